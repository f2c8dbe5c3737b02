#pragma once

#include <chrono>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "hmpc/geometry/collision_world.h"
#include "hmpc/planning/guide_path.h"
#include "hmpc/planning/guide_settings.h"

namespace hmpc::planning {

/// Plans a coarse collision-free polyline for a sphere of radius
/// settings.robot_radius_m among the boxes of a geometry::CollisionWorld, with
/// OMPL in a 3-D RealVectorStateSpace bounded by the world's workspace.
///
/// - States are checked with CollisionWorld::IsSphereFree() and
///   IsInWorkspace(); motions with CollisionWorld::IsSegmentFree(), which is
///   exact for boxes, so every segment of the guide is collision-free, not
///   merely at a sampling resolution. The contact convention is the world's:
///   touching a face is allowed.
/// - If the straight segment from start to goal is free, Plan() returns it
///   (two waypoints) without calling OMPL: no planner can do better.
/// - Simplification (GuideSettings::simplify) shortcuts with OMPL's
///   PathSimplifier and then greedily drops every vertex whose neighbours see
///   each other; each shortcut is checked exactly.
/// - Tautening (GuideSettings::tauten_sweeps > 0, after simplification) pulls
///   the simplified polyline taut, deterministically (no random numbers). It
///   splits every segment at its midpoint, then sweeps: each interior vertex q
///   with neighbours a, b moves toward the closest point of the chord [a, b],
///   then along each axis to the minimizer of |q − a| + |b − q| on that line
///   (so that a vertex held by a box slides along the box's edge, where the
///   shortest path bends), each move as far as both segments stay free
///   (IsSegmentFree() on the endpoint of the move, bisection on its fraction);
///   then every vertex whose neighbours see each other is dropped. A sweep that
///   shortens the path by less than a relative 1e-9 splits the segments again
///   (at most 6 splits in all, and never beyond 64 vertices) or ends the pass.
///   The corner length is convex along each move and smallest at its end, and
///   dropping uses the triangle inequality, so tautening never lengthens the
///   path. Segments it makes keep 0.1 mm of clearance beyond robot_radius_m, so
///   that independent exact checks with a contact tolerance agree at box edges.
///   It finds the shortest path in the homotopy class of the simplified one
///   only approximately (a local method): a guide that goes around the wrong
///   side of an obstacle stays there. Cost: O(sweeps × vertices × boxes) exact
///   segment checks, a few ms to a few tens of ms on the scenario suite.
/// - Before every plan OMPL's process-wide seed is set to settings.seed, so a
///   second Plan() in the same process repeats the first (see GuideSettings on
///   what is reproducible). OMPL 1.5 lets setSeed() run again after random
///   numbers were drawn: it re-seeds the generator of seeds for every RNG
///   created afterwards, and warns only because RNGs that already exist keep
///   their streams. Plan() creates all of its OMPL objects after seeding, so the
///   warning does not apply; it is suppressed.
/// - OMPL's console output is captured during Plan() into
///   GuidePath::planner_log (warnings and errors); nothing is printed.
///
/// Thread safety: Plan() is const, but OMPL's seed, log level and output handler
/// are process-wide, so Plan() calls are serialized by a process-wide mutex:
/// concurrent calls are safe and each stays reproducible, but they do not run in
/// parallel. Do not use OMPL elsewhere in the process while Plan() runs.
/// GuideSettings' cost of a path: its flight time at settings.axis_speed_m_s,
/// or its length where every speed is +inf.
[[nodiscard]] double GuideCost(const GuideSettings& settings,
                               const std::vector<Eigen::Vector3d>& waypoints);

class GuidePathPlanner {
 public:
  /// @param world the obstacles and workspace; shared, must not be null.
  /// @throws std::invalid_argument if world is null or settings.Validate() fails
  ///         (the message is Validate()'s).
  GuidePathPlanner(std::shared_ptr<const geometry::CollisionWorld> world, GuideSettings settings);

  /// Plans from p_W_start to p_W_goal. Bad positions (non-finite, outside the
  /// workspace, in collision) are reported as kInvalidStart / kInvalidGoal, and
  /// an exception from OMPL or FCL as kPlannerError with its text in message:
  /// Plan() itself does not throw (except std::bad_alloc). Allocates (OMPL
  /// builds its trees on every call).
  [[nodiscard]] GuidePath Plan(const Eigen::Vector3d& p_W_start,
                               const Eigen::Vector3d& p_W_goal) const;

  [[nodiscard]] const GuideSettings& settings() const { return settings_; }
  /// @throws std::invalid_argument if settings.Validate() fails; then nothing changes.
  void set_settings(const GuideSettings& settings);
  [[nodiscard]] const geometry::CollisionWorld& world() const { return *world_; }

 private:
  // One OMPL plan from `seed`; the time limit counts from `started`.
  [[nodiscard]] GuidePath PlanWithSeed(const Eigen::Vector3d& p_W_start,
                                       const Eigen::Vector3d& p_W_goal, std::uint32_t seed,
                                       std::chrono::steady_clock::time_point started) const;

  std::shared_ptr<const geometry::CollisionWorld> world_;
  GuideSettings settings_;
};

}  // namespace hmpc::planning
