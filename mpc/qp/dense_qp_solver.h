#pragma once

/// @file
/// DenseQpSolver: a dual active-set (Goldfarb-Idnani) solver for DenseQp.
///
/// Method (Goldfarb & Idnani, "A numerically stable dual method for solving
/// strictly convex quadratic programs", Math. Programming 27, 1983). Every row
/// and every simple bound is one constraint that can be active at its lower or
/// its upper side; with σ = +1 at the lower side and σ = −1 at the upper side,
/// an active constraint reads σ nᵀx = σ b (n a row of A or a unit vector eⱼ).
/// The iterate is always dual feasible: x minimizes ½xᵀHx + fᵀx subject to the
/// working set W as equalities, with multipliers of the right sign. Each step
/// picks the most violated constraint and either adds it (full step) or drops a
/// blocking member of W (partial step); the objective of x, the dual objective,
/// increases monotonically and bounds the optimum from below, which gives the
/// cutoff. A violated constraint p that is linearly dependent on W,
/// σ_p n_p = Σ r_k σ_k n_k, with no blocking member proves infeasibility when
/// σ_p b_p − Σ r_k σ_k b_k > 0, and λ = (1, −r) is the Farkas certificate. When that
/// gap is not positive (within certificate_tolerance), p holds wherever W does: it is
/// implied by W and its violation at x is roundoff (typically the second row of a big-M
/// pair c x − M δ ≤ 0, −c x − M δ ≤ 0 once δ is fixed at 0 and the first row is active,
/// violated by M times the roundoff in δ). Such a p is set aside, not claimed
/// infeasible, until a constraint leaves W; the final KKT check still covers it.
///
/// Factorizations. H = L Lᵀ (Cholesky) once per H. With Mᵂ = L⁻¹ N_W (the
/// working set's normals in the metric of H), the solver keeps the triangular
/// factor R of Mᵂ = Q R, which is Goldfarb-Idnani's R, without storing Q (or
/// J = L⁻ᵀQ): adding a constraint appends a column to R, dropping one restores
/// the triangle with Givens rotations, O(n q + q²) per change, never a
/// refactoring. The projections that need Q are computed as Mᵂ R⁻¹ R⁻ᵀ Mᵂᵀ n,
/// with a second (reorthogonalization) pass when cancellation makes the first
/// inaccurate. Keeping J would cost O(n²) per change and a full rebuild for each
/// warm start; this keeps both proportional to the working set. The columns
/// L⁻¹aᵢ and L⁻¹eⱼ are computed when a constraint is first used and kept while
/// H and A do not change.
///
/// Verification. No status that a branch and bound acts on is returned unchecked,
/// because a wrong "optimal", "infeasible" or "pruned" silently breaks its proof:
///  * kSolved: the KKT conditions are recomputed from the data (stationarity
///    ‖Hx + f + Aᵀy + z‖∞ relative to max(1, ‖Hx‖∞, ‖f‖∞, maxᵢ |λᵢ| ‖nᵢ‖∞) within
///    QpSettings::kkt_tolerance; the active rows and bounds on their side within
///    primal_tolerance (1 + |bound|), the others within primal_tolerance, except the
///    side of one set aside as implied by W (above), which holds to W's accuracy and
///    is held to primal_tolerance (1 + |bound|) like W; multiplier signs). A failure
///    gets up to two steps of iterative refinement of (x, y, z) on the final working
///    set, O(n² + m n) each.
///  * kInfeasible: the Farkas certificate documented on QpResult is recomputed from the
///    data and must pass QpSettings::certificate_tolerance.
///  * kCutoff: the dual bound is recomputed from the data at the current multipliers λ
///    as L(x, λ) − ½ eᵀH⁻¹e, e = ∇ₓL(x, λ), which is a lower bound on the optimum for
///    any x (exactly, not only at a stationary x); the cutoff is claimed only when this
///    bound reaches it, otherwise the solve goes on.
/// A claim that still fails is retried once from a cold working set (a working-set
/// factorization from scratch); a second failure returns kNumericalError with the
/// reason in info.message. The checks cost O(q n + m + n) on the kSolved path (H x is
/// needed for the objective anyway) and allocate nothing.
///
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hmpc/mpc/qp/dense_qp.h"
#include "hmpc/mpc/qp/qp_settings.h"
#include "hmpc/mpc/qp/qp_status.h"

