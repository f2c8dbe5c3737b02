#include "hmpc/planning/internal/ompl_conversions.h"

namespace hmpc::planning::internal {

GuideStatus ToGuideStatus(ompl::base::PlannerStatus status) {
  // A third-party enum: its set differs between OMPL 1.5 and 2.x, hence the default.
  switch (ompl::base::PlannerStatus::StatusType(status)) {
    case ompl::base::PlannerStatus::EXACT_SOLUTION:
      return GuideStatus::kFound;
    case ompl::base::PlannerStatus::APPROXIMATE_SOLUTION:
      return GuideStatus::kApproximate;
    case ompl::base::PlannerStatus::TIMEOUT:
      return GuideStatus::kNotFound;
    case ompl::base::PlannerStatus::INVALID_START:
      return GuideStatus::kInvalidStart;
    case ompl::base::PlannerStatus::INVALID_GOAL:
      return GuideStatus::kInvalidGoal;
    default:
      return GuideStatus::kPlannerError;
  }
}

}  // namespace hmpc::planning::internal
