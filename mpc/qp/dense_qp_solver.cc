#include "hmpc/mpc/qp/dense_qp_solver.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>
#include <string>
#include <utility>

#include "hmpc/geometry/contract.h"
#include "hmpc/mpc/qp/internal/qp_workspace.h"

namespace hmpc::mpc {
namespace {

using Clock = std::chrono::steady_clock;
using internal::CertificateCheck;
using internal::MatrixMap;
using internal::ToStringWithPrecision;
constexpr double kInf = std::numeric_limits<double>::infinity();

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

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

DenseQpSolver::DenseQpSolver(int max_variables, int max_constraints, QpSettings settings)
    : max_variables_(max_variables), max_constraints_(max_constraints) {
  HMPC_THROW_UNLESS(max_variables >= 0, "max_variables = " + std::to_string(max_variables));
  HMPC_THROW_UNLESS(max_constraints >= 0, "max_constraints = " + std::to_string(max_constraints));
  set_settings(settings);
  workspace_ = std::make_unique<internal::QpWorkspace>(max_variables, max_constraints);
}

DenseQpSolver::~DenseQpSolver() = default;
DenseQpSolver::DenseQpSolver(DenseQpSolver&&) noexcept = default;
DenseQpSolver& DenseQpSolver::operator=(DenseQpSolver&&) noexcept = default;

void DenseQpSolver::set_settings(const QpSettings& settings) {
  const std::optional<std::string> error = settings.Validate();
  HMPC_THROW_UNLESS(!error.has_value(), *error);
  settings_ = settings;
}

namespace {

// One call of DenseQpSolver::Solve() (the method of dense_qp_solver.h), its
// steps as members: the data checks, the factorizations, the starting working
// set, the main loop, a constraint's addition, and the verified return.
class ActiveSetSolve {
 public:
  ActiveSetSolve(const DenseQp& qp, const WorkingSet& warm_start, const QpSolveOptions& options,
                 const QpSettings& settings, internal::QpWorkspace* ws, QpResult* result,
                 Clock::time_point start)
      : qp_(qp),
        warm_start_(warm_start),
        options_(options),
        settings_(settings),
        ws_(*ws),
        result_(*result),
        info_(result->info),
        start_(start),
        n_(qp.num_variables()),
        m_(qp.num_constraints()),
        num_ids_(n_ + m_) {}

  QpStatus Run() {
    ResetResult();
    if (std::optional<QpStatus> invalid = CheckData()) return *invalid;
    if (std::optional<QpStatus> non_convex = Factor()) return *non_convex;
    // Every kSolved, kInfeasible and kCutoff is verified against the data before it is
    // returned. A failed verification restarts once from a cold working set (a fresh
    // factorization of W); a second failure is a kNumericalError.
    for (int attempt = 0;; ++attempt) {
      ws_.ForgetImplied();
      if (attempt > 0) ClearWorkingSet();
      StartWorkingSet(/*use_warm_start=*/attempt == 0);
      restart_ = false;
      if (std::optional<QpStatus> status = Iterate()) return *status;
      if (!restart_) {
        if (std::optional<QpStatus> status = ReturnOptimal()) return *status;
        verification_failure_ = "an optimal point was rejected: " + verification_failure_;
      }
      if (attempt >= 1) {
        return Fail(QpStatus::kNumericalError,
                    verification_failure_ +
                        " (again after a cold restart); H or the rows are too ill-conditioned");
      }
    }
  }

 private:
  void ResetResult() {
    info_.iterations = 0;
    info_.constraints_added = 0;
    info_.constraints_dropped = 0;
    info_.warm_start_dropped = 0;
    info_.working_set_size = 0;
    info_.factorization_reused = false;
    info_.dual_objective = -kInf;
    info_.message.clear();
    result_.x.resize(n_);
    result_.row_multipliers.resize(m_);
    result_.bound_multipliers.resize(n_);
    result_.working_set.rows.assign(m_, ActiveSide::kInactive);
    result_.working_set.bounds.assign(n_, ActiveSide::kInactive);
    result_.objective = std::numeric_limits<double>::quiet_NaN();
  }

