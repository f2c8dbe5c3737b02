#include "hmpc/geometry/collision_world.h"

#include <algorithm>
#include <cmath>
#include <exception>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Geometry>
#include <fcl/broadphase/broadphase_dynamic_AABB_tree.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/capsule.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/collision_object.h>
#include <fcl/narrowphase/collision_request.h>
#include <fcl/narrowphase/collision_result.h>

#include "hmpc/geometry/contract.h"

namespace hmpc::geometry {
namespace {

// Code-pasteable forms of the inputs, for error messages.
std::string Format(const Eigen::Vector3d& v) {
  std::ostringstream out;
  out.precision(17);
  out << "Eigen::Vector3d(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return out.str();
}

std::string Format(const Box& box) {
  return "Box{" + Format(box.min_W) + ", " + Format(box.max_W) + "}";
}

std::string Format(double value) {
  std::ostringstream out;
  out.precision(17);
  out << value;
  return out.str();
}

bool IsValidRadius(double radius_m) {
  return std::isfinite(radius_m) && radius_m >= 0.0;
}

// Strict overlap of the closed boxes [lo, hi] and `box`: if they only touch, an
// object inside [lo, hi] cannot meet the open interior of `box`. This also makes
// a point on a face of the shrunk box free, as the open convention says (FCL's
// boxes are closed).
bool OverlapsStrictly(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Box& box) {
  return (lo.array() < box.max_W.array()).all() && (hi.array() > box.min_W.array()).all();
}

// An FCL object whose world AABB is set to a given box instead of the one FCL
// computes: FCL bounds a rotated shape (the capsule of a segment) by a sphere,
// and rounds a box's AABB through its center and side. With the AABBs set
// here, the broadphase's closed overlap test keeps every box that
// OverlapsStrictly() keeps, so the tree only removes work, never answers.
class ObjectWithAabb final : public fcl::CollisionObjectd {
 public:
  ObjectWithAabb(const std::shared_ptr<fcl::CollisionGeometryd>& geometry,
                 const fcl::Transform3d& X_WG, const Eigen::Vector3d& lo_W,
                 const Eigen::Vector3d& hi_W)
      : fcl::CollisionObjectd(geometry, X_WG) {
    aabb.min_ = lo_W;
    aabb.max_ = hi_W;
  }
};

// A non-owning shared_ptr (the aliasing constructor with an empty owner): FCL's
// CollisionObject wants a shared_ptr, and a query's shape lives on the stack,
// so this keeps queries free of allocation.
std::shared_ptr<fcl::CollisionGeometryd> Borrow(fcl::CollisionGeometryd* geometry) {
  return std::shared_ptr<fcl::CollisionGeometryd>(std::shared_ptr<fcl::CollisionGeometryd>(),
                                                  geometry);
}

// What the broadphase callback needs; one per query, on the stack.
struct QueryData {
  Eigen::Vector3d lo;  // the query's AABB, as given to its ObjectWithAabb
  Eigen::Vector3d hi;
  bool collision = false;
};

// fcl::CollisionCallBack: o1 is a box of the tree, o2 the query (the order
// collisionRecurse() uses). Returning true stops the traversal, at the first
// real contact. It reads the objects only, so concurrent queries are safe.
bool StopAtFirstContact(fcl::CollisionObjectd* box, fcl::CollisionObjectd* query, void* cdata) {
  auto* data = static_cast<QueryData*>(cdata);
  const Box& shrunk = *static_cast<const Box*>(box->getUserData());
  if (!OverlapsStrictly(data->lo, data->hi, shrunk)) return false;
  const fcl::CollisionRequestd request;  // one contact, no contact details
  fcl::CollisionResultd result;
  // The (geometry, pose) overload, query first, as a per-box loop would call it.
  fcl::collide(query->collisionGeometry().get(), query->getTransform(),
               box->collisionGeometry().get(), box->getTransform(), request, result);
  data->collision = result.isCollision();
  return data->collision;
}

}  // namespace

// One tree leaf per obstacle whose interior shrunk by τ is not empty. Built
// once; afterwards only read (see StopAtFirstContact()).
struct CollisionWorld::FclData {
  std::vector<Box> shrunk;              // the boxes B ⊖ τ that FCL sees
  std::vector<ObjectWithAabb> objects;  // objects[i] is shrunk[i]; its user data points there
  fcl::DynamicAABBTreeCollisionManagerd manager;

