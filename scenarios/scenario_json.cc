#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "hmpc/scenarios/internal/loader_rules.h"
#include "hmpc/scenarios/load_scenario.h"

namespace hmpc::scenarios {

using internal::kPi;

std::string ToJson(const Scenario& scenario, int indent) {
  using nlohmann::ordered_json;
  const auto vector = [](const Eigen::VectorXd& v) {
    return ordered_json(std::vector<double>(v.data(), v.data() + v.size()));
  };
  const auto endpoint = [&](const Endpoint& e) {
    ordered_json out;
    out["given"] = ToString(e.form);
    out["position"] = vector(e.p_W);
    out["state"] = vector(e.state);
    return out;
  };
  ordered_json config;
  config["name"] = scenario.name;
  config["description"] = scenario.description;
  config["file"] = scenario.file;
  config["model"] = scenario.model_id;
  config["model_source"] = scenario.model_path;
  config["state_names"] = scenario.model.state_names;
  config["input_names"] = scenario.model.input_names;
  config["sample_time"] = scenario.sample_time_s;
  config["start"] = endpoint(scenario.start);
  config["goal"] = endpoint(scenario.goal);
  config["goal"]["tolerance"] = scenario.goal_tolerance_m;
  ordered_json& input = config["input"];
  input["given_in"] = ToString(scenario.input.given_in);
  input["lower"] = vector(scenario.input.lower);
  input["upper"] = vector(scenario.input.upper);
  if (scenario.input.given_in == InputUnits::kDegrees) {
    input["lower_deg"] = vector(scenario.input.lower * (180.0 / kPi));
    input["upper_deg"] = vector(scenario.input.upper * (180.0 / kPi));
  }
  config["workspace"] = {{"min", vector(scenario.workspace.min_W)},
                         {"max", vector(scenario.workspace.max_W)}};
  config["obstacles"] = ordered_json::array();
  for (const Obstacle& obstacle : scenario.obstacles) {
    config["obstacles"].push_back({{"name", obstacle.name},
                                   {"min", vector(obstacle.box.min_W)},
                                   {"max", vector(obstacle.box.max_W)}});
  }
  ordered_json& limits = config["limits"];
  limits = ordered_json::object();
  ordered_json sources = ordered_json::object();
  for (const LimitsConfig::Group& group : scenario.limits.groups) {
    limits[group.key] = group.values.empty() ? ordered_json(nullptr) : ordered_json(group.values);
    sources[group.key] = ToString(group.source);
  }
  limits["source"] = std::move(sources);
  const MpcConfig& mpc = scenario.mpc;
  config["mpc"] = {{"formulation", ToString(mpc.formulation)},
                   {"horizon", mpc.horizon},
                   {"terminal", ToString(mpc.terminal)},
                   {"weights",
                    {{"state", mpc.weights.state},
                     {"input", mpc.weights.input},
                     {"delta", mpc.weights.delta},
                     {"aux", mpc.weights.aux},
                     {"terminal", mpc.weights.terminal}}},
                   {"segment_safe", mpc.segment_safe},
                   {"path_safe", mpc.path_safe},
                   {"path_points", mpc.path_points},
                   {"clearance", mpc.clearance_m},
                   {"reference", ToString(mpc.reference)},
                   {"max_steps", mpc.max_steps}};
  config["planner"] = {{"algorithm", ToString(scenario.planner.algorithm)},
                       {"time_limit", scenario.planner.time_limit_s},
                       {"seed", scenario.planner.seed},
                       {"attempts", EffectiveAttempts(scenario.planner)}};
  config["solver"] = {
      {"warm_start", ToString(scenario.solver.warm_start)},
      {"node_limit", scenario.solver.node_limit},
      {"qp_limit", scenario.solver.qp_limit > 0 ? ordered_json(scenario.solver.qp_limit)
                                                : ordered_json(nullptr)},
      {"time_limit", scenario.solver.time_limit_s},
      {"gap", scenario.solver.gap},
      {"memory_limit_mb", EffectiveMemoryLimitMb(scenario.solver)}};
  ordered_json& overrides = config["overrides"];
  overrides = ordered_json::object();
  for (const auto& [option, value] : scenario.overrides) overrides["--" + option] = value;
  // Free text may hold any bytes: replace invalid UTF-8 rather than throw.
  return config.dump(indent, ' ', false, ordered_json::error_handler_t::replace);
}

}  // namespace hmpc::scenarios
