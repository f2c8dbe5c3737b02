#include "scenarios/load_scenario.h"

#include <algorithm>
#include <array>
#include <cctype>
#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <initializer_list>
#include <iomanip>
#include <limits>
#include <map>
#include <optional>
#include <sstream>
#include <string_view>
#include <system_error>

#include <nlohmann/json.hpp>
#include <yaml-cpp/eventhandler.h>
#include <yaml-cpp/yaml.h>

#include "geometry/contract.h"
#include "mpc/mld/obstacle_encoding.h"

namespace hmpc::scenarios {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr std::size_t kMaxShownChars = 60;  // values quoted in messages are cut to this

std::string Compose(const std::string& source, int line, const std::string& key,
                    const std::string& rule) {
  std::string out;
  if (!source.empty()) {
    out += source;
    if (line > 0) out += ":" + std::to_string(line);
    out += ": ";
  }
  if (!key.empty()) out += key + ": ";
  out += rule;
  return out;
}

// ---------------------------------------------------------------------------
// Formatting values for messages.

// Shortest text that reads back as the same double ("40", "0.0145", "1e+20").
std::string FormatNumber(double value) {
  std::array<char, 64> buffer{};
  const auto result = std::to_chars(buffer.data(), buffer.data() + buffer.size(), value);
  return std::string(buffer.data(), result.ptr);
}

std::string FormatVector(const Eigen::Ref<const Eigen::VectorXd>& v) {
  std::string out = "[";
  for (Eigen::Index i = 0; i < v.size(); ++i) {
    if (i > 0) out += ", ";
    out += FormatNumber(v[i]);
  }
  return out + "]";
}

std::string Quote(std::string_view text) {
  std::string out = "\"";
  const std::size_t shown = std::min(text.size(), kMaxShownChars);
  for (std::size_t i = 0; i < shown; ++i) {
    const char c = text[i];
    if (c == '"' || c == '\\') {
      out += '\\';
      out += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      out += (c == '\n') ? "\\n" : "?";  // keep the message on one line
    } else {
      out += c;
    }
  }
  if (shown < text.size()) out += "...";
  return out + "\"";
}

std::string JoinNames(const std::vector<std::string>& names, const std::string& prefix = "") {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += ", ";
    out += prefix + names[i];
  }
  return out;
}

// ---------------------------------------------------------------------------
// Scalars: one parser for YAML values and command-line overrides.

// A value as the rules see it: a YAML node reduced to what matters for its
// type, or a command-line string (always a plain scalar).
struct RawValue {
  enum class Kind { kScalar, kNull, kMap, kList };
  Kind kind = Kind::kScalar;
  std::string text;     // the scalar as written
  bool quoted = false;  // quoted or tagged !!str: a string, never a number or a boolean
};

RawValue ToRaw(const YAML::Node& node) {
  RawValue value;
  switch (node.Type()) {
    case YAML::NodeType::Scalar:
      value.kind = RawValue::Kind::kScalar;
      value.text = node.Scalar();
      // yaml-cpp tags a quoted scalar "!"; a plain one "?".
      value.quoted = node.Tag() == "!" || node.Tag() == "tag:yaml.org,2002:str";
      break;
    case YAML::NodeType::Sequence:
      value.kind = RawValue::Kind::kList;
      break;
    case YAML::NodeType::Map:
      value.kind = RawValue::Kind::kMap;
      break;
    case YAML::NodeType::Null:
    case YAML::NodeType::Undefined:
      value.kind = RawValue::Kind::kNull;
      break;
  }
  return value;
}

// How a value appears after "got": numbers as written, strings quoted.
std::string Got(const RawValue& value, bool quote_plain) {
  switch (value.kind) {
    case RawValue::Kind::kNull:
      return "null";
    case RawValue::Kind::kMap:
      return "a map";
    case RawValue::Kind::kList:
      return "a list";
    case RawValue::Kind::kScalar:
      break;
  }
  if (value.quoted || quote_plain || value.text.empty() || value.text.size() > kMaxShownChars) {
    return Quote(value.text);
  }
  for (const char c : value.text) {
    if (static_cast<unsigned char>(c) < 0x20) return Quote(value.text);
  }
  return value.text;
}

bool IsPlainScalar(const RawValue& value) {
  return value.kind == RawValue::Kind::kScalar && !value.quoted;
}

bool IsOneOf(std::string_view text, std::initializer_list<std::string_view> spellings) {
  return std::find(spellings.begin(), spellings.end(), text) != spellings.end();
}

using Rule = std::optional<std::string>;  // the broken rule, or std::nullopt if the value is valid

