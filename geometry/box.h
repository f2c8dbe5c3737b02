#pragma once

#include <Eigen/Core>

namespace hmpc::geometry {

/// An axis-aligned box in the world frame W, closed: it holds the points p with
/// min_W ≤ p ≤ max_W on every axis. Obstacles are treated as open sets by the
/// planners (touching a face is allowed), see Contains().
struct Box {
  Eigen::Vector3d min_W = Eigen::Vector3d::Zero();  ///< Lowest corner, in W [m].
  Eigen::Vector3d max_W = Eigen::Vector3d::Zero();  ///< Highest corner, in W [m]; > min_W.

  /// Center of the box, in W [m].
  [[nodiscard]] Eigen::Vector3d center() const { return 0.5 * (min_W + max_W); }
  /// Half side lengths [m].
  [[nodiscard]] Eigen::Vector3d half_extents() const { return 0.5 * (max_W - min_W); }

  /// The box grown by `margin_m` on every side (shrunk if negative).
  [[nodiscard]] Box Inflated(double margin_m) const {
    const Eigen::Vector3d d = Eigen::Vector3d::Constant(margin_m);
    return Box{min_W - d, max_W + d};
  }

  /// True iff p_W lies in the open interior (strictly inside on every axis).
  [[nodiscard]] bool ContainsStrictly(const Eigen::Vector3d& p_W) const {
    return (p_W.array() > min_W.array()).all() && (p_W.array() < max_W.array()).all();
  }

  /// True iff every coordinate of min_W and max_W is finite and min_W < max_W on every axis.
  [[nodiscard]] bool IsValid() const {
    return min_W.allFinite() && max_W.allFinite() && (min_W.array() < max_W.array()).all();
  }
};

}  // namespace hmpc::geometry
