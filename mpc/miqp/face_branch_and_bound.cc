#include "mpc/miqp/face_branch_and_bound.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "geometry/contract.h"

namespace hmpc::mpc {
namespace {

constexpr int kFaces = 6;

}  // namespace

FaceBranchAndBound::FaceBranchAndBound(int max_variables, int max_constraints, int max_binaries,
                                       BnbSettings settings)
    : max_variables_(internal::CheckedSizes("FaceBranchAndBound", max_variables, max_constraints,
                                            max_binaries)),
      max_constraints_(max_constraints),
      max_binaries_(max_binaries),
      settings_(internal::ValidatedSettings(settings)),
      // The QP: the continuous variables; the binary-free rows plus at most two
      // half-spaces per face binary (segment-safe).
      search_(max_variables, max_constraints + 2 * max_binaries, 5 * max_binaries + 2,
              max_binaries + 2, std::min(6 * settings_.max_nodes + 2, 1 << 16), settings_) {
  const int max_rows = max_constraints + 2 * max_binaries;
  continuous_.reserve(static_cast<size_t>(max_variables));
  faces_.reserve(static_cast<size_t>(max_binaries));
  group_order_.reserve(static_cast<size_t>(max_binaries));
  decided_.reserve(static_cast<size_t>(max_binaries));
  hint_face_.reserve(static_cast<size_t>(max_binaries));
  incumbent_faces_.reserve(static_cast<size_t>(max_binaries));
  named_rows_.reserve(static_cast<size_t>(max_constraints));
  row_has_binary_.reserve(static_cast<size_t>(max_constraints));
  base_rows_.reserve(static_cast<size_t>(max_constraints));
  face_upper_.resize(max_rows);
  incumbent_x_.resize(max_variables);
  w_.resize(max_variables);
  hw_.resize(max_variables);
}

void FaceBranchAndBound::set_settings(const BnbSettings& settings) {
  internal::ValidatedSettings(settings);
  search_.set_settings(settings);
  settings_ = settings;
}

void FaceBranchAndBound::ApplyPath(int decision) {
  for (Eigen::Index r = num_base_rows_; r < qp_.upper.size(); ++r) qp_.upper[r] = kInfinity;
  std::fill(decided_.begin(), decided_.end(), -1);
  const auto activate = [&](int group, int face) {
    const FaceRows& rows = faces_[static_cast<size_t>(kFaces * group + face)];
    for (int r = rows.first_row; r < rows.first_row + rows.num_rows; ++r) {
      qp_.upper[r] = face_upper_[r];
    }
    if (decided_[static_cast<size_t>(group)] < 0) decided_[static_cast<size_t>(group)] = face;
  };
  for (size_t k = 0; k < faces_.size(); ++k) {
    if (faces_[k].forced) activate(static_cast<int>(k) / kFaces, static_cast<int>(k) % kFaces);
  }
  const std::vector<internal::Decision>& decisions = search_.decisions();
  for (int d = decision; d >= 0; d = decisions[static_cast<size_t>(d)].parent) {
    activate(decisions[static_cast<size_t>(d)].item, decisions[static_cast<size_t>(d)].choice);
  }
}

double FaceBranchAndBound::FaceViolation(int group, int face, const Eigen::VectorXd& x) const {
  const FaceRows& rows = faces_[static_cast<size_t>(kFaces * group + face)];
  double violation = -kInfinity;
  for (int r = rows.first_row; r < rows.first_row + rows.num_rows; ++r) {
    violation = std::max(violation, qp_.A.row(r).dot(x) - face_upper_[r]);
  }
  return violation;
}

void FaceBranchAndBound::OfferIncumbent(const HybridMpcProblem& problem, bool from_hint,
                                        BnbResult* result) {
  const Miqp& miqp = problem.miqp;
  const Eigen::VectorXd& x = search_.qp_result().x;
  // The Miqp cost at (x, any δ): binaries carry no cost (checked in Solve()).
  w_.setZero();
  for (size_t a = 0; a < continuous_.size(); ++a) {
    w_[continuous_[a]] = x[static_cast<Eigen::Index>(a)];
  }
  hw_.noalias() = miqp.H * w_;
  const double cost = 0.5 * w_.dot(hw_) + miqp.f.dot(w_) + miqp.constant;
  if (!search_.Improves(cost)) return;
  incumbent_x_.head(qp_.f.size()) = x;
  const int num_groups = static_cast<int>(decided_.size());
  for (int g = 0; g < num_groups; ++g) {
    int face = decided_[static_cast<size_t>(g)];
    if (face < 0) {  // the face that holds best (ties: lowest)
      double best = kInfinity;
      for (int f = 0; f < kFaces; ++f) {
        if (!faces_[static_cast<size_t>(kFaces * g + f)].possible) continue;
        const double violation = FaceViolation(g, f, x);
        if (violation < best) {
          best = violation;
          face = f;
        }
      }
    }
    incumbent_faces_[static_cast<size_t>(g)] = face;
  }
  search_.AcceptIncumbent(cost, from_hint, result);
}

BnbStatus FaceBranchAndBound::Solve(const HybridMpcProblem& problem, const BinaryHint& hint,
                                    BnbResult* result, Eigen::VectorXi* faces) {
  HMPC_THROW_UNLESS(result != nullptr, "FaceBranchAndBound::Solve: result is null");
  const Miqp& miqp = problem.miqp;
  CheckShapes(miqp);
  HMPC_THROW_UNLESS(problem.formulation == Formulation::kAvoid,
                    "FaceBranchAndBound needs the avoid formulation (the paper formulation has "
                    "no face groups; use BranchAndBound)");
  const int n = miqp.num_variables();
  const int m = miqp.num_constraints();
  const int nb = miqp.num_binaries();
  const int num_groups = static_cast<int>(problem.groups.size());
  internal::CheckFits("FaceBranchAndBound", n, m, nb, max_variables_, max_constraints_,
                      max_binaries_);
  HMPC_THROW_UNLESS(kFaces * num_groups <= nb, "problem has " + std::to_string(num_groups) +
                                                   " groups but only " + std::to_string(nb) +
                                                   " binaries");
  internal::CheckHint(hint, nb);
  search_.Begin(miqp.constant, result);
  BnbInfo& info = result->info;
  const auto finish = [&](BnbStatus status) {
    search_.Finish(status, result);
    WriteSolution(problem, result, faces);
    return status;
  };

  // Structure checks (contract): binaries without cost, rows with binaries all
  // encoding rows, half-spaces free of binaries.
  continuous_.clear();
  {
    size_t next = 0;
    for (int i = 0; i < n; ++i) {
      if (next < miqp.binary_indices.size() && miqp.binary_indices[next] == i) {
        ++next;
        continue;
      }
      continuous_.push_back(i);
    }
  }
  for (const int i : miqp.binary_indices) {
    HMPC_THROW_UNLESS(miqp.f[i] == 0.0 && miqp.H.row(i).cwiseAbs().maxCoeff() == 0.0 &&
                          miqp.H.col(i).cwiseAbs().maxCoeff() == 0.0,
                      "binary variable " + std::to_string(i) +
                          " has a cost; the face branch and bound needs cost-free face binaries");
  }
  if (std::optional<std::string> error = FindDataError(miqp)) {
    info.message = *error;
    return finish(BnbStatus::kInvalidInput);
  }
  if (!internal::IsSymmetric(miqp.H)) {
    info.message = "Miqp::H is not symmetric";
    return finish(BnbStatus::kInvalidInput);
  }

  // Encoding rows are the ones the groups name; count the other rows and the face rows.
  // A face whose binary cannot be 1 never enters a relaxation: no rows.
  const auto can_hold = [&](const DisjunctionFace& face) {
    return !face.impossible && face.binary >= 0 && face.binary < n &&
           miqp.x_upper[face.binary] >= 0.5;
  };
  int num_face_rows = 0;
  for (const DisjunctionGroup& group : problem.groups) {
    for (const DisjunctionFace& face : group.faces) {
      for (const HalfSpaceRow& half : face.half_spaces) {
        HMPC_THROW_UNLESS(half.g.size() <= n,
                          "a face half-space has " + std::to_string(half.g.size()) +
                              " coefficients; expected at most " + std::to_string(n));
        if (can_hold(face) && half.g.cwiseAbs().maxCoeff() > 0.0) ++num_face_rows;
      }
    }
  }
  // The rows with a binary, found column by column (A is column-major).
  row_has_binary_.assign(static_cast<size_t>(m), false);
  for (const int i : miqp.binary_indices) {
    const auto column = miqp.A.col(i);
    for (int r = 0; r < m; ++r) {
      if (column[r] != 0.0) row_has_binary_[static_cast<size_t>(r)] = true;
    }
  }
  int num_base_rows = 0;
  for (int r = 0; r < m; ++r) num_base_rows += row_has_binary_[static_cast<size_t>(r)] ? 0 : 1;
  num_base_rows_ = num_base_rows;
  const int nc = static_cast<int>(continuous_.size());
  const int rows = num_base_rows + num_face_rows;
  HMPC_THROW_UNLESS(rows <= max_constraints_ + 2 * max_binaries_,
                    "the face relaxation has " + std::to_string(rows) + " rows; at most " +
                        std::to_string(max_constraints_ + 2 * max_binaries_) + " fit");

  qp_.H.resize(nc, nc);
  qp_.f.resize(nc);
  qp_.A.resize(rows, nc);
  qp_.lower.resize(rows);
  qp_.upper.resize(rows);
  qp_.x_lower.resize(nc);
  qp_.x_upper.resize(nc);
  for (int a = 0; a < nc; ++a) {
    const int i = continuous_[static_cast<size_t>(a)];
    for (int b = 0; b < nc; ++b) qp_.H(a, b) = miqp.H(i, continuous_[static_cast<size_t>(b)]);
    qp_.f[a] = miqp.f[i];
    qp_.x_lower[a] = miqp.x_lower[i];
    qp_.x_upper[a] = miqp.x_upper[i];
  }
  // The rows that the groups name (their encoding), to check the rows with binaries.
  named_rows_.assign(static_cast<size_t>(m), false);
  for (const DisjunctionGroup& group : problem.groups) {
    if (group.at_least_one_row >= 0 && group.at_least_one_row < m) {
      named_rows_[static_cast<size_t>(group.at_least_one_row)] = true;
    }
    for (const DisjunctionFace& face : group.faces) {
      for (const int r : face.big_m_rows) {
        if (r >= 0 && r < m) named_rows_[static_cast<size_t>(r)] = true;
      }
    }
  }
  base_rows_.clear();
  for (int r = 0; r < m; ++r) {
    if (row_has_binary_[static_cast<size_t>(r)]) {
      HMPC_THROW_UNLESS(
          named_rows_[static_cast<size_t>(r)],
          "Miqp row " + std::to_string(r) + " involves a binary but encodes no face of a group");
      continue;
    }
    qp_.lower[static_cast<Eigen::Index>(base_rows_.size())] = miqp.lower[r];
    qp_.upper[static_cast<Eigen::Index>(base_rows_.size())] = miqp.upper[r];
    base_rows_.push_back(r);
  }
  for (int a = 0; a < nc; ++a) {  // column by column, as A is stored
    const auto from = miqp.A.col(continuous_[static_cast<size_t>(a)]);
    auto to = qp_.A.col(a);
    for (int k = 0; k < num_base_rows; ++k) to[k] = from[base_rows_[static_cast<size_t>(k)]];
  }
  int row = num_base_rows;
  faces_.assign(static_cast<size_t>(kFaces * num_groups), FaceRows{});
  const double tolerance = settings_.qp.primal_tolerance;
  for (int g = 0; g < num_groups; ++g) {
    const DisjunctionGroup& group = problem.groups[static_cast<size_t>(g)];
    for (int f = 0; f < kFaces; ++f) {
      const DisjunctionFace& face = group.faces[static_cast<size_t>(f)];
      FaceRows& out = faces_[static_cast<size_t>(kFaces * g + f)];
      out.first_row = row;
      HMPC_THROW_UNLESS(face.binary >= 0 && face.binary < n,
                        "group " + std::to_string(g) + " face " + std::to_string(f) +
                            " has binary index " + std::to_string(face.binary));
      out.possible = can_hold(face);
      out.forced = miqp.x_lower[face.binary] > 0.5;
      for (const HalfSpaceRow& half : face.half_spaces) {
        if (!can_hold(face)) break;
        if (!(half.g.cwiseAbs().maxCoeff() > 0.0)) {  // a constant row (p_0)
          out.possible = out.possible && half.h >= -tolerance;
          continue;
        }
        double least = 0.0;  // min of g·x over the variable bounds (interval test)
        for (const int i : miqp.binary_indices) {
          if (i >= half.g.size()) break;  // increasing: the rest lie beyond g
          HMPC_THROW_UNLESS(half.g[i] == 0.0, "a half-space of group " + std::to_string(g) +
                                                  " face " + std::to_string(f) +
                                                  " involves binary variable " + std::to_string(i));
        }
        for (int a = 0; a < nc; ++a) {
          const int i = continuous_[static_cast<size_t>(a)];
          const double coefficient = i < half.g.size() ? half.g[i] : 0.0;
          qp_.A(row, a) = coefficient;
          if (coefficient != 0.0) {
            least += coefficient * (coefficient > 0.0 ? qp_.x_lower[a] : qp_.x_upper[a]);
          }
        }
        out.possible = out.possible && !(least > half.h + tolerance);
        qp_.lower[row] = -kInfinity;
        qp_.upper[row] = kInfinity;
        face_upper_[row] = half.h;
        ++row;
      }
      out.num_rows = row - out.first_row;
      out.forced = out.forced && out.possible;
    }
  }
  HMPC_DEMAND(row == rows);

  group_order_.resize(static_cast<size_t>(num_groups));
  for (int g = 0; g < num_groups; ++g) group_order_[static_cast<size_t>(g)] = g;
  std::sort(group_order_.begin(), group_order_.end(), [&](int a, int b) {
    const DisjunctionGroup& ga = problem.groups[static_cast<size_t>(a)];
    const DisjunctionGroup& gb = problem.groups[static_cast<size_t>(b)];
    if (ga.step != gb.step) return ga.step < gb.step;
    if (ga.box != gb.box) return ga.box < gb.box;
    return a < b;
  });
  decided_.assign(static_cast<size_t>(num_groups), -1);
  incumbent_faces_.assign(static_cast<size_t>(num_groups), -1);
  hint_face_.assign(static_cast<size_t>(num_groups), -1);
  bool full_hint = hint.has_value() && num_groups > 0;
  if (hint) {
    // Position of each binary in binary_indices, by binary search (they are increasing).
    for (int g = 0; g < num_groups; ++g) {
      for (int f = 0; f < kFaces && hint_face_[static_cast<size_t>(g)] < 0; ++f) {
        const int i = problem.groups[static_cast<size_t>(g)].faces[static_cast<size_t>(f)].binary;
        const auto it = std::lower_bound(miqp.binary_indices.begin(), miqp.binary_indices.end(), i);
        if (it == miqp.binary_indices.end() || *it != i) continue;
        const Eigen::Index k = it - miqp.binary_indices.begin();
        if ((*hint)[k] == 1 && faces_[static_cast<size_t>(kFaces * g + f)].possible) {
          hint_face_[static_cast<size_t>(g)] = f;
        }
      }
      full_hint = full_hint && hint_face_[static_cast<size_t>(g)] >= 0;
    }
  }

  if (full_hint) {
    int last = -1;
    for (int g = 0; g < num_groups; ++g) {
      last = search_.AddDecision({last, g, hint_face_[static_cast<size_t>(g)]});
    }
    ApplyPath(last);
    const std::optional<BnbStatus> stop = search_.TryHint(
        qp_,
        [&] {
          OfferIncumbent(problem, /*from_hint=*/true, result);
        },
        result);
    if (stop) {
      WriteSolution(problem, result, faces);
      return *stop;
    }
    search_.ClearDecisions();
  }

  search_.Run(
      qp_,
      [&](int decision) {
        ApplyPath(decision);
      },
      [&](const internal::OpenNode& node, double cost) {
        return Expand(problem, node, cost, result);
      },
      result);
  WriteSolution(problem, result, faces);
  return result->status;
}

internal::Expansion FaceBranchAndBound::Expand(const HybridMpcProblem& problem,
                                               const internal::OpenNode& node, double cost,
                                               BnbResult* result) {
  const Eigen::VectorXd& x = search_.qp_result().x;
  const double tolerance = settings_.qp.primal_tolerance;
  // The first violated disjunction by (step, box).
  int branch = -1;
  std::array<double, kFaces> violation{};
  for (const int g : group_order_) {
    if (decided_[static_cast<size_t>(g)] >= 0) continue;
    double least = kInfinity;
    for (int f = 0; f < kFaces; ++f) {
      violation[static_cast<size_t>(f)] = kInfinity;
      if (!faces_[static_cast<size_t>(kFaces * g + f)].possible) continue;
      violation[static_cast<size_t>(f)] = FaceViolation(g, f, x);
      least = std::min(least, violation[static_cast<size_t>(f)]);
    }
    if (least > tolerance) {
      branch = g;
      break;
    }
  }
  if (branch < 0) {
    OfferIncumbent(problem, /*from_hint=*/false, result);
    return internal::Expansion::kNext;
  }

  // Children: possible faces, the hint's first (unless the hint gave the
  // incumbent: bnb_types.h), then by violation (ties: lowest face).
  std::array<int, kFaces> children{};
  int num_children = 0;
  for (int f = 0; f < kFaces; ++f) {
    if (faces_[static_cast<size_t>(kFaces * branch + f)].possible)
      children[static_cast<size_t>(num_children++)] = f;
  }
  if (num_children == 0) {
    ++result->info.nodes_infeasible;
    return internal::Expansion::kNext;
  }
  const int hinted = settings_.hint_child_first && !result->info.hint_feasible
                         ? hint_face_[static_cast<size_t>(branch)]
                         : -1;
  const auto before = [&](int a, int b) {
    if ((a == hinted) != (b == hinted)) return a == hinted;
    return violation[static_cast<size_t>(a)] < violation[static_cast<size_t>(b)];
  };
  for (int c = 1; c < num_children; ++c) {  // insertion sort: stable, no allocation
    const int face = children[static_cast<size_t>(c)];
    int d = c;
    for (; d > 0 && before(face, children[static_cast<size_t>(d - 1)]); --d) {
      children[static_cast<size_t>(d)] = children[static_cast<size_t>(d - 1)];
    }
    children[static_cast<size_t>(d)] = face;
  }
  search_.PushChildren(node, cost, branch, children.data(), num_children,
                       search_.qp_result().working_set);
  return internal::Expansion::kNext;
}

void FaceBranchAndBound::WriteSolution(const HybridMpcProblem& problem, BnbResult* result,
                                       Eigen::VectorXi* faces) const {
  const Miqp& miqp = problem.miqp;
  const int n = miqp.num_variables();
  const int nb = miqp.num_binaries();
  const int num_groups = static_cast<int>(problem.groups.size());
  if (search_.has_incumbent() && result->status != BnbStatus::kInvalidInput) {
    result->x.setZero(n);
    for (size_t a = 0; a < continuous_.size(); ++a) {
      result->x[continuous_[a]] = incumbent_x_[static_cast<Eigen::Index>(a)];
    }
    for (int i : miqp.binary_indices) {
      if (miqp.x_lower[i] > 0.5) result->x[i] = 1.0;  // forced faces
    }
    for (int g = 0; g < num_groups; ++g) {
      const int face = incumbent_faces_[static_cast<size_t>(g)];
      if (face >= 0) {
        result->x[problem.groups[static_cast<size_t>(g)].faces[static_cast<size_t>(face)].binary] =
            1.0;
      }
    }
    result->delta.resize(nb);
    for (int k = 0; k < nb; ++k) {
      result->delta[k] = result->x[miqp.binary_indices[static_cast<size_t>(k)]] > 0.5 ? 1 : 0;
    }
    if (faces != nullptr) {
      faces->resize(num_groups);
      for (int g = 0; g < num_groups; ++g) (*faces)[g] = incumbent_faces_[static_cast<size_t>(g)];
    }
  } else {
    result->x.setConstant(n, std::numeric_limits<double>::quiet_NaN());
    result->delta.setConstant(nb, -1);
    if (faces != nullptr) faces->setConstant(num_groups, -1);
  }
}

}  // namespace hmpc::mpc
