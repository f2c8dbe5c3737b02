#pragma once

/// @file
/// The flown path inside one sample: what the vehicle does between two samples
/// when it flies the continuous model ẋ = A x + B u with u_k held over
/// [t_k, t_k + Ts] (zero-order hold, as Ad, Bd assume). For τ ∈ [0, Ts]
///
///   x(t_k + τ) = Φ(τ) x_k + Γ(τ) u_k,   Φ(τ) = e^{Aτ},   Γ(τ) = ∫_0^τ e^{As} ds B,
///
/// so every state at an intermediate time is affine in (x_k, u_k), hence in
/// the MIQP's inputs U, and with u constant ẋ obeys the homogeneous equation:
///
///   ẍ(τ + σ) = e^{Aσ} ẍ(τ),   ẍ(τ) = A (A x(τ) + B u).                          (1)
///
/// Points. The path-safe MIQP (hybrid_mpc_problem.h) cuts every sample at the
/// q + 1 points τ_i = i·Ts/q, i = 0..q, and constrains the state and position
/// there. Between two neighbouring points a component x_s is its linear
/// interpolation ℓ_s plus the deviation e_s = x_s − ℓ_s (e_s = 0 at both
/// points), so on [τ_i, τ_{i+1}]
///
///   x_s(τ) ≤ max(x_s(τ_i), x_s(τ_{i+1})) + max e_s,                             (2)
///
/// and likewise from below. A limit |x_s| ≤ L_s imposed at every point with
/// L_s tightened by a margin m_s ≥ sup |e_s| therefore holds along the whole
/// flown path; so does a box face p_a ≤ h (or ≥) imposed at every point with
/// h moved out by the margin of the position state of axis a.
///
/// Margins (ComputePathMargins). e_s(τ) is linear in the data z of the sample,
/// and the margin is its largest value over the z that the MIQP's own rows
/// admit: the limits at the points, without their margins (a superset, so the
/// maximum is an upper bound for the tightened rows). Which z:
///  * a sample that follows a constrained sample (every sample of a plan but
///    the loop's very first, whose predecessor is the previous step's executed
///    first sample, constrained by the same rows): z = (x_{k−1}, u_{k−1}, u_k)
///    with |x_{k−1}| ≤ L on the limited states, the inputs in their box, and
///    the limits at the points of samples k − 1 and k;
///  * the first sample of the loop, from a known x_0: z = u_0 in its box with
///    the limits at the points of the sample.
/// Two samples rather than one, because the R-50's rotor-fuselage modes
/// (eigenvalues ≈ −4.2 ± 20j and −4.2 ± 14j) ring for a fraction of a second
/// after every step of the input: from an arbitrary state in the limits they
/// ring far harder than from a state that the previous held input produced.
/// Each margin is the maximum of linear programs max ±e_s(τ)·z over z, for τ
/// on a grid of G interior points of every [τ_i, τ_{i+1}], solved with
/// DenseQpSolver (H = εI in scaled variables) and certified by weak duality:
/// for any multipliers y, w of the rows and bounds (signs as QpResult) and
/// r = c − Gᵀy − w, every feasible z has
///   c·z ≤ Σᵢ (yᵢ > 0 ? yᵢ hiᵢ : yᵢ loᵢ) + Σⱼ (wⱼ > 0 ? wⱼ zuⱼ : wⱼ zlⱼ) + ‖r‖₁ ‖z‖∞,
/// with ‖z‖∞ ≤ Z from the same bound on the coordinates (Z = B / (1 − ρ), B
/// the largest coordinate bound without the residual term and ρ the largest
/// ‖r‖₁ of those programs). Between two grid points δ apart, (2) applied to
/// e_s adds δ²/8 · sup |ẍ_s|, bounded over the sample by (1) on sub-cells.
/// Unbounded (no limits on the states the dynamics need) is an error: the
/// deviation of a held input over a whole sample then has no useful bound.
///
/// Certified extrema (SampleMaximum, SecondDerivativeBound). For a known
/// (x_k, u_k), the bound on |ẍ_s| over [τ, τ + w] comes from (1) as a Taylor
/// series with exact terms up to order K and the tail bounded through
/// ‖A‖∞; the maximum of |x_s| over the sample is found by refining (2) until
/// the bound is within a tolerance of a value attained at a point.
///
/// Thread-safety: SampleFlow is immutable after construction; every const
/// method may be called concurrently. Everything here allocates (set-up and
/// verification, not the solver's inner loop).

#include <array>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hmpc/mpc/state_limits.h"

namespace hmpc::mpc {

/// Φ(τ_i), Γ(τ_i) at the points τ_i = i·Ts/q, i = 1..q, of a sample
/// (Φ(τ_q) = Ad, Γ(τ_q) = Bd).
struct PathPointMaps {
  int points = 0;                      ///< q ≥ 1; 0 = no points (samples only).
  std::vector<Eigen::MatrixXd> Phi;    ///< q matrices, nx×nx.
  std::vector<Eigen::MatrixXd> Gamma;  ///< q matrices, nx×nu.
};

/// The continuous model over one sample of length Ts (file comment).
class SampleFlow {
 public:
  SampleFlow() = default;
  /// @throws std::invalid_argument unless Ac is nx×nx, Bc nx×nu (nu ≥ 1), both
  ///         finite, and Ts finite and > 0.
  SampleFlow(Eigen::MatrixXd Ac, Eigen::MatrixXd Bc, double Ts);

