#pragma once

/// @file
/// One planning query end to end, as `hmpc plan` and `hmpc compare` run it:
/// scenario -> collision world -> OMPL guide path -> closed-loop hybrid MPC ->
/// independent verification of the executed trajectory.

#include <array>
#include <functional>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

#include "hmpc/geometry/collision_world.h"
#include "hmpc/mpc/closed_loop.h"
#include "hmpc/mpc/hybrid_mpc_problem.h"
#include "hmpc/planning/guide_path.h"
#include "hmpc/scenarios/scenario.h"

namespace hmpc::query {

/// The obstacles inflated by mpc.clearance, in the workspace.
[[nodiscard]] std::shared_ptr<const geometry::CollisionWorld> MakeWorld(
    const scenarios::Scenario& scenario);

/// The MIQP description of every step (model at the scenario's sample time,
/// inflated boxes, weights, formulation, state limits) and, with path_safe,
/// the path points and their margins (mpc/flown_path.h; some 40 ms for the
/// R-50 at q = 6).
/// @throws scenarios::ScenarioError naming mpc.path_safe or the limits when the
///         flown path's margins cannot be bounded or reach a limit (more path
///         points or more limits are needed), and naming start or goal when a
///         point the MIQP fixes (the start, whose first sample is constrained in
///         the avoid formulation with segment_safe or path_safe; the goal under a
///         terminal equality) lies on no face of a box grown by the solver margin
///         of 0.1 mm and, with path_safe, the margins of the path points: every
///         plan would be infeasible.
[[nodiscard]] mpc::HybridMpcSpec MakeSpec(const scenarios::Scenario& scenario);

/// The closed loop's settings from the scenario's mpc and solver sections.
[[nodiscard]] mpc::ClosedLoopSettings MakeLoopSettings(const scenarios::Scenario& scenario,
                                                       mpc::WarmStartStrategy warm_start);

/// The warm-start strategy named by solver.warm_start.

/// Plans the guide path from the start to the goal with the scenario's planner.
[[nodiscard]] planning::GuidePath PlanGuide(const scenarios::Scenario& scenario,
                                            std::shared_ptr<const geometry::CollisionWorld> world);

/// The largest displacement along `direction` that the model can reach in
/// `horizon` steps from hover, divided by the horizon: v_nom·Ts [m per step].
///
/// With G_j = C Ad^j Bd (3×nu), d = direction/|direction| and the input box
/// U = [u_lower, u_upper], the forced response from the trim x = 0 (hover: the
/// R-50's Ad keeps the positions, so the same holds hovering anywhere) reaches
///
///   D_N(d) = max over u_0..u_{N−1} ∈ U of d·Σ_j G_j u_{N−1−j}
///          = Σ_{j=0}^{N−1} [ |dᵀG_j|·(u_upper − u_lower)/2 + dᵀG_j·(u_upper + u_lower)/2 ],
///
/// and the result is max(0, D_N(d)) / N. For the R-50 at Ts = 1 s with the
/// suite's ±1 inputs it is ≥ 399 m per step along every axis for N ≥ 4 (1 step
/// alone reaches 54 m), far more than any guide step of the suite.
/// Allocates (small temporaries); thread-safe.
/// @throws std::invalid_argument if the model's sizes disagree (Ad nx×nx, Bd
///         nx×nu, C 3×nx), the bounds are not finite with nu entries and
///         u_lower ≤ u_upper, direction is not finite and non-zero, or horizon < 1.
[[nodiscard]] double NominalStepLength(const mpc::DiscreteModel& model,
                                       const Eigen::VectorXd& u_lower,
                                       const Eigen::VectorXd& u_upper,
                                       const Eigen::Vector3d& direction, int horizon);

/// How the guide's samples move along the guide, and what the cost pulls toward.
struct GuidePace {
  /// The states whose values are the position's rates (the rows of C·Ac select
  /// them: u, v, w for the R-50); all −1 if C·Ac is not such a selection, and
  /// the progress reference then gives positions only.
  std::array<int, 3> velocity_states{-1, -1, -1};
  /// |ṗ_a| ≤ speed_limit_m_s[a]: the limits of velocity_states; +inf where none.
  Eigen::Vector3d speed_limit_m_s =
      Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
  mpc::CostReference reference = mpc::CostReference::kGoal;
};

/// The pace of a scenario: its continuous model's velocity states, their
/// limits and mpc.reference.
[[nodiscard]] GuidePace MakeGuidePace(const scenarios::Scenario& scenario);

/// The guide on each MPC step's time grid, and the step's references.
///
/// Progress: the guide is a polyline of arc length L (planning/resample.h). At
/// every call, s_0 is the arc length of the guide point nearest the vehicle's
/// position p = C x among those not behind the previous call's s_0 (the first
/// call starts at 0), or, when a box of `world` stands between p and that
/// point (the guide comes back on the far side of a wall), the first local
/// minimum of the distance walking on from the previous s_0
/// (ArcLengthPath::ProjectAhead()). So progress follows the vehicle, never goes
/// back, never jumps through a wall, and does not depend on the step index k.
///
/// Samples: p_0 = p, and p_k = guide(s_k), k = 1..N (N = the step's horizon),
/// clamped at the guide's end, with s_{k+1} = s_k + step_k and
///
///   step_k = (L − s_0) / N                                 terminal equality;
///   step_k = Ts · v(d_k)                                   terminal cost, with a speed limit;
///   step_k = min(L / N, NominalStepLength(d, N))           terminal cost, without one;
///
/// d_k the guide's direction at s_k (d the direction of the segment holding
/// s_0) and v(d) = min_a L_a / |d_a| the fastest the velocity limits L allow
/// along d (GuidePace). With a terminal equality the plan must end at the
/// target in N steps, so the rest of the guide is spread over them. With a
/// terminal cost the samples move at the pace the limits allow, or without
/// limits no faster than v_nom = NominalStepLength/Ts, the fastest the model
/// gets along the guide from hover in N steps (for the R-50 with ±1 inputs
/// ≥ 399 m per step, so L / N decides: a spacing that does not shrink as the
/// vehicle nears the end, where the rest over N would let the references
/// close in on it step by step, geometrically).
///
/// References. kGuideVertex: the farthest guide vertex after s_0 in line of
/// sight of p (the segment from p to it is free in `world`), else the end of
/// the segment holding s_0; the goal itself as soon as it is in sight.
/// kGuideProgress: x_ref,k = the goal state with its position replaced by
/// guide(s_k) and, when GuidePace has velocity states, its velocity by
/// (guide(s_{k+1}) − guide(s_k)) / Ts, k = 0..N: points that run ahead of the
/// vehicle's progress at the pace above and stop at the target (a "carrot" as
/// in model predictive contouring control).
///
/// The returned callable keeps copies of the guide, spec.model, the goal, the
/// input bounds, the pace and `world` (shared), and the progress s_0 as state:
/// one sampler per closed loop, not thread-safe.
/// @pre guide.waypoints is not empty (else std::invalid_argument).
/// @throws std::invalid_argument as planning::ArcLengthPath and NominalStepLength().
[[nodiscard]] mpc::GuideSampler MakeGuideSampler(
    const planning::GuidePath& guide, const mpc::HybridMpcSpec& spec,
    std::shared_ptr<const geometry::CollisionWorld> world, const GuidePace& pace = {});

/// A guide sampler (MakeGuideSampler()) and the means to hand it a new guide.
struct GuideFollower {
  mpc::GuideSampler sample;
  /// From now on `sample` follows `guide` (waypoints not empty), its progress
  /// restarted at the guide's start: the closed loop's replanning.
  std::function<void(const planning::GuidePath& guide)> replace;
};

/// As MakeGuideSampler(), with replace. Both callables share the guide and the
/// progress: one follower per closed loop, not thread-safe.
[[nodiscard]] GuideFollower MakeGuideFollower(const planning::GuidePath& guide,
                                              const mpc::HybridMpcSpec& spec,
                                              std::shared_ptr<const geometry::CollisionWorld> world,
                                              const GuidePace& pace = {});

/// The flown path of an executed trajectory: the held-input curve of the
/// continuous model over every executed sample (mpc/flown_path.h), checked
/// against the obstacles as given, the workspace and the state limits, each
/// certified (geometry/curve_check.h, mpc::MaximumOverSample()).
struct FlownPathCheck {
  bool available = false;          ///< False for a discrete model: only the samples are known.
  int path_collisions = 0;         ///< Executed samples whose curve enters a box deeper than τ.
  int path_outside_workspace = 0;  ///< Executed samples whose curve leaves the workspace by > τ.
  /// Least signed distance of the curve to the obstacles as given [m] (attained;
  /// the proven least is within 1 mm of it); +inf without obstacles or samples.
  double min_path_clearance = std::numeric_limits<double>::infinity();
  /// Per executed step: how deep its sample's curve enters a box [m] (0 if it
  /// does not), and the states whose limit its curve exceeds.
  std::vector<double> step_depth;
  std::vector<std::vector<std::string>> step_violations;
  /// Executed samples whose curve exceeds a state limit by more than 1e-6 (1 + L).
  int limit_violations = 0;
  /// Per state: the largest |x_s| over the samples and the curves between them
  /// (attained, within 1e-7 (1 + |x|) of the proven maximum); computed for the
  /// states of the limit groups (mpc/state_limits.h) the model has, 0 elsewhere.
  Eigen::VectorXd max_abs_state;
  /// The largest |(u, v, w)| at the samples and at 64 points per sample [m/s]
  /// (0 if the model has no states named u, v, w).
  double max_speed = 0.0;
  /// The largest distance of the flown curve from the chord between its two
  /// samples, at 64 points per sample [m]: what chord-only constraints miss.
  double max_chord_deviation = 0.0;
};

/// Everything one closed loop produced, checked.
struct LoopOutcome {
  mpc::ClosedLoopResult loop;
  std::vector<Eigen::Vector3d> executed;  ///< p(0), p(1), … of the states.
  /// Every sample and every segment against the obstacles as given (not
  /// inflated by mpc.clearance) and the workspace, by FCL; min_clearance and
  /// min_segment_clearance are distances to those boxes.
  geometry::TrajectoryCheck check;
  /// The flown path between the samples, against the same boxes, the workspace
  /// and the scenario's state limits.
  FlownPathCheck flown;
  /// The guides planned again during the loop (a stall or the corridor, see
  /// mpc::ClosedLoopSettings::stall_steps), each with the step it was planned before.
  std::vector<std::pair<int, planning::GuidePath>> replanned_guides;

