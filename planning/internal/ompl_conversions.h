#pragma once

/// @file
/// Conversions between OMPL's types and ours. Internal: planning/internal/ is
/// the only place OMPL types appear.

#include <Eigen/Core>
#include <ompl/base/PlannerStatus.h>
#include <ompl/base/State.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>

#include "hmpc/planning/guide_path.h"

namespace hmpc::planning::internal {

/// The position held by a state of a 3-D RealVectorStateSpace.
[[nodiscard]] inline Eigen::Vector3d ToPosition(const ompl::base::State& state) {
  const double* v = state.as<ompl::base::RealVectorStateSpace::StateType>()->values;
  return {v[0], v[1], v[2]};
}

/// Writes p_W into a state of a 3-D RealVectorStateSpace.
inline void SetPosition(const Eigen::Vector3d& p_W, ompl::base::State* state) {
  double* v = state->as<ompl::base::RealVectorStateSpace::StateType>()->values;
  v[0] = p_W.x();
  v[1] = p_W.y();
  v[2] = p_W.z();
}

/// Maps OMPL's status to ours. An approximate path does not reach the goal, so
/// it is kApproximate, never kFound.
[[nodiscard]] GuideStatus ToGuideStatus(ompl::base::PlannerStatus status);

}  // namespace hmpc::planning::internal
