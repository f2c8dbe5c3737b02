#pragma once

/// @file
/// FaceBranchAndBound: an exact branch and bound over face choices for a
/// DisjunctiveQp (disjunctive_qp.h), the avoid MIQP of hybrid_mpc_problem.h
/// without its big-M rows.
///
/// The avoid MIQP asks, for every group (box j, step k), that at least one of
/// the 6 faces hold: rows a·y ≤ b over the inputs y (one per point the face
/// covers: p_k, or p_k and p_{k+1} segment-safe, or the points of the flown
/// path). Its big-M relaxation of a group whose faces are all free is nearly
/// vacuous (δ = 1/6 on every face relaxes each row by 5/6 of a big-M that spans
/// the workspace), so a generic branch and bound on the binaries explores huge
/// trees. Here a node instead decides, for some groups, which face holds; its
/// relaxation is the QP over y with
///   the base rows and bounds (input, workspace, limit, terminal rows)
///   + the rows of the decided faces (no big-M, no binary),
/// which is as tight on the decided groups as the MIQP itself, and ignores the
/// undecided ones. A face row is a side of a base row (disjunctive_qp.h), so
/// the decided faces only move base rows' bounds: the QP has the base's rows
/// whatever the number of boxes, and a node whose decided faces bound one row
/// from both sides with no room between (lower above upper by more than the
/// primal tolerance) is infeasible without a QP. It is a relaxation: any
/// feasible point of the node's subtree satisfies it, and the child's
/// relaxation only tightens rows.
///
/// Branching: on the first group, by (step, box), whose disjunction the relaxed
/// solution violates (no face holds within QpSettings::primal_tolerance). Its
/// children are its possible faces: the hint's face first (hint_child_first;
/// not when a full hint gave the incumbent), then by increasing violation at
/// the relaxed solution (ties: lowest face).
/// A face is skipped if the problem marks it impossible or if a row cannot hold
/// anywhere within the variable bounds (interval test).
/// A node whose relaxed solution satisfies every disjunction gives an
/// incumbent: its cost is the relaxation's, so its subtree is done.
///
/// The hint: a full one (a face for every group) is tried as the incumbent
/// once the root's relaxation turns out to need branching, warm-started from
/// the root's working set, before the root's children are explored; when the
/// root's relaxed point already satisfies every disjunction the hint is not
/// needed and not solved (BnbInfo::hint_skipped), so a hint never costs a QP
/// on a problem that a single relaxation settles. Under a QP budget
/// (BnbSettings::max_qp_solves) the full hint is the first QP instead: there
/// the first QP has to give a plan, and the root starts from its working set.
///
/// The root hint: a caller that can read faces off the root's relaxed point
/// (the closed loop times its guide by the root's positions, which fly at the
/// model's own pace) passes a RootHint. It is asked once, when the root needs
/// branching and no incumbent exists yet; a full answer is tried as the
/// incumbent as above, and any answer orders the children in place of the
/// given hint. An answer that gives no incumbent is followed by the next
/// attempt, at most kRootHintAttempts in all (BnbInfo::hint_repaired: a
/// later attempt gave it). Under a QP budget every attempt is made even when
/// the given hint gave an incumbent, and the better plan is kept: a feasible
/// hint (the closed loop's shifted plan) can be far from the optimum, and the
/// budget leaves the search no QPs to improve on it.
///
/// Everything else follows BranchAndBound: node selection, warm start from the
/// parent's working set, pruning by the QP cutoff, limits, info and result (x
/// over all of w: the binaries set to 1 for one face that holds per group, 0
/// elsewhere). BnbSettings::integrality_tolerance and binary_regularization are
/// not used: there are no binaries in the QPs.
///
/// Memory and threads as BranchAndBound: sized in the constructor, Solve()
/// allocates nothing on a second solve of the same size (except best-bound
/// growth); one instance per thread.

#include <functional>
#include <memory>

#include <Eigen/Core>

#include "hmpc/mpc/miqp/bnb_types.h"
#include "hmpc/mpc/miqp/disjunctive_qp.h"

namespace hmpc::mpc {

/// Reads a hint off the root's relaxed point y (the continuous variables):
/// writes one entry per binary in {-1, 0, 1} (binary_indices order) into
/// *hint and returns true, or returns false for no (further) opinion.
/// `attempt` counts the answers asked for at this root: 0 first, then 1, ...
/// while the answers so far gave no incumbent (a repair, e.g. a more cautious
/// timing), or under a QP budget in any case, up to kRootHintAttempts.
using RootHint =
    std::function<bool(const Eigen::VectorXd& root_y, int attempt, Eigen::VectorXi* hint)>;

/// The most answers a RootHint is asked for at one root, each a QP.
inline constexpr int kRootHintAttempts = 2;

class FaceBranchAndBound {
 public:
  /// Sizes for problems with at most `max_continuous` continuous variables (y),
  /// `max_rows` base rows (the relaxation's rows; the big-M Miqp of the same
  /// problem has at least as many, and at least as many variables, so its
  /// sizes do too) and `max_binaries` binaries; the face rows are read from
  /// the problem. Memory: O(max_rows · max_continuous) for the QP,
  /// O(groups · max_continuous) for the parents' working sets.
  /// @throws std::invalid_argument if a size is negative or settings.Validate() fails.
  FaceBranchAndBound(int max_continuous, int max_rows, int max_binaries, BnbSettings settings = {});
  ~FaceBranchAndBound();
  FaceBranchAndBound(FaceBranchAndBound&&) noexcept;
  FaceBranchAndBound& operator=(FaceBranchAndBound&&) noexcept;

  /// Solves `problem`; overwrites *result and returns result->status. Bad
  /// values give kInvalidInput, never a throw.
  /// @param hint nullopt, or one entry per binary in {-1, 0, 1} (binary_indices
  ///        order), as HintFromGuide() gives: a group's hinted face is its first
  ///        face with hint 1 (not impossible); a group without one has no opinion.
  /// @param faces if not null, receives the chosen face (0..5) of every group
  ///        (order of problem.groups) when HasSolution(status), else -1s.
  /// @param initial_point if not null, a point y over the continuous variables
  ///        near the expected solution (the closed loop's previous plan, shifted
  ///        by one sample): the rows and bounds it meets with equality (within
  ///        the QP's tolerance) start the first relaxation as its working set.
  ///        It changes the QP iterations, never the answer; ignored if its
  ///        size is not the number of continuous variables.
  /// @param root_hint if not null, asked for a hint at the root (file comment);
  ///        a malformed answer throws as a malformed hint does.
  /// @throws std::invalid_argument if the problem is empty (num_variables = 0: no
  ///         disjunctive form), CheckShapes() fails, the problem exceeds the
  ///         sizes, the hint is malformed, or result is null.
  BnbStatus Solve(const DisjunctiveQp& problem, const BinaryHint& hint, BnbResult* result,
                  Eigen::VectorXi* faces = nullptr, const Eigen::VectorXd* initial_point = nullptr,
                  const RootHint* root_hint = nullptr);

  [[nodiscard]] const BnbSettings& settings() const;
  /// @throws std::invalid_argument if settings.Validate() fails (nothing changes then).
  void set_settings(const BnbSettings& settings);

  [[nodiscard]] int max_variables() const;  ///< max_continuous + max_binaries
  [[nodiscard]] int max_continuous() const;
  [[nodiscard]] int max_constraints() const;
  [[nodiscard]] int max_binaries() const;

 private:
  class Impl;  // the search's state and workspaces (the .cc file)
  std::unique_ptr<Impl> impl_;
};

}  // namespace hmpc::mpc
