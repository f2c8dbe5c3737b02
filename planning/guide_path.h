#pragma once

#include <cstdint>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

namespace hmpc::planning {

/// Why GuidePathPlanner::Plan() returned. Append new values at the end; switches
/// over this enum have no default, so -Wswitch shows every place to update.
enum class GuideStatus {
  kNotSolved,     ///< Plan() has not run. Nothing in the GuidePath is meaningful.
  kFound,         ///< waypoints run from the start to the goal exactly, and every segment
                  ///< is collision-free (exact check). The only status with HasSolution().
  kApproximate,   ///< No path to the goal within the limits; waypoints run from the start to
                  ///< the state nearest the goal, every segment collision-free. Usable for
                  ///< partial progress only: it does not reach the goal.
  kNotFound,      ///< No path within the iteration or time limit. waypoints is empty.
  kInvalidStart,  ///< The start is not finite, outside the workspace, or in collision.
                  ///< waypoints is empty; message says which.
  kInvalidGoal,   ///< The same for the goal.
  kPlannerError,  ///< OMPL failed (an exception or an unexpected status), or its path failed
                  ///< the final exact re-check. waypoints is empty; message says why.
};

/// The enumerator's name without the k, e.g. "Found".
[[nodiscard]] std::string_view ToString(GuideStatus status);
std::ostream& operator<<(std::ostream& out, GuideStatus status);
/// True iff the waypoints reach the goal (kFound). kApproximate is deliberately
/// false: OMPL's PlannerStatus converts to true for an approximate path that
/// misses the goal, a trap not to repeat.
[[nodiscard]] bool HasSolution(GuideStatus status);

/// A coarse collision-free polyline from start to goal, and how it was found.
/// Plain Eigen data, so that mpc/ can use it without OMPL or FCL.
struct GuidePath {
  GuideStatus status = GuideStatus::kNotSolved;
  std::vector<Eigen::Vector3d> waypoints;  ///< p_W of the polyline's vertices [m].
  double length_m = 0.0;                   ///< Sum of the segment lengths [m].
  double time_s = 0.0;                     ///< Wall-clock time of Plan() [s].
  std::int64_t iterations = 0;             ///< Evaluations of the termination condition
                                           ///< (about one per planner iteration).
  bool time_limit_reached = false;  ///< The time safety net stopped the planner, so the result
                                    ///< may depend on the machine's speed (see GuideSettings).
  bool direct = false;     ///< The straight segment start-goal was free; OMPL was not called.
  int attempts = 0;        ///< OMPL plans run (GuideSettings::attempts; 0 if direct).
  std::uint32_t seed = 0;  ///< The seed of the path kept (0 if direct or none).
  double cost = 0.0;       ///< GuideCost() of the waypoints.
  std::string message;     ///< Empty on kFound; otherwise why the status was reached.
  std::vector<std::string> planner_log;  ///< OMPL's warnings and errors during Plan(), which
                                         ///< are captured instead of printed.
};

}  // namespace hmpc::planning