  QpStatus Finish(QpStatus status) {
    result_.status = status;
    info_.solve_time_s = SecondsSince(start_);
    return status;
  }

  QpStatus Fail(QpStatus status, std::string message) {
    ws_.active_valid = false;
    result_.x.setConstant(std::numeric_limits<double>::quiet_NaN());
    result_.row_multipliers.setZero();
    result_.bound_multipliers.setZero();
    info_.message = std::move(message);
    return Finish(status);
  }

  // Bad values and options: kInvalidInput. H and A were checked by the solve that
  // factored them (matrices_unchanged).
  std::optional<QpStatus> CheckData() {
    if (std::optional<std::string> error =
            options_.matrices_unchanged ? FindVectorDataError(qp_) : FindDataError(qp_)) {
      return Fail(QpStatus::kInvalidInput, std::move(*error));
    }
    if (std::isnan(options_.cutoff)) {
      return Fail(QpStatus::kInvalidInput, "QpSolveOptions::cutoff is NaN");
    }
    if (!(options_.time_limit_s >= 0.0)) {
      return Fail(QpStatus::kInvalidInput, "QpSolveOptions::time_limit_s must be >= 0");
    }
    // The sooner of the two limits; 0 = none.
    time_limit_ = settings_.time_limit_s > 0.0 && options_.time_limit_s > 0.0
                      ? std::min(settings_.time_limit_s, options_.time_limit_s)
                      : std::max(settings_.time_limit_s, options_.time_limit_s);
    return std::nullopt;
  }

  // The Cholesky of H and the L⁻¹ columns, reused when H (and A) are unchanged;
  // kNonConvex if H is not positive definite.
  std::optional<QpStatus> Factor() {
    const int n = n_, m = m_;
    ws_.n = n;
    ws_.m = m;
    bool same_h = ws_.factored_n == n;
    if (same_h && !options_.matrices_unchanged) {
      same_h = Eigen::Map<const Eigen::VectorXd>(qp_.H.data(), n * n) == ws_.H.head(n * n);
    }
    if (!same_h) {
      ws_.factored_n = -1;
      ws_.factored_m = -1;
      ws_.active_valid = false;
      ws_.H.head(n * n) = Eigen::Map<const Eigen::VectorXd>(qp_.H.data(), n * n);
      if (!ws_.Factor(qp_.H, settings_.hessian_pivot_tolerance)) {
        return Fail(QpStatus::kNonConvex,
                    "H is not positive definite: a Cholesky pivot of its lower triangle is <= "
                    "hessian_pivot_tolerance * H_jj");
      }
      ws_.factored_n = n;
    }
    bool same_a = same_h && ws_.factored_m == m;
    if (same_a && !options_.matrices_unchanged) {
      same_a = Eigen::Map<const Eigen::VectorXd>(qp_.A.data(), n * m) == ws_.A.head(n * m);
    }
    if (!same_h) ws_.ForgetNormals(0, m + n);
    if (!same_a) {
      ws_.active_valid = false;
      ws_.A.head(n * m) = Eigen::Map<const Eigen::VectorXd>(qp_.A.data(), n * m);
      ws_.ForgetNormals(0, m + n);  // bound columns move with m, too
      ws_.factored_m = m;
    }
    info_.factorization_reused = same_h;
    ws_.FindLiveRows(qp_);
    ws_.v0.head(n) = qp_.f;
    ws_.MatL().triangularView<Eigen::Lower>().solveInPlace(ws_.v0.head(n));
    half_v0_norm2_ = 0.5 * ws_.v0.head(n).squaredNorm();
    return std::nullopt;
  }

