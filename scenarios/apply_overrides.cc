#include <algorithm>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "hmpc/geometry/contract.h"
#include "hmpc/scenarios/internal/loader_rules.h"
#include "hmpc/scenarios/load_scenario.h"

namespace hmpc::scenarios {

using internal::CheckCrossRules;
using internal::FindSetting;
using internal::JoinNames;
using internal::Problem;
using internal::RawValue;
using internal::ResolveSegmentSafe;
using internal::Rule;
using internal::Setting;
using internal::Settings;

const std::vector<OverridableKey>& OverridableKeys() {
  static const std::vector<OverridableKey> kKeys = [] {
    std::vector<OverridableKey> keys;
    for (const Setting& setting : Settings()) {
      keys.push_back(OverridableKey{setting.option, setting.key, setting.value, setting.help});
    }
    return keys;
  }();
  return kKeys;
}

void ApplyOverrides(Scenario* scenario,
                    const std::vector<std::pair<std::string, std::string>>& overrides) {
  HMPC_THROW_UNLESS(scenario != nullptr, "scenario must not be null");
  Scenario result = *scenario;
  std::vector<const Setting*> applied;
  for (const auto& [name, value] : overrides) {
    const Setting* setting = FindSetting(name);
    if (setting == nullptr) {
      std::vector<std::string> options;
      for (const Setting& s : Settings()) options.emplace_back(s.option);
      const std::string shown = name.substr(0, 2) == "--" ? name : "--" + name;
      throw ScenarioError("", 0, shown,
                          "is not an overridable key; expected one of " + JoinNames(options, "--"));
    }
    RawValue raw;
    raw.text = value;
    if (Rule broken = setting->apply(raw, &result)) {
      throw ScenarioError("", 0, std::string("--") + setting->option, *broken);
    }
    result.overrides.emplace_back(setting->option, value);
    applied.push_back(setting);
  }
  if (const std::optional<Problem> problem = CheckCrossRules(result)) {
    // The file was valid, so an override caused it: name the last one involved.
    std::string option;
    for (const Setting* setting : applied) {
      const auto& causes = problem->causes;
      if (std::find(causes.begin(), causes.end(), setting->key) != causes.end()) {
        option = std::string("--") + setting->option;
      }
    }
    const auto line = result.lines.find(problem->key);
    const std::string where = line == result.lines.end()
                                  ? ""
                                  : " (" + result.file + ":" + std::to_string(line->second) + ")";
    throw ScenarioError(option.empty() ? result.file : "", 0, option,
                        problem->key + where + ": " + problem->rule);
  }
  ResolveSegmentSafe(&result.mpc, result.model.is_continuous);
  *scenario = std::move(result);
}

void ApplyOverride(Scenario* scenario, const std::string& option, const std::string& value) {
  ApplyOverrides(scenario, {{option, value}});
}

}  // namespace hmpc::scenarios
