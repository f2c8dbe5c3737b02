#include "hmpc/mpc/miqp/disjunctive_qp.h"

#include <algorithm>
#include <string>

#include "hmpc/geometry/contract.h"

namespace hmpc::mpc {

void CheckShapes(const DisjunctiveQp& problem) {
  CheckShapes(problem.base);
  const int nc = problem.num_continuous();
  const int rows = problem.num_face_rows();
  HMPC_THROW_UNLESS(problem.base.num_variables() == nc,
                    "DisjunctiveQp: base has " + std::to_string(problem.base.num_variables()) +
                        " variables but continuous names " + std::to_string(nc));
  HMPC_THROW_UNLESS(static_cast<int>(problem.face_row.size()) == rows &&
                        problem.face_sign.size() == rows && problem.face_big_m.size() == rows,
                    "DisjunctiveQp: face_row has " + std::to_string(problem.face_row.size()) +
                        ", face_sign " + std::to_string(problem.face_sign.size()) +
                        " and face_big_m " + std::to_string(problem.face_big_m.size()) +
                        " entries; expected face_upper's " + std::to_string(rows));
  const int base_rows = problem.base.num_constraints();
  for (int r = 0; r < rows; ++r) {
    const int row = problem.face_row[static_cast<std::size_t>(r)];
    HMPC_THROW_UNLESS(row >= 0 && row < base_rows,
                      "DisjunctiveQp: face row " + std::to_string(r) + " bounds base row " +
                          std::to_string(row) + "; the base has " + std::to_string(base_rows));
    HMPC_THROW_UNLESS(problem.face_sign[r] == 1.0 || problem.face_sign[r] == -1.0,
                      "DisjunctiveQp: face_sign(" + std::to_string(r) + ") must be +1 or -1");
  }
  // Both index lists increasing and, merged, exactly 0..num_variables−1 (no
  // allocation: Solve() runs this on every call).
  for (const std::vector<int>* list : {&problem.continuous, &problem.binary_indices}) {
    for (std::size_t k = 1; k < list->size(); ++k) {
      HMPC_THROW_UNLESS((*list)[k - 1] < (*list)[k],
                        "DisjunctiveQp: continuous and binary_indices must be increasing");
    }
  }
  HMPC_THROW_UNLESS(nc + problem.num_binaries() == problem.num_variables,
                    "DisjunctiveQp: continuous and binary indices must cover all " +
                        std::to_string(problem.num_variables) + " variables");
  std::size_t a = 0, b = 0;
  for (int i = 0; i < problem.num_variables; ++i) {
    if (a < problem.continuous.size() && problem.continuous[a] == i) {
      ++a;
    } else if (b < problem.binary_indices.size() && problem.binary_indices[b] == i) {
      ++b;
    } else {
      HMPC_THROW_UNLESS(false, "DisjunctiveQp: variable " + std::to_string(i) +
                                   " is neither continuous nor binary, or is used twice");
    }
  }
  for (std::size_t g = 0; g < problem.groups.size(); ++g) {
    for (const DisjunctiveFace& face : problem.groups[g].faces) {
      HMPC_THROW_UNLESS(
          face.num_rows >= 0 && face.first_row >= 0 && face.first_row + face.num_rows <= rows,
          "DisjunctiveQp: a face of group " + std::to_string(g) + " has rows out of range");
      HMPC_THROW_UNLESS(std::binary_search(problem.binary_indices.begin(),
                                           problem.binary_indices.end(), face.binary),
                        "DisjunctiveQp: a face of group " + std::to_string(g) +
                            " has binary index " + std::to_string(face.binary) +
                            ", which is not a binary");
    }
  }
}

}  // namespace hmpc::mpc
