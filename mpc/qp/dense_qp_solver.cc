#include "mpc/qp/dense_qp_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <sstream>
#include <utility>

#include "geometry/contract.h"

namespace hmpc::mpc {
namespace {

using Clock = std::chrono::steady_clock;
using MatrixMap = Eigen::Map<Eigen::MatrixXd>;
constexpr double kInf = std::numeric_limits<double>::infinity();

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string ToStringWithPrecision(double value, int precision = 17) {
  std::ostringstream out;
  out.precision(precision);
  out << value;
  return out.str();
}

// What Workspace::CheckCertificate found for the candidate Farkas vector of a violated
// constraint p that is linearly dependent on the working set.
enum class CertificateCheck {
  kValid,          // Aᵀy + z = 0 and a negative support value: p proves infeasibility.
  kNotInSpan,      // Aᵀy + z is not small: the dependence (or r) is wrong numerically.
  kNotSeparating,  // Aᵀy + z = 0 but the support value is not negative: p is implied by
                   // the working set (its "violation" is roundoff in x), not infeasible.
};

}  // namespace

int WorkingSet::num_active() const {
  const auto active = [](ActiveSide side) {
    return side != ActiveSide::kInactive;
  };
  return static_cast<int>(std::count_if(rows.begin(), rows.end(), active) +
                          std::count_if(bounds.begin(), bounds.end(), active));
}

std::string QpInfo::BriefReport() const {
  std::ostringstream out;
  out << "iterations " << iterations << " (added " << constraints_added << ", dropped "
      << constraints_dropped << ", warm-start dropped " << warm_start_dropped << "), active "
      << working_set_size << ", factorization " << (factorization_reused ? "reused" : "computed")
      << ", dual objective " << dual_objective << ", time " << solve_time_s * 1e6 << " us";
  if (!message.empty()) out << ": " << message;
  return out.str();
}

// All storage is allocated here, once, at the constructor's sizes; Solve() only
// makes Maps over it. Constraint ids: rows of A are 0..m-1, the bounds of x are m..m+n-1.
// A constraint in the working set is σ nᵀx >= σ b with σ = +1 (lower side) or -1 (upper).
// In the variables v = Lᵀx + L⁻¹f the QP is min ½‖v‖² s.t. σ mᵀv >= σ (b + mᵀv0), m = L⁻¹n,
// v0 = L⁻¹f; the working set's signed columns σ m form MW = Q R (Q not stored).
struct DenseQpSolver::Workspace {
  Workspace(int max_n, int max_m)
      : cap_n(max_n),
        cap_m(max_m),
        H(Eigen::VectorXd::Zero(std::max(1, max_n * max_n))),
        L(H),
        R(H),
        MW(H),
        // Written before they are read (A by the solve that copies it, a column
        // of normals by Normal()): left uninitialized, so that sizing for many
        // rows touches no memory that a solve does not use.
        A(std::max(1, max_n * max_m)),
        normals(std::max(1, max_n * (max_n + max_m))),
        normal_norm(Eigen::VectorXd::Zero(max_n + max_m)),
        normal_ready(max_n + max_m, 0),
        v0(Eigen::VectorXd::Zero(max_n)),
        v(v0),
        x(v0),
        g(v0),
        w(v0),
        r(v0),
        zv(v0),
        tmp(v0),
        d(v0),
        u(v0),
        e(v0),
        Ax(Eigen::VectorXd::Zero(max_m)),
        act_id(max_n, 0),
        act_sign(max_n, 0),
        act_eq(max_n, 0),
        state(max_n + max_m, 0),
        implied(max_n + max_m, 0) {
    run_start.reserve(static_cast<std::size_t>(max_m));
    run_length.reserve(static_cast<std::size_t>(max_m));
  }

  int cap_n;
  int cap_m;
  // n×n (leading dimension n) and n×m buffers.
  Eigen::VectorXd H, L, R, MW;
  Eigen::VectorXd A;
  // L⁻¹ n per constraint id (n×(m+n)), computed when first needed and kept while H
  // and A do not change: a QP usually touches few of its rows.
  Eigen::VectorXd normals;
  Eigen::VectorXd normal_norm;     // ‖L⁻¹ n‖ per constraint id.
  std::vector<char> normal_ready;  // Per constraint id.
  Eigen::VectorXd v0, v, x, g, w, r, zv, tmp, d, u;
  Eigen::VectorXd e;  // Residuals of the verifications (n).
  Eigen::VectorXd Ax;
  std::vector<int> act_id;
  std::vector<signed char> act_sign;
  std::vector<char> act_eq;
  std::vector<signed char> state;  // Per constraint id: 0 inactive, +1 lower, -1 upper.
  // Per constraint id: a violated constraint found to be implied by the working set (a
  // dependent normal whose bound the working set's combination already meets), so its
  // violation is roundoff in x; the violation search skips it until a constraint leaves
  // the working set, which can make it independent again.
  std::vector<signed char> implied;  // 0, or the implied side (+1 lower, −1 upper)
  int num_implied = 0;
  // Runs [start, start + length) of consecutive rows with a finite side: the rows whose
  // A x the solve needs. A row with both sides infinite can neither be violated nor
  // enter the working set (a branch and bound keeps its undecided rows that way), so
  // its entry of Ax is left as it is.
  std::vector<int> run_start, run_length;
  int num_live_rows = 0;