// A finite number, in YAML 1.2 core spelling (.inf and .nan are numbers, but not finite).
Rule ReadNumber(const RawValue& value, double* out) {
  const std::string must = "must be a number (got " + Got(value, false) + ")";
  if (!IsPlainScalar(value)) return must;
  std::string_view text = value.text;
  if (IsOneOf(text, {".inf", ".Inf", ".INF", "+.inf", "+.Inf", "+.INF", "-.inf", "-.Inf", "-.INF",
                     ".nan", ".NaN", ".NAN"})) {
    return "must be finite (got " + value.text + ")";
  }
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);  // from_chars takes no '+'
  // from_chars also reads "inf", "nan" and "infinity", which YAML reads as strings.
  const std::size_t first_digit = (!text.empty() && text.front() == '-') ? 1 : 0;
  if (text.size() <= first_digit ||
      !(std::isdigit(static_cast<unsigned char>(text[first_digit])) || text[first_digit] == '.')) {
    return must;
  }
  double parsed = 0.0;
  const char* end = text.data() + text.size();
  const auto [ptr, error] = std::from_chars(text.data(), end, parsed, std::chars_format::general);
  if (error == std::errc::result_out_of_range) {
    return "must be a finite number within the range of a double (got " + Got(value, false) + ")";
  }
  if (error != std::errc() || ptr != end) return must;
  if (!std::isfinite(parsed)) return "must be finite (got " + value.text + ")";
  *out = parsed;
  return std::nullopt;
}

Rule ReadNumberAbove(const RawValue& value, double limit, bool allow_equal, double* out) {
  double parsed = 0.0;
  if (Rule broken = ReadNumber(value, &parsed)) return broken;
  if (allow_equal ? !(parsed >= limit) : !(parsed > limit)) {
    return std::string("must be ") + (allow_equal ? ">= " : "> ") + FormatNumber(limit) + " (got " +
           value.text + ")";
  }
  *out = parsed;
  return std::nullopt;
}

Rule ReadPositive(const RawValue& value, double* out) {
  return ReadNumberAbove(value, 0.0, false, out);
}
Rule ReadNonNegative(const RawValue& value, double* out) {
  return ReadNumberAbove(value, 0.0, true, out);
}

// An integer written as one (digits with an optional sign), in [min, max]. The
// message states the upper limit only if show_max (it is a type limit elsewhere).
Rule ReadInteger(const RawValue& value, std::int64_t min, std::int64_t max, bool show_max,
                 std::int64_t* out) {
  const std::string full_range = "in [" + std::to_string(min) + ", " + std::to_string(max) + "]";
  const std::string range = show_max ? full_range : ">= " + std::to_string(min);
  const std::string must = "must be an integer " + range + " (got " + Got(value, false) + ")";
  if (!IsPlainScalar(value)) return must;
  std::string_view text = value.text;
  if (!text.empty() && text.front() == '+') text.remove_prefix(1);
  const std::size_t first_digit = (!text.empty() && text.front() == '-') ? 1 : 0;
  if (text.size() <= first_digit) return must;
  for (std::size_t i = first_digit; i < text.size(); ++i) {
    if (!std::isdigit(static_cast<unsigned char>(text[i]))) return must;
  }
  std::int64_t parsed = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, error] = std::from_chars(text.data(), end, parsed);
  if (error == std::errc::result_out_of_range) {
    return "must be an integer " + full_range + " (got " + value.text + ")";
  }
  if (error != std::errc() || ptr != end) return must;
  if (parsed < min) return must;
  if (parsed > max) return "must be an integer " + full_range + " (got " + value.text + ")";
  *out = parsed;
  return std::nullopt;
}

template <typename Int>
Rule ReadIntegerAs(const RawValue& value, std::int64_t min, bool show_max, Int* out) {
  std::int64_t parsed = 0;
  const auto max = static_cast<std::int64_t>(std::numeric_limits<Int>::max());
  if (Rule broken = ReadInteger(value, min, max, show_max, &parsed)) return broken;
  *out = static_cast<Int>(parsed);
  return std::nullopt;
}

Rule ReadBool(const RawValue& value, bool* out) {
  if (IsPlainScalar(value)) {
    if (IsOneOf(value.text, {"true", "True", "TRUE"})) {
      *out = true;
      return std::nullopt;
    }
    if (IsOneOf(value.text, {"false", "False", "FALSE"})) {
      *out = false;
      return std::nullopt;
    }
  }
  return "must be true or false (got " + Got(value, true) + ")";
}

template <typename Enum>
Rule ReadEnum(const RawValue& value, std::optional<Enum> (*parse)(std::string_view),
              std::initializer_list<Enum> all, Enum* out) {
  if (value.kind == RawValue::Kind::kScalar) {
    if (const std::optional<Enum> parsed = parse(value.text)) {
      *out = *parsed;
      return std::nullopt;
    }
  }
  std::string names;
  for (const Enum e : all) {
    if (!names.empty()) names += ", ";
    names += ToString(e);
  }
  return "must be one of " + names + " (got " + Got(value, true) + ")";
}

// ---------------------------------------------------------------------------
// State limits (mpc/state_limits.h): the model's defaults unless the file or an
// override says otherwise.

// The model's default values of a group, or empty.
std::vector<double> ModelDefault(const mpc::LinearModel& model, const std::string& key) {
  for (const auto& [group, values] : model.default_limits) {
    if (group == key) return values;
  }
  return {};
}

