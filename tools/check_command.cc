// `hmpc check FILE.yaml [overrides]`: validates a scenario file, applies the
// command-line overrides of its mpc, planner and solver keys, checks what the
// MIQP needs of it (MakeSpec: the flown path's margins, the fixed points), and
// prints the effective settings (the "config" object of a result file) as JSON.

#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "hmpc/scenarios/load_scenario.h"
#include "hmpc/tools/commands.h"
#include "hmpc/tools/outputs.h"
#include "hmpc/tools/query/query.h"
#include "hmpc/tools/scenario_overrides.h"

namespace hmpc::tools {
namespace {

struct CheckOptions {
  std::string file;
  ScenarioOverrideOptions overrides;
};

}  // namespace

void RegisterCheckCommand(CLI::App& app, CommandRun* run) {
  CLI::App* cmd = app.add_subcommand(
      "check", "Validate a scenario file and print its effective settings as JSON");
  auto options = std::make_shared<CheckOptions>();
  cmd->add_option("file", options->file, "Scenario YAML file")->required();
  options->overrides.AddTo(cmd);
  cmd->callback([run, options] {
    *run = [options] {
      try {
        scenarios::Scenario scenario = scenarios::LoadScenario(options->file);
        scenarios::ApplyOverrides(&scenario, options->overrides.Given());
        (void)query::MakeSpec(scenario);  // the margins and fixed points, as `hmpc plan` would
        nlohmann::ordered_json settings =
            nlohmann::ordered_json::parse(scenarios::ToJson(scenario));
        Stamp(&settings);
        std::cout << settings.dump(2) << "\n";
        return kExitOk;
      } catch (const scenarios::ScenarioError& e) {
        std::cerr << e.what() << "\n";
        return kExitBadInput;
      }
    };
  });
}

}  // namespace hmpc::tools
