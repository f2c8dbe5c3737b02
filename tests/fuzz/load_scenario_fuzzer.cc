// libFuzzer target for the scenario loader: any bytes must either load into a
// Scenario that keeps every documented invariant, or throw ScenarioError.
// Any other exception, a sanitizer report, a hang or an abort is a bug.
//
// Lines of the form "#--option=value" (YAML comments, so the parse ignores them)
// are applied as command-line overrides, so that ApplyOverrides() is fuzzed too.
// Built with HMPC_BUILD_FUZZERS and run by tools/fuzz_scenario.sh.

#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "hmpc/mpc/model.h"
#include "hmpc/scenarios/load_scenario.h"

namespace {

using hmpc::scenarios::Scenario;

void Require(bool condition, const char* what) {
  if (!condition) {
    std::fprintf(stderr, "broken invariant: %s\n", what);
    std::abort();
  }
}

std::vector<std::pair<std::string, std::string>> OverridesIn(const std::string& text) {
  std::vector<std::pair<std::string, std::string>> overrides;
  std::size_t begin = 0;
  while (begin < text.size()) {
    std::size_t end = text.find('\n', begin);
    if (end == std::string::npos) end = text.size();
    const std::string line = text.substr(begin, end - begin);
    if (line.rfind("#--", 0) == 0) {
      const std::size_t equals = line.find('=');
      if (equals != std::string::npos) {
        overrides.emplace_back(line.substr(1, equals - 1), line.substr(equals + 1));
      }
    }
    begin = end + 1;
  }
  return overrides;
}

void CheckInvariants(const Scenario& s) {
  const int nx = s.model.num_states();
  const int nu = s.model.num_inputs();
  Require(!s.name.empty(), "name");
  Require(std::isfinite(s.sample_time_s) && s.sample_time_s > 0, "sample_time");
  for (const auto* e : {&s.start, &s.goal}) {
    Require(e->state.size() == nx && e->state.allFinite(), "endpoint state");
    Require(s.workspace.Contains(e->p_W), "endpoint in workspace");
    for (const auto& obstacle : s.obstacles) {
      Require(!obstacle.box.Inflated(s.mpc.clearance_m).ContainsStrictly(e->p_W),
              "endpoint outside obstacles");
    }
  }
  Require(std::isfinite(s.goal_tolerance_m) && s.goal_tolerance_m > 0, "tolerance");
  Require(s.input.lower.size() == nu && s.input.upper.size() == nu, "input sizes");
  Require(s.input.lower.allFinite() && s.input.upper.allFinite(), "input finite");
  Require((s.input.lower.array() <= s.input.upper.array()).all(), "input order");
  Require(s.workspace.IsValid(), "workspace");
  for (const auto& obstacle : s.obstacles) {
    Require(obstacle.box.IsValid() && !obstacle.name.empty(), "obstacle");
  }
  Require(s.mpc.horizon >= 1 && s.mpc.max_steps >= 1, "mpc integers");
  Require(std::isfinite(s.mpc.clearance_m) && s.mpc.clearance_m >= 0, "clearance");
  Require(s.mpc.weights.state > 0 && s.mpc.weights.input >= 0 && s.mpc.weights.delta >= 0 &&
              s.mpc.weights.aux >= 0 && s.mpc.weights.terminal >= 0,
          "weights");
  Require(!(s.mpc.formulation == hmpc::scenarios::Formulation::kPaper && s.mpc.segment_safe),
          "segment_safe with paper");
  Require(s.planner.time_limit_s > 0 && std::isfinite(s.planner.time_limit_s), "planner");
  Require(s.planner.seed >= 1, "seed");
  Require(s.solver.node_limit >= 1 && s.solver.time_limit_s > 0 && s.solver.gap >= 0 &&
              std::isfinite(s.solver.time_limit_s) && std::isfinite(s.solver.gap),
          "solver");
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  // Only the built-in model: the fuzzer must not read whatever path it invents.
  static const hmpc::mpc::LinearModel kR50 = hmpc::mpc::BuiltinModel("r50");
  hmpc::scenarios::LoadOptions options;
  options.load_model = [](const std::string& id_or_path) {
    if (id_or_path == "r50") return kR50;
    throw hmpc::mpc::ModelError(id_or_path + ": model files are not read by the fuzzer");
  };
  Scenario scenario;
  try {
    scenario = hmpc::scenarios::LoadScenarioFromString(text, "fuzz.yaml", "", options);
  } catch (const hmpc::scenarios::ScenarioError& e) {
    Require(e.what()[0] != '\0', "message");
    return 0;
  }
  CheckInvariants(scenario);
  try {
    hmpc::scenarios::ApplyOverrides(&scenario, OverridesIn(text));
  } catch (const hmpc::scenarios::ScenarioError& e) {
    Require(e.what()[0] != '\0', "override message");
  }
  CheckInvariants(scenario);
  const nlohmann::json config = nlohmann::json::parse(hmpc::scenarios::ToJson(scenario));
  Require(config.at("mpc").at("horizon").get<int>() == scenario.mpc.horizon, "json");
  return 0;
}