// Every group from the model's defaults.
LimitsConfig ModelLimits(const mpc::LinearModel& model) {
  LimitsConfig limits;
  for (const mpc::LimitGroup& group : mpc::LimitGroups()) {
    std::vector<double> values = ModelDefault(model, group.key);
    const LimitSource source = values.empty() ? LimitSource::kOff : LimitSource::kModel;
    limits.groups.push_back({group.key, std::move(values), source});
  }
  return limits;
}

// limits.state from the groups. @throws std::invalid_argument as mpc::MakeStateLimits().
void ResolveLimits(const mpc::LinearModel& model, LimitsConfig* limits) {
  mpc::LimitValues values;
  for (const LimitsConfig::Group& group : limits->groups) {
    if (!group.values.empty()) values.emplace_back(group.key, group.values);
  }
  limits->state = mpc::MakeStateLimits(model.state_names, values);
}

// The rule of mpc::MakeStateLimits()'s message, without the function's prefix.
std::string LimitRule(const std::invalid_argument& e) {
  const std::string what = e.what();
  const std::size_t at = what.find("failed: ");
  std::string rule = at == std::string::npos ? what : what.substr(at + 8);
  const std::size_t colon = rule.find(": ");  // "limits.velocity[2]: ..." -> the rule alone
  if (rule.rfind("limits", 0) == 0 && colon != std::string::npos) rule = rule.substr(colon + 2);
  return rule;
}

// ---------------------------------------------------------------------------
// The keys of the mpc, planner and solver sections: one table drives the file
// and the command line, so that both apply the same rules.

using ApplyFunction = Rule (*)(const RawValue& value, Scenario* scenario);

// `text` as x,y,z [m], the hover state there (the form `position` of a start or goal).
Rule ReadHoverPosition(const std::string& text, const Scenario& scenario, Endpoint* endpoint);

struct Setting {
  const char* key;     // path in the file
  const char* option;  // command-line option without "--"
  const char* value;   // what the option takes, for --help: INT, FLOAT, BOOL, X,Y,Z, a|b
  const char* help;
  ApplyFunction apply;
};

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

// ---------------------------------------------------------------------------
// Rules that involve several keys: checked after loading and after overrides.

struct Problem {
  std::string key;                  // where the problem shows in the file
  std::string rule;                 // what is wrong
  std::vector<std::string> causes;  // the keys whose override can cause it
};

std::string EndpointKey(const std::string& which, const Endpoint& endpoint) {
  return which + "." + std::string(ToString(endpoint.form));
}

std::string DescribeBox(const geometry::Box& box) {
  return "min " + FormatVector(box.min_W) + ", max " + FormatVector(box.max_W);
}

// Where |x| <= bound fails for an endpoint given as a state, in words.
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

// The effective segment_safe and path_safe: avoid-only, true by default
// (path_safe also needs a continuous model); and the effective reference:
// progress by default, goal (the seed's J) with the paper formulation.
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

// The hover state at position p: the position states p, every other state 0.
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

// ---------------------------------------------------------------------------
// The loader.

// A node with the key path and the 1-based line where it was written.
struct Located {
  YAML::Node node;
  std::string path;
  int line = 0;
};

struct Entry {
  std::string key;
  Located value;
};

int LineOf(const YAML::Node& node, int fallback) {
  const YAML::Mark mark = node.Mark();
  return mark.line >= 0 ? mark.line + 1 : fallback;
}

class Loader {
 public:
  Loader(std::string source, std::string base_dir, const LoadOptions& options)
      : source_(std::move(source)), base_dir_(std::move(base_dir)), options_(options) {}

  Scenario Load(const std::string& text);

 private:
  [[noreturn]] void Fail(int line, const std::string& path, const std::string& rule) const {
    throw ScenarioError(source_, line, path, rule);
  }
  void Check(const Located& where, const Rule& broken) const {
    if (broken) Fail(where.line, where.path, *broken);
  }

  std::vector<Entry> ReadMap(const Located& where, const std::vector<std::string>& allowed);
  static const Located* Find(const std::vector<Entry>& entries, const std::string& key);
  const Located& Require(const std::vector<Entry>& entries, const Located& where,
                         const std::string& key) const;
  Located Element(const Located& list, std::size_t i, const YAML::Node& node) const;

  std::string ReadString(const Located& where) const;
  double ReadNumberAt(const Located& where) const;
  Eigen::VectorXd ReadVector(const Located& where, Eigen::Index size,
                             const std::string& what) const;
  void ReadModel(const Located& where);
  void ReadEndpoint(const Located& where, bool is_goal, Endpoint* endpoint);
  void ReadInput(const Located& where);
  void ReadWorkspace(const Located& where);
  void ReadObstacles(const Located& where);
  void ReadLimits(const Located& where);
  void ReadSection(const Located& where);
  void CheckPlacement() const;

  std::string source_;
  std::string base_dir_;
  const LoadOptions& options_;
  Scenario scenario_;
  std::optional<std::array<int, 3>> position_states_;
  std::map<std::string, int> obstacle_lines_;  // obstacles[i] -> line
};

