#include "hmpc/mpc/miqp/internal/binary_groups.h"

#include <algorithm>
#include <cmath>
#include <cstddef>

namespace hmpc::mpc::internal {
namespace {

// Equal up to rounding of the data (the bounds may carry a fixed variable's shift).
bool Near(double a, double b) {
  return std::abs(a - b) <= 1e-12 * std::max(1.0, std::abs(b));
}

// The coefficient c if row r is Σ c·x_i over two or more free binaries and
// nothing else, with lower side c and upper side c (exactly one) or at least
// c·|G| (at least one); 0 otherwise.
double GroupCoefficient(const Eigen::MatrixXd& A, const Eigen::VectorXd& lower,
                        const Eigen::VectorXd& upper, const std::vector<int>& column_binary,
                        Eigen::Index r) {
  double c = 0.0;
  int count = 0;
  for (Eigen::Index i = 0; i < A.cols(); ++i) {
    const int k = column_binary[static_cast<std::size_t>(i)];
    const double a = A(r, i);
    if (a == 0.0 || k == -2) continue;
    if (k < 0 || a < 0.0 || (count > 0 && a != c)) return 0.0;
    c = a;
    ++count;
  }
  if (count < 2 || !Near(lower[r], c)) return 0.0;
  const bool exactly_one = Near(upper[r], c);
  const bool at_least_one = upper[r] >= c * count * (1.0 - 1e-12);
  return exactly_one || at_least_one ? c : 0.0;
}

// Lowering variable i only loosens every row but `group_row` (see the header).
bool Monotone(const Eigen::MatrixXd& A, const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
              Eigen::Index i, Eigen::Index group_row) {
  for (Eigen::Index r = 0; r < A.rows(); ++r) {
    if (r == group_row) continue;
    const double a = A(r, i);
    if ((a > 0.0 && std::isfinite(lower[r])) || (a < 0.0 && std::isfinite(upper[r]))) {
      return false;
    }
  }
  return true;
}

}  // namespace

void BinaryGroups::Clear(int num_binaries, int num_rows) {
  groups.clear();
  members.clear();
  member_column.clear();
  member_first.clear();
  member_count.clear();
  member_rows.clear();
  member_coefficients.clear();
  rows.clear();
  group_of.assign(static_cast<std::size_t>(num_binaries), -1);
  base_drops.assign(static_cast<std::size_t>(num_rows), 0);
  row_mark.assign(static_cast<std::size_t>(num_rows), -1);
}

void FindBinaryGroups(const Eigen::MatrixXd& A, const Eigen::VectorXd& lower,
                      const Eigen::VectorXd& upper, const std::vector<int>& column_binary,
                      const std::vector<char>& costless, BinaryGroups* out) {
  const Eigen::Index m = A.rows();
  const Eigen::Index n = A.cols();
  out->Clear(static_cast<int>(costless.size()), static_cast<int>(m));
  const auto is_member = [&](Eigen::Index r, Eigen::Index i) {
    return A(r, i) != 0.0 && column_binary[static_cast<std::size_t>(i)] >= 0;
  };
  for (Eigen::Index r = 0; r < m; ++r) {
    const double c = GroupCoefficient(A, lower, upper, column_binary, r);
    if (c == 0.0) continue;
    bool accepted = true;
    for (Eigen::Index i = 0; i < n && accepted; ++i) {
      if (!is_member(r, i)) continue;
      const int k = column_binary[static_cast<std::size_t>(i)];
      accepted = costless[static_cast<std::size_t>(k)] != 0 &&
                 out->group_of[static_cast<std::size_t>(k)] < 0 && Monotone(A, lower, upper, i, r);
    }
    if (!accepted) continue;
    const int g = out->num_groups();
    BinaryGroup group;
    group.row = static_cast<int>(r);
    group.coefficient = c;
    group.first_member = static_cast<int>(out->members.size());
    group.first_row = static_cast<int>(out->rows.size());
    out->rows.push_back(static_cast<int>(r));
    out->row_mark[static_cast<std::size_t>(r)] = g;
    for (Eigen::Index i = 0; i < n; ++i) {
      if (!is_member(r, i)) continue;
      const int k = column_binary[static_cast<std::size_t>(i)];
      out->group_of[static_cast<std::size_t>(k)] = g;
      ++group.num_members;
      out->members.push_back(k);
      out->member_column.push_back(static_cast<int>(i));
      out->member_first.push_back(static_cast<int>(out->member_rows.size()));
      int count = 0;
      for (Eigen::Index row = 0; row < m; ++row) {
        if (row == r || A(row, i) == 0.0) continue;
        out->member_rows.push_back(static_cast<int>(row));
        out->member_coefficients.push_back(A(row, i));
        ++count;
        if (out->row_mark[static_cast<std::size_t>(row)] != g) {
          out->row_mark[static_cast<std::size_t>(row)] = g;
          out->rows.push_back(static_cast<int>(row));
        }
      }
      out->member_count.push_back(count);
    }
    group.num_rows = static_cast<int>(out->rows.size()) - group.first_row;
    for (int j = group.first_row; j < group.first_row + group.num_rows; ++j) {
      ++out->base_drops[static_cast<std::size_t>(out->rows[static_cast<std::size_t>(j)])];
    }
    out->groups.push_back(group);
  }
}

}  // namespace hmpc::mpc::internal
