#include "hmpc/tools/scenario_overrides.h"

#include <algorithm>

#include "hmpc/scenarios/load_scenario.h"

namespace hmpc::tools {

void ScenarioOverrideOptions::AddTo(CLI::App* cmd, const std::vector<std::string>& skip) {
  const std::vector<scenarios::OverridableKey>& keys = scenarios::OverridableKeys();
  values_.assign(keys.size(), "");  // sized before CLI11 takes references into it
  options_.assign(keys.size(), nullptr);
  for (std::size_t i = 0; i < keys.size(); ++i) {
    if (std::find(skip.begin(), skip.end(), keys[i].option) != skip.end()) continue;
    options_[i] = cmd->add_option("--" + keys[i].option, values_[i],
                                  keys[i].help + " (overrides " + keys[i].key + ")")
                      ->type_name(keys[i].value)
                      ->group("Scenario overrides");
  }
}

std::vector<std::pair<std::string, std::string>> ScenarioOverrideOptions::Given() const {
  std::vector<std::pair<std::string, std::string>> given;
  const std::vector<scenarios::OverridableKey>& keys = scenarios::OverridableKeys();
  for (std::size_t i = 0; i < options_.size(); ++i) {
    if (options_[i] != nullptr && options_[i]->count() > 0) {
      given.emplace_back(keys[i].option, values_[i]);
    }
  }
  return given;
}

}  // namespace hmpc::tools