std::vector<Entry> Loader::ReadMap(const Located& where, const std::vector<std::string>& allowed) {
  const RawValue raw = ToRaw(where.node);
  if (raw.kind != RawValue::Kind::kMap) {
    Fail(where.line, where.path, "must be a map (got " + Got(raw, true) + ")");
  }
  std::vector<Entry> entries;
  std::map<std::string, int> first_line;
  for (auto it = where.node.begin(); it != where.node.end(); ++it) {
    // Copies: the iterator's operator-> returns a temporary proxy.
    const YAML::Node key_node = it->first;
    const YAML::Node value_node = it->second;
    const int key_line = LineOf(key_node, where.line);
    const RawValue key = ToRaw(key_node);
    if (key.kind != RawValue::Kind::kScalar) {
      Fail(key_line, where.path, "keys must be names (got " + Got(key, true) + " as a key)");
    }
    const std::string path = where.path.empty() ? key.text : where.path + "." + key.text;
    if (std::find(allowed.begin(), allowed.end(), key.text) == allowed.end()) {
      Fail(key_line, path, "unknown key; expected one of " + JoinNames(allowed));
    }
    const auto [previous, inserted] = first_line.emplace(key.text, key_line);
    if (!inserted) {
      Fail(key_line, path,
           "duplicate key (first given at line " + std::to_string(previous->second) + ")");
    }
    // A missing value (null) has the mark of whatever follows it: use the key's line.
    const int line = value_node.IsNull() ? key_line : LineOf(value_node, key_line);
    entries.push_back(Entry{key.text, Located{value_node, path, line}});
    scenario_.lines[path] = line;
  }
  return entries;
}

const Located* Loader::Find(const std::vector<Entry>& entries, const std::string& key) {
  for (const Entry& entry : entries) {
    if (entry.key == key) return &entry.value;
  }
  return nullptr;
}

const Located& Loader::Require(const std::vector<Entry>& entries, const Located& where,
                               const std::string& key) const {
  const Located* found = Find(entries, key);
  if (found == nullptr) {
    Fail(where.line, where.path.empty() ? key : where.path + "." + key, "missing required key");
  }
  return *found;
}

Located Loader::Element(const Located& list, std::size_t i, const YAML::Node& node) const {
  return Located{node, list.path + "[" + std::to_string(i) + "]",
                 node.IsNull() ? list.line : LineOf(node, list.line)};
}

std::string Loader::ReadString(const Located& where) const {
  const RawValue raw = ToRaw(where.node);
  if (raw.kind != RawValue::Kind::kScalar) {
    Fail(where.line, where.path, "must be a string (got " + Got(raw, true) + ")");
  }
  return raw.text;
}

double Loader::ReadNumberAt(const Located& where) const {
  double value = 0.0;
  Check(where, ReadNumber(ToRaw(where.node), &value));
  return value;
}

Eigen::VectorXd Loader::ReadVector(const Located& where, Eigen::Index size,
                                   const std::string& what) const {
  const RawValue raw = ToRaw(where.node);
  const std::string expected = std::to_string(size) + " numbers" + what;
  if (raw.kind != RawValue::Kind::kList) {
    Fail(where.line, where.path, "must be a list of " + expected + " (got " + Got(raw, true) + ")");
  }
  if (where.node.size() != static_cast<std::size_t>(size)) {
    Fail(where.line, where.path,
         "must have " + expected + " (got " + std::to_string(where.node.size()) + ")");
  }
  Eigen::VectorXd v(size);
  std::size_t i = 0;
  for (auto it = where.node.begin(); it != where.node.end(); ++it, ++i) {
    v[static_cast<Eigen::Index>(i)] = ReadNumberAt(Element(where, i, *it));
  }
  return v;
}

void Loader::ReadModel(const Located& where) {
  scenario_.model_id = ReadString(where);
  if (scenario_.model_id.empty()) {
    Fail(where.line, where.path,
         "must be a built-in model id (" + JoinNames(mpc::BuiltinModelIds()) +
             ") or the path of a model JSON file (got \"\")");
  }
  const std::vector<std::string> builtin = mpc::BuiltinModelIds();
  if (std::find(builtin.begin(), builtin.end(), scenario_.model_id) != builtin.end()) {
    scenario_.model_path = scenario_.model_id;
  } else {
    std::filesystem::path path(scenario_.model_id);
    if (path.is_relative() && !base_dir_.empty()) path = std::filesystem::path(base_dir_) / path;
    scenario_.model_path = path.lexically_normal().string();
  }
  try {
    scenario_.model = options_.load_model ? options_.load_model(scenario_.model_path)
                                          : mpc::LoadModel(scenario_.model_path);
  } catch (const mpc::ModelError& e) {
    Fail(where.line, where.path, e.what());
  } catch (const std::exception& e) {
    Fail(where.line, where.path, std::string("cannot load the model: ") + e.what());
  }
  position_states_ = mpc::FindPositionStates(scenario_.model.C);
}

