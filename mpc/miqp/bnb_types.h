#pragma once

/// @file
/// Settings, status, info and result of the branch-and-bound solvers
/// (BranchAndBound on a Miqp, FaceBranchAndBound on an avoid-encoded Miqp).
///
/// Bounds. upper_bound is the cost of the incumbent (the best integer-feasible
/// point found, evaluated with the original objective of the Miqp, constant
/// included). lower_bound is a proven bound: no integer-feasible point costs
/// less. A node is pruned when its bound b satisfies
///   b ≥ upper_bound − tolerance,  tolerance = max(absolute_gap, relative_gap · max(1,
///   |upper_bound|)),
/// so an optimal result is optimal within that tolerance. The reported gap is
///   gap = (upper_bound − lower_bound) / max(1, |upper_bound|),
/// +∞ without an incumbent, 0 when the problem was proven infeasible.

#include <cstddef>
#include <functional>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <vector>

#include <Eigen/Core>

#include "hmpc/mpc/miqp/miqp.h"
#include "hmpc/mpc/qp/qp_settings.h"

namespace hmpc::mpc {

/// Which open node the search takes next.
enum class BnbNodeSelection {
  kDepthFirst,          ///< Always the most recent child (DAQP): smallest memory, the child
                        ///< reuses its parent's factorization.
  kBestBoundAfterDive,  ///< Depth-first until the first incumbent exists, then the open node
                        ///< with the lowest bound (ties: the deepest, then the newest), which
                        ///< proves optimality in the fewest relaxations.
};

/// A search in progress, as BnbSettings::progress sees it.
struct BnbProgress {
  int nodes_explored = 0;
  int qp_solves = 0;
  double incumbent = 0.0;  ///< The best cost found; +inf without an incumbent.
  double bound = 0.0;      ///< The proven lower bound so far; −inf before the root.
  double elapsed_s = 0.0;  ///< Since Solve() began [s].
};

/// Knobs of the branch-and-bound solvers. Defaults in place; Validate() checks
/// the ranges (NaN fails every rule).
struct BnbSettings {
  int max_nodes = 10'000;     ///< Most node relaxations per Solve(). > 0.
  int max_qp_solves = 0;      ///< Most QP solves per Solve(), every one counted (the hint's,
                              ///< its repair's, polishing): the real-time budget. 0 = off.
                              ///< >= 0.
  double time_limit_s = 0.0;  ///< Wall-clock budget per Solve() [s], checked between nodes
                              ///< and by the node QPs; 0 = off. >= 0. Set it in the control
                              ///< loop, not in tests.
  /// Most bytes the search's own storage may hold (the open nodes, the
  /// decisions of their paths and the working sets stored for them), checked
  /// between nodes: past it the search stops as at a node limit, with its
  /// incumbent. The problem's data and the solver's workspaces (linear in the
  /// problem, sized before the search) are not counted. 0 = off.
  std::size_t max_search_bytes = 0;
  double absolute_gap = 1e-6;  ///< Absolute pruning tolerance (cost units). >= 0.
  double relative_gap = 1e-9;  ///< Relative pruning tolerance, times max(1, |upper_bound|).
                               ///< In [0, 1).
  double integrality_tolerance = 1e-6;  ///< |δ − round(δ)| at or below this is integral.
                                        ///< In (0, 0.5).
  double binary_regularization = 1e-6;  ///< ε_i = this · max(1, max_r A_ri²) of the term
                                        ///< ε_i (δ_i² − δ_i) added to the relaxation of every
                                        ///< binary with H_ii < 2 ε_i (see BranchAndBound).
                                        ///< In [0, 1e-2].
  bool hint_child_first = true;         ///< Explore first the child that agrees with the hint,
                                        ///< unless a full hint already gave the incumbent:
                                        ///< its leaf is then evaluated, and depth-first, the
                                        ///< search relaxes no node the cold one would not.
  bool root_rounding = true;            ///< BranchAndBound: at a root that branches without an
                              ///< incumbent, one QP with the binaries rounded and repaired
                              ///< (branch_and_bound.h). FaceBranchAndBound ignores it.
  BnbNodeSelection node_selection = BnbNodeSelection::kBestBoundAfterDive;
  QpSettings qp;  ///< Used for every node relaxation.
  /// If set, called between nodes once every progress_interval_s of a Solve()
  /// (the first time after one interval), for a progress display. It must not
  /// throw; it does not change the search.
  std::function<void(const BnbProgress&)> progress;
  double progress_interval_s = 1.0;  ///< > 0.

