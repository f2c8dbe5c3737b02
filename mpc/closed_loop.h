#pragma once

/// @file
/// The receding-horizon loop of a planning query (DESIGN.md, data flow):
///
///   for k = 0, 1, …:   stop if |p_k − p_goal| ≤ tolerance (reached) or k = max_steps
///                      build the step's MIQP from x_k        (hybrid_mpc_problem.h)
///                      warm start from the guide and/or the previous step
///                      solve it by branch and bound, apply u_0:
///                      x_{k+1} = Ad x_k + Bd u_0
///
/// The plant is the linear model itself (the paper formulation's identity
/// dynamics inside a box model a trapped vehicle inside the optimizer; the
/// executed trajectory is checked against the boxes afterwards, geometry/).
/// Guide positions arrive through a callback as plain data, so this file knows
/// nothing of OMPL or FCL.

#include <functional>
#include <limits>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "hmpc/mpc/hybrid_mpc_problem.h"
#include "hmpc/mpc/miqp/bnb_types.h"

namespace hmpc::mpc {

/// What seeds each step's branch and bound (DESIGN.md, warm starts).
enum class WarmStartStrategy {
  kNone,   ///< Cold: no hint.
  kGuide,  ///< avoid: the faces of the guide timed by the root relaxation's plan
           ///< (GuideSamples::path_ahead, TimeGuideByPlan), asked at a root that needs
           ///< branching and tried as the incumbent, then, if infeasible, once more
           ///< with that plan at 0.7 of its pace (the repair). Under a QP budget the
           ///< first QP's hint is the guide's samples at 0.7 of their pace, timed the
           ///< same way. paper: the binaries read off the guide samples (a full hint).
  kShift,  ///< The previous step's optimal binaries moved one step earlier; the last
           ///< step has no opinion (a partial hint: it only orders children). Cold at k = 0.
  kGuideAndShift,  ///< The shifted binaries with the last step from the guide (a full hint);
                   ///< kGuide at k = 0; at a root that still needs branching with no
                   ///< incumbent, the timed guide as for kGuide.
  kOptimal,        ///< A measurement, not a warm start: each step is first solved cold (not
                   ///< counted in its report) and, if that proves an optimum, its binaries
                   ///< are the hint. What no hint can beat: the B&B's work once it knows the
                   ///< answer. Count its nodes and QP solves, not its times (the counted
                   ///< solve reuses the cold one's factorizations).
};

[[nodiscard]] std::string_view ToString(WarmStartStrategy strategy);
std::ostream& operator<<(std::ostream& out, WarmStartStrategy strategy);

/// What each step's cost pulls toward (HybridMpcSpec's x_reference and
/// stage_references). A terminal equality pins x_N = x_goal whatever this is.
enum class CostReference {
  kGoal,           ///< The goal state at every stage (DESIGN.md's J).
  kGuideVertex,    ///< A hover state at GuideSamples::reference (a guide vertex).
  kGuideProgress,  ///< GuideSamples::stage_references: states moving along the guide.
};

[[nodiscard]] std::string_view ToString(CostReference reference);

/// What the guide path says for one step.
struct GuideSamples {
  std::vector<Eigen::Vector3d> positions;  ///< p_0..p_N, N = horizon: p_0 the vehicle's
                                           ///< position, p_1..p_N on the guide [m].
  Eigen::Vector3d reference = Eigen::Vector3d::Zero();  ///< The cost target's position
                                                        ///< for kGuideVertex [m].
  /// x_ref,0..x_ref,N for kGuideProgress (N + 1 states); empty otherwise.
  std::vector<Eigen::VectorXd> stage_references;
  /// The guide from p_0's point on it to p_N, with its vertices between [m].
  /// The guide warm starts time it by the root relaxation's plan
  /// (TimeGuideByPlan) for a hint the dynamics can meet; empty: not timed.
  std::vector<Eigen::Vector3d> path_ahead;
  /// The vehicle's progress along the guide (the arc length of p_0) and its
  /// distance from the guide [m]; NaN if the sampler does not know them. The
  /// loop's stall and corridor checks read them (ClosedLoopSettings).
  double progress_m = std::numeric_limits<double>::quiet_NaN();
  double off_guide_m = std::numeric_limits<double>::quiet_NaN();
};

/// The guide's samples for step k from state x over `horizon` steps (the
/// step's horizon, see ClosedLoopSettings::shrink_horizon). Used for the warm
/// start and, with a guide reference, for the cost's target.
using GuideSampler = std::function<GuideSamples(const Eigen::VectorXd& x, int k, int horizon)>;

/// Plans the guide again from state x before step k and hands it to the
/// loop's GuideSampler; returns false if no new guide was found (the sampler
/// then keeps the old one).
using GuideReplanner = std::function<bool(const Eigen::VectorXd& x, int k)>;

/// Knobs of the closed loop.
struct ClosedLoopSettings {
  int max_steps = 50;             ///< Steps before the query gives up. >= 1.
  double goal_tolerance_m = 1.0;  ///< Reached when |p − p_goal| ≤ this [m]. > 0.
  WarmStartStrategy warm_start = WarmStartStrategy::kGuide;
  /// The cost's target of each step. kGuideVertex: the goal state with its
  /// position replaced by GuideSamples::reference (HybridMpcSpec::x_reference);
  /// kGuideProgress: GuideSamples::stage_references (HybridMpcSpec::
  /// stage_references). A terminal equality still pins x_N to the goal.
  CostReference reference = CostReference::kGoal;
  /// Paper formulation: compute the big-Ms of each step from the states that
  /// step can reach (ReachableStateBounds), which is exact and much tighter than
  /// the spec's PaperEncoding::state_bounds; false uses them as given.
  bool reachable_state_bounds = true;
  /// With a terminal equality, step k plans over N − k steps instead of N: the
  /// arrival time of the first plan is kept (shrinking-horizon MPC), so the
  /// loop executes the optimal N-step transfer (Bellman's principle) and
  /// arrives at step N. A receding fixed horizon can postpone the arrival for
  /// ever when x_goal is not an equilibrium of the model (the seed's x_f has
  /// u = 1 m/s and θ ≠ 0); measured on paper_box it settles 21 m from the goal.
  /// Ignored with a terminal cost.
  bool shrink_horizon = true;
  /// Stall: over the last stall_steps steps the vehicle gained less than
  /// stall_gain_m both along the guide (GuideSamples::progress_m, when the
  /// sampler knows it) and toward the goal. A stall asks the GuideReplanner for
  /// a new guide; a stall with no gain since the last replanning, or with no
  /// replanner or no new guide, ends the loop as kStalled. 0 turns it off.
  int stall_steps = 5;
  double stall_gain_m = 1.0;  ///< > 0 [m].
  /// With kGuideProgress, a vehicle farther than this from the guide
  /// (GuideSamples::off_guide_m) has left its corridor: the guide is planned
  /// again as for a stall (no status change if that fails) [m]; +inf: never.
  double corridor_m = std::numeric_limits<double>::infinity();
  /// A step without a solution (a limit before any incumbent, a failed or an
  /// infeasible MIQP) flies the previous step's plan one sample on, which the
  /// previous MIQP constrained exactly as this one would (the model has no
  /// disturbance, so the state is that plan's next one); the loop ends only
  /// when no plan is left (kNoSolution, or kInfeasible / kError as the step
  /// ended). False: the loop ends at the first such step (kLimit for a limit).
  bool fallback = true;
  BnbSettings bnb;  ///< Per step: node, QP and time limits (time_limit_s bounds the whole
                    ///< step, StepReport::step_time_s: the search gets what is left), gap.