  // True iff `query` (whose AABB is [lo, hi]) collides with a box.
  bool Collides(ObjectWithAabb* query, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) const {
    QueryData data{lo, hi};
    // The const overload collide(object, data, callback) only walks the tree;
    // the manager is set up in the constructor and never updated after.
    manager.collide(query, &data, &StopAtFirstContact);
    return data.collision;
  }
};

CollisionWorld::CollisionWorld(std::vector<Box> obstacles, Box workspace,
                               double contact_tolerance_m)
    : obstacles_(std::move(obstacles)),
      workspace_(workspace),
      contact_tolerance_m_(contact_tolerance_m) {
  HMPC_THROW_UNLESS(
      std::isfinite(contact_tolerance_m) && contact_tolerance_m >= 0.0,
      "contact_tolerance_m = " + Format(contact_tolerance_m) + "; must be finite and >= 0");
  HMPC_THROW_UNLESS(workspace_.IsValid(),
                    "workspace = " + Format(workspace_) + "; must be finite with min_W < max_W");
  auto data = std::make_unique<FclData>();
  data->shrunk.reserve(obstacles_.size());
  for (std::size_t i = 0; i < obstacles_.size(); ++i) {
    const Box& box = obstacles_[i];
    HMPC_THROW_UNLESS(box.IsValid(), "obstacles[" + std::to_string(i) + "] = " + Format(box) +
                                         "; must be finite with min_W < max_W");
    const Box shrunk = box.Inflated(-contact_tolerance_m_);
    // Thinner than 2τ on some axis: its shrunk interior is empty, it never collides.
    if (!(shrunk.min_W.array() < shrunk.max_W.array()).all()) continue;
    data->shrunk.push_back(shrunk);
  }
  // Sized once: the manager and the user data keep pointers into both vectors.
  data->objects.reserve(data->shrunk.size());
  std::vector<fcl::CollisionObjectd*> leaves;
  leaves.reserve(data->shrunk.size());
  for (Box& shrunk : data->shrunk) {
    fcl::Transform3d X_WC = fcl::Transform3d::Identity();
    X_WC.translation() = shrunk.center();
    data->objects.emplace_back(std::make_shared<fcl::Boxd>(shrunk.max_W - shrunk.min_W), X_WC,
                               shrunk.min_W, shrunk.max_W);
    data->objects.back().setUserData(&shrunk);
    leaves.push_back(&data->objects.back());
  }
  data->manager.registerObjects(leaves);
  data->manager.setup();
  fcl_ = std::move(data);
}

CollisionWorld::~CollisionWorld() = default;
CollisionWorld::CollisionWorld(CollisionWorld&&) noexcept = default;
CollisionWorld& CollisionWorld::operator=(CollisionWorld&&) noexcept = default;

bool CollisionWorld::IsSphereFree(const Eigen::Vector3d& p_W, double radius_m) const {
  HMPC_THROW_UNLESS(p_W.allFinite(), "p_W = " + Format(p_W));
  HMPC_THROW_UNLESS(IsValidRadius(radius_m), "radius_m = " + Format(radius_m));
  const Eigen::Vector3d lo = p_W.array() - radius_m;
  const Eigen::Vector3d hi = p_W.array() + radius_m;
  try {
    fcl::Sphered sphere(radius_m);
    fcl::Transform3d X_WS = fcl::Transform3d::Identity();
    X_WS.translation() = p_W;
    ObjectWithAabb query(Borrow(&sphere), X_WS, lo, hi);
    return !fcl_->Collides(&query, lo, hi);
  } catch (const std::exception& e) {
    throw std::runtime_error("CollisionWorld::IsSphereFree(" + Format(p_W) + ", " +
                             Format(radius_m) + "): FCL failed: " + e.what());
  }
}

bool CollisionWorld::IsSegmentFree(const Eigen::Vector3d& p_W_start, const Eigen::Vector3d& p_W_end,
                                   double radius_m) const {
  HMPC_THROW_UNLESS(p_W_start.allFinite(), "p_W_start = " + Format(p_W_start));
  HMPC_THROW_UNLESS(p_W_end.allFinite(), "p_W_end = " + Format(p_W_end));
  HMPC_THROW_UNLESS(IsValidRadius(radius_m), "radius_m = " + Format(radius_m));
  const Eigen::Vector3d d = p_W_end - p_W_start;
  const double length = d.norm();
  if (length == 0.0) return IsSphereFree(p_W_start, radius_m);
  const Eigen::Vector3d lo = p_W_start.cwiseMin(p_W_end).array() - radius_m;
  const Eigen::Vector3d hi = p_W_start.cwiseMax(p_W_end).array() + radius_m;
  try {
    // The volume swept by the sphere is a capsule: FCL's capsule is centered at
    // the origin of its frame K with its axis along z.
    fcl::Capsuled capsule(radius_m, length);
    fcl::Transform3d X_WK = fcl::Transform3d::Identity();
    X_WK.linear() =
        Eigen::Quaterniond::FromTwoVectors(Eigen::Vector3d::UnitZ(), d / length).toRotationMatrix();
    X_WK.translation() = 0.5 * (p_W_start + p_W_end);
    ObjectWithAabb query(Borrow(&capsule), X_WK, lo, hi);
    return !fcl_->Collides(&query, lo, hi);
  } catch (const std::exception& e) {
    throw std::runtime_error("CollisionWorld::IsSegmentFree(" + Format(p_W_start) + ", " +
                             Format(p_W_end) + ", " + Format(radius_m) +
                             "): FCL failed: " + e.what());
  }
}

bool CollisionWorld::IsInWorkspace(const Eigen::Vector3d& p_W) const {
  // Written so that NaN fails every comparison.
  return (p_W.array() >= workspace_.min_W.array() - contact_tolerance_m_).all() &&
         (p_W.array() <= workspace_.max_W.array() + contact_tolerance_m_).all();
}

double CollisionWorld::SignedDistance(const Eigen::Vector3d& p_W) const {
  HMPC_THROW_UNLESS(p_W.allFinite(), "p_W = " + Format(p_W));
  double distance = std::numeric_limits<double>::infinity();
  for (const Box& box : obstacles_)
    distance = std::min(distance, geometry::SignedDistance(p_W, box));
  return distance;
}

double CollisionWorld::SphereDistance(const Eigen::Vector3d& p_W, double radius_m) const {
  HMPC_THROW_UNLESS(IsValidRadius(radius_m), "radius_m = " + Format(radius_m));
  return SignedDistance(p_W) - radius_m;
}

double CollisionWorld::SegmentSignedDistance(const Eigen::Vector3d& p_W_start,
                                             const Eigen::Vector3d& p_W_end) const {
  HMPC_THROW_UNLESS(p_W_start.allFinite(), "p_W_start = " + Format(p_W_start));
  HMPC_THROW_UNLESS(p_W_end.allFinite(), "p_W_end = " + Format(p_W_end));
  double distance = std::numeric_limits<double>::infinity();
  for (const Box& box : obstacles_) {
    distance = std::min(distance, geometry::SegmentSignedDistance(p_W_start, p_W_end, box));
  }
  return distance;
}

TrajectoryCheck CollisionWorld::CheckTrajectory(const std::vector<Eigen::Vector3d>& p_W,
                                                double radius_m) const {
  HMPC_THROW_UNLESS(IsValidRadius(radius_m), "radius_m = " + Format(radius_m));
  TrajectoryCheck check;
  check.num_samples = static_cast<int>(p_W.size());
  for (std::size_t i = 0; i < p_W.size(); ++i) {
    if (!p_W[i].allFinite()) {
      ++check.non_finite_samples;
      continue;
    }
    if (!IsInWorkspace(p_W[i])) ++check.outside_workspace_samples;
    if (!IsSphereFree(p_W[i], radius_m)) {
      ++check.sample_collisions;
      if (check.first_sample_collision < 0) check.first_sample_collision = static_cast<int>(i);
    }
    const double clearance = SignedDistance(p_W[i]) - radius_m;
    check.min_clearance = std::min(check.min_clearance, clearance);
    check.min_segment_clearance = std::min(check.min_segment_clearance, clearance);
    if (i + 1 < p_W.size() && p_W[i + 1].allFinite()) {
      if (!IsSegmentFree(p_W[i], p_W[i + 1], radius_m)) {
        ++check.segment_collisions;
        if (check.first_segment_collision < 0) check.first_segment_collision = static_cast<int>(i);
      }
      check.min_segment_clearance = std::min(check.min_segment_clearance,
                                             SegmentSignedDistance(p_W[i], p_W[i + 1]) - radius_m);
    }
  }
  return check;
}

}  // namespace hmpc::geometry
