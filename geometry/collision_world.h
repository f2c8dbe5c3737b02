#pragma once

#include <limits>
#include <memory>
#include <vector>

#include <Eigen/Core>

#include "hmpc/geometry/box.h"
#include "hmpc/geometry/path_checks.h"

namespace hmpc::geometry {

/// What CollisionWorld::CheckTrajectory() found along a polyline of positions.
/// Segment i joins samples i and i + 1. Counts are over finite samples only.
struct TrajectoryCheck {
  int num_samples = 0;                ///< Points in the polyline.
  int sample_collisions = 0;          ///< Samples whose sphere collides with a box (FCL).
  int segment_collisions = 0;         ///< Segments whose swept sphere collides with a box (FCL);
                                      ///< a colliding sample also makes its segments collide.
  int outside_workspace_samples = 0;  ///< Samples outside the workspace (beyond the tolerance).
  int non_finite_samples = 0;         ///< Samples with a NaN or infinite coordinate; they and
                                      ///< their segments are not checked.
  /// Least SphereDistance() over the finite samples [m]; +inf without boxes or samples.
  double min_clearance = std::numeric_limits<double>::infinity();
  /// Least signed distance over the whole polyline (the segments between finite
  /// samples, and the samples) minus the radius [m]; ≤ min_clearance.
  double min_segment_clearance = std::numeric_limits<double>::infinity();
  int first_sample_collision = -1;   ///< Index of the first colliding sample, or -1.
  int first_segment_collision = -1;  ///< Index of the first colliding segment, or -1.

  /// True iff no sample or segment collides, no sample is outside the workspace
  /// and every sample is finite.
  [[nodiscard]] bool IsCollisionFree() const {
    return sample_collisions == 0 && segment_collisions == 0 && outside_workspace_samples == 0 &&
           non_finite_samples == 0;
  }
};

/// An immutable set of axis-aligned box obstacles inside a workspace box, with
/// collision and distance queries for a sphere of radius r ≥ 0 (r = 0: a point).
///
/// Contact convention (path_checks.h): obstacles are open. A sphere (or a
/// segment swept by it) collides with box B iff it meets the open interior of
/// B shrunk by the contact tolerance τ, so touching a face is not a collision.
/// The workspace is closed and grown by τ: p is inside iff
/// workspace.min_W − τ ≤ p ≤ workspace.max_W + τ.
///
/// Collision predicates use FCL (sphere–box, and capsule–box for a segment: the
/// capsule of radius r around the segment is exactly the volume the sphere
/// sweeps, so segment checks are exact for boxes, with no sampling resolution).
/// The shrunk boxes sit in an FCL dynamic AABB tree, built once by the
/// constructor (O(n log n) for n boxes). A query descends the tree with the
/// axis-aligned bounding box of the sphere or swept sphere, runs the exact FCL
/// test on each box whose AABB strictly overlaps it, and stops at the first
/// contact. Its cost is O(log n) plus the boxes near the query for boxes that
/// are spread out; a query whose AABB overlaps many boxes (a long diagonal
/// segment across a dense world) still visits each of them. The tree only
/// prunes: the answer is the one a loop over every box would give.
/// Distances are closed form (path_checks.h) and loop over all boxes (linear
/// in n), measured to the boxes as given, not shrunk by τ.
///
/// Thread-safe: every query is const. It walks the tree through FCL's const
/// collide(object, data, callback), which only reads the tree (the tree is
/// never updated after construction), and calls FCL's narrow phase through its
/// (geometry, transform) overload on shapes built on the stack per query, so
/// nothing shared is mutated. Queries allocate nothing themselves (FCL may,
/// for a contact). Construction allocates the tree.
class CollisionWorld {
 public:
  /// @param obstacles the boxes, already inflated by the caller's clearance. Each
  ///        must satisfy Box::IsValid(). Boxes outside the workspace are allowed.
  /// @param workspace the closed region the robot may occupy; IsValid().
  /// @param contact_tolerance_m τ [m], finite and ≥ 0.
  /// @throws std::invalid_argument naming the first bad box or the tolerance.
  CollisionWorld(std::vector<Box> obstacles, Box workspace,
                 double contact_tolerance_m = kDefaultContactTolerance);
  ~CollisionWorld();
  CollisionWorld(const CollisionWorld&) = delete;
  CollisionWorld& operator=(const CollisionWorld&) = delete;
  CollisionWorld(CollisionWorld&&) noexcept;
  CollisionWorld& operator=(CollisionWorld&&) noexcept;

