#include "hmpc/planning/internal/fcl_state_validity_checker.h"

#include "hmpc/planning/internal/ompl_conversions.h"

namespace hmpc::planning::internal {

FclStateValidityChecker::FclStateValidityChecker(
    const ompl::base::SpaceInformationPtr& si,
    std::shared_ptr<const geometry::CollisionWorld> world, double robot_radius_m)
    : ompl::base::StateValidityChecker(si),
      world_(std::move(world)),
      robot_radius_m_(robot_radius_m) {
  specs_.clearanceComputationType = ompl::base::StateValidityCheckerSpecs::EXACT;
}

bool FclStateValidityChecker::isValid(const ompl::base::State* state) const {
  const Eigen::Vector3d p_W = ToPosition(*state);
  // The world's workspace test (grown by the contact tolerance) rather than
  // OMPL's satisfiesBounds(), so that OMPL and our pre-checks agree.
  return world_->IsInWorkspace(p_W) && world_->IsSphereFree(p_W, robot_radius_m_);
}

double FclStateValidityChecker::clearance(const ompl::base::State* state) const {
  return world_->SphereDistance(ToPosition(*state), robot_radius_m_);
}

ExactMotionValidator::ExactMotionValidator(const ompl::base::SpaceInformationPtr& si,
                                           std::shared_ptr<const geometry::CollisionWorld> world,
                                           double robot_radius_m)
    : ompl::base::MotionValidator(si), world_(std::move(world)), robot_radius_m_(robot_radius_m) {}

bool ExactMotionValidator::checkMotion(const ompl::base::State* s1,
                                       const ompl::base::State* s2) const {
  const Eigen::Vector3d p_W_end = ToPosition(*s2);
  return world_->IsInWorkspace(p_W_end) &&
         world_->IsSegmentFree(ToPosition(*s1), p_W_end, robot_radius_m_);
}

bool ExactMotionValidator::checkMotion(const ompl::base::State* s1, const ompl::base::State* s2,
                                       std::pair<ompl::base::State*, double>& lastValid) const {
  if (checkMotion(s1, s2)) return true;
  const Eigen::Vector3d p_W_start = ToPosition(*s1);
  const Eigen::Vector3d d = ToPosition(*s2) - p_W_start;
  // [0, t] is free for every t below the first contact and for no t above it,
  // so bisection on the exact segment test converges to the first contact.
  double free_t = 0.0;
  double blocked_t = 1.0;
  for (int iteration = 0; iteration < 50; ++iteration) {
    const double t = 0.5 * (free_t + blocked_t);
    const Eigen::Vector3d p_W_t = p_W_start + t * d;
    if (world_->IsInWorkspace(p_W_t) && world_->IsSegmentFree(p_W_start, p_W_t, robot_radius_m_)) {
      free_t = t;
    } else {
      blocked_t = t;
    }
  }
  lastValid.second = free_t;
  if (lastValid.first != nullptr)
    si_->getStateSpace()->interpolate(s1, s2, free_t, lastValid.first);
  return false;
}

}  // namespace hmpc::planning::internal