  [[nodiscard]] ActiveSide SideOf(int id) const {
    if (id < m_) return warm_start_.rows.empty() ? ActiveSide::kInactive : warm_start_.rows[id];
    return warm_start_.bounds.empty() ? ActiveSide::kInactive : warm_start_.bounds[id - m_];
  }
  static int SignOf(ActiveSide side) {
    return side == ActiveSide::kLower ? 1 : (side == ActiveSide::kUpper ? -1 : 0);
  }
  // ½‖v‖² − ½‖v0‖², the dual objective of the working set, less u_p·slack while p
  // is being added.
  [[nodiscard]] double DualObjective(double u_p = 0.0, double slack = 0.0) const {
    return 0.5 * ws_.v.head(n_).squaredNorm() - half_v0_norm2_ - u_p * slack;
  }

  void ClearWorkingSet() {
    ws_.q = 0;
    std::fill(ws_.state.begin(), ws_.state.begin() + num_ids_, static_cast<signed char>(0));
  }

  // Adds constraint `id` at `sign` unless the working set is full or its normal is
  // dependent on the members'; false then.
  bool TryAdd(int id, int sign, bool equality) {
    if (ws_.q >= n_) return false;
    ws_.Project(static_cast<double>(sign) * ws_.Normal(qp_, id));
    const double norm = ws_.normal_norm(id);
    if (!(ws_.zv.head(n_).norm() > settings_.dependence_tolerance * norm)) return false;
    ws_.Append(qp_, id, sign, equality, 0.0);
    return true;
  }

  // The working set the main loop starts from: the previous solve's, kept factored,
  // when it equals the warm start ("hot"); else the equalities and the warm start's
  // members, each added if independent; then members with a wrong-sign multiplier
  // dropped, so that the start is dual feasible.
  void StartWorkingSet(bool use_warm_start) {
    bool hot = use_warm_start && ws_.active_valid;
    for (int id = 0; hot && id < num_ids_; ++id) hot = ws_.state[id] == SignOf(SideOf(id));
    if (!hot) ClearWorkingSet();
    // Members whose side went infinite leave; equality flags follow the current data.
    for (int k = ws_.q - 1; k >= 0; --k) {
      if (!std::isfinite(ws_.Bound(qp_, ws_.act_id[k], ws_.act_sign[k]))) {
        ws_.Remove(k);
        ++info_.warm_start_dropped;
      } else {
        ws_.act_eq[k] = ws_.IsEquality(qp_, ws_.act_id[k]) ? 1 : 0;
      }
    }
    // Equalities first (never dropped later), then the rest of the warm start.
    for (int id = 0; id < num_ids_; ++id) {
      if (ws_.state[id] != 0 || !ws_.IsEquality(qp_, id)) continue;
      const ActiveSide side = use_warm_start ? SideOf(id) : ActiveSide::kInactive;
      const int sign = side == ActiveSide::kUpper ? -1 : 1;
      if (!TryAdd(id, sign, true) && side != ActiveSide::kInactive) ++info_.warm_start_dropped;
    }
    if (!hot && use_warm_start) {
      for (int id = 0; id < num_ids_; ++id) {
        const int sign = SignOf(SideOf(id));
        if (sign == 0 || ws_.state[id] != 0) continue;
        if (!std::isfinite(ws_.Bound(qp_, id, sign)) || !TryAdd(id, sign, false)) {
          ++info_.warm_start_dropped;
        }
      }
    }
    // Dual feasibility: drop the most negative inequality multiplier until none is left.
    ws_.ComputeMultipliers(qp_);
    for (;;) {
      int worst = -1;
      double worst_value = -settings_.dual_tolerance;
      for (int k = 0; k < ws_.q; ++k) {
        if (!ws_.act_eq[k] && ws_.u(k) < worst_value) {
          worst = k;
          worst_value = ws_.u(k);
        }
      }
      if (worst < 0) break;
      ws_.Remove(worst);
      ++info_.warm_start_dropped;
      ws_.ComputeMultipliers(qp_);
    }
    for (int k = 0; k < ws_.q; ++k) {
      if (!ws_.act_eq[k]) ws_.u(k) = std::max(ws_.u(k), 0.0);
    }
    ws_.v.head(n_).noalias() = ws_.MatMW().leftCols(ws_.q) * ws_.u.head(ws_.q);
    ws_.active_valid = true;
  }

