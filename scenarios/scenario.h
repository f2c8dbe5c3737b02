#pragma once

/// @file
/// The validated contents of one scenario file (scenarios/FORMAT.md),
/// with every default of the format filled in. A Scenario is produced only by
/// LoadScenario() / LoadScenarioFromString() (scenarios/load_scenario.h) and
/// changed only by ApplyOverrides(), which validate everything, so a consumer
/// may rely on every invariant documented here.
///
/// Units: positions in m, times in s, inputs in the model's own units (the
/// R-50's are whatever the seed's matrices use; see DESIGN.md, seed note 1).

#include <cstdint>
#include <map>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "hmpc/geometry/box.h"
#include "hmpc/mpc/closed_loop.h"
#include "hmpc/mpc/hybrid_mpc_problem.h"
#include "hmpc/mpc/model.h"
#include "hmpc/mpc/state_limits.h"
#include "hmpc/planning/guide_settings.h"

namespace hmpc::scenarios {

/// mpc.formulation and mpc.terminal are mpc's own (mpc/hybrid_mpc_problem.h):
/// "paper" | "avoid" (default) and "equality" | "cost" (default).
using mpc::Formulation;
using mpc::TerminalKind;

/// mpc.reference is the closed loop's own (mpc/closed_loop.h): what each stage
/// cost pulls toward, "goal" (kGoal: the seed's J, which `hmpc export` writes),
/// "guide" (kGuideVertex) or "progress" (kGuideProgress, default). A terminal
/// equality pins x_N = x_goal whichever it is.
using mpc::CostReference;

/// planner.algorithm is planning's own (planning/guide_settings.h): "rrtconnect"
/// (default), "rrtstar", "prmstar", "bitstar", "informedrrtstar".
using planning::GuideAlgorithm;

/// solver.warm_start is the closed loop's own (mpc/closed_loop.h): "none",
/// "guide" (default), "shift", "guide+shift"; a file cannot name kOptimal (a
/// bound for `hmpc compare`, not a warm start).
using mpc::WarmStartStrategy;

/// Which key gave a start or goal.
enum class PointForm {
  kPosition,  ///< `position: [x, y, z]`: the hover state there, every other state 0.
  kState,     ///< `state: [...]`: the full model state.
};

/// Which pair gave the input bounds.
enum class InputUnits {
  kModel,    ///< `lower` / `upper`, in the model's units, used as given.
  kDegrees,  ///< `lower_deg` / `upper_deg`, converted to radians.
};

/// Where a group of limits came from.
enum class LimitSource {
  kModel,  ///< The model's default (its file's "limits").
  kFile,   ///< The scenario's `limits` section (or an override).
  kOff,    ///< Turned off: `limits: none`, or the group written as `none`.
};

/// The file spelling of each value ("position", "degrees", "file", ...); the
/// libraries' enums above print their own (mpc::ToString(), planning::ToString()).
[[nodiscard]] std::string_view ToString(PointForm value);
[[nodiscard]] std::string_view ToString(InputUnits value);
[[nodiscard]] std::string_view ToString(LimitSource value);

std::ostream& operator<<(std::ostream& out, PointForm value);
std::ostream& operator<<(std::ostream& out, InputUnits value);
std::ostream& operator<<(std::ostream& out, LimitSource value);

/// The value whose ToString() is `text` exactly (case-sensitive), or std::nullopt.
[[nodiscard]] std::optional<Formulation> ParseFormulation(std::string_view text);
[[nodiscard]] std::optional<TerminalKind> ParseTerminal(std::string_view text);
[[nodiscard]] std::optional<CostReference> ParseReference(std::string_view text);
[[nodiscard]] std::optional<WarmStartStrategy> ParseWarmStart(std::string_view text);

/// mpc.weights: Q = state·I, R = input·I, P = terminal·I (DESIGN.md); delta and
/// aux weight the paper formulation's ||δ - δ_f||² and ||z - z_f||² terms.
struct MpcWeights {
  double state = 1.0;     ///< > 0, finite.
  double input = 1.0;     ///< >= 0, finite.
  double delta = 1.0;     ///< >= 0, finite.
  double aux = 1.0;       ///< >= 0, finite.
  double terminal = 1.0;  ///< >= 0, finite.
};

/// The `mpc:` section. The in-place values are the format's defaults.
struct MpcConfig {
  Formulation formulation = Formulation::kAvoid;
  int horizon = 4;  ///< N, steps; >= 1.
  TerminalKind terminal = TerminalKind::kCost;
  MpcWeights weights;
  /// Every segment between two samples stays outside every box. Effective
  /// value: with kPaper always false (it is an avoid-only constraint); with
  /// kAvoid the given value, else true.
  bool segment_safe = true;
  bool segment_safe_given = false;  ///< true iff the file or an override set segment_safe.
  double clearance_m = 0.0;         ///< Every box is inflated by this on every side [m]; >= 0.
  /// Effective value: the given one, else kGoal with kPaper (the seed's J) and
  /// kGuideProgress with kAvoid.
  CostReference reference = CostReference::kGuideProgress;
  bool reference_given = false;  ///< true iff the file or an override set reference.
  int max_steps = 50;            ///< Closed-loop steps before the query gives up; >= 1.
  /// The flown path between samples (the held-input curve of the continuous
  /// model) stays outside every box, and the limits hold along it. Effective
  /// value: false with kPaper or a discrete model; otherwise the given value,
  /// else true.
  bool path_safe = true;
  bool path_safe_given = false;  ///< true iff the file or an override set path_safe.
  int path_points = 6;           ///< Points per sample q of the path constraints; >= 1.
};

/// The `limits` section (mpc/state_limits.h), resolved against the model.
struct LimitsConfig {
  /// One per group of mpc::LimitGroups(), in that order: the values in the
  /// group's unit (empty: no limit) and their source.
  struct Group {
    std::string key;
    std::vector<double> values;
    LimitSource source = LimitSource::kOff;
  };
  std::vector<Group> groups;
  ::hmpc::mpc::StateLimits state;  ///< The limits in model units (nx entries; +inf: none).
};

/// The `planner:` section.
struct PlannerConfig {
  GuideAlgorithm algorithm = GuideAlgorithm::kRrtConnect;
  double time_limit_s = 1.0;  ///< > 0, finite.
  /// OMPL's seed; in [1, 2^32 - 1] (OMPL ignores 0). Same seed, same guide, same results.
  std::uint32_t seed = 1;
  /// Guides planned from seed, seed + 1, ...; the fastest to fly at the velocity
  /// limits is kept (GuideSettings::attempts). >= 1; 0: EffectiveAttempts().
  int attempts = 0;
};

/// planner.attempts, or its default: 8 for RRT-Connect, whose first solutions
/// differ by a fifth in length from seed to seed (8 give most of an optimizing
/// planner's guide at a tenth of its time), 1 for the optimizing planners,
/// which refine one tree for their whole iteration budget.
[[nodiscard]] int EffectiveAttempts(const PlannerConfig& planner);

/// The `solver:` section (branch and bound, per MPC step).
struct SolverConfig {
  WarmStartStrategy warm_start = WarmStartStrategy::kGuide;
  std::int64_t node_limit = 100000;  ///< B&B nodes per MPC step; >= 1.
  int qp_limit = 0;                  ///< QP solves per MPC step, all counted; >= 1, 0 = none.
  double time_limit_s = 10.0;        ///< Per MPC step [s]; > 0, finite.
  double gap = 0.0;                  ///< Relative gap at which B&B may stop; >= 0 (0: prove).
  /// The search's own memory per MPC step [MB] (mpc::BnbSettings::max_search_bytes);
  /// > 0, finite; 0 = not given: EffectiveMemoryLimitMb() takes the machine's.
  double memory_limit_mb = 0.0;
};

/// solver.memory_limit_mb, or without one half the machine's physical memory
/// (sysconf), or 4096 MB where the machine does not say.
[[nodiscard]] double EffectiveMemoryLimitMb(const SolverConfig& solver);

/// A start or goal: always a full model state, whichever form the file used.
struct Endpoint {
  PointForm form = PointForm::kState;
  Eigen::VectorXd state;  ///< num_states() entries, finite.
  /// C·state, the position [m]; inside the workspace and outside every obstacle
  /// inflated by mpc.clearance (touching a face is allowed).
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();
};

/// The input bounds u_min <= u <= u_max, in the model's units.
struct InputBounds {
  InputUnits given_in = InputUnits::kModel;  ///< Which pair the file used.
  Eigen::VectorXd lower;                     ///< num_inputs() entries, finite, <= upper.
  Eigen::VectorXd upper;                     ///< num_inputs() entries, finite.
};

/// One box obstacle.
struct Obstacle {
  std::string name;   ///< [A-Za-z0-9_-]+, unique in the scenario; default "obstacle<i>".
  geometry::Box box;  ///< Valid (min < max), and it overlaps the workspace's interior.
};

/// One validated planning query.
struct Scenario {
  std::string file;         ///< The file as named to the loader (or the source name of a string).
  std::string name;         ///< [A-Za-z0-9_-]+.
  std::string description;  ///< Free text; "" if absent (trailing white space removed).
  std::string model_id;     ///< `model:` as written: a built-in id or a path.
  std::string model_path;   ///< What was loaded: the built-in id, or the path resolved
                            ///< against the scenario file's directory.
  ::hmpc::mpc::LinearModel model;  ///< The model; num_states() >= 3.
  double sample_time_s = 1.0;      ///< Ts [s]; > 0, finite; equals model.Ts if discrete.

  Endpoint start;
  Endpoint goal;
  double goal_tolerance_m = 1.0;  ///< Reached when |p - p_goal| <= this [m]; > 0.

  InputBounds input;
  geometry::Box workspace;  ///< Bounds on position; valid (min < max).
  std::vector<Obstacle> obstacles;

  LimitsConfig limits;  ///< Start and goal states lie within them.
  MpcConfig mpc;
  PlannerConfig planner;
  SolverConfig solver;

  /// Things that are allowed but probably not meant, each located like an
  /// error ("FILE:LINE: key: why"); the CLI prints them.
  std::vector<std::string> warnings;

  /// 1-based line of every key path that the file gave ("mpc.horizon",
  /// "obstacles[1].max"), for messages about the file after loading.
  std::map<std::string, int> lines;
  /// The overrides applied after loading, in order: (option without "--", value).
  std::vector<std::pair<std::string, std::string>> overrides;
};

}  // namespace hmpc::scenarios