  void FindLiveRows(const DenseQp& qp) {
    run_start.clear();
    run_length.clear();
    num_live_rows = 0;
    for (int i = 0; i < m; ++i) {
      if (!(std::isfinite(qp.lower[i]) || std::isfinite(qp.upper[i]))) continue;
      ++num_live_rows;
      if (!run_start.empty() && run_start.back() + run_length.back() == i) {
        ++run_length.back();
      } else {
        run_start.push_back(i);
        run_length.push_back(1);
      }
    }
  }

  // Ax = A x on the live rows.
  void ComputeAx(const DenseQp& qp) {
    if (num_live_rows == m) {
      if (m > 0) Ax.head(m).noalias() = qp.A * x.head(n);
      return;
    }
    for (std::size_t k = 0; k < run_start.size(); ++k) {
      Ax.segment(run_start[k], run_length[k]).noalias() =
          qp.A.middleRows(run_start[k], run_length[k]) * x.head(n);
    }
  }

  int n = 0;  // Size of the problem being solved.
  int m = 0;
  int q = 0;                  // Working-set size.
  int factored_n = -1;        // Size of the H held in H and L; -1: none.
  int factored_m = -1;        // Rows of the A held in A; -1: none.
  bool active_valid = false;  // R, MW, act_*, state describe a working set for L and A.

  MatrixMap MatL() { return MatrixMap(L.data(), n, n); }
  MatrixMap MatR() { return MatrixMap(R.data(), n, n); }
  MatrixMap MatMW() { return MatrixMap(MW.data(), n, n); }

  // L⁻¹ n for constraint id: L⁻¹ aᵢ for a row, L⁻¹ eⱼ for a bound.
  Eigen::Block<MatrixMap, Eigen::Dynamic, 1, true> Normal(const DenseQp& qp, int id) {
    MatrixMap all(normals.data(), n, m + n);
    auto column = all.col(id);
    if (!normal_ready[id]) {
      MatrixMap Lm = MatL();
      if (id < m) {
        column = qp.A.row(id).transpose();
        Lm.triangularView<Eigen::Lower>().solveInPlace(column);
      } else {
        // L⁻¹ eⱼ is zero above j: solve with the trailing block only.
        const int j = id - m;
        column.setZero();
        column(j) = 1.0;
        Lm.bottomRightCorner(n - j, n - j)
            .triangularView<Eigen::Lower>()
            .solveInPlace(column.tail(n - j));
      }
      normal_norm(id) = column.norm();
      normal_ready[id] = 1;
    }
    return column;
  }
  void ForgetNormals(int first_id, int end_id) {
    std::fill(normal_ready.begin() + first_id, normal_ready.begin() + end_id, 0);
  }
  // sign: the side found implied (+1 lower, −1 upper), as a working-set sign.
  void MarkImplied(int id, int sign) {
    implied[id] = static_cast<signed char>(sign);
    ++num_implied;
  }
  void ForgetImplied() {
    if (num_implied == 0) return;
    std::fill(implied.begin(), implied.end(), 0);  // Rare: only after an implied constraint.
    num_implied = 0;
  }

  // Cholesky H = L Lᵀ into L, then L⁻¹; false if a pivot is not positive enough.
  bool Factor(const Eigen::MatrixXd& Hq, double pivot_tolerance) {
    MatrixMap Lm = MatL();
    const double max_diagonal = n > 0 ? Hq.diagonal().maxCoeff() : 0.0;
    if (n > 0 && !(max_diagonal > 0.0)) return false;
    Lm.setZero();
    for (int j = 0; j < n; ++j) {
      const int k = n - j;
      Lm.col(j).tail(k) = Hq.col(j).tail(k);
      if (j > 0) {
        Lm.col(j).tail(k).noalias() -= Lm.bottomLeftCorner(k, j) * Lm.row(j).head(j).transpose();
      }
      const double pivot = Lm(j, j);
      // Relative to the column's own diagonal: what elimination left of H_jj. A
      // test against the largest diagonal would call a decoupled variable with a
      // small weight (a binary's regularization next to 1e8 input weights) singular.
      if (!(pivot > 0.0 && pivot > pivot_tolerance * Hq(j, j)) || !std::isfinite(pivot)) {
        return false;
      }
      const double root = std::sqrt(pivot);
      Lm.col(j).tail(k) /= root;
    }
    return true;
  }

  // For the signed normal mp (length n) against the working set: w = R⁻ᵀ MWᵀ mp,
  // r = R⁻¹ w, zv = mp - MW r (with one reorthogonalization step).
  void Project(const Eigen::Ref<const Eigen::VectorXd>& mp) {
    zv.head(n) = mp;
    if (q == 0) return;
    MatrixMap Rm = MatR();
    MatrixMap M = MatMW();
    auto R_q = Rm.topLeftCorner(q, q);
    w.head(q).noalias() = M.leftCols(q).transpose() * mp;
    R_q.triangularView<Eigen::Upper>().transpose().solveInPlace(w.head(q));
    r.head(q) = w.head(q);
    R_q.triangularView<Eigen::Upper>().solveInPlace(r.head(q));
    zv.head(n).noalias() -= M.leftCols(q) * r.head(q);
    // The normal equations lose accuracy when most of mp lies in the span of MW
    // (cancellation); then a second pass restores it ("twice is enough").
    if (zv.head(n).squaredNorm() > 0.25 * mp.squaredNorm()) return;
    g.head(q).noalias() = M.leftCols(q).transpose() * zv.head(n);
    R_q.triangularView<Eigen::Upper>().transpose().solveInPlace(g.head(q));
    w.head(q) += g.head(q);
    R_q.triangularView<Eigen::Upper>().solveInPlace(g.head(q));
    r.head(q) += g.head(q);
    zv.head(n).noalias() -= M.leftCols(q) * g.head(q);
  }

