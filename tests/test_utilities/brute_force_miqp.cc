#include "tests/test_utilities/brute_force_miqp.h"

#include <algorithm>
#include <cmath>
#include <memory>
#include <vector>

#include "hmpc/mpc/qp/dense_qp.h"
#include "hmpc/mpc/qp/dense_qp_solver.h"

namespace hmpc::test {
namespace {

// The QP over the continuous variables x_c for fixed binaries δ:
//   minimize ½ x_cᵀ H_cc x_c + (f_c + H_cb δ)ᵀ x_c  (+ ½ δᵀH_bbδ + f_bᵀδ + constant)
//   subject to lower − A_b δ ≤ A_c x_c ≤ upper − A_b δ, bounds on x_c.
// Solved by our QP solver; the substitution needs no regularization of H.
class FixedBinaryQp {
 public:
  explicit FixedBinaryQp(const mpc::Miqp& problem) : problem_(problem) {
    const int n = problem.num_variables();
    const int m = problem.num_constraints();
    size_t next = 0;
    for (int i = 0; i < n; ++i) {
      if (next < problem.binary_indices.size() && problem.binary_indices[next] == i) {
        ++next;
      } else {
        continuous_.push_back(i);
      }
    }
    const int nc = static_cast<int>(continuous_.size());
    const int nb = problem.num_binaries();
    qp_.H.resize(nc, nc);
    qp_.A.resize(m, nc);
    qp_.x_lower.resize(nc);
    qp_.x_upper.resize(nc);
    fc_.resize(nc);
    Hcb_.resize(nc, nb);
    Ab_.resize(m, nb);
    for (int a = 0; a < nc; ++a) {
      const int i = continuous_[static_cast<size_t>(a)];
      fc_[a] = problem.f[i];
      qp_.x_lower[a] = problem.x_lower[i];
      qp_.x_upper[a] = problem.x_upper[i];
      for (int c = 0; c < nc; ++c) qp_.H(a, c) = problem.H(i, continuous_[static_cast<size_t>(c)]);
      for (int k = 0; k < nb; ++k) {
        Hcb_(a, k) = problem.H(i, problem.binary_indices[static_cast<size_t>(k)]);
      }
      for (int r = 0; r < m; ++r) qp_.A(r, a) = problem.A(r, i);
    }
    for (int k = 0; k < nb; ++k) {
      for (int r = 0; r < m; ++r)
        Ab_(r, k) = problem.A(r, problem.binary_indices[static_cast<size_t>(k)]);
    }
    solver_ = std::make_unique<mpc::DenseQpSolver>(nc, m);
  }

  EnumerationResult Solve(const Eigen::VectorXi& delta_int) {
    const mpc::Miqp& p = problem_;
    const int n = p.num_variables();
    const int nb = p.num_binaries();
    const int nc = static_cast<int>(continuous_.size());
    EnumerationResult out;
    out.delta = delta_int;
    Eigen::VectorXd delta = delta_int.cast<double>();
    for (int k = 0; k < nb; ++k) {
      const int i = p.binary_indices[static_cast<size_t>(k)];
      if (delta[k] < p.x_lower[i] - 1e-9 || delta[k] > p.x_upper[i] + 1e-9) return out;
    }
    const Eigen::VectorXd shift = Ab_ * delta;
    Eigen::VectorXd xc(nc);
    if (nc == 0) {
      for (int r = 0; r < p.num_constraints(); ++r) {
        if (shift[r] < p.lower[r] - 1e-9 || shift[r] > p.upper[r] + 1e-9) return out;
      }
    } else {
      qp_.f = fc_ + Hcb_ * delta;
      qp_.lower = p.lower - shift;
      qp_.upper = p.upper - shift;
      ++out.qp_solves;
      const mpc::QpStatus status = solver_->Solve(qp_, cold_, &result_);
      if (status == mpc::QpStatus::kInfeasible) return out;
      if (status != mpc::QpStatus::kSolved) {
        ++out.qp_failures;
        return out;
      }
      xc = result_.x;
    }
    out.x.resize(n);
    for (int a = 0; a < nc; ++a) out.x[continuous_[static_cast<size_t>(a)]] = xc[a];
    for (int k = 0; k < nb; ++k) out.x[p.binary_indices[static_cast<size_t>(k)]] = delta[k];
    out.feasible = true;
    out.cost = p.Objective(out.x);
    return out;
  }

 private:
  const mpc::Miqp& problem_;
  std::vector<int> continuous_;
  mpc::DenseQp qp_;
  Eigen::VectorXd fc_;
  Eigen::MatrixXd Hcb_;
  Eigen::MatrixXd Ab_;
  std::unique_ptr<mpc::DenseQpSolver> solver_;
  mpc::QpResult result_;
  mpc::WorkingSet cold_;
};

}  // namespace

struct FixedBinarySolver::Impl {
  explicit Impl(const mpc::Miqp& problem) : qp(problem) {}
  FixedBinaryQp qp;
};

FixedBinarySolver::FixedBinarySolver(const mpc::Miqp& problem)
    : impl_(std::make_unique<Impl>(problem)) {}
FixedBinarySolver::~FixedBinarySolver() = default;
EnumerationResult FixedBinarySolver::Solve(const Eigen::VectorXi& delta) {
  return impl_->qp.Solve(delta);
}

double MaxViolation(const mpc::Miqp& problem, const Eigen::VectorXd& x) {
  double violation = 0.0;
  const Eigen::VectorXd ax = problem.A * x;
  for (Eigen::Index r = 0; r < ax.size(); ++r) {
    violation = std::max({violation, problem.lower[r] - ax[r], ax[r] - problem.upper[r]});
  }
  for (Eigen::Index i = 0; i < x.size(); ++i) {
    violation = std::max({violation, problem.x_lower[i] - x[i], x[i] - problem.x_upper[i]});
  }
  return violation;
}

EnumerationResult SolveWithBinariesFixed(const mpc::Miqp& problem, const Eigen::VectorXi& delta) {
  FixedBinaryQp qp(problem);
  return qp.Solve(delta);
}

void Accumulate(const EnumerationResult& one, const Eigen::VectorXi& delta,
                EnumerationResult* best) {
  best->qp_solves += one.qp_solves;
  best->qp_failures += one.qp_failures;
  if (one.feasible && (!best->feasible || one.cost < best->cost)) {
    best->feasible = true;
    best->cost = one.cost;
    best->x = one.x;
    best->delta = delta;
  }
}

EnumerationResult SolveByEnumeration(const mpc::Miqp& problem) {
  const int nb = problem.num_binaries();
  FixedBinaryQp qp(problem);
  EnumerationResult best;
  best.delta = Eigen::VectorXi::Constant(nb, -1);
  Eigen::VectorXi delta(nb);
  for (long long code = 0; code < (1LL << nb); ++code) {
    for (int k = 0; k < nb; ++k) delta[k] = static_cast<int>((code >> k) & 1);
    const EnumerationResult one = qp.Solve(delta);
    Accumulate(one, delta, &best);
  }
  return best;
}

}  // namespace hmpc::test
