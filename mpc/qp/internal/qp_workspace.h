#pragma once

/// @file
/// The storage and the linear algebra of DenseQpSolver (dense_qp_solver.h):
/// the factors of H and of the working set, the cached L⁻¹ columns of the
/// constraints, and the checks of a claimed solution, certificate or bound.
/// Internal: included by dense_qp_solver.cc alone.

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hmpc/mpc/qp/dense_qp.h"

namespace hmpc::mpc::internal {

using MatrixMap = Eigen::Map<Eigen::MatrixXd>;
inline constexpr double kQpInf = std::numeric_limits<double>::infinity();

inline std::string ToStringWithPrecision(double value, int precision = 17) {
  std::ostringstream out;
  out.precision(precision);
  out << value;
  return out.str();
}

// What QpWorkspace::CheckCertificate found for the candidate Farkas vector of a violated
// constraint p that is linearly dependent on the working set.
enum class CertificateCheck {
  kValid,          // Aᵀy + z = 0 and a negative support value: p proves infeasibility.
  kNotInSpan,      // Aᵀy + z is not small: the dependence (or r) is wrong numerically.
  kNotSeparating,  // Aᵀy + z = 0 but the support value is not negative: p is implied by
                   // the working set (its "violation" is roundoff in x), not infeasible.
};

// All storage is allocated here, once, at the constructor's sizes; Solve() only
// makes Maps over it. Constraint ids: rows of A are 0..m-1, the bounds of x are m..m+n-1.
// A constraint in the working set is σ nᵀx >= σ b with σ = +1 (lower side) or -1 (upper).
// In the variables v = Lᵀx + L⁻¹f the QP is min ½‖v‖² s.t. σ mᵀv >= σ (b + mᵀv0), m = L⁻¹n,
// v0 = L⁻¹f; the working set's signed columns σ m form MW = Q R (Q not stored).
struct QpWorkspace {
  QpWorkspace(int max_n, int max_m)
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
    return std::isfinite(bound) ? bound : -kQpInf;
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

}  // namespace hmpc::mpc::internal