  // The most violated constraint at x: (id, σ, violation), id −1 if none exceeds the
  // primal tolerance; ties go to the lowest id.
  struct Violated {
    int id = -1;
    int sign = 0;
    double amount = 0.0;
  };
  Violated MostViolated() {
    Violated worst{-1, 0, settings_.primal_tolerance};
    ws_.ComputeAx(qp_);
    for (int id = 0; id < num_ids_; ++id) {
      if (ws_.state[id] != 0 || ws_.implied[id]) continue;
      const double value = id < m_ ? ws_.Ax(id) : ws_.x(id - m_);
      const double below = ws_.Bound(qp_, id, 1) - value;
      const double above = value - ws_.Bound(qp_, id, -1);
      if (below > worst.amount) {
        worst = {id, 1, below};
      } else if (above > worst.amount) {
        worst = {id, -1, above};
      }
    }
    return worst;
  }

  // The main loop (Goldfarb-Idnani): add the most violated constraint until none is.
  // Returns a status to end with, or nullopt at an optimal candidate (x primal and dual
  // feasible) or for a restart (restart_).
  std::optional<QpStatus> Iterate() {
    for (;;) {
      const double objective = DualObjective();
      info_.dual_objective = objective;
      if (objective >= options_.cutoff && CutoffVerified(-1, 0, 0.0)) {
        return StopEarly(QpStatus::kCutoff, std::min(objective, verified_bound_), {});
      }
      ws_.ComputeX();
      if (!ws_.x.head(n_).allFinite()) {
        return Fail(QpStatus::kNumericalError, "the iterate x is not finite");
      }
      const Violated p = MostViolated();
      if (p.id < 0) return std::nullopt;  // primal feasible and dual feasible: optimal
      if (std::optional<QpStatus> status = Add(p)) return status;
      if (restart_) return std::nullopt;
    }
  }

  // Steps toward adding the violated constraint p, dropping blocking members, until p
  // joins the working set, is found implied by it (set aside) or proves infeasibility.
  // Returns a status to end with, or nullopt to go on (restart_ if a claim failed).
  std::optional<QpStatus> Add(const Violated& p) {
    const int n = n_;
    const bool p_equality = ws_.IsEquality(qp_, p.id);
    double slack = -p.amount;  // σ (nᵀx - b) < 0
    double u_p = 0.0;
    for (;;) {
      if (info_.iterations >= settings_.max_iterations) {
        return StopEarly(
            QpStatus::kIterationLimit, DualObjective(u_p, slack),
            "stopped at QpSettings::max_iterations = " + std::to_string(settings_.max_iterations));
      }
      if (time_limit_ > 0.0 && SecondsSince(start_) > time_limit_) {
        return StopEarly(QpStatus::kTimeLimit, DualObjective(u_p, slack),
                         "stopped at the time limit of " + ToStringWithPrecision(time_limit_) +
                             " s (QpSettings::time_limit_s, QpSolveOptions::time_limit_s)");
      }
      ++info_.iterations;
      ws_.Project(static_cast<double>(p.sign) * ws_.Normal(qp_, p.id));
      const double z_norm2 = ws_.zv.head(n).squaredNorm();
      const bool dependent = ws_.q >= n || !(std::sqrt(z_norm2) > settings_.dependence_tolerance *
                                                                      ws_.normal_norm(p.id));
      const double full_step = dependent ? kInf : -slack / z_norm2;
      // Blocking: an inequality whose multiplier would reach zero first.
      double max_r = 0.0;
      for (int k = 0; k < ws_.q; ++k) max_r = std::max(max_r, std::abs(ws_.r(k)));
      const double r_floor = 1e-12 * std::max(1.0, max_r);
      int blocking = -1;
      double partial_step = kInf;
      for (int k = 0; k < ws_.q; ++k) {
        if (ws_.act_eq[k] || !(ws_.r(k) > r_floor)) continue;
        const double step = ws_.u(k) / ws_.r(k);
        if (step < partial_step) {
          partial_step = step;
          blocking = k;
        }
      }
      if (dependent && blocking < 0) return DependentWithoutBlocker(p, u_p);
      const double step = std::min(full_step, partial_step);
      if (!std::isfinite(step)) {
        return Fail(QpStatus::kNumericalError, "a step length is not finite");
      }
      if (!dependent) ws_.v.head(n) += step * ws_.zv.head(n);
      ws_.u.head(ws_.q) -= step * ws_.r.head(ws_.q);
      u_p += step;
      slack += step * z_norm2;
      if (partial_step < full_step) {
        ws_.u(blocking) = 0.0;
        ws_.Remove(blocking);
        ++info_.constraints_dropped;
        const double dual = DualObjective(u_p, slack);
        if (dual >= options_.cutoff && CutoffVerified(p.id, p.sign, u_p)) {
          return StopEarly(QpStatus::kCutoff, std::min(dual, verified_bound_), {});
        }
        continue;
      }
      ws_.Append(qp_, p.id, p.sign, p_equality, u_p);
      ++info_.constraints_added;
      return std::nullopt;
    }
  }

