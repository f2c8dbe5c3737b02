#include <cmath>
#include <string>

#include "hmpc/mpc/internal/problem_build.h"

namespace hmpc::mpc::internal {
namespace {

// True if a·w ≤ upper holds for every w within the variable bounds of q (the
// maximum of a·w over them is at most upper): the row adds nothing.
bool ImpliedByBounds(const Eigen::VectorXd& a, double upper, const Miqp& q) {
  double most = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (a[i] > 0.0) most += a[i] * q.x_upper[i];
    if (a[i] < 0.0) most += a[i] * q.x_lower[i];
  }
  return most <= upper;  // +inf (an unbounded variable) never passes
}

}  // namespace

void BuildPaper(Build* bp) {
  Build& b = *bp;
  HybridMpcProblem& P = b.P;
  const HybridMpcSpec& spec = b.spec;
  const PaperEncoding& encoding = b.paper();
  const bool trap_eliminated = P.paper->trap_eliminated;
  const MldSystem* mld = &P.paper->dynamics();
  const int nd = P.index.num_deltas_per_step, nz = P.index.num_aux_per_step;
  Miqp& q = P.miqp;
  q.H = b.H;
  q.f = b.f;
  q.constant = b.constant;
  q.x_lower = b.x_lower;
  q.x_upper = b.x_upper;
  Rows rows(b.n, /*named=*/true);
  WorkspaceRows workspace_rows;
  AddBaseRows(b, PathPoints{}, &rows, &workspace_rows);
  for (int k = 0; k < b.N; ++k) {
    for (int r = 0; r < mld->num_rows(); ++r) {
      // E2 δ_k + E3 z_k − E1 u_k − E4 (S_k w + c_k) ≤ E5
      Eigen::VectorXd a = -(mld->E4.row(r) * b.S(k)).transpose();
      a.segment(P.index.Input(k, 0), b.nu) -= mld->E1.row(r).transpose();
      if (nd > 0) a.segment(P.index.Delta(k, 0), nd) += mld->E2.row(r).transpose();
      if (nz > 0) a.segment(P.index.Aux(k, 0), nz) += mld->E3.row(r).transpose();
      const double upper = mld->E5[r] + mld->E4.row(r).dot(b.c(k));
      // Without the trap, the rows of fixed binaries (all of step 0, in_j ≤ δ_{j,f}
      // and the OR's) hold by the bounds; the seed's MLD keeps every row.
      if (trap_eliminated && ImpliedByBounds(a, upper, q)) continue;
      rows.Add(a.transpose(), -kInfinity, upper,
               "k" + std::to_string(k) + "_" + mld->row_names[static_cast<std::size_t>(r)]);
    }
  }
  if (encoding.enforce_state_bounds) {
    for (int k = 1; k < b.N; ++k) {
      for (int i = 0; i < b.nx; ++i) {
        double lo = encoding.state_bounds.lower[i];
        double up = encoding.state_bounds.upper[i];
        for (int r = 0; r < 3; ++r) {  // the workspace rows already imply these
          if (b.position[static_cast<std::size_t>(r)] != i) continue;
          if (lo <= spec.workspace.min_W[r]) lo = -kInfinity;
          if (up >= spec.workspace.max_W[r]) up = kInfinity;
        }
        if (!std::isfinite(lo) && !std::isfinite(up)) continue;
        rows.Add(
            b.S(k).row(i), lo - b.c(k)[i], up - b.c(k)[i],
            "xb" + std::to_string(k) + "_" + spec.model.state_names[static_cast<std::size_t>(i)]);
      }
    }
  }
  q.A = rows.TakeA();
  q.lower = rows.lower();
  q.upper = rows.upper();
  q.row_names = std::move(rows.names());
}

}  // namespace hmpc::mpc::internal