  /// No collision at the samples, on the segments or along the flown path, no
  /// sample or flown point outside the workspace, and no limit exceeded.
  [[nodiscard]] bool IsSafe() const {
    return check.IsCollisionFree() && flown.path_collisions == 0 &&
           flown.path_outside_workspace == 0 && flown.limit_violations == 0;
  }
};

/// The guide the closed loop follows: `guide`, or without a path to the goal
/// the straight segment from the start to the goal (whose samples inside a box
/// then have no opinion, so the warm start is partial).
[[nodiscard]] planning::GuidePath UsableGuide(const scenarios::Scenario& scenario,
                                              const planning::GuidePath& guide);

/// The closed loop's cost: Σ over the executed steps k of w_state ‖x_k − x_goal‖²
/// + w_input ‖u_k‖², toward the goal whatever the cost's reference (so that
/// runs with different references compare).
[[nodiscard]] double ClosedLoopCost(const scenarios::Scenario& scenario,
                                    const mpc::ClosedLoopResult& loop);

/// Checks the flown path of `loop` (FlownPathCheck).
[[nodiscard]] FlownPathCheck CheckFlownPath(const scenarios::Scenario& scenario,
                                            const mpc::ClosedLoopResult& loop);

/// Runs the closed loop with `warm_start` and checks its trajectory (see
/// LoopOutcome::check). `world` (MakeWorld(): the inflated boxes) gives the
/// guide sampler's line of sight; the check builds its own world of the raw
/// boxes.
/// @param on_step as in mpc::RunClosedLoop.
/// @param on_search called once a second while a step's branch and bound runs
///        (mpc::BnbSettings::progress).
[[nodiscard]] LoopOutcome RunLoop(
    const scenarios::Scenario& scenario,
    const std::shared_ptr<const geometry::CollisionWorld>& world, const planning::GuidePath& guide,
    mpc::WarmStartStrategy warm_start,
    const std::function<void(const mpc::StepReport&)>& on_step = {},
    const std::function<void(const mpc::BnbProgress&)>& on_search = {});

/// One planning query end to end, as `hmpc plan` runs it.
struct Query {
  mpc::WarmStartStrategy strategy = mpc::WarmStartStrategy::kGuide;  ///< solver.warm_start's.
  planning::GuidePath guide;                                         ///< PlanGuide()'s.
  LoopOutcome outcome;                                               ///< RunLoop()'s.
};

/// MakeWorld(), PlanGuide() and RunLoop() with the scenario's warm start.
/// @param on_step as in mpc::RunClosedLoop; an exception it throws stops the
///        query and propagates.
/// @param on_search as in RunLoop().
/// @throws scenarios::ScenarioError as RunLoop().
[[nodiscard]] Query RunQuery(const scenarios::Scenario& scenario,
                             const std::function<void(const mpc::StepReport&)>& on_step = {},
                             const std::function<void(const mpc::BnbProgress&)>& on_search = {});

/// A step whose MIQP cannot be had because the closed loop stops before it.
class StepNotReached : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// The MIQP that the closed loop of `hmpc plan` solves at step `step`, as
/// `hmpc export` writes it: the spec of MakeSpec() and mpc::StepSpec(), with
/// the cost's reference the loop has there (its progress along the guide and
/// its guides planned again). Step 0 starts from the scenario's start state;
/// step k > 0 runs the closed loop (same guide, warm start and solver
/// settings) k steps first, so it costs the first k steps' solves (OMPL is
/// seeded: the run is reproducible).
/// @throws scenarios::ScenarioError as MakeSpec().
/// @throws std::invalid_argument if step < 0 or, under a terminal equality,
///         step is past the arrival step (the step has no MIQP).
/// @throws StepNotReached if the closed loop stops before step.
[[nodiscard]] mpc::HybridMpcProblem StepProblem(const scenarios::Scenario& scenario, int step);

}  // namespace hmpc::query