  // p is dependent on the working set and nothing blocks. Farkas: σ_p n_p − Σ r_k σ_k n_k
  // = 0 while σ_p b_p − Σ r_k σ_k b_k > 0, so the weights λ = (1, −r) >= 0 on the
  // inequalities prove infeasibility. If instead σ_p b_p − Σ r_k σ_k b_k <= 0, p holds
  // wherever the working set does: it is implied, its violation at x is roundoff, and it
  // is set aside (only while no step with p has been taken, so that the dual iterate
  // stays that of W). A certificate that fails its check asks for a restart.
  std::optional<QpStatus> DependentWithoutBlocker(const Violated& p, double u_p) {
    WriteWorkingSet();
    result_.row_multipliers.setZero();
    result_.bound_multipliers.setZero();
    const auto put = [&](int id, double lambda, int sign) {
      const double y = -lambda * sign;
      if (id < m_) {
        result_.row_multipliers(id) = y;
      } else {
        result_.bound_multipliers(id - m_) = y;
      }
    };
    put(p.id, 1.0, p.sign);
    for (int k = 0; k < ws_.q; ++k) {
      // r_k is at most Add()'s roundoff floor here; a tiny positive one must not flip a side.
      const double lambda = ws_.act_eq[k] ? -ws_.r(k) : std::max(0.0, -ws_.r(k));
      put(ws_.act_id[k], lambda, ws_.act_sign[k]);
    }
    const CertificateCheck check =
        ws_.CheckCertificate(qp_, p.id, result_.row_multipliers, result_.bound_multipliers,
                             settings_.certificate_tolerance, nullptr);
    if (check == CertificateCheck::kNotSeparating && u_p == 0.0) {
      ws_.MarkImplied(p.id, p.sign);
      return std::nullopt;
    }
    if (check != CertificateCheck::kValid) {
      ws_.CheckCertificate(qp_, p.id, result_.row_multipliers, result_.bound_multipliers,
                           settings_.certificate_tolerance, &verification_failure_);
      verification_failure_ = "an infeasibility claim was rejected: " + verification_failure_;
      restart_ = true;
      return std::nullopt;
    }
    result_.x.setConstant(std::numeric_limits<double>::quiet_NaN());
    info_.dual_objective = kInf;
    info_.message =
        p.id < m_ ? "row " + std::to_string(p.id) : "bound of x(" + std::to_string(p.id - m_) + ")";
    info_.message += " cannot be satisfied together with the working set";
    ws_.active_valid = false;
    return Finish(QpStatus::kInfeasible);
  }

