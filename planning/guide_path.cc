#include "hmpc/planning/guide_path.h"

namespace hmpc::planning {

std::string_view ToString(GuideStatus status) {
  switch (status) {
    case GuideStatus::kNotSolved:
      return "NotSolved";
    case GuideStatus::kFound:
      return "Found";
    case GuideStatus::kApproximate:
      return "Approximate";
    case GuideStatus::kNotFound:
      return "NotFound";
    case GuideStatus::kInvalidStart:
      return "InvalidStart";
    case GuideStatus::kInvalidGoal:
      return "InvalidGoal";
    case GuideStatus::kPlannerError:
      return "PlannerError";
  }
  return "Unknown";  // only for a value cast from an out-of-range integer
}

std::ostream& operator<<(std::ostream& out, GuideStatus status) {
  return out << ToString(status);
}

bool HasSolution(GuideStatus status) {
  return status == GuideStatus::kFound;
}

}  // namespace hmpc::planning
