#pragma once

/// @file
/// Certified checks of a smooth curve p(t), t ∈ [0, T] (the flown path of one
/// sample, mpc/flown_path.h), against box obstacles and the workspace: closed
/// form, no FCL, no sampling resolution.
///
/// Bound. On a piece [a, b] of width w the curve's deviation from its chord
/// ℓ(t) (the segment from p(a) to p(b)) is e = p − ℓ with e(a) = e(b) = 0, so
/// per axis |e_i(t)| ≤ (t − a)(b − t)/2 · sup|p̈_i| ≤ w²/8 · sup|p̈_i| =: m_i, and
/// the curve on the piece lies in the chord's box hull grown by m. The signed
/// distance to a box is 1-Lipschitz, so on the piece it is at least
///   SegmentSignedDistance(chord, box) − ‖m‖₂,
/// or, cheaper and also valid, the gap between the grown hull and the box when
/// they do not meet. The least signed distance over the curve is found by
/// refining the pieces (halving them) whose lower bound is below the least
/// value attained at a piece end, until the two are within `tolerance_m`;
/// refinement also goes on while a piece could hide a penetration deeper than
/// the contact tolerance τ that no evaluated point shows yet. The workspace
/// excess is bounded the same way per axis. Pieces shorter than 1e-9 of the
/// duration are not split further (their bound is reported as it is).
///
/// Contact convention as path_checks.h: obstacles are open, and a point
/// collides with a box when it lies in the box shrunk by τ (signed distance
/// < −τ). Thread-safe if the curve's callables are; allocates.

#include <functional>
#include <limits>
#include <vector>

#include <Eigen/Core>

#include "hmpc/geometry/box.h"
#include "hmpc/geometry/path_checks.h"

namespace hmpc::geometry {

/// A curve known through its points and a bound on its second derivative.
struct Curve {
  double duration_s = 0.0;  ///< T > 0 [s].
  /// p(t) [m], t ∈ [0, T].
  std::function<Eigen::Vector3d(double t)> position;
  /// b with |p̈_i(t + s)| ≤ b_i for every s ∈ [0, width] and axis i [m/s²].
  std::function<Eigen::Vector3d(double t, double width)> acceleration_bound;
};

/// What CheckCurve() proved and found.
struct CurveCheck {
  /// The least signed distance to the boxes at an evaluated point [m] (+∞
  /// without boxes), and where.
  double min_signed_distance = std::numeric_limits<double>::infinity();
  double t_min_s = 0.0;
  /// Every point of the curve has at least this signed distance [m]; it is
  /// within tolerance_m of min_signed_distance unless the refinement stopped
  /// at its shortest piece.
  double min_signed_distance_bound = std::numeric_limits<double>::infinity();
  /// Some evaluated point lies in a box shrunk by τ (a penetration deeper than τ).
  bool collides = false;
  /// How far the curve leaves the workspace [m]: attained at an evaluated
  /// point, and a proven upper bound; 0 inside.
  double workspace_excess = 0.0;
  double workspace_excess_bound = 0.0;
  /// The workspace excess exceeds τ at some evaluated point.
  bool leaves_workspace = false;
};

/// Checks `curve` (file comment), starting from 64 equal pieces.
/// @throws std::invalid_argument if the duration is not finite and > 0, a
///         callable is empty, a box or the workspace is not valid, or a
///         tolerance is not finite (τ ≥ 0, tolerance_m > 0).
[[nodiscard]] CurveCheck CheckCurve(const Curve& curve, const std::vector<Box>& boxes,
                                    const Box& workspace,
                                    double contact_tolerance_m = kDefaultContactTolerance,
                                    double tolerance_m = 1e-3);

}  // namespace hmpc::geometry
