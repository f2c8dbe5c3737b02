#pragma once

#include <optional>
#include <string>

#include <Eigen/Core>

namespace hmpc::mpc {

/// A dense convex QP:
///
///   minimize    ½ xᵀ H x + fᵀ x
///   subject to  lower ≤ A x ≤ upper        (m general rows)
///               x_lower ≤ x ≤ x_upper      (n simple bounds)
///
/// H is n×n symmetric positive definite and A is m×n. A row (or a bound pair)
/// with lower == upper is an equality; ±infinity marks a missing side.
struct DenseQp {
  Eigen::MatrixXd H;        ///< n×n, symmetric positive definite.
  Eigen::VectorXd f;        ///< n.
  Eigen::MatrixXd A;        ///< m×n (m may be 0).
  Eigen::VectorXd lower;    ///< m.
  Eigen::VectorXd upper;    ///< m.
  Eigen::VectorXd x_lower;  ///< n.
  Eigen::VectorXd x_upper;  ///< n.

  [[nodiscard]] int num_variables() const { return static_cast<int>(f.size()); }
  [[nodiscard]] int num_constraints() const { return static_cast<int>(A.rows()); }
};

/// @throws std::invalid_argument if the shapes disagree (a programming error).
void CheckShapes(const DenseQp& qp);

/// The first bad value (NaN/Inf in H, f or A; a NaN bound; lower > upper;
/// lower = +∞; upper = −∞) as a message, or std::nullopt. Never throws.
[[nodiscard]] std::optional<std::string> FindDataError(const DenseQp& qp);

/// FindDataError() without H and A (f and the bounds only): for a solve whose
/// caller promises H and A unchanged since a checked solve. Never throws.
[[nodiscard]] std::optional<std::string> FindVectorDataError(const DenseQp& qp);

}  // namespace hmpc::mpc
