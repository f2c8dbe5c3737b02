#pragma once

/// @file
/// Adapters from geometry::CollisionWorld to OMPL's checkers, for a sphere of
/// radius robot_radius_m in a 3-D RealVectorStateSpace whose bounds are the
/// world's workspace. Internal: the only header that names OMPL's checker types.

#include <memory>
#include <utility>

#include <ompl/base/MotionValidator.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/StateValidityChecker.h>

#include "hmpc/geometry/collision_world.h"

namespace hmpc::planning::internal {

/// A state is valid iff its position is in the workspace and the sphere there
/// collides with no box. OMPL requires isValid() to be thread-safe; this class
/// holds only immutable data.
class FclStateValidityChecker final : public ompl::base::StateValidityChecker {
 public:
  /// @pre world is not null (GuidePathPlanner checks it).
  FclStateValidityChecker(const ompl::base::SpaceInformationPtr& si,
                          std::shared_ptr<const geometry::CollisionWorld> world,
                          double robot_radius_m);

  // Overrides keep OMPL's camelCase names.
  bool isValid(const ompl::base::State* state) const override;
  /// Signed distance of the sphere to the nearest box [m] (CollisionWorld::SphereDistance()).
  double clearance(const ompl::base::State* state) const override;

 private:
  std::shared_ptr<const geometry::CollisionWorld> world_;
  double robot_radius_m_;
};

/// Checks a straight motion exactly: the sphere swept along the segment must
/// collide with no box (CollisionWorld::IsSegmentFree(), an FCL capsule test),
/// and the end state must be in the workspace (then so is the whole segment,
/// the workspace being convex). No sampling resolution is involved.
///
/// OMPL's valid/invalid motion counters are left at zero: updating them from
/// const methods would be shared mutable state.
class ExactMotionValidator final : public ompl::base::MotionValidator {
 public:
  /// @pre world is not null.
  ExactMotionValidator(const ompl::base::SpaceInformationPtr& si,
                       std::shared_ptr<const geometry::CollisionWorld> world,
                       double robot_radius_m);

  /// Assumes s1 is valid, as OMPL's contract says.
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2) const override;
  /// As above; on failure, lastValid.second is the largest fraction t found by
  /// bisection (to 2^-50) such that the motion from s1 to the state at t is free,
  /// and lastValid.first, if not null, is set to that state.
  bool checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                   std::pair<ompl::base::State*, double>& lastValid) const override;

 private:
  std::shared_ptr<const geometry::CollisionWorld> world_;
  double robot_radius_m_;
};

}  // namespace hmpc::planning::internal
