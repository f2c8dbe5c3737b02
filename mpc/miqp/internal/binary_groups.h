#pragma once

/// @file
/// Disjunctive groups of binaries, found in a Miqp's own rows, for
/// BranchAndBound's group branching. Not part of the API.
///
/// A group is a row Σ_{i∈G} c·x_i ≥ c (at least one, upper side ≥ c·|G|) or
/// = c (exactly one), c > 0, over two or more free binaries and nothing else,
/// whose members are all *monotone*: a member i has no cost of its own (column
/// i of H and f_i are zero) and lowering it can only loosen every other row it
/// is in (a positive coefficient only on rows without a lower side, a negative
/// one only on rows without an upper side). The avoid formulation's face rows
/// a·y + M δ ≤ h + M and Σ_f δ_f ≥ 1 are such groups; the seed's MLD, whose
/// propositions are equivalences, has none.
///
/// Two facts make a group a branching object that needs no regularized binary:
/// - Covering: any feasible point with several members at 1 stays feasible and
///   no costlier with all but one of them lowered to 0 (monotone; a member is
///   in no other group's row, since that row would have a lower side). So the
///   children "member j = 1, the others 0", one per member, hold an optimum of
///   their parent between them.
/// - Relaxing: while a group is undecided its members are fixed to 0 and every
///   row that holds a member, the group's row included, is dropped (both sides
///   infinite). Dropping rows and fixing costless members that only loosen rows
///   can only lower the optimum, so the node's QP is a lower bound, and it has
///   no regularization term: no bound is lost to it.
/// The members are then never variables of a node's QP: at every node each is
/// 0 or 1, and its value moves into the bounds of the rows it is in.

#include <vector>

#include <Eigen/Core>

namespace hmpc::mpc::internal {

struct BinaryGroup {
  int row = -1;              ///< The at-least-one (or exactly-one) row.
  double coefficient = 0.0;  ///< c, each member's coefficient in it.
  int first_member = 0;      ///< Its members: BinaryGroups::members[first_member ...].
  int num_members = 0;
  int first_row = 0;  ///< Rows to drop while undecided (the group's row included):
  int num_rows = 0;   ///< BinaryGroups::rows[first_row ...], each once.
};

/// The groups of one problem and, per member, the rows it is in.
struct BinaryGroups {
  std::vector<BinaryGroup> groups;
  std::vector<int> members;        ///< Binary positions k (binary_indices order).
  std::vector<int> member_column;  ///< The problem's variable of members[j].
  std::vector<int> member_first;   ///< member_rows[member_first[j] ...]: the rows the
  std::vector<int> member_count;   ///< member's value switches (not the group's row),
  std::vector<int> member_rows;    ///< with its coefficient in each.
  std::vector<double> member_coefficients;
  std::vector<int> rows;        ///< See BinaryGroup::first_row.
  std::vector<int> group_of;    ///< Per binary position k: its group, or -1.
  std::vector<int> base_drops;  ///< Per row: how many groups drop it when all are undecided.
  std::vector<int> row_mark;    ///< Scratch of FindBinaryGroups, per row.

  void Clear(int num_binaries, int num_rows);
  [[nodiscard]] int num_groups() const { return static_cast<int>(groups.size()); }
};

/// Finds the groups of the rows lower <= A x <= upper: column_binary[i] is
/// variable i's binary position k if it is a free binary, -1 for a free
/// continuous variable and -2 for a variable whose fixed value the bounds
/// already hold (its coefficients are ignored); costless[k] says that column
/// k's binary has a zero column of H and a zero f. Vectors keep their capacity.
void FindBinaryGroups(const Eigen::MatrixXd& A, const Eigen::VectorXd& lower,
                      const Eigen::VectorXd& upper, const std::vector<int>& column_binary,
                      const std::vector<char>& costless, BinaryGroups* out);

}  // namespace hmpc::mpc::internal