  // Optimal, once the KKT conditions are verified against the data; nullopt if they
  // are not (verification_failure_ says why). On failure, two steps of iterative
  // refinement on the final working set usually recover the accuracy that the
  // triangular solves with an ill-conditioned L lost.
  std::optional<QpStatus> ReturnOptimal() {
    const int n = n_;
    ws_.tmp.head(n).noalias() = qp_.H * ws_.x.head(n);
    bool verified = ws_.VerifySolution(qp_, settings_.kkt_tolerance, settings_.primal_tolerance,
                                       settings_.dual_tolerance, &verification_failure_);
    for (int refinement = 0; !verified && refinement < 2; ++refinement) {
      ws_.RefineSolution(qp_);
      verified = ws_.VerifySolution(qp_, settings_.kkt_tolerance, settings_.primal_tolerance,
                                    settings_.dual_tolerance, &verification_failure_);
    }
    if (!verified) return std::nullopt;
    result_.x = ws_.x.head(n);
    WriteWorkingSet();
    result_.objective = 0.5 * result_.x.dot(ws_.tmp.head(n)) + qp_.f.dot(result_.x);
    info_.dual_objective = result_.objective;
    if (result_.objective >= options_.cutoff) return Finish(QpStatus::kCutoff);
    return Finish(QpStatus::kSolved);
  }

  void WriteWorkingSet() {
    info_.working_set_size = ws_.q;
    std::fill(result_.working_set.rows.begin(), result_.working_set.rows.end(),
              ActiveSide::kInactive);
    std::fill(result_.working_set.bounds.begin(), result_.working_set.bounds.end(),
              ActiveSide::kInactive);
    result_.row_multipliers.setZero();
    result_.bound_multipliers.setZero();
    for (int k = 0; k < ws_.q; ++k) {
      const int id = ws_.act_id[k];
      const ActiveSide side = ws_.act_sign[k] > 0 ? ActiveSide::kLower : ActiveSide::kUpper;
      const double y = -ws_.u(k) * ws_.act_sign[k];
      if (id < m_) {
        result_.working_set.rows[id] = side;
        result_.row_multipliers(id) = y;
      } else {
        result_.working_set.bounds[id - m_] = side;
        result_.bound_multipliers(id - m_) = y;
      }
    }
  }

  QpStatus StopEarly(QpStatus status, double dual_objective, std::string message) {
    ws_.ComputeX();
    result_.x = ws_.x.head(n_);
    WriteWorkingSet();
    result_.objective = dual_objective;
    info_.dual_objective = dual_objective;
    info_.message = std::move(message);
    return Finish(status);
  }

  // A cutoff is claimed only when the dual bound, recomputed from the data at the current
  // multipliers (QpWorkspace::VerifiedDualBound), reaches it as well; otherwise the solve
  // goes on, so roundoff in an ill-conditioned H cannot prune a node wrongly.
  bool CutoffVerified(int p, int p_sign, double u_p) {
    ws_.ComputeX();
    verified_bound_ = ws_.VerifiedDualBound(qp_, p, p_sign, u_p);
    return verified_bound_ >= options_.cutoff;
  }

  const DenseQp& qp_;
  const WorkingSet& warm_start_;
  const QpSolveOptions& options_;
  const QpSettings& settings_;
  internal::QpWorkspace& ws_;
  QpResult& result_;
  QpInfo& info_;
  const Clock::time_point start_;
  const int n_, m_, num_ids_;
  double time_limit_ = 0.0;  // the sooner of the settings' and the options' limit; 0 = none
  double half_v0_norm2_ = 0.0;
  double verified_bound_ = -kInf;
  bool restart_ = false;  // a claim failed its check: start again from cold
  std::string verification_failure_;
};

}  // namespace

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
  return ActiveSetSolve(qp, warm_start, options, settings_, workspace_.get(), result, start).Run();
}

}  // namespace hmpc::mpc
