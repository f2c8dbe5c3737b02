#include "hmpc/mpc/miqp/branch_and_bound.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hmpc/geometry/contract.h"
#include "hmpc/mpc/miqp/internal/binary_groups.h"
#include "hmpc/mpc/miqp/internal/bnb_search.h"
#include "hmpc/mpc/qp/dense_qp.h"
#include "hmpc/mpc/qp/dense_qp_solver.h"

namespace hmpc::mpc {

// The search of BranchAndBound: its settings, sizes and workspaces, sized once
// (the file comment of the header). Private to this file, so its members are
// open to BranchAndBound's forwarding calls.
class BranchAndBound::Impl {
 public:
  Impl(int max_variables, int max_constraints, int max_binaries, BnbSettings settings);
  BnbStatus Solve(const Miqp& problem, const BinaryHint& hint, BnbResult* result);
  void set_settings(const BnbSettings& settings);

  // Forms qp_ over the free variables (kept_) with the fixed ones moved into f,
  // the row bounds and the returned constant; regularizes and rounds the binaries.
  // Returns false, with a message, if a binary has no integer value.
  bool FormRelaxation(const Miqp& problem, double* constant, BnbResult* result);
  // Sets the binaries' bounds of qp_ for the path ending at `decision`, and
  // drops the rows of the groups the path leaves undecided (decided_).
  void ApplyPath(int decision);
  // The problem's point (n) of a relaxation's point, fixed variables and group
  // members (member_value_) inserted, into scratch_.
  void ExpandToScratch(int n, const Eigen::VectorXd& reduced_x);
  // Offers a relaxation's point (reduced), binaries rounded, as an incumbent.
  void OfferIncumbent(const Miqp& problem, const Eigen::VectorXd& reduced_x, bool from_hint,
                      BnbResult* result);
  // Offers scratch_'s head (the problem's point), binaries rounded.
  void OfferScratch(const Miqp& problem, bool from_hint, BnbResult* result);
  // Branches the relaxed `node` (cost with the constant), or polishes a point
  // integral within the tolerance and offers it.
  internal::Expansion Expand(const Miqp& problem, const BinaryHint& hint,
                             const internal::OpenNode& node, double cost, BnbResult* result);
  // Branches the relaxed `node` as Branch() does; at a root that gives no
  // incumbent, then tries RoundRoot() (BnbSettings::root_rounding).
  // Branch: the relaxed `node` (cost with the constant) is branched, or polished
  // or completed into an incumbent (see the file comment).
  internal::Expansion Branch(const Miqp& problem, const BinaryHint& hint,
                             const internal::OpenNode& node, double cost, BnbResult* result);
  // The rounding heuristic at the root (see the file comment): one QP.
  internal::Expansion RoundRoot(const Miqp& problem, BnbResult* result);
  // Expands a node whose binaries outside groups are integral within the
  // tolerance while some group is undecided (see the file comment).
  internal::Expansion ExpandGroups(const Miqp& problem, const BinaryHint& hint,
                                   const internal::OpenNode& node, double cost, BnbResult* result);
  // The largest relative violation of member j's rows (groups_) at the reduced
  // point x with member j at 1 and its group's other members at 0, relative to
  // the rows' bounds with the members' values moved into them.
  [[nodiscard]] double MemberViolation(int j, const Eigen::VectorXd& x) const;
  // The largest relative violation of the problem's rows at its point x, each
  // relative to its bound with the binaries' part moved into it (uses activity_).
  [[nodiscard]] double RowViolation(const Miqp& problem,
                                    const Eigen::Ref<const Eigen::VectorXd>& x);
  // Fixes every binary of qp_ at values[k] (binary order) and moves the groups'
  // members' values into their rows, none dropped: the QP of one full assignment.
  void FixAllBinaries(const Eigen::Ref<const Eigen::VectorXd>& values);
  // Sets the bounds of the groups' rows of qp_ from member_value_ and row_drops_.
  void ApplyGroupRows();
  // Writes x and delta of the incumbent (NaN / -1 without one) into *result.
  void WriteSolution(const Miqp& problem, BnbResult* result) const;

  int max_variables_ = 0;
  int max_constraints_ = 0;
  int max_binaries_ = 0;
  BnbSettings settings_;
  internal::BnbSearch search_;