namespace hmpc::mpc {
namespace internal {
struct QpWorkspace;  // qp/internal/qp_workspace.h
}  // namespace internal

/// Where a constraint of a working set is active.
enum class ActiveSide : std::int8_t {
  kInactive,  ///< Not in the working set.
  kLower,     ///< Active at its lower side: aᵀx = lower (xⱼ = x_lowerⱼ). An equality
              ///< (lower == upper) may be given either side.
  kUpper,     ///< Active at its upper side: aᵀx = upper (xⱼ = x_upperⱼ).
};

/// The constraints believed active, each with its side: the warm start of
/// Solve() and the final set it returns. Both vectors are either empty (nothing
/// active) or sized m and n; index i of `rows` is row i of A, index j of
/// `bounds` is the bound pair of xⱼ. A default WorkingSet is a cold start.
///
/// A warm start need not be consistent: members whose side is infinite, that
/// are linearly dependent on earlier members, or whose multiplier has the wrong
/// sign at the warm-start point are dropped (counted in QpInfo::warm_start_dropped);
/// equalities of the problem are always made active, whatever the warm start says.
struct WorkingSet {
  std::vector<ActiveSide> rows;    ///< Empty, or m entries.
  std::vector<ActiveSide> bounds;  ///< Empty, or n entries.

  /// Makes the set empty (a cold start); keeps the capacity.
  void Clear() {
    rows.clear();
    bounds.clear();
  }
  /// Number of entries that are not kInactive.
  [[nodiscard]] int num_active() const;
};

/// What happened in Solve(); filled for every status.
struct QpInfo {
  int iterations = 0;                 ///< Steps taken: adds + drops (a partial step drops one).
  int constraints_added = 0;          ///< Constraints added to the working set by the main loop.
  int constraints_dropped = 0;        ///< Constraints dropped by the main loop (partial steps).
  int warm_start_dropped = 0;         ///< Warm-start members rejected while building the start.
  int working_set_size = 0;           ///< Active constraints at return (equalities included).
  bool factorization_reused = false;  ///< The Cholesky of H came from an earlier Solve()
                                      ///< with an identical H.
  /// Last dual objective: a lower bound on the optimum (for a convex QP, valid
  /// for every status except kNotSolved, kNonConvex, kNumericalError and
  /// kInvalidInput; +inf for kInfeasible).
  double dual_objective = -std::numeric_limits<double>::infinity();
  /// Wall-clock time of the Solve() call [s].
  double solve_time_s = 0.0;
  /// Empty for kSolved and kCutoff; otherwise says why (the first bad value for
  /// kInvalidInput, the limit for the limits, ...).
  std::string message;

