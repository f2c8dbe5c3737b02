#pragma once

/// @file
/// The search that BranchAndBound and FaceBranchAndBound share: the tree of
/// decisions and its open nodes, the incumbent's cost, the node relaxations with
/// the incumbent's cutoff and their accounting, the limits, and the final bounds.
/// What a node decides, how its QP is formed and how a relaxed node is expanded
/// are the owner's: Run() calls back for them. Not part of the API.

#include <algorithm>
#include <chrono>
#include <optional>
#include <string>
#include <vector>

#include "hmpc/mpc/miqp/bnb_types.h"
#include "hmpc/mpc/miqp/internal/bnb_tree.h"
#include "hmpc/mpc/qp/dense_qp.h"
#include "hmpc/mpc/qp/dense_qp_solver.h"

namespace hmpc::mpc::internal {

/// What a node relaxation ended in, as the search sees it.
enum class Relaxation {
  kSolved,      ///< Solved: qp_result() holds the relaxed point.
  kPruned,      ///< The cutoff proved the node no better than the incumbent.
  kInfeasible,  ///< No point satisfies the node's QP.
  kTimeLimit,   ///< The QP stopped at the time limit.
  kQpLimit,     ///< Not solved: the QP budget (BnbSettings::max_qp_solves) is spent.
  kFailed,      ///< The QP failed; failure() is the status to end with, info.message says why.
};

/// What the owner's expansion of a relaxed node asks the search to do next.
enum class Expansion {
  kNext,       ///< Done with the node (children pushed, incumbent offered, or closed).
  kTimeLimit,  ///< Stop at the time limit; the node stays open with its own cost as bound.
  kQpLimit,    ///< Stop: the QP budget is spent; the node stays open as for kTimeLimit.
  kFailed,     ///< Stop: a QP failed (see Relaxation::kFailed).
};

/// `settings`, if settings.Validate() holds. @throws std::invalid_argument otherwise.
const BnbSettings& ValidatedSettings(const BnbSettings& settings);
/// max_variables, if the three sizes are >= 0 with max_binaries <= max_variables.
/// @throws std::invalid_argument naming `owner` otherwise.
int CheckedSizes(const char* owner, int max_variables, int max_constraints, int max_binaries);
/// @throws std::invalid_argument naming `owner` if the problem's sizes exceed the solver's.
void CheckFits(const char* owner, int n, int m, int nb, int max_variables, int max_constraints,
               int max_binaries);
/// @throws std::invalid_argument unless `hint` is nullopt or has `num_binaries`
///         entries, each -1, 0 or 1.
void CheckHint(const BinaryHint& hint, int num_binaries);

class BnbSearch {
 public:
  /// Sizes: the largest QP (variables, rows), and the expected numbers of open
  /// nodes, parents with open children and decisions (reserved, may grow).
  BnbSearch(int max_variables, int max_rows, int open_capacity, int pool_capacity,
            int decision_capacity, const BnbSettings& settings);

  /// @pre settings.Validate() holds (the owner checks it, to name itself).
  void set_settings(const BnbSettings& settings);
  [[nodiscard]] const BnbSettings& settings() const { return settings_; }

  /// Starts a Solve(): the clock, an empty tree, no incumbent, result->info
  /// cleared. `constant` is the Miqp's objective constant (the QPs omit it).
  void Begin(double constant, BnbResult* result);
  /// Replaces the constant given to Begin() (before the first Relax()): the
  /// owner's QP may carry part of the objective as a constant, too.
  void set_constant(double constant) { constant_ = constant; }

  /// Solves `qp` from `warm_start` with the incumbent's cutoff and counts it;
  /// kQpLimit without solving once the QP budget is spent.
  /// @pre Within one Solve(), every qp has the H and A of the first (only
  ///      bounds change): after the first factorization they are not compared.
  Relaxation Relax(const DenseQp& qp, const WorkingSet& warm_start, BnbResult* result);
  [[nodiscard]] const QpResult& qp_result() const { return qp_result_; }
  /// The last relaxation's cost with the Miqp constant.
  [[nodiscard]] double RelaxedCost() const { return qp_result_.objective + constant_; }

  /// True iff an incumbent exists and `bound` cannot beat it by more than the
  /// pruning tolerance (bnb_types.h).
  [[nodiscard]] bool Beaten(double bound) const;
  /// True iff `cost` would be a better incumbent.
  [[nodiscard]] bool Improves(double cost) const { return cost < upper_bound_; }
  /// Records a better incumbent of cost `cost` (Improves(cost) must hold), and
  /// the first incumbent's work and a trace event in result->info.
  void AcceptIncumbent(double cost, bool from_hint, BnbResult* result);
  /// Notes a proven lower bound on the whole problem (the root's relaxation,
  /// the best open node); a trace event when it has risen enough (bnb_types.h).
  void NoteBound(double bound, BnbResult* result);
  [[nodiscard]] bool has_incumbent() const { return has_incumbent_; }

