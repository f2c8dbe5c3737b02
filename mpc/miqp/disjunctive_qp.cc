#include "mpc/miqp/disjunctive_qp.h"

#include <algorithm>
#include <string>

#include "geometry/contract.h"

namespace hmpc::mpc {

void CheckShapes(const DisjunctiveQp& problem) {
  CheckShapes(problem.base);
  const int nc = problem.num_continuous();
  const int rows = problem.num_face_rows();
  HMPC_THROW_UNLESS(problem.base.num_variables() == nc,
                    "DisjunctiveQp: base has " + std::to_string(problem.base.num_variables()) +
                        " variables but continuous names " + std::to_string(nc));
  HMPC_THROW_UNLESS(problem.face_A.rows() == rows && problem.face_A.cols() == nc &&
                        problem.face_big_m.size() == rows,
                    "DisjunctiveQp: face_A is " + std::to_string(problem.face_A.rows()) + "x" +
                        std::to_string(problem.face_A.cols()) + ", face_upper has " +
                        std::to_string(rows) + " and face_big_m " +
                        std::to_string(problem.face_big_m.size()) + " entries; expected " +
                        std::to_string(rows) + "x" + std::to_string(nc));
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