  // Appends (id, sign) with the w and zv of the last Project() for its signed normal.
  void Append(const DenseQp& qp, int id, int sign, bool equality, double multiplier) {
    HMPC_DEMAND(q < n);
    MatrixMap Rm = MatR();
    Rm.col(q).head(q) = w.head(q);
    Rm(q, q) = zv.head(n).norm();
    MatMW().col(q) = static_cast<double>(sign) * Normal(qp, id);
    act_id[q] = id;
    act_sign[q] = static_cast<signed char>(sign);
    act_eq[q] = equality ? 1 : 0;
    u(q) = multiplier;
    state[id] = static_cast<signed char>(sign);
    ++q;
  }

  // Removes working-set position j; Givens rotations restore R's triangle. A smaller
  // working set may no longer imply the constraints marked implied: they are checked again.
  void Remove(int j) {
    MatrixMap Rm = MatR();
    MatrixMap M = MatMW();
    state[act_id[j]] = 0;
    ForgetImplied();
    for (int k = j; k + 1 < q; ++k) {
      Rm.col(k).head(k + 2) = Rm.col(k + 1).head(k + 2);
      M.col(k) = M.col(k + 1);
      act_id[k] = act_id[k + 1];
      act_sign[k] = act_sign[k + 1];
      act_eq[k] = act_eq[k + 1];
      u(k) = u(k + 1);
    }
    --q;
    for (int k = j; k < q; ++k) {
      // Zero R(k + 1, k), rotating rows k and k + 1 over columns k..q-1.
      const double a = Rm(k, k);
      const double b = Rm(k + 1, k);
      const double h = std::hypot(a, b);
      if (h == 0.0) continue;
      const double c = a / h;
      const double s = b / h;
      for (int col = k; col < q; ++col) {
        const double top = Rm(k, col);
        const double bottom = Rm(k + 1, col);
        Rm(k, col) = c * top + s * bottom;
        Rm(k + 1, col) = -s * top + c * bottom;
      }
      // Keep the diagonal positive so that ‖zv‖ columns compose consistently.
      if (Rm(k, k) < 0.0) Rm.row(k).segment(k, q - k) *= -1.0;
    }
    for (int k = 0; k < q; ++k) Rm(q, k) = 0.0;
  }

  double Bound(const DenseQp& qp, int id, int sign) const {
    if (id < m) return sign > 0 ? qp.lower(id) : qp.upper(id);
    return sign > 0 ? qp.x_lower(id - m) : qp.x_upper(id - m);
  }
  bool IsEquality(const DenseQp& qp, int id) const {
    return id < m ? qp.lower(id) == qp.upper(id) : qp.x_lower(id - m) == qp.x_upper(id - m);
  }

  // Multipliers u of the working set as equalities: R ᵀR u = dᵂ, dₖ = σₖ bₖ + (σₖ mₖ)ᵀ v0.
  void ComputeMultipliers(const DenseQp& qp) {
    if (q == 0) return;
    MatrixMap M = MatMW();
    u.head(q).noalias() = M.leftCols(q).transpose() * v0.head(n);
    for (int k = 0; k < q; ++k) u(k) += act_sign[k] * Bound(qp, act_id[k], act_sign[k]);
    auto R_q = MatR().topLeftCorner(q, q);
    R_q.triangularView<Eigen::Upper>().transpose().solveInPlace(u.head(q));
    R_q.triangularView<Eigen::Upper>().solveInPlace(u.head(q));
  }

  // x = L⁻ᵀ (v - v0).
  void ComputeX() {
    x.head(n) = v.head(n) - v0.head(n);
    MatL().transpose().triangularView<Eigen::Upper>().solveInPlace(x.head(n));
  }

  // e += weight · n_id (the raw normal: row id of A, or e_j).
  void AddNormal(const DenseQp& qp, int id, double weight) {
    if (id < m) {
      e.head(n).noalias() += weight * qp.A.row(id).transpose();
    } else {
      e(id - m) += weight;
    }
  }
  double NormalInfNorm(const DenseQp& qp, int id) const {
    return id < m ? qp.A.row(id).lpNorm<Eigen::Infinity>() : 1.0;
  }
  double NormalDot(const DenseQp& qp, int id, const Eigen::Ref<const Eigen::VectorXd>& y) const {
    return id < m ? qp.A.row(id).dot(y) : y(id - m);
  }

  // A rigorous lower bound on the optimum from the multipliers λ = (u, u_p) ≥ 0 of the
  // constraints σ nᵀx ≥ σ b (W, and p when p >= 0), independent of how accurate x is:
  // the dual function is q(λ) = L(x, λ) - ½ eᵀH⁻¹e for every x, e = ∇ₓL(x, λ), because L
  // is quadratic in x with Hessian H. Equalities enter with their free-sign multipliers.
  // Uses x (ComputeX() first), tmp and e. O(n² + q n).
  double VerifiedDualBound(const DenseQp& qp, int p, int p_sign, double u_p) {
    tmp.head(n).noalias() = qp.H * x.head(n);
    e.head(n) = tmp.head(n) + qp.f;
    double lagrangian = 0.5 * x.head(n).dot(tmp.head(n)) + qp.f.dot(x.head(n));
    const auto add = [&](int id, int sign, double lambda) {
      if (lambda == 0.0) return;
      AddNormal(qp, id, -lambda * sign);
      lagrangian -= lambda * sign * (NormalDot(qp, id, x.head(n)) - Bound(qp, id, sign));
    };
    for (int k = 0; k < q; ++k) add(act_id[k], act_sign[k], u(k));
    if (p >= 0) add(p, p_sign, u_p);
    MatL().triangularView<Eigen::Lower>().solveInPlace(e.head(n));
    const double bound = lagrangian - 0.5 * e.head(n).squaredNorm();
    return std::isfinite(bound) ? bound : -kInf;
  }

