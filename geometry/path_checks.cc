#include "hmpc/geometry/path_checks.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <utility>

#include "hmpc/geometry/contract.h"

namespace hmpc::geometry {
namespace {

std::string ToleranceDetail(double contact_tolerance_m) {
  std::ostringstream out;
  out.precision(17);
  out << "contact_tolerance_m = " << contact_tolerance_m << "; must be finite and >= 0";
  return out.str();
}

}  // namespace

double SignedDistance(const Eigen::Vector3d& p_W, const Box& box) {
  // q > 0 on the axes where p lies beyond a face, q <= 0 where it lies between
  // the two faces; outside the box only the positive part counts, inside only
  // the face nearest to p.
  const Eigen::Vector3d q = (p_W - box.center()).cwiseAbs() - box.half_extents();
  const double outside = q.cwiseMax(0.0).norm();
  const double inside = std::min(q.maxCoeff(), 0.0);
  return outside + inside;
}

double SegmentSignedDistance(const Eigen::Vector3d& p_W_start, const Eigen::Vector3d& p_W_end,
                             const Box& box) {
  const Eigen::Vector3d d = p_W_end - p_W_start;
  const auto f = [&](double t) {
    return SignedDistance(p_W_start + t * d, box);
  };
  // Golden-section search: f is convex along the segment, so the bracket
  // [lo, hi] always contains a minimizer. 0.618^80 < 1e-16.
  constexpr double kInverseGolden = 0.6180339887498949;
  double lo = 0.0;
  double hi = 1.0;
  double t1 = hi - kInverseGolden * (hi - lo);
  double t2 = lo + kInverseGolden * (hi - lo);
  double f1 = f(t1);
  double f2 = f(t2);
  for (int iteration = 0; iteration < 80; ++iteration) {
    if (f1 <= f2) {
      hi = t2;
      t2 = t1;
      f2 = f1;
      t1 = hi - kInverseGolden * (hi - lo);
      f1 = f(t1);
    } else {
      lo = t1;
      t1 = t2;
      f1 = f2;
      t2 = lo + kInverseGolden * (hi - lo);
      f2 = f(t2);
    }
  }
  return std::min({f1, f2, f(0.0), f(1.0)});
}

bool SegmentIntersectsOpenBox(const Eigen::Vector3d& p_W_start, const Eigen::Vector3d& p_W_end,
                              const Box& box) {
  if (!(box.min_W.array() < box.max_W.array()).all()) return false;  // empty interior
  const Eigen::Vector3d d = p_W_end - p_W_start;
  // The segment is p(t) = p_W_start + t d, t ∈ [0, 1]. On each axis the open
  // slab min < p_i(t) < max holds on an open t-interval; the segment meets the
  // open box iff the intersection (enter, exit) of those intervals meets [0, 1].
  double enter = -std::numeric_limits<double>::infinity();
  double exit = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (d(i) == 0.0) {
      if (!(box.min_W(i) < p_W_start(i) && p_W_start(i) < box.max_W(i))) return false;
      continue;
    }
    double t_min = (box.min_W(i) - p_W_start(i)) / d(i);
    double t_max = (box.max_W(i) - p_W_start(i)) / d(i);
    if (t_min > t_max) std::swap(t_min, t_max);
    enter = std::max(enter, t_min);
    exit = std::min(exit, t_max);
  }
  return enter < exit && enter < 1.0 && exit > 0.0;
}

int CountSegmentCollisions(const std::vector<Eigen::Vector3d>& p_W, const std::vector<Box>& boxes,
                           double contact_tolerance_m) {
  HMPC_THROW_UNLESS(std::isfinite(contact_tolerance_m) && contact_tolerance_m >= 0.0,
                    ToleranceDetail(contact_tolerance_m));
  int count = 0;
  for (std::size_t i = 0; i + 1 < p_W.size(); ++i) {
    for (const Box& box : boxes) {
      if (SegmentIntersectsOpenBox(p_W[i], p_W[i + 1], box.Inflated(-contact_tolerance_m))) {
        ++count;
        break;
      }
    }
  }
  return count;
}

bool IsPathCollisionFree(const std::vector<Eigen::Vector3d>& p_W, const std::vector<Box>& boxes,
                         double contact_tolerance_m) {
  if (p_W.size() == 1) {
    return CountSegmentCollisions({p_W[0], p_W[0]}, boxes, contact_tolerance_m) == 0;
  }
  return CountSegmentCollisions(p_W, boxes, contact_tolerance_m) == 0;
}

}  // namespace hmpc::geometry
