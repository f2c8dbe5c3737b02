// `hmpc check FILE.yaml [overrides]`: validates a scenario file, applies the
// command-line overrides of its mpc, planner and solver keys, and prints the
// effective settings (the "config" object of a result file) as JSON.

#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "scenarios/load_scenario.h"
#include "tools/commands.h"

namespace hmpc::tools {
namespace {

struct CheckOptions {
  std::string file;
  // One slot per scenarios::OverridableKeys() entry; set iff the option was given.
  std::vector<std::string> values = std::vector<std::string>(scenarios::OverridableKeys().size());
  std::vector<CLI::Option*> options;
};

}  // namespace

void RegisterCheckCommand(CLI::App& app, CommandRun* run) {
  CLI::App* cmd = app.add_subcommand(
      "check", "Validate a scenario file and print its effective settings as JSON");
  auto options = std::make_shared<CheckOptions>();
  cmd->add_option("file", options->file, "Scenario YAML file")->required();
  const std::vector<scenarios::OverridableKey>& keys = scenarios::OverridableKeys();
  for (std::size_t i = 0; i < keys.size(); ++i) {
    options->options.push_back(cmd->add_option("--" + keys[i].option, options->values[i],
                                               keys[i].help + " (overrides " + keys[i].key + ")"));
  }
  cmd->callback([run, options] {
    *run = [options] {
      try {
        scenarios::Scenario scenario = scenarios::LoadScenario(options->file);
        std::vector<std::pair<std::string, std::string>> overrides;
        const std::vector<scenarios::OverridableKey>& all = scenarios::OverridableKeys();
        for (std::size_t i = 0; i < all.size(); ++i) {
          if (options->options[i]->count() > 0) {
            overrides.emplace_back(all[i].option, options->values[i]);
          }
        }
        scenarios::ApplyOverrides(&scenario, overrides);
        std::cout << scenarios::ToJson(scenario) << "\n";
        return kExitOk;
      } catch (const scenarios::ScenarioError& e) {
        std::cerr << e.what() << "\n";
        return kExitBadInput;
      }
    };
  });
}

}  // namespace hmpc::tools
