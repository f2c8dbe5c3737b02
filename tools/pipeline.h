#pragma once

/// @file
/// One planning query end to end, as `hmpc plan` and `hmpc compare` run it:
/// scenario -> collision world -> OMPL guide path -> closed-loop hybrid MPC ->
/// independent verification of the executed trajectory.

#include <functional>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "geometry/collision_world.h"
#include "mpc/closed_loop.h"
#include "mpc/hybrid_mpc_problem.h"
#include "planning/guide_path.h"
#include "scenarios/scenario.h"

namespace hmpc::tools {

/// The obstacles inflated by mpc.clearance, in the workspace.
[[nodiscard]] std::shared_ptr<const geometry::CollisionWorld> MakeWorld(
    const scenarios::Scenario& scenario);

/// The MIQP description of every step (model at the scenario's sample time,
/// inflated boxes, weights, formulation).
[[nodiscard]] mpc::HybridMpcSpec MakeSpec(const scenarios::Scenario& scenario);

/// The closed loop's settings from the scenario's mpc and solver sections.
[[nodiscard]] mpc::ClosedLoopSettings MakeLoopSettings(const scenarios::Scenario& scenario,
                                                       mpc::WarmStartStrategy warm_start);

/// The warm-start strategy named by solver.warm_start.
[[nodiscard]] mpc::WarmStartStrategy ToStrategy(scenarios::WarmStart warm_start);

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

/// The guide on each MPC step's time grid, and the step's reference point.
///
/// Progress: the guide is a polyline of arc length L (planning/resample.h). At
/// every call, s_0 is the arc length of the guide point nearest the vehicle's
/// position p = C x among those not behind the previous call's s_0 (the first
/// call starts at 0), so progress follows the vehicle, never goes back, and
/// does not depend on the step index k.
///
/// Samples: p_0 = p, and p_k = guide(s_0 + k·step), k = 1..N (N = the step's
/// horizon), clamped at the guide's end, with
///
///   step = (L − s_0) / N                                   terminal equality,
///   step = min((L − s_0) / N, NominalStepLength(d, N))     terminal cost,
///
/// where d is the direction of the guide segment holding s_0 (at the guide's
/// end or on a zero-length segment, the first rule). With a terminal equality the plan must end at
/// the target in N steps, so the rest of the guide is spread over them. With a
/// terminal cost the samples go no faster than v_nom = NominalStepLength/Ts,
/// the fastest the model can get along the guide from hover in N steps; a
/// sample farther than that is where no plan can be at step k. (For the suite's
/// R-50 and ±1 inputs v_nom·Ts ≥ 399 m per step never binds against guide
/// steps of at most ~21 m, so the suite's results equal those of
/// step = (L − s_0)/N, measured with `hmpc compare`; it can bind for slow
/// models, small input bounds or a short Ts.)
///
/// Reference (reference: guide): the farthest guide vertex after s_0 in line of
/// sight of p (the segment from p to it is free in `world`), else the end of
/// the segment holding s_0. The goal itself is the reference as soon as it is
/// in sight.
///
/// The returned callable keeps copies of the guide, spec.model, the input
/// bounds and `world` (shared), and the progress s_0 as state: one sampler per
/// closed loop, not thread-safe.
/// @pre guide.waypoints is not empty (else std::invalid_argument).
/// @throws std::invalid_argument as planning::ArcLengthPath and NominalStepLength().
[[nodiscard]] mpc::GuideSampler MakeGuideSampler(
    const planning::GuidePath& guide, const mpc::HybridMpcSpec& spec,
    std::shared_ptr<const geometry::CollisionWorld> world);

/// Everything one closed loop produced, checked.
struct LoopOutcome {
  mpc::ClosedLoopResult loop;
  std::vector<Eigen::Vector3d> executed;  ///< p(0), p(1), … of the states.
  /// Every sample and every segment against the obstacles as given (not
  /// inflated by mpc.clearance) and the workspace, by FCL; min_clearance and
  /// min_segment_clearance are distances to those boxes.
  geometry::TrajectoryCheck check;
};

/// Runs the closed loop with `warm_start` and checks its trajectory (see
/// LoopOutcome::check). `world` (MakeWorld(): the inflated boxes) gives the
/// guide sampler's line of sight; the check builds its own world of the raw
/// boxes.
/// @param on_step as in mpc::RunClosedLoop.
[[nodiscard]] LoopOutcome RunLoop(const scenarios::Scenario& scenario,
                                  const std::shared_ptr<const geometry::CollisionWorld>& world,
                                  const planning::GuidePath& guide,
                                  mpc::WarmStartStrategy warm_start,
                                  const std::function<void(const mpc::StepReport&)>& on_step = {});

}  // namespace hmpc::tools
