#pragma once

/// @file
/// One planning query end to end, as `hmpc plan` and `hmpc compare` run it:
/// scenario -> collision world -> OMPL guide path -> closed-loop hybrid MPC ->
/// independent verification of the executed trajectory.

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

/// The guide's samples for each MPC step (see the .cc for the rule); `world`
/// decides which guide vertices the vehicle can see.
/// @pre guide.waypoints is not empty.
[[nodiscard]] mpc::GuideSampler MakeGuideSampler(
    const planning::GuidePath& guide, const Eigen::MatrixXd& C,
    std::shared_ptr<const geometry::CollisionWorld> world);

/// Everything one closed loop produced, checked.
struct LoopOutcome {
  mpc::ClosedLoopResult loop;
  std::vector<Eigen::Vector3d> executed;  ///< p(0), p(1), … of the states.
  geometry::TrajectoryCheck check;        ///< Samples and segments against the boxes.
};

/// Runs the closed loop with `warm_start` and checks its trajectory.
/// @param on_step as in mpc::RunClosedLoop.
[[nodiscard]] LoopOutcome RunLoop(const scenarios::Scenario& scenario,
                                  const std::shared_ptr<const geometry::CollisionWorld>& world,
                                  const planning::GuidePath& guide,
                                  mpc::WarmStartStrategy warm_start,
                                  const std::function<void(const mpc::StepReport&)>& on_step = {});

}  // namespace hmpc::tools
