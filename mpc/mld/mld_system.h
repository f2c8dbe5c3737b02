#pragma once

/// @file
/// Discrete-time mixed logical dynamical (MLD) systems, in the notation of
/// Bemporad & Morari, "Control of systems integrating logic, dynamics, and
/// constraints", Automatica 35(3), 1999, as used by the seed (Salmah et al.,
/// ICA 2013, eqs. 15-17):
///
///   x[k+1] = A x[k] + B1 u[k] + B2 δ[k] + B3 z[k]
///   y[k]   = C x[k] + D1 u[k] + D2 δ[k] + D3 z[k]
///   E2 δ[k] + E3 z[k] ≤ E1 u[k] + E4 x[k] + E5
///
/// x ∈ ℝⁿˣ state, u ∈ ℝⁿᵘ input, δ ∈ {0,1}ⁿᵟ binaries, z ∈ ℝⁿᶻ auxiliaries,
/// y ∈ ℝⁿʸ output; the inequality has nₑ rows. Field names follow the paper so
/// that code and derivation read alike.

#include <string>
#include <vector>

#include <Eigen/Core>

namespace hmpc::mpc {

/// An MLD system (see the file comment). A plain aggregate: build it with
/// MldBuilder (mpc/mld/mld_builder.h) or by hand, then call CheckShapes().
struct MldSystem {
  Eigen::MatrixXd A;   ///< nx×nx.
  Eigen::MatrixXd B1;  ///< nx×nu.
  Eigen::MatrixXd B2;  ///< nx×nδ.
  Eigen::MatrixXd B3;  ///< nx×nz.
  Eigen::MatrixXd C;   ///< ny×nx.
  Eigen::MatrixXd D1;  ///< ny×nu.
  Eigen::MatrixXd D2;  ///< ny×nδ.
  Eigen::MatrixXd D3;  ///< ny×nz.
  Eigen::MatrixXd E1;  ///< nₑ×nu.
  Eigen::MatrixXd E2;  ///< nₑ×nδ.
  Eigen::MatrixXd E3;  ///< nₑ×nz.
  Eigen::MatrixXd E4;  ///< nₑ×nx.
  Eigen::VectorXd E5;  ///< nₑ.

  std::vector<std::string> state_names;      ///< nx names, or empty.
  std::vector<std::string> input_names;      ///< nu names, or empty.
  std::vector<std::string> binary_names;     ///< nδ names, or empty.
  std::vector<std::string> auxiliary_names;  ///< nz names, or empty.
  std::vector<std::string> row_names;        ///< nₑ names, or empty.

  [[nodiscard]] int num_states() const { return static_cast<int>(A.rows()); }
  [[nodiscard]] int num_inputs() const { return static_cast<int>(B1.cols()); }
  [[nodiscard]] int num_binaries() const { return static_cast<int>(B2.cols()); }
  [[nodiscard]] int num_auxiliaries() const { return static_cast<int>(B3.cols()); }
  [[nodiscard]] int num_outputs() const { return static_cast<int>(C.rows()); }
  [[nodiscard]] int num_rows() const { return static_cast<int>(E5.size()); }
};

/// @throws std::invalid_argument naming the first matrix whose shape disagrees,
///         e.g. "MldSystem::E3 is 4x2; expected 4x3 (rows of E5 x columns of B3)",
///         or a name list of the wrong length.
void CheckShapes(const MldSystem& system);

/// A x + B1 u + B2 δ + B3 z. @pre shapes agree (CheckShapes()); sizes of the
/// arguments are checked. @throws std::invalid_argument on a size mismatch.
[[nodiscard]] Eigen::VectorXd NextState(const MldSystem& system, const Eigen::VectorXd& x,
                                        const Eigen::VectorXd& u, const Eigen::VectorXd& delta,
                                        const Eigen::VectorXd& z);

/// C x + D1 u + D2 δ + D3 z. @throws std::invalid_argument on a size mismatch.
[[nodiscard]] Eigen::VectorXd Output(const MldSystem& system, const Eigen::VectorXd& x,
                                     const Eigen::VectorXd& u, const Eigen::VectorXd& delta,
                                     const Eigen::VectorXd& z);

/// The violation of every inequality row, (E2 δ + E3 z) − (E1 u + E4 x + E5):
/// ≤ 0 where the row holds. @throws std::invalid_argument on a size mismatch.
[[nodiscard]] Eigen::VectorXd RowResiduals(const MldSystem& system, const Eigen::VectorXd& x,
                                           const Eigen::VectorXd& u, const Eigen::VectorXd& delta,
                                           const Eigen::VectorXd& z);

/// True iff every row holds within `tolerance` (≥ 0).
[[nodiscard]] bool SatisfiesRows(const MldSystem& system, const Eigen::VectorXd& x,
                                 const Eigen::VectorXd& u, const Eigen::VectorXd& delta,
                                 const Eigen::VectorXd& z, double tolerance);

}  // namespace hmpc::mpc
