#include "hmpc/mpc/miqp/internal/bnb_search.h"

#include <algorithm>
#include <string>

#include "hmpc/geometry/contract.h"

namespace hmpc::mpc::internal {

const BnbSettings& ValidatedSettings(const BnbSettings& settings) {
  const std::optional<std::string> error = settings.Validate();
  HMPC_THROW_UNLESS(!error, *error);
  return settings;
}

int CheckedSizes(const char* owner, int max_variables, int max_constraints, int max_binaries) {
  HMPC_THROW_UNLESS(max_variables >= 0 && max_constraints >= 0 && max_binaries >= 0 &&
                        max_binaries <= max_variables,
                    std::string(owner) + " sizes (max_variables " + std::to_string(max_variables) +
                        ", max_constraints " + std::to_string(max_constraints) + ", max_binaries " +
                        std::to_string(max_binaries) +
                        ") must be >= 0 with max_binaries <= max_variables");
  return max_variables;
}

void CheckFits(const char* owner, int n, int m, int nb, int max_variables, int max_constraints,
               int max_binaries) {
  HMPC_THROW_UNLESS(n <= max_variables && m <= max_constraints && nb <= max_binaries,
                    "problem has " + std::to_string(n) + " variables, " + std::to_string(m) +
                        " rows, " + std::to_string(nb) + " binaries; this " + owner + " holds " +
                        std::to_string(max_variables) + ", " + std::to_string(max_constraints) +
                        ", " + std::to_string(max_binaries));
}

void CheckHint(const BinaryHint& hint, int num_binaries) {
  if (!hint) return;
  HMPC_THROW_UNLESS(hint->size() == num_binaries,
                    "hint has " + std::to_string(hint->size()) + " entries; expected " +
                        std::to_string(num_binaries) + " (one per binary)");
  for (Eigen::Index k = 0; k < hint->size(); ++k) {
    HMPC_THROW_UNLESS(
        (*hint)[k] >= -1 && (*hint)[k] <= 1,
        "hint[" + std::to_string(k) + "] = " + std::to_string((*hint)[k]) + "; must be -1, 0 or 1");
  }
}

BnbSearch::BnbSearch(int max_variables, int max_rows, int open_capacity, int pool_capacity,
                     int decision_capacity, const BnbSettings& settings)
    : settings_(settings), qp_solver_(max_variables, max_rows, settings.qp) {
  open_.Reserve(open_capacity);
  warm_pool_.Reserve(pool_capacity, max_rows, max_variables);
  initial_.rows.reserve(static_cast<size_t>(max_rows));
  initial_.bounds.reserve(static_cast<size_t>(max_variables));
  decisions_.reserve(static_cast<size_t>(decision_capacity));
}

void BnbSearch::set_settings(const BnbSettings& settings) {
  qp_solver_.set_settings(settings.qp);
  settings_ = settings;
}

double BnbSearch::Elapsed() const {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
}

bool BnbSearch::TimeUp() const {
  return settings_.time_limit_s > 0.0 && Elapsed() >= settings_.time_limit_s;
}

void BnbSearch::ReportProgress(const BnbInfo& info) {
  const double elapsed = Elapsed();
  if (elapsed < next_progress_s_) return;
  next_progress_s_ = elapsed + settings_.progress_interval_s;
  settings_.progress({info.nodes_explored, info.qp_solves,
                      has_incumbent_ ? upper_bound_ : kInfinity, lower_seen_, elapsed});
}

void BnbSearch::Begin(double constant, BnbResult* result) {
  start_ = std::chrono::steady_clock::now();
  next_progress_s_ = settings_.progress_interval_s;
  result->status = BnbStatus::kNotSolved;
  std::vector<BnbTraceEvent> trace = std::move(result->info.trace);  // keeps its capacity
  trace.clear();
  result->info = BnbInfo{};
  result->info.trace = std::move(trace);
  lower_seen_ = -kInfinity;
  lower_traced_ = -kInfinity;
  has_incumbent_ = false;
  incumbent_is_hint_ = false;
  upper_bound_ = kInfinity;
  pruned_bound_ = kInfinity;
  matrices_factored_ = false;
  decisions_.clear();
  open_.Clear();
  warm_pool_.Clear();
  order_ = 0;
  root_slot_ = -1;
  has_initial_ = false;
  constant_ = constant;
}

Relaxation BnbSearch::Relax(const DenseQp& qp, const WorkingSet& warm_start, BnbResult* result) {
  if (QpBudgetSpent(result->info)) return Relaxation::kQpLimit;
  QpSolveOptions options;
  if (has_incumbent_) {
    options.cutoff = upper_bound_ - PruneTolerance(settings_, upper_bound_) - constant_;
  }
  options.matrices_unchanged = matrices_factored_;
  if (settings_.time_limit_s > 0.0) {  // the QP stops when the search must
    options.time_limit_s = std::max(settings_.time_limit_s - Elapsed(), 1e-9);
  }
  qp_solver_.Solve(qp, warm_start, options, &qp_result_);
  BnbInfo& info = result->info;
  ++info.qp_solves;
  info.qp_iterations += qp_result_.info.iterations;
  const bool stuck = qp_result_.status == QpStatus::kIterationLimit ||
                     qp_result_.status == QpStatus::kNumericalError;
  if (stuck && warm_start.num_active() > 0 && !QpBudgetSpent(info)) {
    // A warm start can lead the active-set method into a cycle of degenerate
    // steps that a cold start does not take (the seed's MLD, big-Ms near 1e5):
    // once, from cold, counted as a QP of its own.
    cold_start_.Clear();
    if (settings_.time_limit_s > 0.0) {
      options.time_limit_s = std::max(settings_.time_limit_s - Elapsed(), 1e-9);
    }
    qp_solver_.Solve(qp, cold_start_, options, &qp_result_);
    ++info.qp_solves;
    ++info.cold_restarts;
    info.qp_iterations += qp_result_.info.iterations;
  }
  switch (qp_result_.status) {
    case QpStatus::kSolved:
      matrices_factored_ = true;
      return Relaxation::kSolved;
    case QpStatus::kCutoff:
      matrices_factored_ = true;
      return Relaxation::kPruned;
    case QpStatus::kInfeasible:
      matrices_factored_ = true;
      return Relaxation::kInfeasible;
    case QpStatus::kTimeLimit:
      return Relaxation::kTimeLimit;
    case QpStatus::kNonConvex:
      failure_ = BnbStatus::kInvalidInput;
      info.message =
          "the relaxation's Hessian is not positive definite: H must be positive definite on "
          "the continuous variables; QP: " +
          qp_result_.info.message;
      return Relaxation::kFailed;
    case QpStatus::kInvalidInput:
      failure_ = BnbStatus::kInvalidInput;
      info.message = "relaxation QP: " + qp_result_.info.message;
      return Relaxation::kFailed;
    case QpStatus::kIterationLimit:
    case QpStatus::kNumericalError:
    case QpStatus::kNotSolved:
      failure_ = BnbStatus::kRelaxationFailed;
      info.message = "relaxation QP ended " + std::string(ToString(qp_result_.status)) + ": " +
                     qp_result_.info.message;
      return Relaxation::kFailed;
  }
  failure_ = BnbStatus::kRelaxationFailed;
  return Relaxation::kFailed;
}

bool BnbSearch::Beaten(double bound) const {
  return has_incumbent_ && bound >= upper_bound_ - PruneTolerance(settings_, upper_bound_);
}

void BnbSearch::AcceptIncumbent(double cost, bool from_hint, BnbResult* result) {
  BnbInfo& info = result->info;
  if (!has_incumbent_) {
    info.first_incumbent_qp_solves = info.qp_solves;
    info.first_incumbent_s = Elapsed();
    info.first_incumbent_objective = cost;
    info.first_incumbent_from_hint = from_hint;
  }
  upper_bound_ = cost;
  has_incumbent_ = true;
  incumbent_is_hint_ = from_hint;
  ++info.incumbent_updates;
  AddTraceEvent(result);
  if (settings_.node_selection == BnbNodeSelection::kBestBoundAfterDive) {
    open_.SwitchToBestBound();
  }
}

void BnbSearch::NoteBound(double bound, BnbResult* result) {
  if (!(bound > lower_seen_)) return;
  lower_seen_ = bound;
  const double scale =
      std::max(1.0, std::isfinite(upper_bound_) ? std::abs(upper_bound_) : std::abs(bound));
  if (!std::isfinite(lower_traced_) || bound - lower_traced_ > kTraceBoundStep * scale) {
    AddTraceEvent(result);
  }
}

void BnbSearch::AddTraceEvent(BnbResult* result) {
  lower_traced_ = lower_seen_;
  result->info.trace.push_back(
      {result->info.qp_solves, Elapsed(), has_incumbent_ ? upper_bound_ : kInfinity, lower_seen_});
}

void BnbSearch::PushChildren(const OpenNode& parent, double cost, int item, const int* choices,
                             int num_choices, const WorkingSet& warm_start) {
  const int slot = warm_pool_.Store(warm_start, num_choices);
  for (int c = num_choices - 1; c >= 0; --c) {  // the first choice on top of the stack
    decisions_.push_back({parent.decision, item, choices[c]});
    open_.Push({static_cast<int>(decisions_.size()) - 1, parent.depth + 1, slot, cost, order_++});
  }
}

int BnbSearch::AddDecision(const Decision& decision) {
  decisions_.push_back(decision);
  return static_cast<int>(decisions_.size()) - 1;
}

BnbStatus BnbSearch::Finish(BnbStatus status, BnbResult* result) {
  BnbInfo& info = result->info;
  double lower = -kInfinity;
  switch (status) {
    case BnbStatus::kOptimal:
      lower = std::min(upper_bound_, pruned_bound_);
      break;
    case BnbStatus::kInfeasible:
      lower = kInfinity;
      break;
    case BnbStatus::kFeasible:
    case BnbStatus::kLimitNoSolution:
    case BnbStatus::kRelaxationFailed:
      lower = std::min({upper_bound_, pruned_bound_, open_.MinBound()});
      break;
    case BnbStatus::kNotSolved:
    case BnbStatus::kInvalidInput:
      break;
  }
  info.upper_bound = has_incumbent_ ? upper_bound_ : kInfinity;
  info.lower_bound = lower;
  info.gap = RelativeGap(info.upper_bound, info.lower_bound);
  // The final event carries the final bound (never below the ones before:
  // every bound noted came from a node that the incumbent did not beat).
  lower_seen_ = std::max(lower_seen_, std::min(lower, upper_bound_));
  AddTraceEvent(result);
  for (const BnbTraceEvent& event : info.trace) {
    if (std::isfinite(event.incumbent) && std::isfinite(lower) &&
        event.incumbent - lower <= 0.01 * std::max(1.0, std::abs(event.incumbent))) {
      info.qp_solves_to_gap_1pct = event.qp_solves;
      break;
    }
  }
  info.incumbent_from_hint = has_incumbent_ && incumbent_is_hint_;
  const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start_;
  info.solve_time_s = elapsed.count();
  result->status = status;
  return status;
}

}  // namespace hmpc::mpc::internal