  [[nodiscard]] int num_states() const { return static_cast<int>(A_.rows()); }
  [[nodiscard]] int num_inputs() const { return static_cast<int>(B_.cols()); }
  [[nodiscard]] double Ts() const { return Ts_; }
  [[nodiscard]] const Eigen::MatrixXd& A() const { return A_; }
  [[nodiscard]] const Eigen::MatrixXd& B() const { return B_; }

  /// Φ(τ) and Γ(τ) (file comment), by the matrix exponential of
  /// [[A, B], [0, 0]]·τ. @throws std::invalid_argument unless τ is finite, ≥ 0.
  void Transition(double tau, Eigen::MatrixXd* Phi, Eigen::MatrixXd* Gamma) const;

  /// x(τ) from x(0) = x under the held input u.
  /// @throws std::invalid_argument on sizes or a bad τ.
  [[nodiscard]] Eigen::VectorXd State(const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                                      double tau) const;

  /// The maps of the q points of a sample. @throws std::invalid_argument if q < 1.
  [[nodiscard]] PathPointMaps PointMaps(int points) const;

  /// b with |ẍ_i(τ + σ)| ≤ b_i for every σ ∈ [0, width] and every state i,
  /// where x = x(τ) and the input u is held: (1) of the file comment as a
  /// Taylor series in σ with exact terms up to order 12 and the tail bounded
  /// by ‖A‖∞. @throws std::invalid_argument on sizes or width not finite, ≥ 0.
  [[nodiscard]] Eigen::VectorXd SecondDerivativeBound(const Eigen::VectorXd& x,
                                                      const Eigen::VectorXd& u, double width) const;

 private:
  Eigen::MatrixXd A_;
  Eigen::MatrixXd B_;
  double Ts_ = 0.0;
  double norm_A_ = 0.0;  // ‖A‖∞, the induced (max row sum) norm
};

/// The largest |x_s(τ)| over a sample, certified.
struct SampleMaximum {
  double value = 0.0;  ///< Attained: |x_s| at some evaluated τ.
  double bound = 0.0;  ///< Proven: |x_s(τ)| ≤ bound for every τ ∈ [0, Ts]; bound − value ≤
                       ///< the tolerance asked for (or the refinement hit its depth limit).
  double tau = 0.0;  ///< Where `value` was attained [s].
};

/// The certified maximum of |x_s| over [0, Ts] from (x, u), for state s, by
/// (2) of the file comment on 64 pieces refined in halves until the bound is
/// within `tolerance` of the attained value (pieces shorter than 1e-9 s are
/// not split further). @throws std::invalid_argument on sizes, s out of range
/// or tolerance not finite and > 0.
[[nodiscard]] SampleMaximum MaximumOverSample(const SampleFlow& flow, const Eigen::VectorXd& x,
                                              const Eigen::VectorXd& u, int s, double tolerance);

/// MaximumOverSample() for several states at once, sharing the pieces and the
/// bounds of ẍ (a piece is split while any state still needs it): one entry
/// per entry of `states`, each within its own tolerance.
/// @throws std::invalid_argument as MaximumOverSample(), or if the two lists differ in length.
[[nodiscard]] std::vector<SampleMaximum> MaximaOverSample(const SampleFlow& flow,
                                                          const Eigen::VectorXd& x,
                                                          const Eigen::VectorXd& u,
                                                          const std::vector<int>& states,
                                                          const std::vector<double>& tolerances);

/// Margins of the path-safe MIQP, per state (file comment, "Margins").
struct PathMargins {
  /// nx entries in the states' units: m_s for every state with a limit and
  /// every position state, 0 elsewhere.
  Eigen::VectorXd state;
  /// False iff no z meets the rows (only possible for a known x_0 from which no
  /// input keeps the first sample in the limits); `state` is then 0.
  bool feasible = true;
};

/// Knobs of ComputePathMargins(); the defaults are what the README measures.
struct PathMarginSettings {
  int grid = 7;                  ///< G, interior grid points per piece [τ_i, τ_{i+1}]; ≥ 1.
  double regularization = 1e-6;  ///< ε of the scaled LPs' H = εI; in (0, 1e-2].
};

/// The margins of the points of a sample (file comment).
/// @param points q ≥ 1.
/// @param positions the indices of the position states (C's selection).
/// @param state_names nx names for messages, or empty.
/// @param x_first nullptr: a sample that follows a constrained sample;
///        otherwise the known start state of the loop's first sample (nx).
/// @throws std::invalid_argument on sizes, q < 1, bad settings, input bounds
///         that are not finite intervals, and if the deviation is unbounded
///         (the message names the state and says which limits are missing).
[[nodiscard]] PathMargins ComputePathMargins(
    const SampleFlow& flow, int points, const Eigen::VectorXd& u_lower,
    const Eigen::VectorXd& u_upper, const StateLimits& limits, const std::array<int, 3>& positions,
    const std::vector<std::string>& state_names = {}, const Eigen::VectorXd* x_first = nullptr,
    const PathMarginSettings& settings = {});

}  // namespace hmpc::mpc