  /// True iff the point p_W collides with no box (the workspace is not checked).
  /// @throws std::invalid_argument if p_W is not finite.
  /// @throws std::runtime_error if FCL fails (the message holds the inputs).
  [[nodiscard]] bool IsPointFree(const Eigen::Vector3d& p_W) const { return IsSphereFree(p_W, 0); }

  /// True iff the sphere of radius_m centered at p_W collides with no box.
  /// @throws std::invalid_argument if p_W is not finite or radius_m is not finite and ≥ 0.
  /// @throws std::runtime_error if FCL fails.
  [[nodiscard]] bool IsSphereFree(const Eigen::Vector3d& p_W, double radius_m) const;

  /// True iff the sphere of radius_m swept along the segment [p_W_start, p_W_end]
  /// collides with no box. Exact for boxes (an FCL capsule–box test).
  /// @throws std::invalid_argument if an endpoint is not finite or radius_m is not finite and ≥ 0.
  /// @throws std::runtime_error if FCL fails.
  [[nodiscard]] bool IsSegmentFree(const Eigen::Vector3d& p_W_start, const Eigen::Vector3d& p_W_end,
                                   double radius_m = 0.0) const;

  /// True iff p_W is in the workspace grown by the contact tolerance (closed).
  /// False for a non-finite p_W.
  [[nodiscard]] bool IsInWorkspace(const Eigen::Vector3d& p_W) const;

  /// Signed distance from p_W to the nearest box [m] (negative inside a box);
  /// +inf without boxes. @throws std::invalid_argument if p_W is not finite.
  [[nodiscard]] double SignedDistance(const Eigen::Vector3d& p_W) const;

  /// SignedDistance(p_W) − radius_m: the clearance of the sphere [m], negative if
  /// it penetrates. The sphere collides iff this is < −τ, up to O(τ) at box edges
  /// and corners, where the shrunk box is rounded differently.
  /// @throws std::invalid_argument as IsSphereFree().
  [[nodiscard]] double SphereDistance(const Eigen::Vector3d& p_W, double radius_m) const;

  /// Least signed distance from the segment to the nearest box [m]; +inf without boxes.
  /// @throws std::invalid_argument if an endpoint is not finite.
  [[nodiscard]] double SegmentSignedDistance(const Eigen::Vector3d& p_W_start,
                                             const Eigen::Vector3d& p_W_end) const;

  /// Verifies a polyline of positions of a sphere of radius_m: every sample and
  /// every segment (FCL), the workspace, and the clearances. Never throws on the
  /// values in p_W: non-finite samples are counted. Allocates nothing itself.
  /// @throws std::invalid_argument if radius_m is not finite and ≥ 0.
  /// @throws std::runtime_error if FCL fails.
  [[nodiscard]] TrajectoryCheck CheckTrajectory(const std::vector<Eigen::Vector3d>& p_W,
                                                double radius_m = 0.0) const;

  /// The obstacles as given to the constructor.
  [[nodiscard]] const std::vector<Box>& obstacles() const { return obstacles_; }
  [[nodiscard]] const Box& workspace() const { return workspace_; }
  /// τ [m].
  [[nodiscard]] double contact_tolerance_m() const { return contact_tolerance_m_; }

 private:
  struct FclData;  // FCL types never appear in this header

  std::vector<Box> obstacles_;
  Box workspace_;
  double contact_tolerance_m_;
  std::unique_ptr<const FclData> fcl_;
};

}  // namespace hmpc::geometry
