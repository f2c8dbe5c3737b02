#pragma once

/// @file
/// A guide polyline parametrized by arc length, for sampling it onto the MPC
/// time grid and tracking progress along it in the closed loop.
///
/// With waypoints w_0..w_M and cumulative lengths s_0 = 0,
/// s_{i+1} = s_i + |w_{i+1} − w_i|, L = s_M, the path is
///
///   p(s) = w_i + (s − s_i) / (s_{i+1} − s_i) · (w_{i+1} − w_i)   for s_i ≤ s < s_{i+1},
///
/// clamped: p(s) = w_0 for s ≤ 0 and p(s) = w_M for s ≥ L. On the MPC grid,
/// with nominal speed v (m per step) and horizon N, the samples are
/// p_k = p(s_0 + k v), k = 0..N, where s_0 is the arc length of the point of
/// the path nearest the current position. Eigen only: mpc/ can use the result.

#include <vector>

#include <Eigen/Core>

namespace hmpc::planning {

/// The point of a path nearest to a query point.
struct PathProjection {
  double s_m = 0.0;                               ///< Its arc length along the path [m].
  Eigen::Vector3d p_W = Eigen::Vector3d::Zero();  ///< The point itself [m].
  double distance_m = 0.0;                        ///< Distance from the query point to it [m].
  int segment = 0;  ///< Index i of the segment (w_i, w_{i+1}) that holds it; 0 for one waypoint.
};

/// An immutable polyline with its arc-length parametrization (see the file comment).
/// Queries are const and thread-safe; only the constructor and Sample() allocate.
class ArcLengthPath {
 public:
  /// @throws std::invalid_argument if waypoints is empty or has a non-finite coordinate.
  explicit ArcLengthPath(std::vector<Eigen::Vector3d> waypoints);

  /// L, the total length [m].
  [[nodiscard]] double length_m() const { return s_.back(); }
  [[nodiscard]] const std::vector<Eigen::Vector3d>& waypoints() const { return waypoints_; }
  /// The arc length at each waypoint [m], nondecreasing from 0 to length_m().
  [[nodiscard]] const std::vector<double>& arc_lengths() const { return s_; }

  /// p(s_m), clamped to the ends.
  /// @throws std::invalid_argument if s_m is NaN.
  [[nodiscard]] Eigen::Vector3d PointAt(double s_m) const;

  /// The point of the path nearest to p_W among those with arc length ≥
  /// min_s_m (clamped to [0, L]). min_s_m > 0 keeps closed-loop progress
  /// monotone, so that a path passing near itself does not send the tracker
  /// back. Ties go to the smallest arc length.
  /// @throws std::invalid_argument if p_W is not finite or min_s_m is NaN.
  [[nodiscard]] PathProjection Project(const Eigen::Vector3d& p_W, double min_s_m = 0.0) const;

  /// The first local minimum of the distance to p_W along the path from
  /// min_s_m on: the segments are visited in order from the one holding
  /// min_s_m (each from min_s_m on), and the walk stops at the first segment
  /// whose nearest point is farther than the best one so far. Unlike
  /// Project(), a later stretch of the path that passes closer (the way back
  /// on the far side of a wall) is not taken. Ties go to the smaller arc length.
  /// @throws std::invalid_argument as Project().
  [[nodiscard]] PathProjection ProjectAhead(const Eigen::Vector3d& p_W, double min_s_m = 0.0) const;

  /// The horizon + 1 points p(s0_m + k step_m), k = 0..horizon, into *p_W
  /// (resized; its capacity is reused).
  /// @throws std::invalid_argument if s0_m is NaN, step_m is not finite and ≥ 0,
  ///         horizon < 0, or p_W is null.
  void Sample(double s0_m, double step_m, int horizon, std::vector<Eigen::Vector3d>* p_W) const;
  /// As above, returning a new vector.
  [[nodiscard]] std::vector<Eigen::Vector3d> Sample(double s0_m, double step_m, int horizon) const;

 private:
  // Project() (the nearest over the whole rest) or ProjectAhead() (the first minimum).
  [[nodiscard]] PathProjection Nearest(const Eigen::Vector3d& p_W, double min_s_m,
                                       bool first_minimum) const;

  std::vector<Eigen::Vector3d> waypoints_;
  std::vector<double> s_;  // s_[i]: arc length at waypoints_[i]; nondecreasing
};

/// The guide on the MPC grid from the current position: horizon + 1 points
/// p_0..p_N, p_k = p(s_0 + k step_m), where s_0 is the arc length of the point of
/// the guide nearest p_W_current (so p_0 is that point, not p_W_current itself).
/// Clamped at the end of the guide.
/// @throws std::invalid_argument as ArcLengthPath, Project() and Sample().
[[nodiscard]] std::vector<Eigen::Vector3d> ResampleGuide(const std::vector<Eigen::Vector3d>& guide,
                                                         const Eigen::Vector3d& p_W_current,
                                                         double step_m, int horizon);

}  // namespace hmpc::planning
