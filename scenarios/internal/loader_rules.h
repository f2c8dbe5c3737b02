#pragma once

/// @file
/// The loader's shared rules (load_scenario.cc, apply_overrides.cc,
/// scenario_json.cc): reading a value by its key's rule, the table of the
/// keys that the file and the command line share, and the rules over several
/// keys. Internal: for scenarios/ alone.

#include <array>
#include <cstdint>
#include <initializer_list>
#include <limits>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>
#include <yaml-cpp/yaml.h>

#include "hmpc/scenarios/load_scenario.h"
#include "hmpc/scenarios/scenario.h"

namespace hmpc::scenarios::internal {

inline constexpr double kPi = 3.14159265358979323846;
inline constexpr std::size_t kMaxShownChars = 60;  // values quoted in messages are cut to this

// "source:line: key: rule", leaving out what is empty (line 0: no line).
std::string Compose(const std::string& source, int line, const std::string& key,
                    const std::string& rule);

// ---------------------------------------------------------------------------
// Formatting values for messages.

// Shortest text that reads back as the same double ("40", "0.0145", "1e+20").
std::string FormatNumber(double value);

// "[a, b, c]" with FormatNumber().
std::string FormatVector(const Eigen::Ref<const Eigen::VectorXd>& v);

// `text` in double quotes, escaped, on one line, cut to kMaxShownChars.
std::string Quote(std::string_view text);

// "a, b, c", each name after `prefix`.
std::string JoinNames(const std::vector<std::string>& names, const std::string& prefix = "");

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

RawValue ToRaw(const YAML::Node& node);

// How a value appears after "got": numbers as written, strings quoted.
std::string Got(const RawValue& value, bool quote_plain);

bool IsPlainScalar(const RawValue& value);

bool IsOneOf(std::string_view text, std::initializer_list<std::string_view> spellings);

using Rule = std::optional<std::string>;  // the broken rule, or std::nullopt if the value is valid
// A finite number, in YAML 1.2 core spelling (.inf and .nan are numbers, but not finite).
Rule ReadNumber(const RawValue& value, double* out);

Rule ReadNumberAbove(const RawValue& value, double limit, bool allow_equal, double* out);

Rule ReadPositive(const RawValue& value, double* out);

Rule ReadNonNegative(const RawValue& value, double* out);

// An integer written as one (digits with an optional sign), in [min, max]. The
// message states the upper limit only if show_max (it is a type limit elsewhere).
Rule ReadInteger(const RawValue& value, std::int64_t min, std::int64_t max, bool show_max,
                 std::int64_t* out);

template <typename Int>
Rule ReadIntegerAs(const RawValue& value, std::int64_t min, bool show_max, Int* out) {
  std::int64_t parsed = 0;
  const auto max = static_cast<std::int64_t>(std::numeric_limits<Int>::max());
  if (Rule broken = ReadInteger(value, min, max, show_max, &parsed)) return broken;
  *out = static_cast<Int>(parsed);
  return std::nullopt;
}

Rule ReadBool(const RawValue& value, bool* out);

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
std::vector<double> ModelDefault(const mpc::LinearModel& model, const std::string& key);

// Every group from the model's defaults.
LimitsConfig ModelLimits(const mpc::LinearModel& model);

// limits.state from the groups. @throws std::invalid_argument as mpc::MakeStateLimits().
void ResolveLimits(const mpc::LinearModel& model, LimitsConfig* limits);

// The rule of mpc::MakeStateLimits()'s message, without the function's prefix.
std::string LimitRule(const std::invalid_argument& e);

// ---------------------------------------------------------------------------
// The keys of the mpc, planner and solver sections: one table drives the file
// and the command line, so that both apply the same rules.

using ApplyFunction = Rule (*)(const RawValue& value, Scenario* scenario);

struct Setting {
  const char* key;     // path in the file
  const char* option;  // command-line option without "--"
  const char* value;   // what the option takes, for --help: INT, FLOAT, BOOL, X,Y,Z, a|b
  const char* help;
  ApplyFunction apply;
};

const std::vector<Setting>& Settings();

// ---------------------------------------------------------------------------
// Rules that involve several keys: checked after loading and after overrides.

struct Problem {
  std::string key;                  // where the problem shows in the file
  std::string rule;                 // what is wrong
  std::vector<std::string> causes;  // the keys whose override can cause it
};

std::string EndpointKey(const std::string& which, const Endpoint& endpoint);

std::string DescribeBox(const geometry::Box& box);

// Where |x| <= bound fails for an endpoint given as a state, in words.
std::optional<std::string> LimitViolation(const Scenario& scenario, const Endpoint& endpoint);

std::optional<Problem> CheckCrossRules(const Scenario& scenario);

// The effective segment_safe and path_safe: avoid-only, true by default
// (path_safe also needs a continuous model); and the effective reference:
// progress by default, goal (the seed's J) with the paper formulation.
void ResolveSegmentSafe(MpcConfig* mpc, bool continuous_model);

// The hover state at position p: the position states p, every other state 0.
Eigen::VectorXd HoverState(const Eigen::Vector3d& p, const std::array<int, 3>& position_states,
                           int num_states);

Rule ReadHoverPosition(const std::string& text, const Scenario& scenario, Endpoint* endpoint);

bool IsName(const std::string& text);

const Setting* FindSetting(std::string_view name);

}  // namespace hmpc::scenarios::internal