void Loader::ReadEndpoint(const Located& where, bool is_goal, Endpoint* endpoint) {
  const std::vector<Entry> entries =
      ReadMap(where, is_goal ? std::vector<std::string>{"position", "state", "tolerance"}
                             : std::vector<std::string>{"position", "state"});
  const Located* position = Find(entries, "position");
  const Located* state = Find(entries, "state");
  if ((position == nullptr) == (state == nullptr)) {
    const int line = position == nullptr ? where.line : std::max(position->line, state->line);
    Fail(line, where.path,
         std::string("must have exactly one of position, state (got ") +
             (position == nullptr ? "neither" : "both") + ")");
  }
  const int nx = scenario_.model.num_states();
  if (position != nullptr) {
    endpoint->form = PointForm::kPosition;
    endpoint->p_W = ReadVector(*position, 3, " [x, y, z]");
    if (!position_states_) {
      Fail(position->line, position->path,
           "the model's C does not select three position states, so the hover state is "
           "undefined; give " +
               where.path + ".state instead");
    }
    endpoint->state = HoverState(endpoint->p_W, *position_states_, nx);
  } else {
    endpoint->form = PointForm::kState;
    endpoint->state = ReadVector(*state, nx, ", one per model state");
    endpoint->p_W = scenario_.model.C * endpoint->state;
  }
  if (const Located* tolerance = Find(entries, "tolerance")) {
    Check(*tolerance, ReadPositive(ToRaw(tolerance->node), &scenario_.goal_tolerance_m));
  }
}

void Loader::ReadInput(const Located& where) {
  const std::vector<Entry> entries = ReadMap(where, {"lower", "upper", "lower_deg", "upper_deg"});
  std::vector<std::string> given;
  for (const Entry& entry : entries) given.push_back(entry.key);
  std::vector<std::string> sorted = given;
  std::sort(sorted.begin(), sorted.end());
  const bool model_units = sorted == std::vector<std::string>{"lower", "upper"};
  const bool degrees = sorted == std::vector<std::string>{"lower_deg", "upper_deg"};
  if (!model_units && !degrees) {
    Fail(where.line, where.path,
         "must have exactly one pair, lower/upper or lower_deg/upper_deg (got " +
             (given.empty() ? std::string("none") : JoinNames(given)) + ")");
  }
  const std::string suffix = degrees ? "_deg" : "";
  const Located& lower_at = *Find(entries, "lower" + suffix);
  const Located& upper_at = *Find(entries, "upper" + suffix);
  const int nu = scenario_.model.num_inputs();
  const Eigen::VectorXd lower = ReadVector(lower_at, nu, ", one per model input");
  const Eigen::VectorXd upper = ReadVector(upper_at, nu, ", one per model input");
  for (Eigen::Index i = 0; i < nu; ++i) {
    if (!(lower[i] <= upper[i])) {
      const std::string index = "[" + std::to_string(i) + "]";
      Fail(LineOf(lower_at.node[static_cast<std::size_t>(i)], lower_at.line), lower_at.path + index,
           "must be <= upper" + suffix + index + " (" + FormatNumber(lower[i]) + " > " +
               FormatNumber(upper[i]) + ")");
    }
  }
  // ±30° written as ±0.5236: degrees that look like radians.
  if (degrees && std::max(lower.cwiseAbs().maxCoeff(), upper.cwiseAbs().maxCoeff()) < 2.0 &&
      (lower.cwiseAbs().maxCoeff() > 0.0 || upper.cwiseAbs().maxCoeff() > 0.0)) {
    scenario_.warnings.push_back(Compose(
        source_, lower_at.line, lower_at.path,
        "every value of lower_deg and upper_deg is below 2 in magnitude: they look like "
        "radians, but are read as degrees (a bound of " +
            FormatNumber(std::max(lower.cwiseAbs().maxCoeff(), upper.cwiseAbs().maxCoeff())) +
            " deg = " +
            FormatNumber(std::max(lower.cwiseAbs().maxCoeff(), upper.cwiseAbs().maxCoeff()) * kPi /
                         180.0) +
            " model units); write lower/upper for model units"));
  }
  scenario_.input.given_in = degrees ? InputUnits::kDegrees : InputUnits::kModel;
  // pi/180 first: x * pi would overflow for |x| near the largest double.
  const double scale = degrees ? kPi / 180.0 : 1.0;
  scenario_.input.lower = lower * scale;
  scenario_.input.upper = upper * scale;
}

void Loader::ReadWorkspace(const Located& where) {
  const std::vector<Entry> entries = ReadMap(where, {"min", "max"});
  const Located& min_at = Require(entries, where, "min");
  const Located& max_at = Require(entries, where, "max");
  scenario_.workspace.min_W = ReadVector(min_at, 3, " [x, y, z]");
  scenario_.workspace.max_W = ReadVector(max_at, 3, " [x, y, z]");
  for (std::size_t i = 0; i < 3; ++i) {
    const auto k = static_cast<Eigen::Index>(i);
    if (!(scenario_.workspace.max_W[k] > scenario_.workspace.min_W[k])) {
      const std::string index = "[" + std::to_string(i) + "]";
      Fail(LineOf(max_at.node[i], max_at.line), max_at.path + index,
           "must be greater than min" + index + " (" + FormatNumber(scenario_.workspace.max_W[k]) +
               " <= " + FormatNumber(scenario_.workspace.min_W[k]) + ")");
    }
  }
}