  // KKT residuals of the final iterate (x, its working set and multipliers u), relative to
  // the size of the terms that cancel. tmp must hold H x and Ax A x (the main loop's last
  // pass computed them). Uses e. O(q n + m + n).
  bool VerifySolution(const DenseQp& qp, double kkt_tolerance, double primal_tolerance,
                      double dual_tolerance, std::string* why) {
    e.head(n) = tmp.head(n) + qp.f;
    double scale =
        std::max({1.0, tmp.head(n).lpNorm<Eigen::Infinity>(), qp.f.lpNorm<Eigen::Infinity>()});
    for (int k = 0; k < q; ++k) {
      const int id = act_id[k];
      AddNormal(qp, id, -u(k) * act_sign[k]);
      scale = std::max(scale, std::abs(u(k)) * NormalInfNorm(qp, id));
      const double b = Bound(qp, id, act_sign[k]);
      const double value = id < m ? Ax(id) : x(id - m);
      if (!(std::abs(value - b) <= primal_tolerance * (1.0 + std::abs(b)))) {
        if (why != nullptr) *why = "active constraint off its side by " + std::to_string(value - b);
        return false;
      }
      if (!act_eq[k] && !(u(k) >= -dual_tolerance)) {
        if (why != nullptr) *why = "wrong-sign multiplier " + std::to_string(u(k));
        return false;
      }
    }
    for (int id = 0; id < m + n; ++id) {
      if (state[id] != 0) continue;
      const double value = id < m ? Ax(id) : x(id - m);
      const double lower = Bound(qp, id, 1), upper = Bound(qp, id, -1);
      // The side set aside as implied by W holds to W's accuracy, which the check
      // above measures relative to each bound: so is it measured.
      const double slack_lower =
          implied[id] == 1 ? primal_tolerance * (1.0 + std::abs(lower)) : primal_tolerance;
      const double slack_upper =
          implied[id] == -1 ? primal_tolerance * (1.0 + std::abs(upper)) : primal_tolerance;
      if (!(value >= lower - slack_lower && value <= upper + slack_upper)) {
        if (why != nullptr) *why = "an inactive constraint is violated";
        return false;
      }
    }
    const double residual = e.head(n).lpNorm<Eigen::Infinity>();
    if (!(residual <= kkt_tolerance * scale)) {
      if (why != nullptr) {
        *why = "stationarity residual " + std::to_string(residual) + " relative to scale " +
               std::to_string(scale);
      }
      return false;
    }
    return true;
  }

  // One step of iterative refinement of (x, u) on the working set, from residuals
  // computed with the data: with e = H x + f - Σ uₖ σₖ nₖ and ρₖ = σₖ (nₖᵀx - bₖ), the
  // correction solves H Δx - Σ Δuₖ σₖ nₖ = -e, σₖ nₖᵀ Δx = -ρₖ through the factors
  // (t = L⁻¹e, RᵀR Δu = MWᵀ t - ρ, Δx = L⁻ᵀ (MW Δu - t)). Then refreshes tmp = H x and
  // Ax = A x. Uses e, g, d. O(n² + q n + m n).
  void RefineSolution(const DenseQp& qp) {
    tmp.head(n).noalias() = qp.H * x.head(n);
    e.head(n) = tmp.head(n) + qp.f;
    for (int k = 0; k < q; ++k) AddNormal(qp, act_id[k], -u(k) * act_sign[k]);
    MatrixMap Lm = MatL();
    Lm.triangularView<Eigen::Lower>().solveInPlace(e.head(n));
    if (q > 0) {
      MatrixMap M = MatMW();
      g.head(q).noalias() = M.leftCols(q).transpose() * e.head(n);
      for (int k = 0; k < q; ++k) {
        const int id = act_id[k];
        g(k) -= act_sign[k] * (NormalDot(qp, id, x.head(n)) - Bound(qp, id, act_sign[k]));
      }
      auto R_q = MatR().topLeftCorner(q, q);
      R_q.triangularView<Eigen::Upper>().transpose().solveInPlace(g.head(q));
      R_q.triangularView<Eigen::Upper>().solveInPlace(g.head(q));
      d.head(n).noalias() = M.leftCols(q) * g.head(q);
      d.head(n) -= e.head(n);
      u.head(q) += g.head(q);
    } else {
      d.head(n) = -e.head(n);
    }
    Lm.transpose().triangularView<Eigen::Upper>().solveInPlace(d.head(n));
    x.head(n) += d.head(n);
    tmp.head(n).noalias() = qp.H * x.head(n);
    ComputeAx(qp);
  }

