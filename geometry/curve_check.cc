#include "hmpc/geometry/curve_check.h"

#include <algorithm>
#include <cmath>
#include <queue>
#include <string>

#include "hmpc/geometry/contract.h"

namespace hmpc::geometry {
namespace {

constexpr int kFirstPieces = 64;
constexpr double kShortestPiece = 1e-9;  // relative to the duration

// One piece [a, a + width] of the curve with its end points and the bound m on
// its deviation from the chord, per axis.
struct Piece {
  double a = 0.0;
  double width = 0.0;
  Eigen::Vector3d pa, pb, m;
  double key = 0.0;  // what the queue orders by (a lower bound to raise, or an upper one)
};

struct LowestFirst {
  bool operator()(const Piece& x, const Piece& y) const { return x.key > y.key; }
};
struct HighestFirst {
  bool operator()(const Piece& x, const Piece& y) const { return x.key < y.key; }
};

// The gap between two boxes [m]: 0 if they meet.
double Gap(const Eigen::Vector3d& lo, const Eigen::Vector3d& hi, const Box& box) {
  const Eigen::Vector3d below = (box.min_W - hi).cwiseMax(0.0);
  const Eigen::Vector3d above = (lo - box.max_W).cwiseMax(0.0);
  return (below + above).norm();
}

// A lower bound on the signed distance of the piece's curve to the boxes.
double LowerBound(const Piece& piece, const std::vector<Box>& boxes) {
  const Eigen::Vector3d lo = piece.pa.cwiseMin(piece.pb) - piece.m;
  const Eigen::Vector3d hi = piece.pa.cwiseMax(piece.pb) + piece.m;
  double bound = std::numeric_limits<double>::infinity();
  for (const Box& box : boxes) {
    const double gap = Gap(lo, hi, box);
    if (gap >= bound) continue;
    bound = std::min(
        bound, gap > 0.0 ? gap : SegmentSignedDistance(piece.pa, piece.pb, box) - piece.m.norm());
  }
  return bound;
}

double SignedDistanceToBoxes(const Eigen::Vector3d& p, const std::vector<Box>& boxes) {
  double distance = std::numeric_limits<double>::infinity();
  for (const Box& box : boxes) distance = std::min(distance, SignedDistance(p, box));
  return distance;
}

double WorkspaceExcess(const Eigen::Vector3d& p, const Box& workspace) {
  return std::max({0.0, (workspace.min_W - p).maxCoeff(), (p - workspace.max_W).maxCoeff()});
}

double WorkspaceExcessBound(const Piece& piece, const Box& workspace) {
  const Eigen::Vector3d lo = piece.pa.cwiseMin(piece.pb) - piece.m;
  const Eigen::Vector3d hi = piece.pa.cwiseMax(piece.pb) + piece.m;
  return std::max({0.0, (workspace.min_W - lo).maxCoeff(), (hi - workspace.max_W).maxCoeff()});
}

}  // namespace

CurveCheck CheckCurve(const Curve& curve, const std::vector<Box>& boxes, const Box& workspace,
                      double contact_tolerance_m, double tolerance_m) {
  HMPC_THROW_UNLESS(std::isfinite(curve.duration_s) && curve.duration_s > 0.0,
                    "curve.duration_s = " + std::to_string(curve.duration_s) + "; must be > 0");
  HMPC_THROW_UNLESS(
      static_cast<bool>(curve.position) && static_cast<bool>(curve.acceleration_bound),
      "curve.position and curve.acceleration_bound must be set");
  HMPC_THROW_UNLESS(workspace.IsValid(), "the workspace is not a valid box");
  for (std::size_t j = 0; j < boxes.size(); ++j) {
    HMPC_THROW_UNLESS(boxes[j].IsValid(), "box " + std::to_string(j) + " is not valid");
  }
  HMPC_THROW_UNLESS(std::isfinite(contact_tolerance_m) && contact_tolerance_m >= 0.0,
                    "contact_tolerance_m must be finite and >= 0");
  HMPC_THROW_UNLESS(std::isfinite(tolerance_m) && tolerance_m > 0.0,
                    "tolerance_m must be finite and > 0");
  const double shortest = kShortestPiece * curve.duration_s;
  const auto make = [&](double a, double width, const Eigen::Vector3d& pa,
                        const Eigen::Vector3d& pb) {
    Piece piece;
    piece.a = a;
    piece.width = width;
    piece.pa = pa;
    piece.pb = pb;
    piece.m = width * width / 8.0 * curve.acceleration_bound(a, width).cwiseAbs();
    return piece;
  };
  std::vector<Piece> first;
  const double width = curve.duration_s / kFirstPieces;
  Eigen::Vector3d pa = curve.position(0.0);
  for (int i = 0; i < kFirstPieces; ++i) {
    const Eigen::Vector3d pb = curve.position((i + 1) * width);
    first.push_back(make(i * width, width, pa, pb));
    pa = pb;
  }

  CurveCheck check;
  const auto attain = [&](const Eigen::Vector3d& p, double t) {
    const double d = SignedDistanceToBoxes(p, boxes);
    if (d < check.min_signed_distance) {
      check.min_signed_distance = d;
      check.t_min_s = t;
    }
    check.workspace_excess = std::max(check.workspace_excess, WorkspaceExcess(p, workspace));
  };
  attain(first.front().pa, 0.0);
  for (const Piece& piece : first) attain(piece.pb, piece.a + piece.width);
  const auto split = [&](const Piece& piece, Piece* left, Piece* right) {
    const double half = piece.width / 2.0;
    const Eigen::Vector3d middle = curve.position(piece.a + half);
    attain(middle, piece.a + half);
    *left = make(piece.a, half, piece.pa, middle);
    *right = make(piece.a + half, half, middle, piece.pb);
  };

  // Clearance: raise the lowest lower bound until it meets the attained least
  // distance, or no penetration deeper than τ can hide in it.
  if (!boxes.empty()) {
    std::priority_queue<Piece, std::vector<Piece>, LowestFirst> open;
    for (Piece piece : first) {
      piece.key = LowerBound(piece, boxes);
      open.push(piece);
    }
    double proven = std::numeric_limits<double>::infinity();
    while (!open.empty()) {
      const Piece piece = open.top();
      const bool close = piece.key >= check.min_signed_distance - tolerance_m;
      const bool decided =
          piece.key >= -contact_tolerance_m || check.min_signed_distance < -contact_tolerance_m;
      if (close && decided) {
        proven = std::min(proven, piece.key);
        break;
      }
      open.pop();
      if (piece.width / 2.0 < shortest) {
        proven = std::min(proven, piece.key);
        continue;
      }
      Piece left, right;
      split(piece, &left, &right);
      left.key = LowerBound(left, boxes);
      right.key = LowerBound(right, boxes);
      open.push(left);
      open.push(right);
    }
    check.min_signed_distance_bound = std::min(proven, check.min_signed_distance);
    check.collides = check.min_signed_distance < -contact_tolerance_m;
  }

  // Workspace: lower the highest upper bound on the excess the same way.
  {
    std::priority_queue<Piece, std::vector<Piece>, HighestFirst> open;
    for (Piece piece : first) {
      piece.key = WorkspaceExcessBound(piece, workspace);
      open.push(piece);
    }
    double proven = check.workspace_excess;
    while (!open.empty()) {
      const Piece piece = open.top();
      const bool close = piece.key <= check.workspace_excess + tolerance_m;
      const bool decided =
          piece.key <= contact_tolerance_m || check.workspace_excess > contact_tolerance_m;
      if (close && decided) {
        proven = std::max(proven, piece.key);
        break;
      }
      open.pop();
      if (piece.width / 2.0 < shortest) {
        proven = std::max(proven, piece.key);
        continue;
      }
      Piece left, right;
      split(piece, &left, &right);
      left.key = WorkspaceExcessBound(left, workspace);
      right.key = WorkspaceExcessBound(right, workspace);
      open.push(left);
      open.push(right);
    }
    check.workspace_excess_bound = std::max(proven, check.workspace_excess);
    check.leaves_workspace = check.workspace_excess > contact_tolerance_m;
  }
  return check;
}

}  // namespace hmpc::geometry
