#pragma once

/// @file
/// Closed-form geometry of axis-aligned boxes, written without FCL so that it
/// can serve as an independent oracle for CollisionWorld (which uses FCL) and
/// for the planners' output.
///
/// Contact convention (shared with CollisionWorld, see kDefaultContactTolerance):
/// obstacles are open sets. An object is in collision with a box B iff it meets
/// the open interior of B shrunk by the contact tolerance τ ≥ 0 on every side,
///
///   int(B ⊖ τ) = { p : min_W + τ < p < max_W − τ on every axis }.
///
/// So touching a face, or penetrating it by at most τ, is not a collision. For a
/// point p this is exactly SignedDistance(p, B) < −τ. A box thinner than 2τ on
/// some axis never collides.

#include <vector>

#include <Eigen/Core>

#include "hmpc/geometry/box.h"

namespace hmpc::geometry {

/// Default contact tolerance τ [m]. It must exceed the constraint tolerance of
/// whatever produced the path: an MPC trajectory that rides a face of a box has
/// samples that penetrate it by up to the QP's primal tolerance (1e-6 by
/// default), so verification callers may want a larger τ. 1 µm is negligible at
/// the scale of a helicopter.
inline constexpr double kDefaultContactTolerance = 1e-6;

/// Signed Euclidean distance from p_W to the closed box [m]: positive outside
/// (distance to the box), zero on the boundary, negative inside (minus the
/// distance to the nearest face). Convex in p_W. Exact up to rounding.
/// @pre box.IsValid() and p_W finite (not checked: this is an inner-loop helper).
[[nodiscard]] double SignedDistance(const Eigen::Vector3d& p_W, const Box& box);

/// Minimum of SignedDistance(p, box) over the segment p ∈ [p_W_start, p_W_end]
/// [m]. The signed distance of a convex set is convex, so a golden-section
/// search finds the minimum to within ~1e-12 of the segment length.
/// @pre as SignedDistance().
[[nodiscard]] double SegmentSignedDistance(const Eigen::Vector3d& p_W_start,
                                           const Eigen::Vector3d& p_W_end, const Box& box);

/// Slab test: true iff the closed segment [p_W_start, p_W_end] meets the open
/// interior of `box` (strict inequalities on every axis). Touching a face, an
/// edge or a corner is not an intersection. A box with min_W ≥ max_W on some
/// axis has an empty interior and is never met. A zero-length segment is a point
/// test (Box::ContainsStrictly). Exact up to the rounding of one division per axis.
[[nodiscard]] bool SegmentIntersectsOpenBox(const Eigen::Vector3d& p_W_start,
                                            const Eigen::Vector3d& p_W_end, const Box& box);

/// Number of segments (p_W[i], p_W[i+1]) of the polyline that collide with some
/// box under the contact convention above (slab test against box.Inflated(−τ)).
/// A polyline with fewer than two points has no segments.
/// @throws std::invalid_argument if contact_tolerance_m is negative or not finite.
[[nodiscard]] int CountSegmentCollisions(const std::vector<Eigen::Vector3d>& p_W,
                                         const std::vector<Box>& boxes,
                                         double contact_tolerance_m = kDefaultContactTolerance);

/// True iff no segment of the polyline collides with any box (as
/// CountSegmentCollisions()); a single point is checked as a point, and an empty
/// polyline is free. The independent re-check for tests and tools: exact for
/// boxes, no sampling resolution.
/// @throws std::invalid_argument if contact_tolerance_m is negative or not finite.
[[nodiscard]] bool IsPathCollisionFree(const std::vector<Eigen::Vector3d>& p_W,
                                       const std::vector<Box>& boxes,
                                       double contact_tolerance_m = kDefaultContactTolerance);

}  // namespace hmpc::geometry