  /// A working set to start the first relaxation from (the hint's, else the
  /// root's) instead of a cold start; cleared by Begin(). Only the work changes.
  /// @pre Begin() was called for this Solve().
  void SetInitialWorkingSet(const WorkingSet& set) {
    initial_.rows = set.rows;
    initial_.bounds = set.bounds;
    has_initial_ = true;
  }

  /// Relaxes the QP of a full hint (the owner has fixed it in `qp`), cold. A
  /// feasible one goes to `offer` (which calls AcceptIncumbent) and its working
  /// set warm-starts the root. Returns the status to end with, if the hint's QP
  /// hit the time limit or failed; nullopt to go on with the search.
  template <typename Offer>
  std::optional<BnbStatus> TryHint(const DenseQp& qp, Offer&& offer, BnbResult* result);

  /// Runs the search from the root until the tree is exhausted or a limit or a
  /// failure stops it, and returns the status (bounds filled by Finish()).
  ///  * apply_path(decision): form the QP of the node whose path ends at
  ///    `decision` (-1: the root) in `qp`; return false if the decisions
  ///    alone make the node infeasible (no QP is solved for it).
  ///  * expand(node, cost): the node's relaxation (qp_result(), cost with the
  ///    constant) is not pruned: branch with PushChildren(), offer an incumbent,
  ///    or close it; return what to do next.
  template <typename ApplyPath, typename Expand>
  BnbStatus Run(const DenseQp& qp, ApplyPath&& apply_path, Expand&& expand, BnbResult* result);

  /// Opens one child of `parent` per entry of `choices` (item takes that
  /// choice), all with bound `cost` and warm-started from `warm_start`; the
  /// first entry comes out first in depth-first order.
  void PushChildren(const OpenNode& parent, double cost, int item, const int* choices,
                    int num_choices, const WorkingSet& warm_start);

  /// Fills result->status and info's bounds, gap and time for `status`
  /// (x and delta are the owner's); returns status.
  BnbStatus Finish(BnbStatus status, BnbResult* result);

  /// The chain of decisions of every node created in this Solve().
  [[nodiscard]] const std::vector<Decision>& decisions() const { return decisions_; }
  /// Appends a decision (the hint's path); returns its index.
  int AddDecision(const Decision& decision);
  /// Forgets every decision (after the hint's path).
  void ClearDecisions() { decisions_.clear(); }

 private:
  [[nodiscard]] bool TimeUp() const;
  /// Calls settings_.progress if an interval has passed since the last call.
  void ReportProgress(const BnbInfo& info);
  [[nodiscard]] bool QpBudgetSpent(const BnbInfo& info) const {
    return settings_.max_qp_solves > 0 && info.qp_solves >= settings_.max_qp_solves;
  }
  [[nodiscard]] double Elapsed() const;
  /// The search's own storage, open nodes, decisions and stored working sets,
  /// holds more than settings_.max_search_bytes (BnbSettings).
  [[nodiscard]] bool MemorySpent() const {
    return settings_.max_search_bytes > 0 &&
           open_.bytes() + decisions_.size() * sizeof(Decision) + warm_pool_.bytes() >
               settings_.max_search_bytes;
  }
  void AddTraceEvent(BnbResult* result);

