#include "mpc/miqp/branch_and_bound.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "geometry/contract.h"

namespace hmpc::mpc {
namespace {

const BnbSettings& Validated(const BnbSettings& settings) {
  const std::optional<std::string> error = settings.Validate();
  HMPC_THROW_UNLESS(!error, *error);
  return settings;
}

int CheckedSizes(int max_variables, int max_constraints, int max_binaries) {
  HMPC_THROW_UNLESS(max_variables >= 0 && max_constraints >= 0 && max_binaries >= 0 &&
                        max_binaries <= max_variables,
                    "BranchAndBound sizes (max_variables " + std::to_string(max_variables) +
                        ", max_constraints " + std::to_string(max_constraints) + ", max_binaries " +
                        std::to_string(max_binaries) +
                        ") must be >= 0 with max_binaries <= max_variables");
  return max_variables;
}

}  // namespace

BranchAndBound::BranchAndBound(int max_variables, int max_constraints, int max_binaries,
                               BnbSettings settings)
    : max_variables_(CheckedSizes(max_variables, max_constraints, max_binaries)),
      max_constraints_(max_constraints),
      max_binaries_(max_binaries),
      settings_(Validated(settings)),
      qp_solver_(max_variables, max_constraints, settings_.qp) {
  open_.Reserve(max_binaries + 2);
  warm_pool_.Reserve(max_binaries + 2, max_constraints, max_variables);
  decisions_.reserve(static_cast<size_t>(std::min(2 * settings_.max_nodes + 2, 1 << 16)));
  binary_lower_.resize(max_binaries);
  binary_upper_.resize(max_binaries);
  incumbent_x_.resize(max_variables);
  scratch_.resize(max_variables);
  node_x_.resize(max_variables);
  hx_.resize(max_variables);
  polish_warm_.rows.reserve(static_cast<size_t>(max_constraints));
  polish_warm_.bounds.reserve(static_cast<size_t>(max_variables));
}

void BranchAndBound::set_settings(const BnbSettings& settings) {
  Validated(settings);
  qp_solver_.set_settings(settings.qp);
  settings_ = settings;
}

bool BranchAndBound::TimeUp() const {
  if (settings_.time_limit_s <= 0.0) return false;
  const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start_;
  return elapsed.count() >= settings_.time_limit_s;
}

void BranchAndBound::ApplyPath(const std::vector<int>& binary_indices, int decision) {
  for (size_t k = 0; k < binary_indices.size(); ++k) {
    const int i = binary_indices[k];
    qp_.x_lower[i] = binary_lower_[static_cast<Eigen::Index>(k)];
    qp_.x_upper[i] = binary_upper_[static_cast<Eigen::Index>(k)];
  }
  for (int d = decision; d >= 0; d = decisions_[static_cast<size_t>(d)].parent) {
    const internal::Decision& fix = decisions_[static_cast<size_t>(d)];
    const int i = binary_indices[static_cast<size_t>(fix.item)];
    qp_.x_lower[i] = fix.choice;
    qp_.x_upper[i] = fix.choice;
  }
}

BranchAndBound::Relaxation BranchAndBound::SolveRelaxation(const WorkingSet& warm_start,
                                                           BnbResult* result) {
  QpSolveOptions options;
  if (has_incumbent_) {
    options.cutoff = upper_bound_ - internal::PruneTolerance(settings_, upper_bound_) - constant_;
  }
  options.matrices_unchanged = matrices_factored_;
  qp_solver_.Solve(qp_, warm_start, options, &qp_result_);
  BnbInfo& info = result->info;
  ++info.qp_solves;
  info.qp_iterations += qp_result_.info.iterations;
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
          "the continuous variables (binaries get BnbSettings::binary_regularization); QP: " +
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

void BranchAndBound::OfferIncumbent(const Miqp& problem, bool from_hint, BnbResult* result) {
  scratch_ = qp_result_.x;
  for (const int i : problem.binary_indices) scratch_[i] = scratch_[i] >= 0.5 ? 1.0 : 0.0;
  // The original objective, without the temporary that Miqp::Objective() allocates.
  hx_.noalias() = problem.H * scratch_;
  const double cost = 0.5 * scratch_.dot(hx_) + problem.f.dot(scratch_) + problem.constant;
  if (!(cost < upper_bound_)) return;
  upper_bound_ = cost;
  incumbent_x_ = scratch_;
  has_incumbent_ = true;
  incumbent_is_hint_ = from_hint;
  ++result->info.incumbent_updates;
  if (settings_.node_selection == BnbNodeSelection::kBestBoundAfterDive) {
    open_.SwitchToBestBound();
  }
}

BnbStatus BranchAndBound::Solve(const Miqp& problem, const BinaryHint& hint, BnbResult* result) {
  HMPC_THROW_UNLESS(result != nullptr, "BranchAndBound::Solve: result is null");
  CheckShapes(problem);
  const int n = problem.num_variables();
  const int m = problem.num_constraints();
  const int nb = problem.num_binaries();
  HMPC_THROW_UNLESS(n <= max_variables_ && m <= max_constraints_ && nb <= max_binaries_,
                    "problem has " + std::to_string(n) + " variables, " + std::to_string(m) +
                        " rows, " + std::to_string(nb) + " binaries; this BranchAndBound holds " +
                        std::to_string(max_variables_) + ", " + std::to_string(max_constraints_) +
                        ", " + std::to_string(max_binaries_));
  if (hint) {
    HMPC_THROW_UNLESS(hint->size() == nb, "hint has " + std::to_string(hint->size()) +
                                              " entries; expected " + std::to_string(nb) +
                                              " (one per binary)");
    for (Eigen::Index k = 0; k < hint->size(); ++k) {
      HMPC_THROW_UNLESS((*hint)[k] >= -1 && (*hint)[k] <= 1,
                        "hint[" + std::to_string(k) + "] = " + std::to_string((*hint)[k]) +
                            "; must be -1, 0 or 1");
    }
  }
  start_ = std::chrono::steady_clock::now();
  result->status = BnbStatus::kNotSolved;
  result->info = BnbInfo{};
  BnbInfo& info = result->info;
  const std::vector<int>& binaries = problem.binary_indices;

  has_incumbent_ = false;
  incumbent_is_hint_ = false;
  upper_bound_ = kInfinity;
  pruned_bound_ = kInfinity;
  matrices_factored_ = false;
  decisions_.clear();
  open_.Clear();
  warm_pool_.Clear();
  constant_ = problem.constant;

  // Fills bounds, x and delta, and returns `status`. Only the failure paths allocate (message).
  const auto finish = [&](BnbStatus status) {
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
    info.gap = internal::RelativeGap(info.upper_bound, info.lower_bound);
    info.incumbent_from_hint = has_incumbent_ && incumbent_is_hint_;
    if (has_incumbent_ && status != BnbStatus::kInvalidInput) {
      result->x = incumbent_x_.head(n);
      result->delta.resize(nb);
      for (int k = 0; k < nb; ++k) {
        result->delta[k] = incumbent_x_[binaries[static_cast<size_t>(k)]] >= 0.5 ? 1 : 0;
      }
    } else {
      result->x.setConstant(n, std::numeric_limits<double>::quiet_NaN());
      result->delta.setConstant(nb, -1);
    }
    const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start_;
    info.solve_time_s = elapsed.count();
    result->status = status;
    return status;
  };

  if (std::optional<std::string> error = FindDataError(problem)) {
    info.message = *error;
    return finish(BnbStatus::kInvalidInput);
  }
  if (!internal::IsSymmetric(problem.H)) {
    info.message = "Miqp::H is not symmetric";
    return finish(BnbStatus::kInvalidInput);
  }

  // The relaxation: H and f regularized on the binaries (see the header), binaries'
  // bounds rounded inward to integers.
  qp_.H = problem.H;
  qp_.f = problem.f;
  qp_.A = problem.A;
  if (m == 0) qp_.A.resize(0, n);
  qp_.lower = problem.lower;
  qp_.upper = problem.upper;
  qp_.x_lower = problem.x_lower;
  qp_.x_upper = problem.x_upper;
  const double tol = settings_.integrality_tolerance;
  for (int k = 0; k < nb; ++k) {
    const int i = binaries[static_cast<size_t>(k)];
    // ε_i scaled by the binary's largest row coefficient (its big-M): the binary's
    // weight in the QP's H⁻¹ metric then stays comparable to its rows' other terms.
    const double scale = m > 0 ? problem.A.col(i).cwiseAbs().maxCoeff() : 0.0;
    const double epsilon = settings_.binary_regularization * std::max(1.0, scale * scale);
    if (problem.H(i, i) < 2.0 * epsilon) {
      qp_.H(i, i) += 2.0 * epsilon;
      qp_.f[i] -= epsilon;
    }
    const double lo = std::max(0.0, std::ceil(problem.x_lower[i] - tol));
    const double up = std::min(1.0, std::floor(problem.x_upper[i] + tol));
    if (lo > up) {
      info.message = "binary variable " + std::to_string(i) + " has no integer value in [" +
                     std::to_string(problem.x_lower[i]) + ", " +
                     std::to_string(problem.x_upper[i]) + "]";
      return finish(BnbStatus::kInfeasible);
    }
    binary_lower_[k] = lo;
    binary_upper_[k] = up;
  }

  long long order = 0;
  int root_slot = -1;
  const bool full_hint = hint && nb > 0 && (hint->array() >= 0).all();
  if (full_hint) {
    bool conflict = false;
    for (int k = 0; k < nb; ++k) {
      const double value = (*hint)[k];
      conflict = conflict || value < binary_lower_[k] || value > binary_upper_[k];
      const int i = binaries[static_cast<size_t>(k)];
      qp_.x_lower[i] = value;
      qp_.x_upper[i] = value;
    }
    if (!conflict) {
      cold_start_.Clear();
      switch (SolveRelaxation(cold_start_, result)) {
        case Relaxation::kSolved:
          info.hint_feasible = true;
          OfferIncumbent(problem, /*from_hint=*/true, result);
          root_slot = warm_pool_.Store(qp_result_.working_set, 1);
          break;
        case Relaxation::kPruned:  // no incumbent yet, so no cutoff: not reached
        case Relaxation::kInfeasible:
          break;
        case Relaxation::kTimeLimit:
          info.message = "time limit reached in the hint's QP";
          open_.Push({-1, 0, -1, -kInfinity, order++});
          return finish(BnbStatus::kLimitNoSolution);
        case Relaxation::kFailed:
          open_.Push({-1, 0, -1, -kInfinity, order++});
          return finish(failure_);
      }
    }
  }

  open_.Push({-1, 0, root_slot, -kInfinity, order++});
  const char* limit = nullptr;
  bool failed = false;
  while (!open_.empty()) {
    internal::OpenNode node = open_.Pop();
    if (has_incumbent_ &&
        node.bound >= upper_bound_ - internal::PruneTolerance(settings_, upper_bound_)) {
      ++info.nodes_pruned_by_bound;
      pruned_bound_ = std::min(pruned_bound_, node.bound);
      warm_pool_.Release(node.warm_slot);
      continue;
    }
    if (info.nodes_explored >= settings_.max_nodes || TimeUp()) {
      limit = info.nodes_explored >= settings_.max_nodes ? "node limit" : "time limit";
      open_.Push(node);
      break;
    }
    ApplyPath(binaries, node.decision);
    ++info.nodes_explored;
    info.max_depth = std::max(info.max_depth, node.depth);
    const Relaxation relaxation =
        SolveRelaxation(node.warm_slot >= 0 ? warm_pool_.Get(node.warm_slot) : cold_start_, result);
    warm_pool_.Release(node.warm_slot);
    node.warm_slot = -1;
    if (relaxation == Relaxation::kPruned) {
      ++info.nodes_pruned_by_bound;
      pruned_bound_ = std::min(pruned_bound_, qp_result_.objective + constant_);
      continue;
    }
    if (relaxation == Relaxation::kInfeasible) {
      ++info.nodes_infeasible;
      continue;
    }
    if (relaxation == Relaxation::kTimeLimit || relaxation == Relaxation::kFailed) {
      open_.Push(node);  // its bound still counts
      if (relaxation == Relaxation::kTimeLimit) {
        limit = "time limit";
      } else {
        failed = true;
      }
      break;
    }
    const double value = qp_result_.objective + constant_;
    if (has_incumbent_ &&
        value >= upper_bound_ - internal::PruneTolerance(settings_, upper_bound_)) {
      ++info.nodes_pruned_by_bound;
      pruned_bound_ = std::min(pruned_bound_, value);
      continue;
    }

    // The most fractional free binary; ties by the lowest position (strict >).
    int branch = -1;
    double most_fractional = tol;
    bool exactly_integral = true;
    for (int k = 0; k < nb; ++k) {
      const int i = binaries[static_cast<size_t>(k)];
      if (qp_.x_lower[i] == qp_.x_upper[i]) continue;
      const double v = qp_result_.x[i];
      const double fraction = std::abs(v - (v >= 0.5 ? 1.0 : 0.0));
      if (fraction != 0.0) exactly_integral = false;
      if (fraction > most_fractional) {
        most_fractional = fraction;
        branch = k;
      }
    }
    const WorkingSet* children_warm = &qp_result_.working_set;
    if (branch < 0 && !exactly_integral) {
      // Integral within the tolerance: polish with every binary fixed to its rounded value.
      node_x_ = qp_result_.x;
      polish_warm_.rows = qp_result_.working_set.rows;
      polish_warm_.bounds = qp_result_.working_set.bounds;
      for (int k = 0; k < nb; ++k) {
        const int i = binaries[static_cast<size_t>(k)];
        const double rounded = node_x_[i] >= 0.5 ? 1.0 : 0.0;
        qp_.x_lower[i] = rounded;
        qp_.x_upper[i] = rounded;
      }
      const Relaxation polished = SolveRelaxation(polish_warm_, result);
      if (polished == Relaxation::kSolved) {
        OfferIncumbent(problem, /*from_hint=*/false, result);
        continue;
      }
      if (polished == Relaxation::kPruned) continue;  // the node's best is no improvement
      if (polished == Relaxation::kTimeLimit || polished == Relaxation::kFailed) {
        node.bound = value;
        open_.Push(node);
        if (polished == Relaxation::kTimeLimit) {
          limit = "time limit";
        } else {
          failed = true;
        }
        break;
      }
      // Rounding made it infeasible: branch on the largest nonzero fraction after all.
      ApplyPath(binaries, node.decision);
      double largest = 0.0;
      for (int k = 0; k < nb; ++k) {
        const int i = binaries[static_cast<size_t>(k)];
        if (qp_.x_lower[i] == qp_.x_upper[i]) continue;
        const double v = node_x_[i];
        const double fraction = std::abs(v - (v >= 0.5 ? 1.0 : 0.0));
        if (fraction > largest) {
          largest = fraction;
          branch = k;
        }
      }
      if (branch < 0) {
        ++info.nodes_infeasible;
        continue;
      }
      qp_result_.x = node_x_;
      children_warm = &polish_warm_;
    } else if (branch < 0) {
      OfferIncumbent(problem, /*from_hint=*/false, result);
      continue;
    }

    const int i = binaries[static_cast<size_t>(branch)];
    int first = qp_result_.x[i] >= 0.5 ? 1 : 0;
    if (settings_.hint_child_first && !info.hint_feasible && hint && (*hint)[branch] >= 0) {
      first = (*hint)[branch];
    }
    const int slot = warm_pool_.Store(*children_warm, 2);
    for (const int choice : {1 - first, first}) {  // the preferred child on top of the stack
      decisions_.push_back({node.decision, branch, choice});
      open_.Push({static_cast<int>(decisions_.size()) - 1, node.depth + 1, slot, value, order++});
    }
  }

  if (failed) return finish(failure_);
  if (limit != nullptr) {
    info.message = std::string(limit) + " reached";
    return finish(has_incumbent_ ? BnbStatus::kFeasible : BnbStatus::kLimitNoSolution);
  }
  return finish(has_incumbent_ ? BnbStatus::kOptimal : BnbStatus::kInfeasible);
}

}  // namespace hmpc::mpc