  /// std::nullopt if every field is in range; otherwise a message naming the first bad one.
  [[nodiscard]] std::optional<std::string> Validate() const;
};

/// How a closed loop ended (the result file's "status").
enum class ClosedLoopStatus {
  kNotRun,      ///< No loop has run (the default of a ClosedLoopResult).
  kReached,     ///< |p − p_goal| ≤ tolerance at the last state.
  kNotReached,  ///< max_steps ran out first.
  kInfeasible,  ///< A step's MIQP was proven infeasible; the loop stopped there.
  kLimit,       ///< A step hit its node, QP or time limit without any feasible point (with
                ///< fallback off; see kNoSolution).
  kError,       ///< A step's relaxation failed or its data were invalid; see message.
  kStalled,     ///< Progress stopped and replanning the guide did not cure it (stall_steps).
  kNoSolution,  ///< A step ended at a node or time limit without a feasible point, and no
                ///< previous plan was left to fall back on (ClosedLoopSettings::fallback).
};

[[nodiscard]] std::string_view ToString(ClosedLoopStatus status);
std::ostream& operator<<(std::ostream& out, ClosedLoopStatus status);

/// One MPC step.
struct StepReport {
  int k = 0;
  Eigen::VectorXd state;  ///< x_k, before the step.
  Eigen::VectorXd input;  ///< u_0 applied (empty if the step had no solution).
  BnbStatus status = BnbStatus::kNotSolved;
  BnbInfo info;  ///< Nodes, QP solves and iterations, bounds, time.
  /// Building the step's MIQP (StepSpec() and HybridMpcBuilder::Build()), sizing
  /// the search for it, and any replanning [s].
  double setup_time_s = 0.0;
  /// The whole step [s]: the guide's samples, the set-up, the warm start's
  /// hint and the search (info.solve_time_s); what bnb.time_limit_s bounds.
  double step_time_s = 0.0;
  double objective = kInfinity;  ///< J at the returned solution (= info.upper_bound).
  /// max(1, |J|, |c|), c the MIQP's constant: J is the difference of terms of
  /// this size (near the reference, J is small against c), so two optima agree
  /// to a relative accuracy of this scale, not of |J| alone.
  double objective_scale = 1.0;
  bool hint_given = false;                 ///< A warm start was passed to the solver.
  bool incumbent_from_warm_start = false;  ///< The first incumbent came from the warm start
                                           ///< (the hint's QP, or the guide timed at the root).
  /// No solution: the input is the previous plan's next one, and so on
  /// (ClosedLoopSettings::fallback); `status` says how the step's search ended.
  bool fallback = false;
  /// The guide was planned again before this step (a stall or the corridor);
  /// the planning time is in setup_time_s.
  bool replanned = false;
  /// GuideSamples::off_guide_m of this step [m]; NaN without a guide.
  double off_guide_m = std::numeric_limits<double>::quiet_NaN();
  std::vector<Eigen::Vector3d> predicted_positions;  ///< p_0..p_N of the returned plan.
  Eigen::VectorXd plan_inputs;  ///< u_0..u_{N−1} of the returned plan (N·nu; empty without one).
  Eigen::VectorXi delta;        ///< The returned binaries (for the shift warm start).
};

/// The whole loop.
struct ClosedLoopResult {
  ClosedLoopStatus status = ClosedLoopStatus::kNotRun;
  std::string message;  ///< Why it stopped, for people.
  std::vector<StepReport> steps;
  std::vector<Eigen::VectorXd> states;  ///< x_0..x_K (K = steps executed).
  long long total_nodes = 0;
  long long total_qp_solves = 0;
  long long total_qp_iterations = 0;
  double total_solve_time_s = 0.0;
  double total_setup_time_s = 0.0;
  /// The loop's own set-up, before its first step and outside every step's
  /// time [s]: the avoid problem's part that no x0 moves (HybridMpcBuilder:
  /// state maps, H, the base rows' coefficients) and the search's workspaces
  /// for it. A step whose structure differs (a shrinking horizon) builds whole,
  /// in its own setup_time_s.
  double prepare_time_s = 0.0;
  int replans = 0;         ///< Steps with StepReport::replanned.
  int fallbacks = 0;       ///< Steps with StepReport::fallback.
  int steps_at_limit = 0;  ///< Steps that ended at a limit with an incumbent (kFeasible).
};

/// The horizon of step k: spec.horizon, or spec.horizon − k with a terminal
/// equality and shrink_horizon (< 1 once the arrival step has passed).
[[nodiscard]] int StepHorizon(const HybridMpcSpec& spec, const ClosedLoopSettings& settings, int k);

/// The MIQP description of step k from state x, as RunClosedLoop() builds it:
/// the step's horizon, the cost's reference from `samples` (settings.reference),
/// the paper formulation's reachable state bounds, and the path margins of
/// sample 0 (AvoidEncoding::first_path_margins at k = 0 only).
/// @throws std::invalid_argument if the horizon has run out or `samples` does
///         not fit it (when the warm start or the reference needs the guide).
[[nodiscard]] HybridMpcSpec StepSpec(const HybridMpcSpec& spec, const ClosedLoopSettings& settings,
                                     const GuideSamples& samples, const Eigen::VectorXd& x, int k);

/// The hint of WarmStartStrategy::kGuideAndShift after the first step: the
/// previous plan's binaries one step on (ShiftBinaryAssignment()), and for the
/// step that leaves open (N − 1 to N) the faces of the guide timed by the
/// previous plan one sample on, p_1..p_N and p_N + (p_N − p_{N−1})
/// (TimeGuideByPlan(), HintFromGuide() with every group): where the vehicle can
/// be at N, not where the guide's own samples, which run ahead at the pace the
/// limits allow, are. The paper formulation (or a guide without its path ahead)
/// takes the guide's samples. Measured over the suite (README, "Anytime search
/// and QP budgets"), the timed faces gave more loops within 5% of the unlimited
/// cost at QP budgets of 1 and 2 per step (12 and 14 of 17, against 9 and 13)
/// and the same at 5 and 20.
/// @pre previous.delta comes from a problem of the same shape (its binaries).
[[nodiscard]] Eigen::VectorXi GuideAndShiftHint(const HybridMpcProblem& problem,
                                                const GuideSamples& guide_samples,
                                                const StepReport& previous);

/// Runs the loop from spec's x0 = x_start toward spec.x_goal. With
/// AvoidSafety::kFlownPath, the encoding's first_path_margins (for x_start)
/// applies to step 0 only; later steps use its path_margins for every sample
/// (flown_path.h).
/// @param guide may be empty only with WarmStartStrategy::kNone and
///        CostReference::kGoal.
/// @param on_step, if set, is called after every step (for progress output).
/// @param replan, if set, plans a new guide for `guide` on a stall or when the
///        vehicle leaves the corridor (ClosedLoopSettings::stall_steps).
/// @throws std::invalid_argument for invalid settings or spec (Validate()), an
///         x_start of the wrong size, or a missing guide.
[[nodiscard]] ClosedLoopResult RunClosedLoop(
    const HybridMpcSpec& spec, const Eigen::VectorXd& x_start, const ClosedLoopSettings& settings,
    const GuideSampler& guide, const std::function<void(const StepReport&)>& on_step = {},
    const GuideReplanner& replan = {});

}  // namespace hmpc::mpc
