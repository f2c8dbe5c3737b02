#pragma once

#include <limits>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

namespace hmpc::mpc {

/// +∞ as used for a missing side of a bound.
inline constexpr double kInfinity = std::numeric_limits<double>::infinity();

/// A solver-independent mixed-integer convex QP:
///
///   minimize    ½ xᵀ H x + fᵀ x + constant
///   subject to  lower ≤ A x ≤ upper
///               x_lower ≤ x ≤ x_upper
///               x_i ∈ {0, 1} for every i in binary_indices
///
/// H is n×n symmetric positive semidefinite, positive definite on the
/// continuous variables once the binaries are fixed (the hybrid MPC problems
/// are). A row with lower == upper is an equality; ±kInfinity marks a missing
/// side. Every binary has x_lower = 0 and x_upper = 1 (or tighter, to fix it).
struct Miqp {
  Eigen::MatrixXd H;                        ///< n×n, symmetric.
  Eigen::VectorXd f;                        ///< n.
  double constant = 0.0;                    ///< Added to the objective; the MPC cost J includes it.
  Eigen::MatrixXd A;                        ///< m×n.
  Eigen::VectorXd lower;                    ///< m; may hold -kInfinity.
  Eigen::VectorXd upper;                    ///< m; may hold +kInfinity.
  Eigen::VectorXd x_lower;                  ///< n; may hold -kInfinity.
  Eigen::VectorXd x_upper;                  ///< n; may hold +kInfinity.
  std::vector<int> binary_indices;          ///< Increasing indices into x.
  std::vector<std::string> variable_names;  ///< n names (QPS column names), or empty.
  std::vector<std::string> row_names;       ///< m names (QPS row names), or empty.

  [[nodiscard]] int num_variables() const { return static_cast<int>(f.size()); }
  [[nodiscard]] int num_constraints() const { return static_cast<int>(A.rows()); }
  [[nodiscard]] int num_binaries() const { return static_cast<int>(binary_indices.size()); }

  /// ½ xᵀHx + fᵀx + constant. @pre x.size() == num_variables().
  [[nodiscard]] double Objective(const Eigen::VectorXd& x) const {
    return 0.5 * x.dot(H * x) + f.dot(x) + constant;
  }
};

/// @throws std::invalid_argument naming the first field whose size disagrees
///         with n = f.size() or m = A.rows(), or a binary index out of range,
///         repeated or unsorted.
void CheckShapes(const Miqp& problem);

/// The first bad value (NaN/Inf in H, f, A or constant; a NaN bound;
/// lower > upper; a binary whose bounds are not within [0, 1]) as a message
/// naming it, or std::nullopt. Never throws.
[[nodiscard]] std::optional<std::string> FindDataError(const Miqp& problem);

}  // namespace hmpc::mpc
