#pragma once

#include <ostream>
#include <string_view>

namespace hmpc::mpc {

/// Why DenseQpSolver::Solve() returned. Append new values at the end; switches
/// over this enum have no default, so -Wswitch shows every place to update.
/// The integer values carry no meaning.
enum class QpStatus {
  kNotSolved,       ///< Solve() has not run. Nothing in the result is meaningful.
  kSolved,          ///< Optimal within the tolerances, with the KKT conditions verified
                    ///< against the data. x, objective, the multipliers and the working set
                    ///< are valid.
  kInfeasible,      ///< No x satisfies the constraints. x is meaningless; the multiplier
                    ///< vectors hold a Farkas certificate (see QpResult), verified against
                    ///< the data.
  kCutoff,          ///< The dual objective reached QpSolveOptions::cutoff, so the optimum is
                    ///< >= cutoff (or the problem is infeasible). objective is that proven
                    ///< lower bound; x is the last (dual-feasible, maybe primal-infeasible)
                    ///< iterate; the working set is a valid warm start. Do not apply x.
  kIterationLimit,  ///< Stopped at max_iterations. x is the last iterate; do not apply it.
                    ///< objective is a valid lower bound on the optimum.
  kTimeLimit,       ///< Stopped at time_limit_s. Same caveat as kIterationLimit.
  kNonConvex,       ///< H is not positive definite (its Cholesky factorization failed or a
                    ///< pivot was below hessian_pivot_tolerance). Nothing else is usable.
  kNumericalError,  ///< A singular working set could not be repaired, a non-finite value
                    ///< appeared, or a result failed its verification (KKT residuals, Farkas
                    ///< certificate; see dense_qp_solver.h) even after a cold restart, as
                    ///< with a very ill-conditioned H. Nothing is usable; info.message says
                    ///< why. Not a proof of anything: a branch and bound must not prune on it.
  kInvalidInput,    ///< NaN/Inf in the data or lower > upper; see info.message. Nothing is
                    ///< usable.
};

/// A short lower-case name ("solved", "cutoff", ...).
[[nodiscard]] std::string_view ToString(QpStatus status);

/// Writes ToString(status), so that gtest prints names.
std::ostream& operator<<(std::ostream& out, QpStatus status);

/// True iff the result's x is an optimal solution that may be used (kSolved only).
[[nodiscard]] constexpr bool HasSolution(QpStatus status) {
  return status == QpStatus::kSolved;
}

}  // namespace hmpc::mpc
