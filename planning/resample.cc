#include "hmpc/planning/resample.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <string>
#include <utility>

#include "hmpc/geometry/contract.h"

namespace hmpc::planning {
namespace {

std::string Format(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

}  // namespace

ArcLengthPath::ArcLengthPath(std::vector<Eigen::Vector3d> waypoints)
    : waypoints_(std::move(waypoints)) {
  HMPC_THROW_UNLESS(!waypoints_.empty(), "waypoints must not be empty");
  s_.reserve(waypoints_.size());
  s_.push_back(0.0);
  for (std::size_t i = 0; i < waypoints_.size(); ++i) {
    HMPC_THROW_UNLESS(waypoints_[i].allFinite(),
                      "waypoints[" + std::to_string(i) + "] is not finite");
    if (i > 0) s_.push_back(s_.back() + (waypoints_[i] - waypoints_[i - 1]).norm());
  }
}

Eigen::Vector3d ArcLengthPath::PointAt(double s_m) const {
  HMPC_THROW_UNLESS(!std::isnan(s_m), "s_m = " + Format(s_m));
  if (s_m <= 0.0) return waypoints_.front();
  if (s_m >= length_m()) return waypoints_.back();
  // The segment i with s_[i] <= s_m < s_[i+1]; zero-length segments are never
  // chosen, since their two ends have the same arc length.
  const auto next = std::upper_bound(s_.begin(), s_.end(), s_m);
  const std::size_t i = static_cast<std::size_t>(next - s_.begin()) - 1;
  const double fraction = (s_m - s_[i]) / (s_[i + 1] - s_[i]);
  return waypoints_[i] + fraction * (waypoints_[i + 1] - waypoints_[i]);
}

PathProjection ArcLengthPath::Project(const Eigen::Vector3d& p_W, double min_s_m) const {
  return Nearest(p_W, min_s_m, /*first_minimum=*/false);
}

PathProjection ArcLengthPath::ProjectAhead(const Eigen::Vector3d& p_W, double min_s_m) const {
  return Nearest(p_W, min_s_m, /*first_minimum=*/true);
}

PathProjection ArcLengthPath::Nearest(const Eigen::Vector3d& p_W, double min_s_m,
                                      bool first_minimum) const {
  HMPC_THROW_UNLESS(p_W.allFinite(), "p_W is not finite");
  HMPC_THROW_UNLESS(!std::isnan(min_s_m), "min_s_m = " + Format(min_s_m));
  const double s_floor = std::clamp(min_s_m, 0.0, length_m());
  PathProjection best;
  best.s_m = s_floor;
  best.p_W = PointAt(s_floor);
  best.distance_m = (p_W - best.p_W).norm();
  // The segment that holds s_floor (the last one if s_floor = L).
  const auto next = std::upper_bound(s_.begin(), s_.end(), s_floor);
  best.segment = std::clamp(static_cast<int>(next - s_.begin()) - 1, 0,
                            std::max(0, static_cast<int>(waypoints_.size()) - 2));
  for (std::size_t i = 0; i + 1 < waypoints_.size(); ++i) {
    const double length = s_[i + 1] - s_[i];
    if (s_[i + 1] < s_floor || length == 0.0) continue;
    const Eigen::Vector3d d = waypoints_[i + 1] - waypoints_[i];
    // The unconstrained minimizer along the segment, kept within the part of
    // the segment at or beyond s_floor.
    const double lowest = std::max(0.0, (s_floor - s_[i]) / length);
    const double t = std::clamp(d.dot(p_W - waypoints_[i]) / (length * length), lowest, 1.0);
    const Eigen::Vector3d candidate = waypoints_[i] + t * d;
    const double distance = (p_W - candidate).norm();
    if (distance < best.distance_m) {  // strict: ties keep the smaller arc length
      best.s_m = s_[i] + t * length;
      best.p_W = candidate;
      best.distance_m = distance;
      best.segment = static_cast<int>(i);
    } else if (first_minimum && distance > best.distance_m) {
      break;  // past the first local minimum
    }
  }
  return best;
}

void ArcLengthPath::Sample(double s0_m, double step_m, int horizon,
                           std::vector<Eigen::Vector3d>* p_W) const {
  HMPC_THROW_UNLESS(p_W != nullptr, "p_W must not be null");
  HMPC_THROW_UNLESS(!std::isnan(s0_m), "s0_m = " + Format(s0_m));
  HMPC_THROW_UNLESS(std::isfinite(step_m) && step_m >= 0.0,
                    "step_m = " + Format(step_m) + "; must be finite and >= 0");
  HMPC_THROW_UNLESS(horizon >= 0, "horizon = " + std::to_string(horizon) + "; must be >= 0");
  p_W->resize(static_cast<std::size_t>(horizon) + 1);
  for (int k = 0; k <= horizon; ++k) {
    (*p_W)[static_cast<std::size_t>(k)] = PointAt(s0_m + k * step_m);
  }
}

std::vector<Eigen::Vector3d> ArcLengthPath::Sample(double s0_m, double step_m, int horizon) const {
  std::vector<Eigen::Vector3d> p_W;
  Sample(s0_m, step_m, horizon, &p_W);
  return p_W;
}

std::vector<Eigen::Vector3d> ResampleGuide(const std::vector<Eigen::Vector3d>& guide,
                                           const Eigen::Vector3d& p_W_current, double step_m,
                                           int horizon) {
  const ArcLengthPath path(guide);
  return path.Sample(path.Project(p_W_current).s_m, step_m, horizon);
}

}  // namespace hmpc::planning