  /// std::nullopt if every field is in range; otherwise a message naming the
  /// first bad field ("BnbSettings::max_nodes = 0; must be > 0").
  [[nodiscard]] std::optional<std::string> Validate() const;
};

/// Why Solve() returned. Append new values at the end; switches over this enum
/// have no default.
enum class BnbStatus {
  kNotSolved,   ///< Solve() has not run. Nothing is meaningful.
  kOptimal,     ///< Tree exhausted: x, delta optimal within the pruning tolerance.
  kFeasible,    ///< A limit (nodes, QP solves, time) stopped the search with an incumbent: x, delta
                ///< are feasible, their cost is upper_bound, lower_bound is proven.
  kInfeasible,  ///< Tree exhausted without an integer-feasible point. x is meaningless.
  kLimitNoSolution,   ///< A limit stopped the search before any incumbent. x is meaningless;
                      ///< lower_bound is proven.
  kRelaxationFailed,  ///< A node QP ended at its iteration limit or in a numerical error; the
                      ///< search cannot go on. x, delta hold the incumbent if upper_bound is
                      ///< finite (feasible, not proven optimal); see info.message.
  kInvalidInput,      ///< Bad values in the problem (NaN, lower > upper, H not positive
                      ///< definite on the continuous variables); see info.message. Nothing is
                      ///< usable.
};

/// A short lower-case name ("optimal", "feasible", ...).
[[nodiscard]] std::string_view ToString(BnbStatus status);
/// Writes ToString(status), so that gtest prints names.
std::ostream& operator<<(std::ostream& out, BnbStatus status);
/// True iff x and delta are an integer-feasible point that may be used.
[[nodiscard]] constexpr bool HasSolution(BnbStatus status) {
  return status == BnbStatus::kOptimal || status == BnbStatus::kFeasible;
}

/// One moment of the search (BnbInfo::trace): the work done so far, the
/// incumbent's cost and the proven lower bound then.
struct BnbTraceEvent {
  int qp_solves = 0;
  double time_s = 0.0;           ///< Since Solve() began [s].
  double incumbent = kInfinity;  ///< +∞ before the first incumbent.
  double bound = -kInfinity;     ///< −∞ before the root's relaxation.
};

/// What happened in Solve(); filled for every status.
struct BnbInfo {
  int nodes_explored = 0;           ///< Node relaxations solved (the hint's QP not included).
  int qp_solves = 0;                ///< Every QP solved: nodes, the hint's, integral polishing.
  long long qp_iterations = 0;      ///< Summed over all QP solves.
  int nodes_pruned_by_bound = 0;    ///< Nodes cut off by the incumbent (QP cutoff or before it).
  int nodes_infeasible = 0;         ///< Node relaxations proven infeasible.
  int incumbent_updates = 0;        ///< Times a better integer-feasible point was found.
  int max_depth = 0;                ///< Deepest node relaxed (the root has depth 0).
  int cold_restarts = 0;            ///< Node QPs that stopped at the iteration limit or a
                                    ///< numerical error from a warm start and were solved again
                                    ///< from cold (each counted in qp_solves).
  int rounding_attempts = 0;        ///< Rounding heuristic QPs (BranchAndBound::root_rounding).
  bool rounding_incumbent = false;  ///< The rounding heuristic gave an incumbent.
  int binary_groups = 0;            ///< Groups BranchAndBound found in the rows and branched
                                    ///< on as groups (branch_and_bound.h); 0 elsewhere.
  bool hint_feasible = false;       ///< A full hint (given, or a FaceBranchAndBound RootHint's)
                                    ///< was tried and its QP was feasible: it gave an incumbent.
  bool hint_repaired = false;       ///< The full hint's QP was infeasible and its repair
                                    ///< (FaceBranchAndBound) gave the first incumbent.
  bool first_incumbent_from_hint = false;  ///< The first incumbent came from the hint: its
                                           ///< QP (hint_feasible) or its repair.
  bool incumbent_from_hint = false;        ///< The final incumbent is the hint's point.
  bool hint_skipped = false;               ///< A full hint was given and not needed: the root's
                                           ///< relaxation was already integer feasible
                                           ///< (FaceBranchAndBound tries the hint after the
                                           ///< root, unless under a QP budget).
  double upper_bound = kInfinity;          ///< Cost of the incumbent; +∞ without one.
  double lower_bound = -kInfinity;         ///< Proven lower bound on the optimal cost.
  double gap = kInfinity;     ///< (upper − lower) / max(1, |upper|); see the file comment.
  double solve_time_s = 0.0;  ///< Wall-clock time of Solve() [s].
  int first_incumbent_qp_solves = -1;            ///< QP solves up to the first incumbent; -1: none.
  double first_incumbent_s = kInfinity;          ///< Time to the first incumbent [s]; +∞: none.
  double first_incumbent_objective = kInfinity;  ///< Its cost; +∞: none.
  int qp_solves_to_gap_1pct = -1;  ///< QP solves until the incumbent was first within 1% of
                                   ///< the final lower bound ((J − lower) ≤ 0.01 max(1, |J|));
                                   ///< -1 if never.
  /// Anytime record, in order: after the root's relaxation, at every new
  /// incumbent, whenever the proven bound has risen by more than
  /// kTraceBoundStep of max(1, |incumbent|), and at the end. Incumbents never
  /// rise, bounds never fall.
  std::vector<BnbTraceEvent> trace;
  std::string message;  ///< Empty unless the status needs explaining.

  /// One line for logs: status-independent counts, bounds and the time.
  [[nodiscard]] std::string BriefReport() const;
};

/// The bound's rise that makes a new BnbInfo::trace event, relative to max(1, |incumbent|).
inline constexpr double kTraceBoundStep = 1e-3;

/// nullopt: no hint. Otherwise one entry per binary (in the order of
/// Miqp::binary_indices): 0 or 1, or -1 for "no opinion".
using BinaryHint = std::optional<Eigen::VectorXi>;

/// The outcome of Solve(). The caller owns it and passes it as BnbResult*, so a
/// reused result keeps its capacity.
struct BnbResult {
  BnbStatus status = BnbStatus::kNotSolved;
  Eigen::VectorXd x;      ///< All n variables (binaries included, exactly 0 or 1); valid iff
                          ///< HasSolution(status) (or see kRelaxationFailed).
  Eigen::VectorXi delta;  ///< The binaries in {0, 1}, in the order of binary_indices.
  BnbInfo info;
};

namespace internal {
/// The pruning tolerance of the file comment for an incumbent cost `upper_bound`.
[[nodiscard]] double PruneTolerance(const BnbSettings& settings, double upper_bound);
/// The gap of the file comment.
[[nodiscard]] double RelativeGap(double upper_bound, double lower_bound);
}  // namespace internal

}  // namespace hmpc::mpc