  // Per-Solve state, kept for its capacity.
  DenseQp qp_;                    // the regularized relaxation of the current node
  std::vector<int> kept_;         // qp_'s variable r is the problem's kept_[r]
  std::vector<int> binary_slot_;  // binary k's variable in qp_, or -1 if the problem fixes it
  Eigen::VectorXd fixed_x_;       // the fixed variables' values (0 elsewhere), n
  Eigen::VectorXd full_lower_;    // the problem's bounds, binaries' rounded, n
  Eigen::VectorXd full_upper_;
  Eigen::VectorXd row_shift_;     // A x_F, m
  Eigen::VectorXd binary_lower_;  // rounded-in original bounds of each binary
  Eigen::VectorXd binary_upper_;
  Eigen::VectorXd incumbent_x_;
  Eigen::VectorXd scratch_;
  Eigen::VectorXd node_x_;
  Eigen::VectorXd hx_;
  WorkingSet polish_warm_;
  // Groups (internal/binary_groups.h) of the current problem.
  internal::BinaryGroups groups_;
  std::vector<int> column_binary_;  // per variable: binary k, -1 continuous, -2 fixed
  std::vector<char> costless_;      // per binary: zero column of H, zero f
  Eigen::VectorXd row_lower_;       // the rows' bounds less the fixed variables' part
  Eigen::VectorXd row_upper_;
  Eigen::VectorXd group_shift_;           // per row: the decided members' part at this node
  std::vector<int> row_drops_;            // per row: undecided groups that drop it at this node
  std::vector<char> decided_;             // per group: decided on the current node's path
  std::vector<int> chosen_;               // per group: the member that holds at the node's point
  std::vector<double> member_value_;      // per member: its value at the current node
  Eigen::VectorXd binary_values_;         // per binary: a full assignment being fixed
  std::vector<double> node_values_;       // member_value_ kept while a candidate is formed
  std::vector<double> member_violation_;  // per member, at the node's point
  std::vector<int> children_;
  Eigen::VectorXd root_x_;    // the root's relaxed point (reduced), for RoundRoot()
  bool branched_ = false;     // Branch() pushed children
  Eigen::VectorXd row_norm_;  // per row: ‖A_r‖
  Eigen::VectorXd activity_;  // per row: A_r x at RoundRoot()'s point
};

BranchAndBound::Impl::Impl(int max_variables, int max_constraints, int max_binaries,
                           BnbSettings settings)
    : max_variables_(
          internal::CheckedSizes("BranchAndBound", max_variables, max_constraints, max_binaries)),
      max_constraints_(max_constraints),
      max_binaries_(max_binaries),
      settings_(internal::ValidatedSettings(settings)),
      search_(max_variables, max_constraints, max_binaries + 2, max_binaries + 2,
              std::min(2 * settings_.max_nodes + 2, 1 << 16), settings_) {
  binary_lower_.resize(max_binaries);
  binary_upper_.resize(max_binaries);
  binary_values_.resize(max_binaries);
  incumbent_x_.resize(max_variables);
  scratch_.resize(max_variables);
  node_x_.resize(max_variables);
  hx_.resize(max_variables);
  fixed_x_.resize(max_variables);
  full_lower_.resize(max_variables);
  full_upper_.resize(max_variables);
  row_shift_.resize(max_constraints);
  kept_.reserve(static_cast<size_t>(max_variables));
  binary_slot_.reserve(static_cast<size_t>(max_binaries));
  polish_warm_.rows.reserve(static_cast<size_t>(max_constraints));
  polish_warm_.bounds.reserve(static_cast<size_t>(max_variables));
}

void BranchAndBound::Impl::set_settings(const BnbSettings& settings) {
  internal::ValidatedSettings(settings);
  search_.set_settings(settings);
  settings_ = settings;
}

void BranchAndBound::Impl::ApplyPath(int decision) {
  const int nb = static_cast<int>(binary_slot_.size());
  for (int k = 0; k < nb; ++k) {
    const int i = binary_slot_[static_cast<size_t>(k)];
    if (i < 0) continue;
    qp_.x_lower[i] = binary_lower_[k];
    qp_.x_upper[i] = binary_upper_[k];
  }
  if (!groups_.groups.empty()) {
    std::fill(decided_.begin(), decided_.end(), 0);
    std::fill(member_value_.begin(), member_value_.end(), 0.0);
  }
  const std::vector<internal::Decision>& decisions = search_.decisions();
  for (int d = decision; d >= 0; d = decisions[static_cast<size_t>(d)].parent) {
    const internal::Decision& fix = decisions[static_cast<size_t>(d)];
    if (fix.item < nb) {
      const int i = binary_slot_[static_cast<size_t>(fix.item)];
      qp_.x_lower[i] = fix.choice;
      qp_.x_upper[i] = fix.choice;
    } else {  // a group's member is 1, the others 0
      const int g = fix.item - nb;
      decided_[static_cast<size_t>(g)] = 1;
      const int j = groups_.groups[static_cast<size_t>(g)].first_member + fix.choice;
      member_value_[static_cast<size_t>(j)] = 1.0;
    }
  }
  if (groups_.groups.empty()) return;
  row_drops_ = groups_.base_drops;
  for (int g = 0; g < groups_.num_groups(); ++g) {
    if (!decided_[static_cast<size_t>(g)]) continue;
    const internal::BinaryGroup& group = groups_.groups[static_cast<size_t>(g)];
    for (int e = group.first_row; e < group.first_row + group.num_rows; ++e) {
      --row_drops_[static_cast<size_t>(groups_.rows[static_cast<size_t>(e)])];
    }
  }
  ApplyGroupRows();
}

void BranchAndBound::Impl::FixAllBinaries(const Eigen::Ref<const Eigen::VectorXd>& values) {
  for (size_t k = 0; k < binary_slot_.size(); ++k) {
    const int i = binary_slot_[k];
    if (i < 0) continue;
    qp_.x_lower[i] = values[static_cast<Eigen::Index>(k)];
    qp_.x_upper[i] = values[static_cast<Eigen::Index>(k)];
  }
  if (!groups_.groups.empty()) {  // the members' values into their rows, none dropped
    for (size_t j = 0; j < groups_.members.size(); ++j) {
      member_value_[j] = values[groups_.members[j]];
    }
    std::fill(row_drops_.begin(), row_drops_.end(), 0);
    ApplyGroupRows();
  }
}

void BranchAndBound::Impl::ApplyGroupRows() {
  for (const int r : groups_.rows) group_shift_[r] = 0.0;
  for (int g = 0; g < groups_.num_groups(); ++g) {
    const internal::BinaryGroup& group = groups_.groups[static_cast<size_t>(g)];
    for (int j = group.first_member; j < group.first_member + group.num_members; ++j) {
      if (member_value_[static_cast<size_t>(j)] == 0.0) continue;
      group_shift_[group.row] += group.coefficient;
      const int first = groups_.member_first[static_cast<size_t>(j)];
      for (int e = first; e < first + groups_.member_count[static_cast<size_t>(j)]; ++e) {
        group_shift_[groups_.member_rows[static_cast<size_t>(e)]] +=
            groups_.member_coefficients[static_cast<size_t>(e)];
      }
    }
  }
  for (const int r : groups_.rows) {
    const bool dropped = row_drops_[static_cast<size_t>(r)] > 0;
    qp_.lower[r] = dropped ? -kInfinity : row_lower_[r] - group_shift_[r];
    qp_.upper[r] = dropped ? kInfinity : row_upper_[r] - group_shift_[r];
  }
}

void BranchAndBound::Impl::ExpandToScratch(int n, const Eigen::VectorXd& reduced_x) {
  scratch_.head(n) = fixed_x_.head(n);
  for (size_t r = 0; r < kept_.size(); ++r) {
    scratch_[kept_[r]] = reduced_x[static_cast<Eigen::Index>(r)];
  }
  for (size_t j = 0; j < groups_.members.size(); ++j) {
    scratch_[groups_.member_column[j]] = member_value_[j];
  }
}

void BranchAndBound::Impl::OfferIncumbent(const Miqp& problem, const Eigen::VectorXd& reduced_x,
                                          bool from_hint, BnbResult* result) {
  ExpandToScratch(problem.num_variables(), reduced_x);
  OfferScratch(problem, from_hint, result);
}

void BranchAndBound::Impl::OfferScratch(const Miqp& problem, bool from_hint, BnbResult* result) {
  // The workspaces keep the constructor's sizes (a later problem may be larger): heads only.
  const int n = problem.num_variables();
  auto x = scratch_.head(n);
  for (const int i : problem.binary_indices) x[i] = x[i] >= 0.5 ? 1.0 : 0.0;
  // The original objective, without the temporary that Miqp::Objective() allocates.
  hx_.head(n).noalias() = problem.H * x;
  const double cost = 0.5 * x.dot(hx_.head(n)) + problem.f.dot(x) + problem.constant;
  if (!search_.Improves(cost)) return;
  incumbent_x_.head(n) = x;
  search_.AcceptIncumbent(cost, from_hint, result);
}

internal::Expansion BranchAndBound::Impl::Expand(const Miqp& problem, const BinaryHint& hint,
                                                 const internal::OpenNode& node, double cost,
                                                 BnbResult* result) {
  // Not on problems whose binaries are all in groups: there the search dives to
  // good incumbents by itself, and measured, an early rounded one only made the
  // best-bound phase start sooner with a worse incumbent.
  // With a hint's incumbent too: the search then knows all the cold one does,
  // so depth-first a feasible hint still never adds nodes.
  const bool round = node.depth == 0 && settings_.root_rounding &&
                     std::any_of(binary_slot_.begin(), binary_slot_.end(), [](int i) {
                       return i >= 0;
                     });
  if (round) root_x_ = search_.qp_result().x;
  branched_ = false;
  const internal::Expansion next = Branch(problem, hint, node, cost, result);
  if (!round || next != internal::Expansion::kNext || !branched_) return next;
  return RoundRoot(problem, result);
}

internal::Expansion BranchAndBound::Impl::RoundRoot(const Miqp& problem, BnbResult* result) {
  // The root's point, every binary rounded, then binaries flipped one at a
  // time while a flip lowers the rows' summed violation (each row's relative
  // to its norm), in at most three passes; then its QP with the binaries fixed.
  const int n = problem.num_variables();
  const int m = problem.num_constraints();
  ExpandToScratch(n, root_x_);
  auto point = scratch_.head(n);
  for (const int i : problem.binary_indices) point[i] = point[i] >= 0.5 ? 1.0 : 0.0;
  if (m > 0) activity_.head(m).noalias() = problem.A * point;
  const auto violation = [&](int r, double value) {
    const double over = std::max(0.0, value - problem.upper[r]);
    const double under = std::max(0.0, problem.lower[r] - value);
    return (over + under) / row_norm_[r];
  };
  for (int pass = 0; pass < 3; ++pass) {
    bool changed = false;
    for (int k = 0; k < problem.num_binaries(); ++k) {
      if (binary_lower_[k] == binary_upper_[k]) continue;
      const int i = problem.binary_indices[static_cast<size_t>(k)];
      const double step = 1.0 - 2.0 * point[i];  // to the other value
      double change = 0.0;
      for (int r = 0; r < m; ++r) {
        const double a = problem.A(r, i);
        if (a != 0.0) change += violation(r, activity_[r] + a * step) - violation(r, activity_[r]);
      }
      if (change >= -1e-12) continue;
      point[i] += step;
      if (m > 0) activity_.head(m) += step * problem.A.col(i);
      changed = true;
    }
    if (!changed) break;
  }
  const int nb = static_cast<int>(binary_slot_.size());
  for (int k = 0; k < nb; ++k) {
    binary_values_[k] = point[problem.binary_indices[static_cast<size_t>(k)]];
  }
  FixAllBinaries(binary_values_.head(nb));
  ++result->info.rounding_attempts;
  const int updates = result->info.incumbent_updates;
  // Relax() writes the result the root's working set is in: start from a copy.
  polish_warm_.rows = search_.qp_result().working_set.rows;
  polish_warm_.bounds = search_.qp_result().working_set.bounds;
  // The next node's ApplyPath() restores qp_ and the members' values.
  switch (search_.Relax(qp_, polish_warm_, result)) {
    case internal::Relaxation::kSolved:
      OfferIncumbent(problem, search_.qp_result().x, /*from_hint=*/false, result);
      result->info.rounding_incumbent = result->info.incumbent_updates > updates;
      return internal::Expansion::kNext;
    case internal::Relaxation::kPruned:
    case internal::Relaxation::kInfeasible:
      return internal::Expansion::kNext;
    case internal::Relaxation::kTimeLimit:
      return internal::Expansion::kTimeLimit;
    case internal::Relaxation::kQpLimit:
      return internal::Expansion::kQpLimit;
    case internal::Relaxation::kFailed:  // a heuristic's QP: the search goes on without it
      result->info.message.clear();
      return internal::Expansion::kNext;
  }
  return internal::Expansion::kFailed;
}

internal::Expansion BranchAndBound::Impl::Branch(const Miqp& problem, const BinaryHint& hint,
                                                 const internal::OpenNode& node, double cost,
                                                 BnbResult* result) {
  const int nb = problem.num_binaries();
  const double tol = settings_.integrality_tolerance;
  const QpResult& relaxed = search_.qp_result();

  // The most fractional free binary; ties by the lowest position (strict >).
  int branch = -1;
  double most_fractional = tol;
  bool exactly_integral = true;
  for (int k = 0; k < nb; ++k) {
    const int i = binary_slot_[static_cast<size_t>(k)];
    if (i < 0 || qp_.x_lower[i] == qp_.x_upper[i]) continue;
    const double v = relaxed.x[i];
    const double fraction = std::abs(v - (v >= 0.5 ? 1.0 : 0.0));
    if (fraction != 0.0) exactly_integral = false;
    if (fraction > most_fractional) {
      most_fractional = fraction;
      branch = k;
    }
  }
  if (branch < 0 && std::find(decided_.begin(), decided_.end(), 0) != decided_.end()) {
    return ExpandGroups(problem, hint, node, cost, result);
  }
  if (branch < 0 && exactly_integral) {
    OfferIncumbent(problem, search_.qp_result().x, /*from_hint=*/false, result);
    return internal::Expansion::kNext;
  }
  const WorkingSet* children_warm = &relaxed.working_set;
  const Eigen::VectorXd* node_x = &relaxed.x;
  if (branch < 0) {
    // Integral within the tolerance: polish with every binary fixed to its rounded value.
    // The polishing QP overwrites the relaxation's result: keep the node's point.
    node_x_ = relaxed.x;
    node_x = &node_x_;
    polish_warm_.rows = relaxed.working_set.rows;
    polish_warm_.bounds = relaxed.working_set.bounds;
    for (int k = 0; k < nb; ++k) {
      const int i = binary_slot_[static_cast<size_t>(k)];
      if (i < 0) continue;
      const double rounded = node_x_[i] >= 0.5 ? 1.0 : 0.0;
      qp_.x_lower[i] = rounded;
      qp_.x_upper[i] = rounded;
    }
    switch (search_.Relax(qp_, polish_warm_, result)) {
      case internal::Relaxation::kSolved:
        OfferIncumbent(problem, search_.qp_result().x, /*from_hint=*/false, result);
        return internal::Expansion::kNext;
      case internal::Relaxation::kPruned:  // the node's best is no improvement
        return internal::Expansion::kNext;
      case internal::Relaxation::kTimeLimit:
        return internal::Expansion::kTimeLimit;
      case internal::Relaxation::kQpLimit:
        return internal::Expansion::kQpLimit;
      case internal::Relaxation::kFailed:
        return internal::Expansion::kFailed;
      case internal::Relaxation::kInfeasible:
        break;
    }
    // Rounding made it infeasible: branch on the largest nonzero fraction after all.
    ApplyPath(node.decision);
    double largest = 0.0;
    for (int k = 0; k < nb; ++k) {
      const int i = binary_slot_[static_cast<size_t>(k)];
      if (i < 0 || qp_.x_lower[i] == qp_.x_upper[i]) continue;
      const double v = node_x_[i];
      const double fraction = std::abs(v - (v >= 0.5 ? 1.0 : 0.0));
      if (fraction > largest) {
        largest = fraction;
        branch = k;
      }
    }
    if (branch < 0) {
      ++result->info.nodes_infeasible;
      return internal::Expansion::kNext;
    }
    children_warm = &polish_warm_;
  }

  const int i = binary_slot_[static_cast<size_t>(branch)];
  int first = (*node_x)[i] >= 0.5 ? 1 : 0;
  if (settings_.hint_child_first && !result->info.hint_feasible && hint && (*hint)[branch] >= 0) {
    first = (*hint)[branch];
  }
  const int choices[2] = {first, 1 - first};
  search_.PushChildren(node, cost, branch, choices, 2, *children_warm);
  branched_ = true;
  return internal::Expansion::kNext;
}

double BranchAndBound::Impl::MemberViolation(int j, const Eigen::VectorXd& x) const {
  const int first = groups_.member_first[static_cast<size_t>(j)];
  double worst = 0.0;
  for (int e = first; e < first + groups_.member_count[static_cast<size_t>(j)]; ++e) {
    const int r = groups_.member_rows[static_cast<size_t>(e)];
    // The row as a QP with the members fixed would hold it: the decided members'
    // values and this member's 1 moved into its bounds, the violation relative
    // to those bounds (not to a bound that still holds a big-M).
    const double shift = group_shift_[r] + groups_.member_coefficients[static_cast<size_t>(e)];
    const double value = qp_.A.row(r).dot(x);
    const double upper = row_upper_[r] - shift;
    const double lower = row_lower_[r] - shift;
    worst = std::max(worst, (value - upper) / (1.0 + std::abs(upper)));
    worst = std::max(worst, (lower - value) / (1.0 + std::abs(lower)));
  }
  return worst;
}

double BranchAndBound::Impl::RowViolation(const Miqp& problem,
                                          const Eigen::Ref<const Eigen::VectorXd>& x) {
  // Relative to each row's bounds with the binaries' part moved into them, as
  // the QP with every binary fixed would hold the row.
  const int m = problem.num_constraints();
  activity_.head(m).setZero();
  for (const int i : problem.binary_indices) {
    if (x[i] != 0.0) activity_.head(m) += x[i] * problem.A.col(i);
  }
  double worst = 0.0;
  for (int r = 0; r < m; ++r) {
    const double value = problem.A.row(r).dot(x) - activity_[r];
    const double upper = problem.upper[r] - activity_[r];
    const double lower = problem.lower[r] - activity_[r];
    worst = std::max(worst, (value - upper) / (1.0 + std::abs(upper)));
    worst = std::max(worst, (lower - value) / (1.0 + std::abs(lower)));
  }
  return worst;
}

internal::Expansion BranchAndBound::Impl::ExpandGroups(const Miqp& problem, const BinaryHint& hint,
                                                       const internal::OpenNode& node, double cost,
                                                       BnbResult* result) {
  const QpResult& relaxed = search_.qp_result();
  const Eigen::VectorXd& x = relaxed.x;
  const double tolerance = settings_.qp.primal_tolerance;
  // Per undecided group the member that holds best; the first group none holds.
  int branch = -1;
  int first_undecided = -1;
  for (int g = 0; g < groups_.num_groups() && branch < 0; ++g) {
    if (decided_[static_cast<size_t>(g)]) continue;
    if (first_undecided < 0) first_undecided = g;
    const internal::BinaryGroup& group = groups_.groups[static_cast<size_t>(g)];
    double least = kInfinity;
    for (int j = group.first_member; j < group.first_member + group.num_members; ++j) {
      const double violation = MemberViolation(j, x);
      member_violation_[static_cast<size_t>(j)] = violation;
      if (violation < least) {
        least = violation;
        chosen_[static_cast<size_t>(g)] = j - group.first_member;
      }
    }
    if (least > tolerance) branch = g;
  }
  if (branch < 0) {
    // Every group holds: the node's point with each group's member at 1 and the
    // other binaries rounded is a candidate; if it costs no more than the node's
    // bound, the node is done.
    const int n = problem.num_variables();
    node_values_ = member_value_;
    for (int g = 0; g < groups_.num_groups(); ++g) {
      if (decided_[static_cast<size_t>(g)]) continue;
      const internal::BinaryGroup& group = groups_.groups[static_cast<size_t>(g)];
      member_value_[static_cast<size_t>(group.first_member + chosen_[static_cast<size_t>(g)])] =
          1.0;
    }
    ExpandToScratch(n, x);
    member_value_ = node_values_;
    auto point = scratch_.head(n);
    for (const int i : problem.binary_indices) point[i] = point[i] >= 0.5 ? 1.0 : 0.0;
    if (RowViolation(problem, point) <= tolerance) {
      OfferScratch(problem, /*from_hint=*/false, result);
      if (search_.Beaten(cost)) return internal::Expansion::kNext;
    }
    branch = first_undecided;  // a costlier or infeasible completion: decide a group
  }

  // Children: the members, the hint's first (unless the hint gave the
  // incumbent), then by violation at this point (ties: the lowest member).
  const internal::BinaryGroup& group = groups_.groups[static_cast<size_t>(branch)];
  int hinted = -1;
  if (settings_.hint_child_first && !result->info.hint_feasible && hint) {
    for (int j = 0; j < group.num_members; ++j) {
      if ((*hint)[groups_.members[static_cast<size_t>(group.first_member + j)]] == 1) {
        hinted = j;
        break;
      }
    }
  }
  children_.resize(static_cast<size_t>(group.num_members));
  for (int j = 0; j < group.num_members; ++j) children_[static_cast<size_t>(j)] = j;
  const auto violation = [&](int j) {
    return member_violation_[static_cast<size_t>(group.first_member + j)];
  };
  const auto before = [&](int a, int b) {
    if ((a == hinted) != (b == hinted)) return a == hinted;
    return violation(a) < violation(b);
  };
  for (size_t c = 1; c < children_.size(); ++c) {  // insertion sort: stable, no allocation
    const int member = children_[c];
    size_t d = c;
    for (; d > 0 && before(member, children_[d - 1]); --d) children_[d] = children_[d - 1];
    children_[d] = member;
  }
  search_.PushChildren(node, cost, problem.num_binaries() + branch, children_.data(),
                       group.num_members, relaxed.working_set);
  branched_ = true;
  return internal::Expansion::kNext;
}

bool BranchAndBound::Impl::FormRelaxation(const Miqp& problem, double* constant,
                                          BnbResult* result) {
  const int n = problem.num_variables();
  const int m = problem.num_constraints();
  const int nb = problem.num_binaries();
  const std::vector<int>& binaries = problem.binary_indices;
  const double tol = settings_.integrality_tolerance;
  // Bounds, binaries' rounded inward to integers.
  Eigen::VectorXd& lower = full_lower_;
  Eigen::VectorXd& upper = full_upper_;
  lower.head(n) = problem.x_lower;
  upper.head(n) = problem.x_upper;
  for (int k = 0; k < nb; ++k) {
    const int i = binaries[static_cast<size_t>(k)];
    const double lo = std::max(0.0, std::ceil(problem.x_lower[i] - tol));
    const double up = std::min(1.0, std::floor(problem.x_upper[i] + tol));
    if (lo > up) {
      result->info.message = "binary variable " + std::to_string(i) + " has no integer value in [" +
                             std::to_string(problem.x_lower[i]) + ", " +
                             std::to_string(problem.x_upper[i]) + "]";
      return false;
    }
    binary_lower_[k] = lo;
    binary_upper_[k] = up;
    lower[i] = lo;
    upper[i] = up;
  }
  fixed_x_.head(n).setZero();
  for (int i = 0; i < n; ++i) {
    if (lower[i] == upper[i]) fixed_x_[i] = lower[i];
  }
  // The rows' bounds lose A_F x_F (the fixed variables' part).
  const Eigen::VectorXd& x_fixed = fixed_x_;
  row_lower_ = problem.lower;
  row_upper_ = problem.upper;
  if (m > 0) {
    row_shift_.head(m).noalias() = problem.A * x_fixed.head(n);
    row_lower_ -= row_shift_.head(m);
    row_upper_ -= row_shift_.head(m);
  }
  // Groups, over these rows; their members are not variables of the QP.
  column_binary_.assign(static_cast<size_t>(n), -1);
  for (int i = 0; i < n; ++i) {
    if (lower[i] == upper[i]) column_binary_[static_cast<size_t>(i)] = -2;
  }
  costless_.assign(static_cast<size_t>(nb), 0);
  for (int k = 0; k < nb; ++k) {
    const int i = binaries[static_cast<size_t>(k)];
    if (column_binary_[static_cast<size_t>(i)] == -1) column_binary_[static_cast<size_t>(i)] = k;
    costless_[static_cast<size_t>(k)] =
        problem.f[i] == 0.0 && (problem.H.col(i).array() == 0.0).all();
  }
  row_norm_.resize(m);
  for (int r = 0; r < m; ++r) row_norm_[r] = std::max(problem.A.row(r).norm(), 1e-300);
  activity_.resize(m);
  internal::FindBinaryGroups(problem.A, row_lower_, row_upper_, column_binary_, costless_,
                             &groups_);
  const size_t num_groups = groups_.groups.size();
  decided_.assign(num_groups, 0);
  chosen_.assign(num_groups, 0);
  member_value_.assign(groups_.members.size(), 0.0);
  member_violation_.assign(groups_.members.size(), 0.0);
  group_shift_.setZero(m);
  row_drops_.assign(static_cast<size_t>(m), 0);
  kept_.clear();
  for (int i = 0; i < n; ++i) {
    const int k = column_binary_[static_cast<size_t>(i)];
    if (k == -2 || (k >= 0 && groups_.group_of[static_cast<size_t>(k)] >= 0)) continue;
    kept_.push_back(i);
  }
  // binary_indices ascend (CheckShapes), as kept_ does: one merge pass.
  binary_slot_.assign(static_cast<size_t>(nb), -1);
  size_t slot = 0;
  for (int k = 0; k < nb; ++k) {
    const int i = binaries[static_cast<size_t>(k)];
    while (slot < kept_.size() && kept_[slot] < i) ++slot;
    if (slot < kept_.size() && kept_[slot] == i) {
      binary_slot_[static_cast<size_t>(k)] = static_cast<int>(slot);
    }
  }
  const int nk = static_cast<int>(kept_.size());
  qp_.x_lower.resize(nk);
  qp_.x_upper.resize(nk);
  for (int r = 0; r < nk; ++r) {
    qp_.x_lower[r] = lower[kept_[static_cast<size_t>(r)]];
    qp_.x_upper[r] = upper[kept_[static_cast<size_t>(r)]];
  }
  // ½ wᵀHw + fᵀw with w = (kept x, fixed x_F): the kept part's f gains H_kF x_F and
  // ½ x_Fᵀ H_FF x_F + f_Fᵀ x_F joins the constant.
  hx_.head(n).noalias() = problem.H * x_fixed.head(n);
  *constant =
      problem.constant + 0.5 * x_fixed.head(n).dot(hx_.head(n)) + problem.f.dot(x_fixed.head(n));
  // Gathered by hand: Eigen's indexed views copy the index vector (an allocation).
  qp_.H.resize(nk, nk);
  qp_.f.resize(nk);
  qp_.A.resize(m, nk);
  for (int c = 0; c < nk; ++c) {
    const int j = kept_[static_cast<size_t>(c)];
    for (int r = 0; r < nk; ++r) qp_.H(r, c) = problem.H(kept_[static_cast<size_t>(r)], j);
    qp_.f[c] = problem.f[j] + hx_[j];
    if (m > 0) qp_.A.col(c) = problem.A.col(j);  // CheckShapes lets m = 0 have 0 columns
  }
  qp_.lower = row_lower_;
  qp_.upper = row_upper_;
  // Regularize the free binaries (see the header).
  for (int k = 0; k < nb; ++k) {
    const int r = binary_slot_[static_cast<size_t>(k)];
    if (r < 0) continue;
    const int i = binaries[static_cast<size_t>(k)];
    // ε_i scaled by the binary's largest row coefficient (its big-M): the binary's
    // weight in the QP's H⁻¹ metric then stays comparable to its rows' other terms.
    const double scale = m > 0 ? problem.A.col(i).cwiseAbs().maxCoeff() : 0.0;
    const double epsilon = settings_.binary_regularization * std::max(1.0, scale * scale);
    if (problem.H(i, i) < 2.0 * epsilon) {
      qp_.H(r, r) += 2.0 * epsilon;
      qp_.f[r] -= epsilon;
    }
  }
  return true;
}

void BranchAndBound::Impl::WriteSolution(const Miqp& problem, BnbResult* result) const {
  const int n = problem.num_variables();
  const int nb = problem.num_binaries();
  if (search_.has_incumbent() && result->status != BnbStatus::kInvalidInput) {
    result->x = incumbent_x_.head(n);
    result->delta.resize(nb);
    for (int k = 0; k < nb; ++k) {
      result->delta[k] =
          incumbent_x_[problem.binary_indices[static_cast<size_t>(k)]] >= 0.5 ? 1 : 0;
    }
  } else {
    result->x.setConstant(n, std::numeric_limits<double>::quiet_NaN());
    result->delta.setConstant(nb, -1);
  }
}

BnbStatus BranchAndBound::Impl::Solve(const Miqp& problem, const BinaryHint& hint,
                                      BnbResult* result) {
  HMPC_THROW_UNLESS(result != nullptr, "BranchAndBound::Impl::Solve: result is null");
  CheckShapes(problem);
  const int n = problem.num_variables();
  const int m = problem.num_constraints();
  const int nb = problem.num_binaries();
  internal::CheckFits("BranchAndBound", n, m, nb, max_variables_, max_constraints_, max_binaries_);
  internal::CheckHint(hint, nb);
  search_.Begin(problem.constant, result);
  const auto finish = [&](BnbStatus status) {
    search_.Finish(status, result);
    WriteSolution(problem, result);
    return status;
  };
  if (std::optional<std::string> error = FindDataError(problem)) {
    result->info.message = *error;
    return finish(BnbStatus::kInvalidInput);
  }
  if (!internal::IsSymmetric(problem.H)) {
    result->info.message = "Miqp::H is not symmetric";
    return finish(BnbStatus::kInvalidInput);
  }

  double constant = 0.0;
  if (!FormRelaxation(problem, &constant, result)) return finish(BnbStatus::kInfeasible);
  search_.set_constant(constant);
  result->info.binary_groups = groups_.num_groups();

  if (hint && nb > 0 && (hint->array() >= 0).all()) {
    bool conflict = false;
    for (int k = 0; k < nb; ++k) {
      binary_values_[k] = (*hint)[k];
      conflict =
          conflict || binary_values_[k] < binary_lower_[k] || binary_values_[k] > binary_upper_[k];
    }
    FixAllBinaries(binary_values_.head(nb));
    if (!conflict) {
      const std::optional<BnbStatus> stop = search_.TryHint(
          qp_,
          [&] {
            OfferIncumbent(problem, search_.qp_result().x, /*from_hint=*/true, result);
          },
          result);
      if (stop) {
        WriteSolution(problem, result);
        return *stop;
      }
    }
  }

  search_.Run(
      qp_,
      [&](int decision) {
        ApplyPath(decision);
        return true;
      },
      [&](const internal::OpenNode& node, double cost) {
        return Expand(problem, hint, node, cost, result);
      },
      result);
  WriteSolution(problem, result);
  return result->status;
}

BranchAndBound::BranchAndBound(int max_variables, int max_constraints, int max_binaries,
                               BnbSettings settings)
    : impl_(std::make_unique<Impl>(max_variables, max_constraints, max_binaries, settings)) {}
BranchAndBound::~BranchAndBound() = default;
BranchAndBound::BranchAndBound(BranchAndBound&&) noexcept = default;
BranchAndBound& BranchAndBound::operator=(BranchAndBound&&) noexcept = default;

BnbStatus BranchAndBound::Solve(const Miqp& problem, const BinaryHint& hint, BnbResult* result) {
  return impl_->Solve(problem, hint, result);
}

const BnbSettings& BranchAndBound::settings() const {
  return impl_->settings_;
}

void BranchAndBound::set_settings(const BnbSettings& settings) {
  impl_->set_settings(settings);
}

int BranchAndBound::max_variables() const {
  return impl_->max_variables_;
}

int BranchAndBound::max_constraints() const {
  return impl_->max_constraints_;
}

int BranchAndBound::max_binaries() const {
  return impl_->max_binaries_;
}

}  // namespace hmpc::mpc
