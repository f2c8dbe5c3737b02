#pragma once

/// @file
/// Loading and validating scenario files (scenarios/FORMAT.md), and
/// the command-line overrides of their mpc, planner and solver keys.
///
/// Every rule of the format is checked before a Scenario is returned; the first
/// broken rule is thrown as a ScenarioError whose what() reads
///
///   FILE:LINE: key.path: rule (values)
///   scenarios/x.yaml:12: obstacles[1].max[2]: must be greater than min[2] (40 <= 40)
///
/// LINE is 1-based. List indices in key paths are 0-based. Project decisions
/// where the format leaves room (each has a test in
/// tests/scenarios/load_scenario_test.cc):
///  - `description`, `obstacles`, `mpc`, `planner`, `solver` and goal.tolerance
///    (default 1.0 m) are optional; every other top-level key is required. A key
///    with no value (null) is a wrong type, also for the optional sections.
///  - Numbers are YAML plain scalars (a quoted "4" is a string). Integers are
///    written as integers: `2.5` and `4.0` are rejected where an integer is
///    required. Booleans are true/false (also True, TRUE, False, FALSE).
///  - The file must hold exactly one YAML document. Duplicate keys are rejected.
///  - An obstacle must overlap the interior of the workspace; one that crosses
///    the workspace's boundary is accepted as it is (not clipped), one that lies
///    entirely outside (or only touches the boundary) is rejected.
///  - Start and goal positions must be inside the closed workspace and not in
///    the open interior of any obstacle inflated by mpc.clearance: touching a
///    face is allowed, as in the avoid formulation (DESIGN.md).
///  - Obstacle names follow the scenario name's pattern [A-Za-z0-9_-]+ and are
///    unique; the default name of obstacles[i] is "obstacle<i>" (0-based, as the
///    key path).
///  - `segment_safe: true` with formulation paper is rejected (the format says
///    "avoid only"); `segment_safe: false` is accepted with either formulation.
///  - `model:` is a built-in id (see mpc::BuiltinModelIds()) or else a path,
///    relative to the scenario file's directory. A discrete model (Ad, Bd, Ts)
///    requires sample_time == its Ts.
///  - `position:` gives the hover state: every state 0 except the three that the
///    model's C selects, which hold the position. A model whose C does not select
///    three states needs `state:`.

#include <functional>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "hmpc/mpc/model.h"
#include "hmpc/scenarios/scenario.h"

namespace hmpc::scenarios {

/// A scenario file, text or override that breaks a rule of the format.
/// what() is the full located message; the parts are kept for tests and tools.
class ScenarioError : public std::runtime_error {
 public:
  /// @param source the file (or source name); "" for a command-line override.
  /// @param line 1-based; 0 if the message has no line (unreadable file, override).
  /// @param key the key path ("obstacles[1].max[2]") or the option ("--horizon"); may be "".
  /// @param rule what is wrong, with the values.
  ScenarioError(std::string source, int line, std::string key, std::string rule);

  [[nodiscard]] const std::string& source() const { return source_; }
  [[nodiscard]] int line() const { return line_; }
  [[nodiscard]] const std::string& key() const { return key_; }
  [[nodiscard]] const std::string& rule() const { return rule_; }

 private:
  std::string source_;
  int line_;
  std::string key_;
  std::string rule_;
};

/// How a loader obtains the model named by `model:`.
struct LoadOptions {
  /// Called with a built-in id or with the path resolved against the scenario's
  /// directory; returns the model or throws (mpc::ModelError or any
  /// std::exception, reported at key `model`). Empty: mpc::LoadModel().
  /// The fuzzer uses this to keep the loader away from the file system.
  std::function<::hmpc::mpc::LinearModel(const std::string& id_or_path)> load_model;
};

/// Reads and validates a scenario file. `path` is used as given in messages;
/// a relative model path is resolved against its directory.
/// @throws ScenarioError for an unreadable file or any broken rule.
[[nodiscard]] Scenario LoadScenario(const std::string& path, const LoadOptions& options = {});

/// Validates scenario text as LoadScenario() does a file. Never throws anything
/// but ScenarioError (yaml-cpp's exceptions are converted), for any bytes.
/// @param source_name names the text in messages and becomes Scenario::file.
/// @param base_dir the directory a relative model path is resolved against; "" is
///        the current directory.
/// @throws ScenarioError for any broken rule.
[[nodiscard]] Scenario LoadScenarioFromString(const std::string& text,
                                              const std::string& source_name,
                                              const std::string& base_dir,
                                              const LoadOptions& options = {});

/// One key of the mpc, planner or solver sections that the command line may
/// override. Option names: the YAML key with '_' -> '-', plain for the mpc and
/// solver keys (--horizon, --segment-safe, --warm-start, --time-limit is the
/// solver's), `weight-` + name for mpc.weights (--weight-state), and prefixed
/// for the planner (--planner is planner.algorithm, --planner-time-limit), except
/// --seed, which no other section has.
struct OverridableKey {
  std::string option;  ///< Without the leading "--", e.g. "planner-time-limit".
  std::string key;     ///< The key path in the file, e.g. "planner.time_limit".
  std::string value;   ///< What it takes, for --help: INT, FLOAT, BOOL, X,Y,Z or the choices.
  std::string help;    ///< One line for --help: meaning, range and default.
};

/// Every overridable key, in the order of scenarios/FORMAT.md.
[[nodiscard]] const std::vector<OverridableKey>& OverridableKeys();

/// Applies `overrides` (option, value) in order with the rules of the file
/// (the same parser: "10", "none", "true", "0.5"), then re-checks the rules that
/// involve several keys (segment_safe with the formulation; start and goal
/// against the obstacles inflated by the clearance). An option may be named
/// "horizon", "--horizon" or "mpc.horizon". Records them in scenario->overrides.
/// Strong guarantee: on a throw, *scenario is unchanged.
/// @throws ScenarioError naming the option, e.g. "--horizon: must be an integer >= 1 (got 0)".
/// @throws std::invalid_argument if scenario is null.
void ApplyOverrides(Scenario* scenario,
                    const std::vector<std::pair<std::string, std::string>>& overrides);

/// ApplyOverrides() with one override.
void ApplyOverride(Scenario* scenario, const std::string& option, const std::string& value);

/// The effective settings after defaults and overrides, as a JSON object (the
/// "config" of a result file): the file's keys with every default filled in,
/// input bounds in model units (plus the degrees given, if any), and the
/// overrides. `indent` < 0 gives one line.
[[nodiscard]] std::string ToJson(const Scenario& scenario, int indent = 2);

}  // namespace hmpc::scenarios
