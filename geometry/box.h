#pragma once

#include <array>
#include <cstddef>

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

  /// True iff p_W lies in the closed box (its faces included).
  [[nodiscard]] bool Contains(const Eigen::Vector3d& p_W) const {
    return (p_W.array() >= min_W.array()).all() && (p_W.array() <= max_W.array()).all();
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

/// A closed half-space {p ∈ ℝ³ : g·p ≤ h} over positions p in W: for a face of a
/// box, the points on or beyond that face (the face's plane included). g is the
/// face's inward unit normal, so h − g·p is the signed distance of p beyond the
/// face's plane [m] (negative on the inner side).
struct FaceHalfSpace {
  Eigen::Vector3d g = Eigen::Vector3d::Zero();  ///< Inward unit normal of the face (±e_axis).
  double h = 0.0;                               ///< Offset [m]: ±(the face's coordinate).
};

/// The names of BoxFaces()' faces, in its order: face f is the side beyond x_min, x_max, ...
inline constexpr std::array<const char*, 6> kBoxFaceNames = {"x_min", "x_max", "y_min",
                                                             "y_max", "z_min", "z_max"};

/// The six faces f = 0..5 of `box` as half-spaces g_f·p ≤ h_f, in the order
///
///   0: p_x ≤ min_x,  1: p_x ≥ max_x,  2: p_y ≤ min_y,
///   3: p_y ≥ max_y,  4: p_z ≤ min_z,  5: p_z ≥ max_z,
///
/// i.e. face 2a + s of axis a, s = 0 the low side (g = e_a, h = min_a) and
/// s = 1 the high side (g = −e_a, h = −max_a). A point p is outside the open box
/// iff some face holds (a point on the boundary satisfies the faces it lies on);
/// it is in the open interior iff none does. No check on `box`: an invalid box
/// gives half-spaces of the same formulas. The big-M encodings of mpc/mld/ use
/// these faces and their order (a binary per face, 6 j + f for box j).
[[nodiscard]] inline std::array<FaceHalfSpace, 6> BoxFaces(const Box& box) {
  std::array<FaceHalfSpace, 6> faces;
  for (int axis = 0; axis < 3; ++axis) {
    const auto low = static_cast<std::size_t>(2 * axis);
    faces[low].g[axis] = 1.0;  // p ≤ min
    faces[low].h = box.min_W[axis];
    faces[low + 1].g[axis] = -1.0;  // p ≥ max  ⇔  −p ≤ −max
    faces[low + 1].h = -box.max_W[axis];
  }
  return faces;
}

}  // namespace hmpc::geometry