  /// One line for logs: status-independent counts and the time.
  [[nodiscard]] std::string BriefReport() const;
};

/// The outcome of Solve(). The caller owns it and passes it as QpResult*, so a
/// reused result keeps its capacity (Solve() then allocates nothing).
///
/// Multiplier sign convention (as OSQP): at a solution,
///   H x + f + Aᵀ y + z = 0,
/// with y = row_multipliers and z = bound_multipliers; yᵢ ≥ 0 when row i is
/// active at its upper side, yᵢ ≤ 0 at its lower side, yᵢ = 0 when inactive
/// (free sign for equalities); likewise zⱼ for the bounds of xⱼ.
///
/// Infeasibility certificate: for kInfeasible, (y, z) = (row_multipliers,
/// bound_multipliers) is instead a Farkas vector with the same sign convention:
///   Aᵀ y + z = 0   and   Σ_{yᵢ>0} yᵢ upperᵢ + Σ_{yᵢ<0} yᵢ lowerᵢ
///                        + Σ_{zⱼ>0} zⱼ x_upperⱼ + Σ_{zⱼ<0} zⱼ x_lowerⱼ < 0,
/// which no x can satisfy (the left side would be yᵀAx + zᵀx = 0). Only sides
/// that are finite appear with a nonzero weight.
struct QpResult {
  QpStatus status = QpStatus::kNotSolved;
  Eigen::VectorXd x;                  ///< n; see status for whether it is usable.
  Eigen::VectorXd row_multipliers;    ///< m: y, or the row part of the certificate.
  Eigen::VectorXd bound_multipliers;  ///< n: z, or the bound part of the certificate.
  WorkingSet working_set;             ///< Final working set (kSolved, kCutoff, limits);
                                      ///< pass it to the next Solve() as its warm start.
  double objective = std::numeric_limits<double>::quiet_NaN();  ///< ½xᵀHx + fᵀx of x; for
                                                                ///< kCutoff and the limits a lower
                                                                ///< bound on the optimum.
  QpInfo info;
};

/// Per-call options of Solve(); the defaults are a plain solve.
struct QpSolveOptions {
  /// Upper bound from elsewhere (the branch and bound's incumbent cost): Solve()
  /// returns kCutoff as soon as the dual objective proves the optimum is
  /// >= cutoff, including at the optimum itself. +∞ = off. NaN is invalid input.
  double cutoff = std::numeric_limits<double>::infinity();
  /// A promise that H and A are the same as in the previous Solve() that
  /// factored them. It skips the O(n² + m n) comparison that otherwise detects
  /// an unchanged H (reuse the Cholesky) and A (reuse the L⁻¹aᵢ) automatically,
  /// and their finiteness check (that solve made it); only f and the bounds may
  /// differ. A false promise gives wrong answers.
  bool matrices_unchanged = false;
  /// Stop after this long [s] of this solve with kTimeLimit, as at
  /// QpSettings::time_limit_s, whichever comes first (the branch and bound's
  /// time left). 0 = only the settings' limit. Not negative, not NaN.
  double time_limit_s = 0.0;
};

/// Dual active-set solver for DenseQp. The workspace is sized in the
/// constructor; Solve() allocates nothing for problems within those sizes,
/// except to grow *result the first time it is used (or resized), and to write
/// info.message on a non-success status. Not thread-safe: use one instance per
/// thread. Copyable is not needed; it is movable.
///
/// Reuse across calls, for the branch and bound: the solver keeps the Cholesky
/// of the last H and the columns L⁻¹aᵢ of the last A, and reuses them when the next
/// problem has the same H and A (compared entry by entry, or promised by
/// QpSolveOptions::matrices_unchanged), so a sequence of node relaxations that
/// differ only in f, bounds and x_lower/x_upper factors H once. It also keeps the
/// factorization of its final working set: a warm start equal to the previous
/// result's working set (the child right after its parent) starts with no
/// factorization work at all.
class DenseQpSolver {
 public:
  /// @throws std::invalid_argument if a size is negative or settings.Validate() fails.
  DenseQpSolver(int max_variables, int max_constraints, QpSettings settings = {});
  ~DenseQpSolver();
  DenseQpSolver(DenseQpSolver&&) noexcept;
  DenseQpSolver& operator=(DenseQpSolver&&) noexcept;
  DenseQpSolver(const DenseQpSolver&) = delete;
  DenseQpSolver& operator=(const DenseQpSolver&) = delete;

  /// Solves `qp` from `warm_start` (empty for a cold start) and overwrites
  /// *result; returns result->status. Only the lower triangle of qp.H enters the
  /// factorization (H is assumed symmetric). Bad values (NaN/Inf, lower > upper,
  /// a NaN cutoff) give kInvalidInput and never throw.
  /// @throws std::invalid_argument if CheckShapes(qp) fails, qp is larger than
  ///         the constructor's sizes, warm_start's vectors are neither empty nor
  ///         sized m and n, or result is null.
  QpStatus Solve(const DenseQp& qp, const WorkingSet& warm_start, const QpSolveOptions& options,
                 QpResult* result);

  /// Solve() with default QpSolveOptions.
  QpStatus Solve(const DenseQp& qp, const WorkingSet& warm_start, QpResult* result) {
    return Solve(qp, warm_start, QpSolveOptions{}, result);
  }

  [[nodiscard]] const QpSettings& settings() const { return settings_; }
  /// @throws std::invalid_argument if settings.Validate() fails (then nothing changes).
  void set_settings(const QpSettings& settings);

  [[nodiscard]] int max_variables() const { return max_variables_; }
  [[nodiscard]] int max_constraints() const { return max_constraints_; }

 private:
  int max_variables_ = 0;
  int max_constraints_ = 0;
  QpSettings settings_;
  std::unique_ptr<internal::QpWorkspace> workspace_;
};

}  // namespace hmpc::mpc