void Loader::ReadObstacles(const Located& where) {
  const RawValue raw = ToRaw(where.node);
  if (raw.kind != RawValue::Kind::kList) {
    Fail(where.line, where.path,
         "must be a list of boxes {name, min, max} (got " + Got(raw, true) + ")");
  }
  std::map<std::string, std::size_t> names;
  std::size_t i = 0;
  for (auto it = where.node.begin(); it != where.node.end(); ++it, ++i) {
    const Located at = Element(where, i, *it);
    scenario_.lines[at.path] = at.line;
    const std::vector<Entry> entries = ReadMap(at, {"name", "min", "max"});
    Obstacle obstacle;
    obstacle.name = "obstacle" + std::to_string(i);
    const Located* name_at = Find(entries, "name");
    if (name_at != nullptr) {
      obstacle.name = ReadString(*name_at);
      if (!IsName(obstacle.name)) {
        Fail(name_at->line, name_at->path,
             "must match [A-Za-z0-9_-]+ (got " + Quote(obstacle.name) + ")");
      }
    }
    const Located& min_at = Require(entries, at, "min");
    const Located& max_at = Require(entries, at, "max");
    obstacle.box.min_W = ReadVector(min_at, 3, " [x, y, z]");
    obstacle.box.max_W = ReadVector(max_at, 3, " [x, y, z]");
    for (std::size_t axis = 0; axis < 3; ++axis) {
      const auto k = static_cast<Eigen::Index>(axis);
      if (!(obstacle.box.max_W[k] > obstacle.box.min_W[k])) {
        const std::string index = "[" + std::to_string(axis) + "]";
        Fail(LineOf(max_at.node[axis], max_at.line), max_at.path + index,
             "must be greater than min" + index + " (" + FormatNumber(obstacle.box.max_W[k]) +
                 " <= " + FormatNumber(obstacle.box.min_W[k]) + ")");
      }
    }
    const auto [previous, inserted] = names.emplace(obstacle.name, i);
    if (!inserted) {
      Fail(name_at != nullptr ? name_at->line : at.line,
           name_at != nullptr ? name_at->path : at.path,
           "name " + Quote(obstacle.name) + " is already used by obstacles[" +
               std::to_string(previous->second) + "]; names must be unique");
    }
    scenario_.obstacles.push_back(std::move(obstacle));
  }
}

// `limits: none`, or a map of groups, each a list of positive numbers in the
// group's unit or `none`; groups not named keep the model's defaults.
void Loader::ReadLimits(const Located& where) {
  const RawValue raw = ToRaw(where.node);
  if (raw.kind == RawValue::Kind::kScalar && IsPlainScalar(raw) && raw.text == "none") {
    for (LimitsConfig::Group& group : scenario_.limits.groups) {
      group.values.clear();
      group.source = LimitSource::kOff;
    }
    scenario_.limits.state = mpc::MakeStateLimits(scenario_.model.state_names, {});
    return;
  }
  if (raw.kind != RawValue::Kind::kMap) {
    Fail(where.line, where.path,
         "must be none or a map of velocity, attitude_deg, rate_deg_s, flapping_deg (got " +
             Got(raw, false) + ")");
  }
  std::vector<std::string> keys;
  for (const mpc::LimitGroup& group : mpc::LimitGroups()) keys.emplace_back(group.key);
  for (const Entry& entry : ReadMap(where, keys)) {
    const mpc::LimitGroup& group = *mpc::FindLimitGroup(entry.key);
    LimitsConfig::Group& out =
        *std::find_if(scenario_.limits.groups.begin(), scenario_.limits.groups.end(),
                      [&](const LimitsConfig::Group& g) {
                        return g.key == entry.key;
                      });
    const RawValue value = ToRaw(entry.value.node);
    if (value.kind == RawValue::Kind::kScalar && IsPlainScalar(value) && value.text == "none") {
      out.values.clear();
      out.source = LimitSource::kOff;
      continue;
    }
    std::string names;
    for (const char* state : group.states) names += std::string(names.empty() ? "" : ", ") + state;
    const Eigen::VectorXd values =
        ReadVector(entry.value, static_cast<Eigen::Index>(group.states.size()),
                   " [" + names + "] in " + group.unit + ", or none");
    for (Eigen::Index k = 0; k < values.size(); ++k) {
      if (!(values[k] > 0.0)) {
        Fail(LineOf(entry.value.node[static_cast<std::size_t>(k)], entry.value.line),
             entry.value.path + "[" + std::to_string(k) + "]",
             "must be > 0 (a bound on |" + std::string(group.states[static_cast<std::size_t>(k)]) +
                 "| in " + group.unit + "; got " + FormatNumber(values[k]) + ")");
      }
    }
    out.values.assign(values.data(), values.data() + values.size());
    out.source = LimitSource::kFile;
    try {
      ResolveLimits(scenario_.model, &scenario_.limits);
    } catch (const std::invalid_argument& e) {
      Fail(entry.value.line, entry.value.path, LimitRule(e));
    }
  }
  ResolveLimits(scenario_.model, &scenario_.limits);
}

