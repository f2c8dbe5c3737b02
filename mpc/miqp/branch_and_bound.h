#pragma once

/// @file
/// BranchAndBound: an exact branch and bound for a Miqp (see miqp.h), with
/// QP relaxations by DenseQpSolver.
///
/// Relaxation. A node fixes some binaries to 0 or 1 (through their bounds); its
/// relaxation is the QP with the other binaries in [0, 1]. Variables that the
/// problem itself fixes (x_lower = x_upper, after rounding a binary's bounds
/// inward) are left out of every relaxation QP: their values move into f, the
/// row bounds and the constant, and the QP's working sets never carry them
/// (the seed's MLD fixes δ_0, and without the trap in_j and trapped too; in
/// its small QPs they were a third of every working set to rebuild). The QP solver needs H
/// positive definite, but binaries often carry no cost (the avoid encoding), so
/// H is singular on them. The relaxation therefore minimizes
///   ½ xᵀHx + fᵀx + constant + Σ_{i binary, H_ii < 2ε_i} ε_i (x_i² − x_i),
///   ε_i = binary_regularization · max(1, max_r A_ri²),
/// i.e. H_ii += 2ε_i and f_i −= ε_i. The added term is 0 at x_i ∈ {0, 1}, so
/// every integer point keeps its exact cost, and ≤ 0 on [0, 1], so the
/// relaxation stays a lower bound on the original problem over the node (weaker
/// by at most Σ ε_i / 4). ε_i is scaled by the binary's largest row coefficient
/// (its big-M) so that, in the QP's H⁻¹ metric, the binary does not swamp the
/// continuous part of its rows: a scale from H's diagonal (up to 10⁹ for the
/// R-50 at horizon 12) made the bound useless, a tiny fixed ε broke the QP
/// numerically. All reported costs are evaluated with the original objective.
/// H must be positive definite on the continuous variables (the hybrid MPC
/// problems are); otherwise the status is kInvalidInput.
///
/// Search (the ideas of DAQP's branch and bound, Arnström et al. 2022, with
/// group branching):
/// - Groups: at-least-one and exactly-one rows over costless binaries that only
///   loosen their other rows (internal/binary_groups.h; the avoid formulation's
///   faces) are found in the problem's own rows. While a group is undecided its
///   binaries are 0 and its rows are out of the node's QP, which is then still
///   a lower bound and carries no regularization; branching on it opens one
///   child per member (that member 1, the others 0), which between them hold an
///   optimum of the parent. A node whose point satisfies every undecided group
///   with one member each, every row checked (QpSettings::primal_tolerance,
///   relative to 1 + |the row's bound with the binaries' part moved into it|, as
///   the QP with the binaries fixed would hold it, never to a bound that still
///   holds a big-M), offers that point as an incumbent and is done if
///   it costs no more than the node's bound; otherwise, or if some group has no
///   member that holds, it branches on the first such group in row order (the
///   earliest step when rows are ordered by step). Children: the hint's member
///   first, then by increasing violation at the node's point.
/// - Binaries outside groups: the most fractional, max min(x_i, 1 − x_i); ties
///   by the lowest position in binary_indices (the earliest time step when
///   binaries are ordered by step). They are branched before the groups. The
///   child that agrees with the hint is explored first; without an opinion, the
///   one x_i rounds to (x_i ≥ 0.5 → 1).
/// - Rounding at the root (BnbSettings::root_rounding): when the root branches
///   on a binary outside groups, its point with every binary rounded, then
///   flipped one binary at a time while a flip lowers the rows' summed
///   violation (each row's relative to its norm; at most three passes), is
///   solved with the binaries fixed: one QP, an incumbent if it is feasible. On
///   the seed's MLD with the trap eliminated it gives the optimum at the second
///   QP (the dive's first leaf cost 21 times the optimum). Skipped when every
///   free binary is in a group: measured on the R-50 avoid MIQPs, its incumbent
///   only started the best-bound phase sooner (6 boxes, N = 12: gap 13% instead
///   of 2.9% at 20,000 nodes).
/// - Node selection: BnbSettings::node_selection (depth-first until the first
///   incumbent, then best bound, by default).
/// - Warm start: every node starts from its parent's final working set; the
///   child taken right after its parent reuses the parent's factorization.
/// - Pruning: the incumbent's cost minus the pruning tolerance (bnb_types.h) is
///   the QP cutoff, so a node that cannot improve stops as soon as its dual
///   objective proves it.
/// - An integral relaxation whose binaries are not exactly 0/1 is polished: the
///   binaries are fixed to their rounded values and the QP re-solved, so the
///   incumbent satisfies the constraints within the QP tolerance.
/// - Hint: a full assignment is tried first as the incumbent (one QP with every
///   binary fixed); a hint that gives no incumbent (partial, or infeasible)
///   orders the children. It never changes which binary is branched on, so it
///   changes the work, never the answer. A feasible full hint does not reorder
///   (its leaf is already evaluated), so depth-first it never enlarges the tree.
///
/// Memory: the QP workspace, the open-node stack (max_binaries + 2) and the
/// working-set pool are sized in the constructor. Solve() allocates nothing on
/// its success path when called again on a problem of the same size, except
/// when best-bound search holds more open nodes than ever before in this
/// instance. Not thread-safe: one instance per thread.

#include <memory>

#include "hmpc/mpc/miqp/bnb_types.h"
#include "hmpc/mpc/miqp/miqp.h"

namespace hmpc::mpc {

class BranchAndBound {
 public:
  /// Sizes every workspace for problems with at most these dimensions.
  /// @throws std::invalid_argument if a size is negative, max_binaries >
  ///         max_variables, or settings.Validate() fails.
  BranchAndBound(int max_variables, int max_constraints, int max_binaries,
                 BnbSettings settings = {});
  ~BranchAndBound();
  BranchAndBound(BranchAndBound&&) noexcept;
  BranchAndBound& operator=(BranchAndBound&&) noexcept;

  /// Solves `problem` and overwrites *result; returns result->status.
  /// Bad values (NaN/Inf, lower > upper, a non-symmetric H, H not positive
  /// definite on the continuous variables) give kInvalidInput, never a throw.
  /// @param hint nullopt, or one entry per binary in {-1, 0, 1} (-1: no opinion).
  /// @throws std::invalid_argument if CheckShapes(problem) fails, the problem
  ///         is larger than the constructor's sizes, the hint has the wrong
  ///         length or an entry outside {-1, 0, 1}, or result is null.
  BnbStatus Solve(const Miqp& problem, const BinaryHint& hint, BnbResult* result);

  [[nodiscard]] const BnbSettings& settings() const;
  /// @throws std::invalid_argument if settings.Validate() fails (nothing changes then).
  void set_settings(const BnbSettings& settings);

  [[nodiscard]] int max_variables() const;
  [[nodiscard]] int max_constraints() const;
  [[nodiscard]] int max_binaries() const;

 private:
  class Impl;  // the search's state and workspaces (the .cc file)
  std::unique_ptr<Impl> impl_;
};

}  // namespace hmpc::mpc
