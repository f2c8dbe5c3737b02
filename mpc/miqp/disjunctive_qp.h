#pragma once

/// @file
/// DisjunctiveQp: a QP over continuous variables y plus disjunctions, the form
/// in which the face branch and bound (face_branch_and_bound.h) takes the
/// avoid MIQP of hybrid_mpc_problem.h, without its binaries and big-M rows:
///
///   minimize    ½ yᵀ H y + fᵀ y + constant
///   subject to  the rows and bounds of `base`                  (always)
///               for every group g, some face F of g with
///                 σ_r a_{b(r)}·y ≤ face_upper_r for every row r of F   (a disjunction)
///
/// A face row is a signed reference to a row of the base: b(r) = face_row[r]
/// and σ_r = face_sign[r] = ±1, so a face tightens one side of that row (σ = +1
/// its upper side to face_upper, σ = −1 its lower side to −face_upper). The
/// avoid MIQP's face half-spaces g·p ≤ h are ± one position at one point, the
/// same coefficients as that point's workspace row: every box shares them. A
/// constraint with coefficients of its own is a base row with both sides
/// infinite (it binds only through its faces).
///
/// Every face stands for a binary of the full MIQP over w = (y, δ): δ = 1
/// means "this face holds". `continuous` and `binary_indices` place y and δ in
/// w, so that a solution, a hint and the MIQP's other views agree on one
/// variable order. `face_big_m` holds, per face row, the M of the MIQP's
/// big-M row a·y + M δ ≤ face_upper + M: an upper bound of a·y − face_upper
/// over the base's feasible set, so that the MIQP with big-M rows
/// (hybrid_mpc_problem.h) has the same feasible y.
///
/// Memory: the base QP and three numbers per face half-space, so a problem
/// with many boxes and a long horizon costs its base rows (points × axes, not
/// boxes) and no dense row per (box, step, face).

#include <array>
#include <vector>

#include <Eigen/Core>

#include "hmpc/mpc/qp/dense_qp.h"

namespace hmpc::mpc {

/// One face of a group: its binary in w and its rows in DisjunctiveQp's face
/// rows (consecutive).
struct DisjunctiveFace {
  int binary = -1;       ///< Index of the face's binary in w.
  int first_row = 0;     ///< First of its rows in face_row / face_sign / face_upper.
  int num_rows = 0;      ///< Its rows; 0 for a face that holds whenever its group is chosen.
  bool possible = true;  ///< False: no point can satisfy it (its binary is fixed at 0).
};

/// At least one of its faces holds.
struct DisjunctiveGroup {
  int box = 0;   ///< The box it keeps the vehicle out of (index into the obstacles).
  int step = 0;  ///< The step (k of hybrid_mpc_problem.h's groups).
  std::array<DisjunctiveFace, 6> faces;
};

/// See the file comment.
struct DisjunctiveQp {
  DenseQp base;                ///< Over y: H, f, the rows that always hold, the bounds.
  double constant = 0.0;       ///< Added to ½ yᵀHy + fᵀy to give the MIQP's objective.
  std::vector<int> face_row;   ///< Per face half-space: the base row it bounds.
  Eigen::VectorXd face_sign;   ///< Per face half-space: +1 (upper side) or −1 (lower side).
  Eigen::VectorXd face_upper;  ///< σ a·y ≤ face_upper, per face row.
  Eigen::VectorXd face_big_m;  ///< The MIQP's big-M of each face row (file comment).
  std::vector<DisjunctiveGroup> groups;
  std::vector<int> continuous;      ///< w index of each variable of y, increasing.
  std::vector<int> binary_indices;  ///< w indices of the face binaries, increasing.
  int num_variables = 0;            ///< Size of w; 0 for an empty problem (no avoid MIQP).

  [[nodiscard]] int num_continuous() const { return static_cast<int>(continuous.size()); }
  [[nodiscard]] int num_binaries() const { return static_cast<int>(binary_indices.size()); }
  [[nodiscard]] int num_face_rows() const { return static_cast<int>(face_upper.size()); }
};

/// @throws std::invalid_argument if the parts disagree: CheckShapes(base)
///         fails, face_row, face_sign or face_big_m has another size than
///         face_upper, a face row names no base row or has a sign other than
///         ±1, a face's rows or binary are out of range, or the
///         variable indices are not increasing and a partition of
///         0..num_variables−1. Allocates nothing (but the message).
void CheckShapes(const DisjunctiveQp& problem);

}  // namespace hmpc::mpc