// Reads an mpc, planner or solver map (or mpc.weights) by the Settings() table.
void Loader::ReadSection(const Located& where) {
  const std::string prefix = where.path + ".";
  std::vector<std::string> allowed;
  for (const Setting& setting : Settings()) {
    const std::string_view key = setting.key;
    if (key.substr(0, prefix.size()) != prefix) continue;
    const std::string child(
        key.substr(prefix.size(), key.find('.', prefix.size()) - prefix.size()));
    if (std::find(allowed.begin(), allowed.end(), child) == allowed.end()) {
      allowed.push_back(child);
    }
  }
  for (const Entry& entry : ReadMap(where, allowed)) {
    const auto setting = std::find_if(Settings().begin(), Settings().end(), [&](const Setting& s) {
      return entry.value.path == s.key;
    });
    if (setting == Settings().end()) {
      ReadSection(entry.value);  // a nested map: mpc.weights
    } else {
      Check(entry.value, setting->apply(ToRaw(entry.value.node), &scenario_));
    }
  }
}

// Start, goal and obstacles against the workspace.
void Loader::CheckPlacement() const {
  static constexpr const char* kAxes[] = {"x", "y", "z"};
  const geometry::Box& workspace = scenario_.workspace;
  const std::pair<const char*, const Endpoint*> endpoints[] = {{"start", &scenario_.start},
                                                               {"goal", &scenario_.goal}};
  for (const auto& [which, endpoint] : endpoints) {
    const std::string key = EndpointKey(which, *endpoint);
    const int line = scenario_.lines.at(key);
    for (std::size_t axis = 0; axis < 3; ++axis) {
      const auto k = static_cast<Eigen::Index>(axis);
      const double p = endpoint->p_W[k];
      if (p >= workspace.min_W[k] && p <= workspace.max_W[k]) continue;
      std::string path = key;
      if (endpoint->form == PointForm::kPosition) {
        path += "[" + std::to_string(axis) + "]";
      } else if (position_states_) {
        path += "[" + std::to_string((*position_states_)[axis]) + "]";
      }
      Fail(line, path,
           std::string("must be inside the workspace: ") + kAxes[axis] + " in [" +
               FormatNumber(workspace.min_W[k]) + ", " + FormatNumber(workspace.max_W[k]) +
               "] (got " + FormatNumber(p) + ")");
    }
  }
  for (std::size_t j = 0; j < scenario_.obstacles.size(); ++j) {
    const geometry::Box& box = scenario_.obstacles[j].box;
    const bool overlaps = (box.max_W.array() > workspace.min_W.array()).all() &&
                          (box.min_W.array() < workspace.max_W.array()).all();
    if (!overlaps) {
      const std::string path = "obstacles[" + std::to_string(j) + "]";
      Fail(scenario_.lines.at(path), path,
           "lies outside the workspace (" + DescribeBox(box) + "; workspace " +
               DescribeBox(workspace) + ")");
    }
  }
}

// Counts documents: yaml-cpp 0.7's YAML::LoadAll() never returns on some invalid
// text. For a ',' outside a flow collection the parser emits an empty document
// without consuming the token, forever (and the list of documents grows without
// bound). So documents are counted with a cap and a progress check, and only the
// first is built, by YAML::Load().
class DocumentStarts final : public YAML::EventHandler {
 public:
  void OnDocumentStart(const YAML::Mark& mark) override { starts.push_back(mark); }
  void OnDocumentEnd() override {}
  void OnNull(const YAML::Mark&, YAML::anchor_t) override {}
  void OnAlias(const YAML::Mark&, YAML::anchor_t) override {}
  void OnScalar(const YAML::Mark&, const std::string&, YAML::anchor_t,
                const std::string&) override {}
  void OnSequenceStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                       YAML::EmitterStyle::value) override {}
  void OnSequenceEnd() override {}
  void OnMapStart(const YAML::Mark&, const std::string&, YAML::anchor_t,
                  YAML::EmitterStyle::value) override {}
  void OnMapEnd() override {}

  std::vector<YAML::Mark> starts;
};