  // The Farkas certificate (y, z) as written into the result, whose nonzero entries are
  // p and the working set: Aᵀy + z = 0 and a negative support value, both relative to
  // the weight Σ |λᵢ| (1 + ‖nᵢ‖∞), as documented on QpResult. Uses e. O(q n).
  //
  // With λ = (1, -r) the support value is -(σ_p b_p - Σ r_k σ_k b_k): minus the amount by
  // which p is violated at every point where the working set holds with equality. When
  // Aᵀy + z = 0 holds but the support is not negative, p is dependent and consistent
  // with the working set (kNotSeparating), e.g. the second row of a big-M pair
  // c x - M δ <= 0, -c x - M δ <= 0 once δ is fixed at 0 and the first is active: its
  // violation at x is only the roundoff of M δ, not infeasibility.
  CertificateCheck CheckCertificate(const DenseQp& qp, int p, const Eigen::VectorXd& y,
                                    const Eigen::VectorXd& z, double tolerance, std::string* why) {
    e.head(n).setZero();
    double weight = 0.0;
    double support = 0.0;
    const auto add = [&](int id) {
      const double lambda = id < m ? y(id) : z(id - m);
      if (lambda == 0.0) return;
      AddNormal(qp, id, lambda);
      weight += std::abs(lambda) * (1.0 + NormalInfNorm(qp, id));
      support += lambda * Bound(qp, id, lambda > 0.0 ? -1 : 1);
    };
    add(p);
    for (int k = 0; k < q; ++k) add(act_id[k]);
    const double residual = e.head(n).lpNorm<Eigen::Infinity>();
    const bool in_span = weight > 0.0 && residual <= tolerance * weight;
    if (in_span && support < -tolerance * weight) return CertificateCheck::kValid;
    if (why != nullptr) {
      *why = "its Farkas certificate fails: |A'y + z| = " + ToStringWithPrecision(residual, 6) +
             ", support " + ToStringWithPrecision(support, 6) + ", weight " +
             ToStringWithPrecision(weight, 6);
    }
    return in_span && std::isfinite(support) ? CertificateCheck::kNotSeparating
                                             : CertificateCheck::kNotInSpan;
  }
};

DenseQpSolver::DenseQpSolver(int max_variables, int max_constraints, QpSettings settings)
    : max_variables_(max_variables), max_constraints_(max_constraints) {
  HMPC_THROW_UNLESS(max_variables >= 0, "max_variables = " + std::to_string(max_variables));
  HMPC_THROW_UNLESS(max_constraints >= 0, "max_constraints = " + std::to_string(max_constraints));
  set_settings(settings);
  workspace_ = std::make_unique<Workspace>(max_variables, max_constraints);
}

DenseQpSolver::~DenseQpSolver() = default;
DenseQpSolver::DenseQpSolver(DenseQpSolver&&) noexcept = default;
DenseQpSolver& DenseQpSolver::operator=(DenseQpSolver&&) noexcept = default;

void DenseQpSolver::set_settings(const QpSettings& settings) {
  const std::optional<std::string> error = settings.Validate();
  HMPC_THROW_UNLESS(!error.has_value(), *error);
  settings_ = settings;
}

QpStatus DenseQpSolver::Solve(const DenseQp& qp, const WorkingSet& warm_start,
                              const QpSolveOptions& options, QpResult* result) {
  const Clock::time_point start = Clock::now();
  HMPC_THROW_UNLESS(result != nullptr, "result is null");
  HMPC_THROW_UNLESS(workspace_ != nullptr, "the solver was moved from");
  CheckShapes(qp);
  const int n = qp.num_variables();
  const int m = qp.num_constraints();
  HMPC_THROW_UNLESS(n <= max_variables_, "the QP has n = " + std::to_string(n) +
                                             " variables; the solver was sized for " +
                                             std::to_string(max_variables_));
  HMPC_THROW_UNLESS(m <= max_constraints_, "the QP has m = " + std::to_string(m) +
                                               " rows; the solver was sized for " +
                                               std::to_string(max_constraints_));
  HMPC_THROW_UNLESS(warm_start.rows.empty() || static_cast<int>(warm_start.rows.size()) == m,
                    "warm_start.rows has " + std::to_string(warm_start.rows.size()) +
                        " entries; expected 0 or m = " + std::to_string(m));
  HMPC_THROW_UNLESS(warm_start.bounds.empty() || static_cast<int>(warm_start.bounds.size()) == n,
                    "warm_start.bounds has " + std::to_string(warm_start.bounds.size()) +
                        " entries; expected 0 or n = " + std::to_string(n));

  Workspace& ws = *workspace_;
  QpInfo& info = result->info;
  info.iterations = 0;
  info.constraints_added = 0;
  info.constraints_dropped = 0;
  info.warm_start_dropped = 0;
  info.working_set_size = 0;
  info.factorization_reused = false;
  info.dual_objective = -kInf;
  info.message.clear();
  result->x.resize(n);
  result->row_multipliers.resize(m);
  result->bound_multipliers.resize(n);
  result->working_set.rows.assign(m, ActiveSide::kInactive);
  result->working_set.bounds.assign(n, ActiveSide::kInactive);
  result->objective = std::numeric_limits<double>::quiet_NaN();

  const auto finish = [&](QpStatus status) {
    result->status = status;
    info.solve_time_s = SecondsSince(start);
    return status;
  };
  const auto fail = [&](QpStatus status, std::string message) {
    ws.active_valid = false;
    result->x.setConstant(std::numeric_limits<double>::quiet_NaN());
    result->row_multipliers.setZero();
    result->bound_multipliers.setZero();
    info.message = std::move(message);
    return finish(status);
  };

  // H and A were checked by the solve that factored them (matrices_unchanged).
  if (std::optional<std::string> error =
          options.matrices_unchanged ? FindVectorDataError(qp) : FindDataError(qp)) {
    return fail(QpStatus::kInvalidInput, std::move(*error));
  }
  if (std::isnan(options.cutoff)) {
    return fail(QpStatus::kInvalidInput, "QpSolveOptions::cutoff is NaN");
  }
  if (!(options.time_limit_s >= 0.0)) {
    return fail(QpStatus::kInvalidInput, "QpSolveOptions::time_limit_s must be >= 0");
  }
  // The sooner of the two limits; 0 = none.
  const double time_limit = settings_.time_limit_s > 0.0 && options.time_limit_s > 0.0
                                ? std::min(settings_.time_limit_s, options.time_limit_s)
                                : std::max(settings_.time_limit_s, options.time_limit_s);

  // --- Factorizations, reused when H (and A) are unchanged. ---
  ws.n = n;
  ws.m = m;
  bool same_h = ws.factored_n == n;
  if (same_h && !options.matrices_unchanged) {
    same_h = Eigen::Map<const Eigen::VectorXd>(qp.H.data(), n * n) == ws.H.head(n * n);
  }
  if (!same_h) {
    ws.factored_n = -1;
    ws.factored_m = -1;
    ws.active_valid = false;
    ws.H.head(n * n) = Eigen::Map<const Eigen::VectorXd>(qp.H.data(), n * n);
    if (!ws.Factor(qp.H, settings_.hessian_pivot_tolerance)) {
      return fail(QpStatus::kNonConvex,
                  "H is not positive definite: a Cholesky pivot of its lower triangle is <= "
                  "hessian_pivot_tolerance * H_jj");
    }
    ws.factored_n = n;
  }
  bool same_a = same_h && ws.factored_m == m;
  if (same_a && !options.matrices_unchanged) {
    same_a = Eigen::Map<const Eigen::VectorXd>(qp.A.data(), n * m) == ws.A.head(n * m);
  }
  if (!same_h) ws.ForgetNormals(0, m + n);
  if (!same_a) {
    ws.active_valid = false;
    ws.A.head(n * m) = Eigen::Map<const Eigen::VectorXd>(qp.A.data(), n * m);
    ws.ForgetNormals(0, m + n);  // bound columns move with m, too
    ws.factored_m = m;
  }
  info.factorization_reused = same_h;
  ws.FindLiveRows(qp);
  const MatrixMap Lm = ws.MatL();
  ws.v0.head(n) = qp.f;
  Lm.triangularView<Eigen::Lower>().solveInPlace(ws.v0.head(n));
  const double half_v0_norm2 = 0.5 * ws.v0.head(n).squaredNorm();
  const int num_ids = m + n;

  const auto side_of = [&](int id) -> ActiveSide {
    if (id < m) return warm_start.rows.empty() ? ActiveSide::kInactive : warm_start.rows[id];
    return warm_start.bounds.empty() ? ActiveSide::kInactive : warm_start.bounds[id - m];
  };
  const auto sign_of = [](ActiveSide side) {
    return side == ActiveSide::kLower ? 1 : (side == ActiveSide::kUpper ? -1 : 0);
  };
  const auto write_working_set = [&] {
    info.working_set_size = ws.q;
    std::fill(result->working_set.rows.begin(), result->working_set.rows.end(),
              ActiveSide::kInactive);
    std::fill(result->working_set.bounds.begin(), result->working_set.bounds.end(),
              ActiveSide::kInactive);
    result->row_multipliers.setZero();
    result->bound_multipliers.setZero();
    for (int k = 0; k < ws.q; ++k) {
      const int id = ws.act_id[k];
      const ActiveSide side = ws.act_sign[k] > 0 ? ActiveSide::kLower : ActiveSide::kUpper;
      const double y = -ws.u(k) * ws.act_sign[k];
      if (id < m) {
        result->working_set.rows[id] = side;
        result->row_multipliers(id) = y;
      } else {
        result->working_set.bounds[id - m] = side;
        result->bound_multipliers(id - m) = y;
      }
    }
  };
  const auto stop_early = [&](QpStatus status, double dual_objective, std::string message) {
    ws.ComputeX();
    result->x = ws.x.head(n);
    write_working_set();
    result->objective = dual_objective;
    info.dual_objective = dual_objective;
    info.message = std::move(message);
    return finish(status);
  };
  // A cutoff is claimed only when the dual bound, recomputed from the data at the current
  // multipliers (Workspace::VerifiedDualBound), reaches it as well; otherwise the solve
  // goes on, so roundoff in an ill-conditioned H cannot prune a node wrongly.
  double verified_bound = -kInf;
  const auto cutoff_verified = [&](int p, int p_sign, double u_p) {
    ws.ComputeX();
    verified_bound = ws.VerifiedDualBound(qp, p, p_sign, u_p);
    return verified_bound >= options.cutoff;
  };
  const double tolerance = settings_.primal_tolerance;

  // Every kSolved, kInfeasible and kCutoff is verified against the data before it is
  // returned. A failed verification restarts once from a cold working set (a fresh
  // factorization of W); a second failure is a kNumericalError.
  std::string verification_failure;
  for (int attempt = 0;; ++attempt) {
    ws.ForgetImplied();
    if (attempt > 0) {
      ws.q = 0;
      std::fill(ws.state.begin(), ws.state.begin() + num_ids, static_cast<signed char>(0));
    }
    // --- Starting working set (the warm start only on the first attempt). ---
    const bool use_warm_start = attempt == 0;
    bool hot = use_warm_start && ws.active_valid;
    for (int id = 0; hot && id < num_ids; ++id) hot = ws.state[id] == sign_of(side_of(id));
    if (!hot) {
      ws.q = 0;
      std::fill(ws.state.begin(), ws.state.begin() + num_ids, static_cast<signed char>(0));
    }
    // Members whose side went infinite leave; equality flags follow the current data.
    for (int k = ws.q - 1; k >= 0; --k) {
      if (!std::isfinite(ws.Bound(qp, ws.act_id[k], ws.act_sign[k]))) {
        ws.Remove(k);
        ++info.warm_start_dropped;
      } else {
        ws.act_eq[k] = ws.IsEquality(qp, ws.act_id[k]) ? 1 : 0;
      }
    }
    const auto try_add = [&](int id, int sign, bool equality) {
      if (ws.q >= n) return false;
      ws.Project(static_cast<double>(sign) * ws.Normal(qp, id));
      const double norm = ws.normal_norm(id);
      if (!(ws.zv.head(n).norm() > settings_.dependence_tolerance * norm)) return false;
      ws.Append(qp, id, sign, equality, 0.0);
      return true;
    };
    // Equalities first (never dropped later), then the rest of the warm start.
    for (int id = 0; id < num_ids; ++id) {
      if (ws.state[id] != 0 || !ws.IsEquality(qp, id)) continue;
      const ActiveSide side = use_warm_start ? side_of(id) : ActiveSide::kInactive;
      const int sign = side == ActiveSide::kUpper ? -1 : 1;
      if (!try_add(id, sign, true) && side != ActiveSide::kInactive) {
        ++info.warm_start_dropped;
      }
    }
    if (!hot && use_warm_start) {
      for (int id = 0; id < num_ids; ++id) {
        const int sign = sign_of(side_of(id));
        if (sign == 0 || ws.state[id] != 0) continue;
        if (!std::isfinite(ws.Bound(qp, id, sign)) || !try_add(id, sign, false)) {
          ++info.warm_start_dropped;
        }
      }
    }
    // Dual feasibility: drop the most negative inequality multiplier until none is left.
    ws.ComputeMultipliers(qp);
    for (;;) {
      int worst = -1;
      double worst_value = -settings_.dual_tolerance;
      for (int k = 0; k < ws.q; ++k) {
        if (!ws.act_eq[k] && ws.u(k) < worst_value) {
          worst = k;
          worst_value = ws.u(k);
        }
      }
      if (worst < 0) break;
      ws.Remove(worst);
      ++info.warm_start_dropped;
      ws.ComputeMultipliers(qp);
    }
    for (int k = 0; k < ws.q; ++k) {
      if (!ws.act_eq[k]) ws.u(k) = std::max(ws.u(k), 0.0);
    }
    ws.v.head(n).noalias() = ws.MatMW().leftCols(ws.q) * ws.u.head(ws.q);
    ws.active_valid = true;

    // --- Main loop (Goldfarb-Idnani). ---
    bool restart = false;
    for (;;) {
      const double objective = 0.5 * ws.v.head(n).squaredNorm() - half_v0_norm2;
      info.dual_objective = objective;
      if (objective >= options.cutoff && cutoff_verified(-1, 0, 0.0)) {
        return stop_early(QpStatus::kCutoff, std::min(objective, verified_bound), {});
      }
      ws.ComputeX();
      if (!ws.x.head(n).allFinite()) {
        return fail(QpStatus::kNumericalError, "the iterate x is not finite");
      }
      // The most violated constraint; ties go to the lowest id.
      int p = -1;
      int p_sign = 0;
      double p_violation = tolerance;
      ws.ComputeAx(qp);
      for (int id = 0; id < num_ids; ++id) {
        if (ws.state[id] != 0 || ws.implied[id]) continue;
        const double value = id < m ? ws.Ax(id) : ws.x(id - m);
        const double below = ws.Bound(qp, id, 1) - value;
        const double above = value - ws.Bound(qp, id, -1);
        if (below > p_violation) {
          p = id;
          p_sign = 1;
          p_violation = below;
        } else if (above > p_violation) {
          p = id;
          p_sign = -1;
          p_violation = above;
        }
      }
      if (p < 0) break;  // Primal feasible and dual feasible: optimal.
      const bool p_equality = ws.IsEquality(qp, p);
      double slack = -p_violation;  // σ (nᵀx - b) < 0
      double u_p = 0.0;
      for (;;) {  // Steps toward adding p, dropping blockers.
        if (info.iterations >= settings_.max_iterations) {
          return stop_early(QpStatus::kIterationLimit,
                            0.5 * ws.v.head(n).squaredNorm() - half_v0_norm2 - u_p * slack,
                            "stopped at QpSettings::max_iterations = " +
                                std::to_string(settings_.max_iterations));
        }
        if (time_limit > 0.0 && SecondsSince(start) > time_limit) {
          return stop_early(QpStatus::kTimeLimit,
                            0.5 * ws.v.head(n).squaredNorm() - half_v0_norm2 - u_p * slack,
                            "stopped at the time limit of " + ToStringWithPrecision(time_limit) +
                                " s (QpSettings::time_limit_s, QpSolveOptions::time_limit_s)");
        }
        ++info.iterations;
        ws.Project(static_cast<double>(p_sign) * ws.Normal(qp, p));
        const double z_norm2 = ws.zv.head(n).squaredNorm();
        const bool dependent =
            ws.q >= n || !(std::sqrt(z_norm2) > settings_.dependence_tolerance * ws.normal_norm(p));
        const double full_step = dependent ? kInf : -slack / z_norm2;
        // Blocking: an inequality whose multiplier would reach zero first.
        double max_r = 0.0;
        for (int k = 0; k < ws.q; ++k) max_r = std::max(max_r, std::abs(ws.r(k)));
        const double r_floor = 1e-12 * std::max(1.0, max_r);
        int blocking = -1;
        double partial_step = kInf;
        for (int k = 0; k < ws.q; ++k) {
          if (ws.act_eq[k] || !(ws.r(k) > r_floor)) continue;
          const double step = ws.u(k) / ws.r(k);
          if (step < partial_step) {
            partial_step = step;
            blocking = k;
          }
        }
        if (dependent && blocking < 0) {
          // Farkas: σ_p n_p - Σ r_k σ_k n_k = 0 while σ_p b_p - Σ r_k σ_k b_k > 0, so the
          // weights λ = (1, -r) >= 0 on the inequalities prove infeasibility. If instead
          // σ_p b_p - Σ r_k σ_k b_k <= 0, p holds wherever the working set does: it is
          // implied, its violation at x is roundoff, and it is set aside (only while no
          // step with p has been taken, so that the dual iterate stays that of W).
          write_working_set();
          result->row_multipliers.setZero();
          result->bound_multipliers.setZero();
          const auto put = [&](int id, double lambda, int sign) {
            const double y = -lambda * sign;
            if (id < m) {
              result->row_multipliers(id) = y;
            } else {
              result->bound_multipliers(id - m) = y;
            }
          };
          put(p, 1.0, p_sign);
          for (int k = 0; k < ws.q; ++k) {
            // r_k <= r_floor here; a tiny positive one is roundoff and must not flip a side.
            const double lambda = ws.act_eq[k] ? -ws.r(k) : std::max(0.0, -ws.r(k));
            put(ws.act_id[k], lambda, ws.act_sign[k]);
          }
          const CertificateCheck check =
              ws.CheckCertificate(qp, p, result->row_multipliers, result->bound_multipliers,
                                  settings_.certificate_tolerance, nullptr);
          if (check == CertificateCheck::kNotSeparating && u_p == 0.0) {
            ws.MarkImplied(p, p_sign);
            break;
          }
          if (check != CertificateCheck::kValid) {
            ws.CheckCertificate(qp, p, result->row_multipliers, result->bound_multipliers,
                                settings_.certificate_tolerance, &verification_failure);
            verification_failure = "an infeasibility claim was rejected: " + verification_failure;
            restart = true;
            break;
          }
          result->x.setConstant(std::numeric_limits<double>::quiet_NaN());
          info.dual_objective = kInf;
          info.message =
              p < m ? "row " + std::to_string(p) : "bound of x(" + std::to_string(p - m) + ")";
          info.message += " cannot be satisfied together with the working set";
          ws.active_valid = false;
          return finish(QpStatus::kInfeasible);
        }
        const double step = std::min(full_step, partial_step);
        if (!std::isfinite(step)) {
          return fail(QpStatus::kNumericalError, "a step length is not finite");
        }
        if (!dependent) ws.v.head(n) += step * ws.zv.head(n);
        ws.u.head(ws.q) -= step * ws.r.head(ws.q);
        u_p += step;
        slack += step * z_norm2;
        if (partial_step < full_step) {
          ws.u(blocking) = 0.0;
          ws.Remove(blocking);
          ++info.constraints_dropped;
          const double dual = 0.5 * ws.v.head(n).squaredNorm() - half_v0_norm2 - u_p * slack;
          if (dual >= options.cutoff && cutoff_verified(p, p_sign, u_p)) {
            return stop_early(QpStatus::kCutoff, std::min(dual, verified_bound), {});
          }
          continue;
        }
        ws.Append(qp, p, p_sign, p_equality, u_p);
        ++info.constraints_added;
        break;
      }
      if (restart) break;
    }

    if (!restart) {
      // --- Optimal, once the KKT conditions are verified against the data. ---
      // On failure, two steps of iterative refinement on the final working set usually
      // recover the accuracy that the triangular solves with an ill-conditioned L lost.
      ws.tmp.head(n).noalias() = qp.H * ws.x.head(n);
      bool verified = ws.VerifySolution(qp, settings_.kkt_tolerance, settings_.primal_tolerance,
                                        settings_.dual_tolerance, &verification_failure);
      for (int refinement = 0; !verified && refinement < 2; ++refinement) {
        ws.RefineSolution(qp);
        verified = ws.VerifySolution(qp, settings_.kkt_tolerance, settings_.primal_tolerance,
                                     settings_.dual_tolerance, &verification_failure);
      }
      if (verified) {
        result->x = ws.x.head(n);
        write_working_set();
        result->objective = 0.5 * result->x.dot(ws.tmp.head(n)) + qp.f.dot(result->x);
        info.dual_objective = result->objective;
        if (result->objective >= options.cutoff) return finish(QpStatus::kCutoff);
        return finish(QpStatus::kSolved);
      }
      verification_failure = "an optimal point was rejected: " + verification_failure;
    }
    if (attempt >= 1) {
      return fail(QpStatus::kNumericalError,
                  verification_failure +
                      " (again after a cold restart); H or the rows are too ill-conditioned");
    }
  }
}

}  // namespace hmpc::mpc