  BnbSettings settings_;
  DenseQpSolver qp_solver_;
  QpResult qp_result_;
  WorkingSet cold_start_;
  WorkingSet initial_;  // SetInitialWorkingSet()
  bool has_initial_ = false;
  std::vector<Decision> decisions_;
  OpenNodeSet open_;
  WorkingSetPool warm_pool_;
  long long order_ = 0;                               // creation counter of open nodes
  int root_slot_ = -1;                                // the hint's working set for the root, or -1
  BnbStatus failure_ = BnbStatus::kRelaxationFailed;  // status of the last kFailed relaxation
  double constant_ = 0.0;
  double upper_bound_ = kInfinity;
  double pruned_bound_ = kInfinity;   // smallest bound of a node pruned by the incumbent
  double lower_seen_ = -kInfinity;    // largest bound passed to NoteBound()
  double lower_traced_ = -kInfinity;  // the bound of the last trace event
  bool matrices_factored_ = false;
  bool has_incumbent_ = false;
  bool incumbent_is_hint_ = false;
  std::chrono::steady_clock::time_point start_;
  double next_progress_s_ = 0.0;  // Elapsed() of the next progress report
};

template <typename Offer>
std::optional<BnbStatus> BnbSearch::TryHint(const DenseQp& qp, Offer&& offer, BnbResult* result) {
  cold_start_.Clear();
  switch (Relax(qp, has_initial_ ? initial_ : cold_start_, result)) {
    case Relaxation::kSolved:
      result->info.hint_feasible = true;
      offer();
      root_slot_ = warm_pool_.Store(qp_result_.working_set, 1);
      return std::nullopt;
    case Relaxation::kPruned:  // no incumbent yet, so no cutoff: not reached
    case Relaxation::kInfeasible:
      return std::nullopt;
    case Relaxation::kTimeLimit:
    case Relaxation::kQpLimit:
      result->info.message = qp_result_.status == QpStatus::kTimeLimit
                                 ? "time limit reached in the hint's QP"
                                 : "QP limit reached before the hint's QP";
      open_.Push({-1, 0, -1, -kInfinity, order_++});
      return Finish(BnbStatus::kLimitNoSolution, result);
    case Relaxation::kFailed:
      open_.Push({-1, 0, -1, -kInfinity, order_++});
      return Finish(failure_, result);
  }
  return Finish(BnbStatus::kRelaxationFailed, result);
}

template <typename ApplyPath, typename Expand>
BnbStatus BnbSearch::Run(const DenseQp& qp, ApplyPath&& apply_path, Expand&& expand,
                         BnbResult* result) {
  BnbInfo& info = result->info;
  if (root_slot_ < 0 && has_initial_) root_slot_ = warm_pool_.Store(initial_, 1);
  open_.Push({-1, 0, root_slot_, -kInfinity, order_++});
  root_slot_ = -1;
  const char* limit = nullptr;
  bool failed = false;
  while (!open_.empty()) {
    OpenNode node = open_.Pop();
    if (Beaten(node.bound)) {
      ++info.nodes_pruned_by_bound;
      pruned_bound_ = std::min(pruned_bound_, node.bound);
      warm_pool_.Release(node.warm_slot);
      continue;
    }
    if (open_.best_bound()) NoteBound(node.bound, result);  // the smallest open bound
    if (settings_.progress) ReportProgress(info);
    if (info.nodes_explored >= settings_.max_nodes || QpBudgetSpent(info) || TimeUp() ||
        MemorySpent()) {
      limit = info.nodes_explored >= settings_.max_nodes ? "node limit"
              : QpBudgetSpent(info)                      ? "QP limit"
              : MemorySpent()                            ? "memory limit"
                                                         : "time limit";
      open_.Push(node);
      break;
    }
    const bool has_relaxation = apply_path(node.decision);
    ++info.nodes_explored;
    info.max_depth = std::max(info.max_depth, node.depth);
    if (!has_relaxation) {
      ++info.nodes_infeasible;
      warm_pool_.Release(node.warm_slot);
      continue;
    }
    const Relaxation relaxation =
        Relax(qp, node.warm_slot >= 0 ? warm_pool_.Get(node.warm_slot) : cold_start_, result);
    warm_pool_.Release(node.warm_slot);
    node.warm_slot = -1;
    if (relaxation == Relaxation::kPruned) {
      ++info.nodes_pruned_by_bound;
      pruned_bound_ = std::min(pruned_bound_, RelaxedCost());
      continue;
    }
    if (relaxation == Relaxation::kInfeasible) {
      ++info.nodes_infeasible;
      continue;
    }
    if (relaxation == Relaxation::kTimeLimit || relaxation == Relaxation::kQpLimit ||
        relaxation == Relaxation::kFailed) {
      if (relaxation == Relaxation::kQpLimit) --info.nodes_explored;  // it was not relaxed
      open_.Push(node);                                               // its bound still counts
      if (relaxation == Relaxation::kTimeLimit) limit = "time limit";
      if (relaxation == Relaxation::kQpLimit) limit = "QP limit";
      failed = relaxation == Relaxation::kFailed;
      break;
    }
    const double cost = RelaxedCost();
    if (Beaten(cost)) {
      ++info.nodes_pruned_by_bound;
      pruned_bound_ = std::min(pruned_bound_, cost);
      continue;
    }
    if (node.depth == 0) NoteBound(cost, result);  // every node costs at least the root
    const Expansion next = expand(static_cast<const OpenNode&>(node), cost);
    if (next != Expansion::kNext) {
      node.bound = cost;
      open_.Push(node);
      if (next == Expansion::kTimeLimit) limit = "time limit";
      if (next == Expansion::kQpLimit) limit = "QP limit";
      failed = next == Expansion::kFailed;
      break;
    }
  }
  if (failed) return Finish(failure_, result);
  if (limit != nullptr) {
    info.message = std::string(limit) + " reached";
    return Finish(has_incumbent_ ? BnbStatus::kFeasible : BnbStatus::kLimitNoSolution, result);
  }
  return Finish(has_incumbent_ ? BnbStatus::kOptimal : BnbStatus::kInfeasible, result);
}

}  // namespace hmpc::mpc::internal