Scenario Loader::Load(const std::string& text) {
  YAML::Node document;
  try {
    std::istringstream in(text);
    YAML::Parser parser(in);
    DocumentStarts documents;
    constexpr std::size_t kEnough = 3;  // two tell "more than one"; a third finds a stuck parser
    while (documents.starts.size() < kEnough && parser.HandleNextDocument(documents)) {
      const std::size_t n = documents.starts.size();
      if (n >= 2 && documents.starts[n - 1].pos == documents.starts[n - 2].pos) {
        const YAML::Mark& at = documents.starts[n - 1];
        const std::size_t pos = static_cast<std::size_t>(std::max(at.pos, 0));
        Fail(at.line + 1, "",
             "YAML syntax error: unexpected " + Quote(text.substr(std::min(pos, text.size()), 1)) +
                 " (column " + std::to_string(at.column + 1) + ")");
      }
    }
    if (documents.starts.size() > 1) {
      Fail(documents.starts[1].line + 1, "", "holds more than one YAML document; expected one");
    }
    document = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    Fail(e.mark.line >= 0 ? e.mark.line + 1 : 0, "", "YAML syntax error: " + e.msg);
  }
  static const std::vector<std::string> kRequired = {"name", "model", "sample_time", "start",
                                                     "goal", "input", "workspace"};
  if (!document.IsDefined() || document.IsNull()) {
    Fail(1, "", "the file is empty; expected a map with the keys " + JoinNames(kRequired));
  }
  const Located root{document, "", LineOf(document, 1)};
  if (!root.node.IsMap()) {
    Fail(root.line, "",
         "must be a map of the scenario's keys (got " + Got(ToRaw(root.node), true) + ")");
  }
  scenario_.file = source_;
  const std::vector<Entry> entries =
      ReadMap(root, {"name", "description", "model", "sample_time", "start", "goal", "input",
                     "workspace", "obstacles", "limits", "mpc", "planner", "solver"});
  for (const std::string& key : kRequired) Require(entries, root, key);

  const Located& name = *Find(entries, "name");
  scenario_.name = ReadString(name);
  if (!IsName(scenario_.name)) {
    Fail(name.line, name.path, "must match [A-Za-z0-9_-]+ (got " + Quote(scenario_.name) + ")");
  }
  if (const Located* description = Find(entries, "description")) {
    scenario_.description = ReadString(*description);
    const std::size_t end = scenario_.description.find_last_not_of(" \t\r\n");
    scenario_.description.erase(end == std::string::npos ? 0 : end + 1);
  }
  ReadModel(*Find(entries, "model"));
  scenario_.limits = ModelLimits(scenario_.model);
  ResolveLimits(scenario_.model, &scenario_.limits);  // checked when the model was parsed

  const Located& sample_time = *Find(entries, "sample_time");
  Check(sample_time, ReadPositive(ToRaw(sample_time.node), &scenario_.sample_time_s));
  if (!scenario_.model.is_continuous) {
    try {
      static_cast<void>(mpc::Discretize(scenario_.model, scenario_.sample_time_s));
    } catch (const mpc::ModelError& e) {
      Fail(sample_time.line, sample_time.path, e.what());
    }
  }

  ReadEndpoint(*Find(entries, "start"), /*is_goal=*/false, &scenario_.start);
  ReadEndpoint(*Find(entries, "goal"), /*is_goal=*/true, &scenario_.goal);
  ReadInput(*Find(entries, "input"));
  ReadWorkspace(*Find(entries, "workspace"));
  if (const Located* obstacles = Find(entries, "obstacles")) ReadObstacles(*obstacles);
  if (const Located* limits = Find(entries, "limits")) ReadLimits(*limits);
  for (const char* section : {"mpc", "planner", "solver"}) {
    if (const Located* at = Find(entries, section)) ReadSection(*at);
  }

  CheckPlacement();
  if (const std::optional<Problem> problem = CheckCrossRules(scenario_)) {
    Fail(scenario_.lines.at(problem->key), problem->key, problem->rule);
  }
  ResolveSegmentSafe(&scenario_.mpc, scenario_.model.is_continuous);
  return std::move(scenario_);
}

const Setting* FindSetting(std::string_view name) {
  if (name.substr(0, 2) == "--") name.remove_prefix(2);
  for (const Setting& setting : Settings()) {
    if (name == setting.option || name == setting.key) return &setting;
  }
  return nullptr;
}

}  // namespace

ScenarioError::ScenarioError(std::string source, int line, std::string key, std::string rule)
    : std::runtime_error(Compose(source, line, key, rule)),
      source_(std::move(source)),
      line_(line),
      key_(std::move(key)),
      rule_(std::move(rule)) {}

Scenario LoadScenario(const std::string& path, const LoadOptions& options) {
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) {
    throw ScenarioError(path, 0, "", "cannot read the file: it is a directory");
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    throw ScenarioError(path, 0, "", std::string("cannot read the file: ") + std::strerror(errno));
  }
  std::ostringstream text;
  text << in.rdbuf();
  if (in.bad()) throw ScenarioError(path, 0, "", "cannot read the file: read error");
  return LoadScenarioFromString(text.str(), path,
                                std::filesystem::path(path).parent_path().string(), options);
}

Scenario LoadScenarioFromString(const std::string& text, const std::string& source_name,
                                const std::string& base_dir, const LoadOptions& options) {
  Loader loader(source_name, base_dir, options);
  try {
    return loader.Load(text);
  } catch (const ScenarioError&) {
    throw;
  } catch (const YAML::Exception& e) {
    // Only the parse can throw these; kept as a safety net so that callers see one type.
    throw ScenarioError(source_name, e.mark.line >= 0 ? e.mark.line + 1 : 0, "",
                        std::string("YAML error: ") + e.msg);
  }
}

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
