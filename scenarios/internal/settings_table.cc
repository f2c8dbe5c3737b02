#include <algorithm>
#include <array>
#include <cctype>
#include <cstddef>
#include <iomanip>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "hmpc/geometry/box.h"
#include "hmpc/mpc/model.h"
#include "hmpc/mpc/state_limits.h"
#include "hmpc/scenarios/internal/loader_rules.h"

namespace hmpc::scenarios::internal {

std::vector<double> ModelDefault(const mpc::LinearModel& model, const std::string& key) {
  for (const auto& [group, values] : model.default_limits) {
    if (group == key) return values;
  }
  return {};
}

LimitsConfig ModelLimits(const mpc::LinearModel& model) {
  LimitsConfig limits;
  for (const mpc::LimitGroup& group : mpc::LimitGroups()) {
    std::vector<double> values = ModelDefault(model, group.key);
    const LimitSource source = values.empty() ? LimitSource::kOff : LimitSource::kModel;
    limits.groups.push_back({group.key, std::move(values), source});
  }
  return limits;
}

void ResolveLimits(const mpc::LinearModel& model, LimitsConfig* limits) {
  mpc::LimitValues values;
  for (const LimitsConfig::Group& group : limits->groups) {
    if (!group.values.empty()) values.emplace_back(group.key, group.values);
  }
  limits->state = mpc::MakeStateLimits(model.state_names, values);
}

std::string LimitRule(const std::invalid_argument& e) {
  const std::string what = e.what();
  const std::size_t at = what.find("failed: ");
  std::string rule = at == std::string::npos ? what : what.substr(at + 8);
  const std::size_t colon = rule.find(": ");  // "limits.velocity[2]: ..." -> the rule alone
  if (rule.rfind("limits", 0) == 0 && colon != std::string::npos) rule = rule.substr(colon + 2);
  return rule;
}

const std::vector<Setting>& Settings() {
  static const std::vector<Setting> kSettings = {
      {"mpc.formulation", "formulation", "avoid|paper",
       "paper (the seed's PWA trap -> MLD) | avoid (face disjunctions); default avoid",
       [](const RawValue& v, Scenario* s) {
         return ReadEnum(v, ParseFormulation, {Formulation::kPaper, Formulation::kAvoid},
                         &s->mpc.formulation);
       }},
      {"mpc.horizon", "horizon", "INT", "MPC horizon N, integer >= 1; default 4",
       [](const RawValue& v, Scenario* s) {
         return ReadIntegerAs(v, 1, false, &s->mpc.horizon);
       }},
      {"mpc.terminal", "terminal", "equality|cost", "equality (x_N = x_goal) | cost; default cost",
       [](const RawValue& v, Scenario* s) {
         return ReadEnum(v, ParseTerminal, {TerminalKind::kEquality, TerminalKind::kCost},
                         &s->mpc.terminal);
       }},
      {"mpc.weights.state", "weight-state", "FLOAT", "state weight (Q = w I), > 0; default 1",
       [](const RawValue& v, Scenario* s) {
         return ReadPositive(v, &s->mpc.weights.state);
       }},
      {"mpc.weights.input", "weight-input", "FLOAT", "input weight (R = w I), >= 0; default 1",
       [](const RawValue& v, Scenario* s) {
         return ReadNonNegative(v, &s->mpc.weights.input);
       }},
      {"mpc.weights.delta", "weight-delta", "FLOAT",
       "binary weight (paper formulation), >= 0; default 1",
       [](const RawValue& v, Scenario* s) {
         return ReadNonNegative(v, &s->mpc.weights.delta);
       }},
      {"mpc.weights.aux", "weight-aux", "FLOAT",
       "auxiliary weight (paper formulation), >= 0; default 1",
       [](const RawValue& v, Scenario* s) {
         return ReadNonNegative(v, &s->mpc.weights.aux);
       }},
      {"mpc.weights.terminal", "weight-terminal", "FLOAT",
       "terminal weight (P = w I), >= 0; default 1",
       [](const RawValue& v, Scenario* s) {
         return ReadNonNegative(v, &s->mpc.weights.terminal);
       }},
      {"mpc.segment_safe", "segment-safe", "BOOL",
       "true | false: segments between samples stay outside every box (avoid only); default "
       "true with avoid",
       [](const RawValue& v, Scenario* s) {
         const Rule broken = ReadBool(v, &s->mpc.segment_safe);
         if (!broken) s->mpc.segment_safe_given = true;
         return broken;
       }},
      {"mpc.clearance", "clearance", "FLOAT", "m, >= 0: every box is inflated by this; default 0",
       [](const RawValue& v, Scenario* s) {
         return ReadNonNegative(v, &s->mpc.clearance_m);
       }},
      {"mpc.reference", "reference", "progress|goal|guide",
       "progress | goal | guide: what the cost pulls toward (points moving along the guide, "
       "the goal, the farthest guide vertex in sight); default progress (goal with the paper "
       "formulation)",
       [](const RawValue& v, Scenario* s) {
         const Rule broken = ReadEnum(
             v, ParseReference,
             {CostReference::kGuideProgress, CostReference::kGoal, CostReference::kGuideVertex},
             &s->mpc.reference);
         if (!broken) s->mpc.reference_given = true;
         return broken;
       }},
      {"mpc.max_steps", "max-steps", "INT",
       "closed-loop steps before giving up, integer >= 1; default 50",
       [](const RawValue& v, Scenario* s) {
         return ReadIntegerAs(v, 1, false, &s->mpc.max_steps);
       }},
      {"mpc.path_safe", "path-safe", "BOOL",
       "true | false: the flown path between samples (the held-input curve) stays outside "
       "every box and within the limits, certified (avoid only); default true with avoid",
       [](const RawValue& v, Scenario* s) {
         const Rule broken = ReadBool(v, &s->mpc.path_safe);
         if (!broken) s->mpc.path_safe_given = true;
         return broken;
       }},
      {"mpc.path_points", "path-points", "INT",
       "points per sample of the path-safe constraints, integer >= 1; default 6",
       [](const RawValue& v, Scenario* s) {
         return ReadIntegerAs(v, 1, false, &s->mpc.path_points);
       }},
      {"planner.algorithm", "planner", "rrtconnect|rrtstar|prmstar|bitstar|informedrrtstar",
       "rrtconnect | rrtstar | prmstar | bitstar | informedrrtstar; default rrtconnect",
       [](const RawValue& v, Scenario* s) {
         return ReadEnum(
             v, planning::ParseGuideAlgorithm,
             {GuideAlgorithm::kRrtConnect, GuideAlgorithm::kRrtStar, GuideAlgorithm::kPrmStar,
              GuideAlgorithm::kBitStar, GuideAlgorithm::kInformedRrtStar},
             &s->planner.algorithm);
       }},
      {"planner.time_limit", "planner-time-limit", "FLOAT",
       "guide planner time limit, s, > 0; default 1",
       [](const RawValue& v, Scenario* s) {
         return ReadPositive(v, &s->planner.time_limit_s);
       }},
      {"planner.seed", "seed", "INT", "planner seed, integer in [1, 4294967295]; default 1",
       [](const RawValue& v, Scenario* s) {
         return ReadIntegerAs(v, 1, true, &s->planner.seed);
       }},
      {"planner.attempts", "planner-attempts", "INT",
       "guides planned from the seeds seed, seed + 1, ...; the fastest to fly at the velocity "
       "limits is kept; integer >= 1; default 8 with rrtconnect, 1 with the optimizing planners",
       [](const RawValue& v, Scenario* s) {
         return ReadIntegerAs(v, 1, false, &s->planner.attempts);
       }},
      {"solver.warm_start", "warm-start", "none|guide|shift|guide+shift",
       "none | guide | shift | guide+shift; default guide",
       [](const RawValue& v, Scenario* s) {
         return ReadEnum(v, ParseWarmStart,
                         {WarmStartStrategy::kNone, WarmStartStrategy::kGuide,
                          WarmStartStrategy::kShift, WarmStartStrategy::kGuideAndShift},
                         &s->solver.warm_start);
       }},
      {"solver.node_limit", "node-limit", "INT",
       "B&B nodes per MPC step, integer >= 1; default 100000",
       [](const RawValue& v, Scenario* s) {
         return ReadIntegerAs(v, 1, false, &s->solver.node_limit);
       }},
      {"solver.qp_limit", "qp-limit", "INT",
       "QP solves per MPC step, every one counted (the warm start's too), integer >= 1; "
       "default none",
       [](const RawValue& v, Scenario* s) {
         return ReadIntegerAs(v, 1, false, &s->solver.qp_limit);
       }},
      {"solver.time_limit", "time-limit", "FLOAT",
       "B&B time limit per MPC step, s, > 0; default 10",
       [](const RawValue& v, Scenario* s) {
         return ReadPositive(v, &s->solver.time_limit_s);
       }},
      {"solver.gap", "gap", "FLOAT",
       "relative gap at which B&B may stop, >= 0 (0: prove); default 0",
       [](const RawValue& v, Scenario* s) {
         return ReadNonNegative(v, &s->solver.gap);
       }},
      {"solver.memory_limit_mb", "memory-limit-mb", "FLOAT",
       "memory of a step's search (its open nodes), MB, > 0; default half the machine's memory",
       [](const RawValue& v, Scenario* s) {
         return ReadPositive(v, &s->solver.memory_limit_mb);
       }},
      {"start.position", "start", "X,Y,Z",
       "start position x,y,z, m, hovering there; default: the file's start",
       [](const RawValue& v, Scenario* s) {
         return ReadHoverPosition(v.text, *s, &s->start);
       }},
      {"goal.position", "goal", "X,Y,Z",
       "goal position x,y,z, m, hovering there (its tolerance stays); default: the file's goal",
       [](const RawValue& v, Scenario* s) {
         return ReadHoverPosition(v.text, *s, &s->goal);
       }},
      // Command line only: the file's `limits` is a section (Loader::ReadLimits).
      {"limits", "limits", "none|model",
       "none | model: no state limits at all, or the model's defaults (replacing the file's "
       "limits section); default: the file's",
       [](const RawValue& v, Scenario* s) -> Rule {
         if (!IsPlainScalar(v) || !IsOneOf(v.text, {"none", "model"})) {
           return "must be none or model (got " + Got(v, true) + ")";
         }
         s->limits = ModelLimits(s->model);
         if (v.text == "none") {
           for (LimitsConfig::Group& group : s->limits.groups) {
             group.values.clear();
             group.source = LimitSource::kOff;
           }
         }
         ResolveLimits(s->model, &s->limits);  // the model's own defaults are valid
         return std::nullopt;
       }},
  };
  return kSettings;
}

std::string EndpointKey(const std::string& which, const Endpoint& endpoint) {
  return which + "." + std::string(ToString(endpoint.form));
}

std::string DescribeBox(const geometry::Box& box) {
  return "min " + FormatVector(box.min_W) + ", max " + FormatVector(box.max_W);
}

std::optional<std::string> LimitViolation(const Scenario& scenario, const Endpoint& endpoint) {
  const std::optional<int> i = mpc::FirstViolatedState(scenario.limits.state, endpoint.state);
  if (!i) return std::nullopt;
  const std::string& name = scenario.model.state_names[static_cast<std::size_t>(*i)];
  for (const mpc::LimitGroup& group : mpc::LimitGroups()) {
    for (std::size_t k = 0; k < group.states.size(); ++k) {
      if (name != group.states[k]) continue;
      // The limit as its group gives it, the state in the same unit to 6 digits.
      const auto config = std::find_if(scenario.limits.groups.begin(), scenario.limits.groups.end(),
                                       [&](const LimitsConfig::Group& g) {
                                         return g.key == group.key;
                                       });
      std::ostringstream value;
      value << std::setprecision(6) << endpoint.state[*i] / group.to_model_units;
      return "state[" + std::to_string(*i) + "] ('" + name + "') = " + value.str() + " " +
             group.unit + " is outside limits." + group.key + "[" + std::to_string(k) +
             "] = " + FormatNumber(config->values[k]) + " " + group.unit +
             " (|value| must be <= the limit; raise it or write limits: none)";
    }
  }
  return "state[" + std::to_string(*i) + "] ('" + name + "') is outside the state limits";
}

std::optional<Problem> CheckCrossRules(const Scenario& scenario) {
  if (scenario.mpc.formulation == Formulation::kPaper && scenario.mpc.segment_safe_given &&
      scenario.mpc.segment_safe) {
    return Problem{"mpc.segment_safe",
                   "is true, but segment_safe applies to formulation avoid only (mpc.formulation "
                   "is paper); set it to false or remove it",
                   {"mpc.segment_safe", "mpc.formulation"}};
  }
  if (scenario.mpc.path_safe_given && scenario.mpc.path_safe) {
    if (scenario.mpc.formulation == Formulation::kPaper) {
      return Problem{"mpc.path_safe",
                     "is true, but path_safe applies to formulation avoid only (mpc.formulation "
                     "is paper: the seed constrains the samples only); set it to false or "
                     "remove it",
                     {"mpc.path_safe", "mpc.formulation"}};
    }
    if (!scenario.model.is_continuous) {
      return Problem{"mpc.path_safe",
                     "is true, but the model is discrete (Ad, Bd): the flown path between "
                     "samples needs the continuous model (Ac, Bc); set it to false",
                     {"mpc.path_safe"}};
    }
  }
  const std::pair<const char*, const Endpoint*> limited[] = {{"start", &scenario.start},
                                                             {"goal", &scenario.goal}};
  for (const auto& [which, endpoint] : limited) {
    if (std::optional<std::string> violation = LimitViolation(scenario, *endpoint)) {
      return Problem{
          EndpointKey(which, *endpoint), *violation, {"limits", EndpointKey(which, *endpoint)}};
    }
  }
  const std::pair<const char*, const Endpoint*> endpoints[] = {{"start", &scenario.start},
                                                               {"goal", &scenario.goal}};
  for (const auto& [which, endpoint] : endpoints) {
    for (std::size_t j = 0; j < scenario.obstacles.size(); ++j) {
      const Obstacle& obstacle = scenario.obstacles[j];
      if (obstacle.box.Inflated(scenario.mpc.clearance_m).ContainsStrictly(endpoint->p_W)) {
        return Problem{
            EndpointKey(which, *endpoint),
            "position " + FormatVector(endpoint->p_W) + " is inside obstacles[" +
                std::to_string(j) + "] \"" + obstacle.name + "\" (" + DescribeBox(obstacle.box) +
                ") inflated by mpc.clearance = " + FormatNumber(scenario.mpc.clearance_m),
            {"mpc.clearance", EndpointKey(which, *endpoint)}};
      }
    }
  }
  return std::nullopt;
}

void ResolveSegmentSafe(MpcConfig* mpc, bool continuous_model) {
  if (!mpc->reference_given) {
    mpc->reference = mpc->formulation == Formulation::kPaper ? CostReference::kGoal
                                                             : CostReference::kGuideProgress;
  }
  if (mpc->formulation == Formulation::kPaper) {
    mpc->segment_safe = false;
  } else if (!mpc->segment_safe_given) {
    mpc->segment_safe = true;
  }
  if (mpc->formulation == Formulation::kPaper || !continuous_model) {
    mpc->path_safe = false;
  } else if (!mpc->path_safe_given) {
    mpc->path_safe = true;
  }
}

Eigen::VectorXd HoverState(const Eigen::Vector3d& p, const std::array<int, 3>& position_states,
                           int num_states) {
  Eigen::VectorXd state = Eigen::VectorXd::Zero(num_states);
  for (std::size_t axis = 0; axis < 3; ++axis) {
    state[position_states[axis]] = p[static_cast<Eigen::Index>(axis)];
  }
  return state;
}

Rule ReadHoverPosition(const std::string& text, const Scenario& scenario, Endpoint* endpoint) {
  const std::string must = "must be three numbers x,y,z (got \"" + text + "\")";
  Eigen::Vector3d p;
  std::size_t begin = 0;
  for (Eigen::Index axis = 0; axis < 3; ++axis) {
    const std::size_t comma = text.find(',', begin);
    if ((axis < 2) == (comma == std::string::npos)) return must;
    RawValue item;
    item.text = text.substr(begin, comma == std::string::npos ? std::string::npos : comma - begin);
    item.text.erase(0, item.text.find_first_not_of(' '));
    item.text.erase(item.text.find_last_not_of(' ') + 1);
    if (ReadNumber(item, &p[axis])) return must;
    begin = comma + 1;
  }
  for (Eigen::Index k = 0; k < 3; ++k) {
    if (p[k] >= scenario.workspace.min_W[k] && p[k] <= scenario.workspace.max_W[k]) continue;
    return std::string("must be inside the workspace: ") + "xyz"[k] + " in [" +
           FormatNumber(scenario.workspace.min_W[k]) + ", " +
           FormatNumber(scenario.workspace.max_W[k]) + "] (got " + FormatNumber(p[k]) + ")";
  }
  const std::optional<std::array<int, 3>> states = mpc::FindPositionStates(scenario.model.C);
  if (!states) {
    return std::string(
        "the model's C does not select three position states, so the hover state is undefined; "
        "give the state in the file instead");
  }
  endpoint->form = PointForm::kPosition;
  endpoint->p_W = p;
  endpoint->state = HoverState(p, *states, scenario.model.num_states());
  return std::nullopt;
}

bool IsName(const std::string& text) {
  if (text.empty()) return false;
  for (const char c : text) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-')) return false;
  }
  return true;
}

const Setting* FindSetting(std::string_view name) {
  if (name.substr(0, 2) == "--") name.remove_prefix(2);
  for (const Setting& setting : Settings()) {
    if (name == setting.option || name == setting.key) return &setting;
  }
  return nullptr;
}

}  // namespace hmpc::scenarios::internal
