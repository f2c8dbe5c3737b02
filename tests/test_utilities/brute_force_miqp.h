#pragma once

/// @file
/// The branch-and-bound oracle: enumerate every assignment of the binaries,
/// solve the QP over the continuous variables with the binaries fixed
/// (substituted into the cost and the rows, so the QP needs no regularization),
/// and keep the cheapest. 2^nb QPs: for small nb only.

#include <memory>

#include <Eigen/Core>

#include "hmpc/mpc/miqp/miqp.h"

namespace hmpc::test {

struct EnumerationResult {
  bool feasible = false;         ///< Some assignment has a feasible QP.
  double cost = mpc::kInfinity;  ///< Optimal cost (Miqp objective, constant included).
  Eigen::VectorXi delta;         ///< An optimal assignment (order of binary_indices).
  Eigen::VectorXd x;             ///< The corresponding full point.
  int qp_solves = 0;             ///< QPs solved.
  int qp_failures = 0;           ///< QPs that ended neither solved nor infeasible (must be 0).
};

/// Solves the QP of `problem` with every binary fixed, repeatedly (the
/// substitution is set up once). `problem` must outlive it.
class FixedBinarySolver {
 public:
  explicit FixedBinarySolver(const mpc::Miqp& problem);
  ~FixedBinarySolver();
  FixedBinarySolver(const FixedBinarySolver&) = delete;
  FixedBinarySolver& operator=(const FixedBinarySolver&) = delete;
  /// As SolveWithBinariesFixed().
  [[nodiscard]] EnumerationResult Solve(const Eigen::VectorXi& delta);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Adds one assignment's QP counts to *best and keeps it if it is feasible and
/// cheaper than *best (ties keep the earlier one).
void Accumulate(const EnumerationResult& one, const Eigen::VectorXi& delta,
                EnumerationResult* best);

/// @pre problem.num_binaries() <= 20.
[[nodiscard]] EnumerationResult SolveByEnumeration(const mpc::Miqp& problem);

/// The QP with every binary fixed to `delta` (order of binary_indices; values
/// outside a binary's bounds make it infeasible): feasible, cost and x of the
/// result are filled, delta copied. qp_solves/qp_failures count this one QP.
[[nodiscard]] EnumerationResult SolveWithBinariesFixed(const mpc::Miqp& problem,
                                                       const Eigen::VectorXi& delta);

/// Largest violation of the rows and bounds of `problem` at x (0 if feasible).
[[nodiscard]] double MaxViolation(const mpc::Miqp& problem, const Eigen::VectorXd& x);

}  // namespace hmpc::test
