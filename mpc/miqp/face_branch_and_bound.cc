#include "hmpc/mpc/miqp/face_branch_and_bound.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "hmpc/geometry/contract.h"
#include "hmpc/mpc/miqp/internal/bnb_search.h"
#include "hmpc/mpc/qp/dense_qp.h"
#include "hmpc/mpc/qp/dense_qp_solver.h"

namespace hmpc::mpc {
namespace {

constexpr int kFaces = 6;

}  // namespace

// The search of FaceBranchAndBound: its settings, sizes and workspaces, sized
// once (the file comment of the header). Private to this file, so its members
// are open to FaceBranchAndBound's forwarding calls.
class FaceBranchAndBound::Impl {
 public:
  Impl(int max_continuous, int max_rows, int max_binaries, BnbSettings settings);
  BnbStatus Solve(const DisjunctiveQp& problem, const BinaryHint& hint, BnbResult* result,
                  Eigen::VectorXi* faces, const Eigen::VectorXd* initial_point,
                  const RootHint* root_hint);
  void set_settings(const BnbSettings& settings);

  struct FaceRows {
    int first_row = 0;  // in the problem's face rows
    int num_rows = 0;
    bool possible = true;
  };

  // faces_ (which faces are possible: the problem's flag and an interval test
  // of each row over the variable bounds) and group_order_ (by step, box).
  void SetUpFaces(const DisjunctiveQp& problem);
  // The rows and bounds of qp_ that `point` meets with equality (within the
  // QP's tolerance), at most one per variable, in initial_.
  const WorkingSet& TightAt(const Eigen::VectorXd& point);
  // Sets qp_'s row bounds to the base's tightened by the faces of the path
  // ending at `decision`; false if they leave a row no room (infeasible).
  bool ApplyPath(int decision);
  // Starts judging faces at a new point: the rows' cached values are stale.
  void JudgeAt();
  // Largest violation of face f of group g at the relaxed x (−∞ if it has no
  // row); x must be the point since the last JudgeAt().
  [[nodiscard]] double FaceViolation(int group, int face, const Eigen::VectorXd& x);
  // Offers qp_result_.x as an incumbent (every group satisfied).
  void OfferIncumbent(bool from_hint, BnbResult* result);
  // Appends the hint's faces as a chain of decisions; returns its last one.
  int HintPath();
  // Reads a hint into hint_face_; returns true iff it names a face for every group.
  bool ParseHint(const Eigen::VectorXi& hint);
  // Relaxes the full hint's QP from `start` and offers its point.
  internal::Expansion TryHint(const WorkingSet& start, BnbResult* result);
  // Branches the relaxed `node` (cost with the constant) on its first violated
  // group, or offers its point when every group holds; at the root, tries the
  // full hint first.
  internal::Expansion Expand(const internal::OpenNode& node, double cost, BnbResult* result);
  // Writes x, delta (and the faces) of the incumbent, or NaN / -1 without one.
  void WriteSolution(const DisjunctiveQp& problem, BnbResult* result, Eigen::VectorXi* faces) const;

  int max_variables_ = 0;
  int max_continuous_ = 0;
  int max_constraints_ = 0;
  int max_binaries_ = 0;
  BnbSettings settings_;
  internal::BnbSearch search_;

  DenseQp qp_;                       // over the continuous variables: the base rows
  std::vector<int> continuous_;      // continuous variable a is w[continuous_[a]]
  std::vector<FaceRows> faces_;      // 6 per group
  std::vector<int> group_order_;     // groups by (step, box)
  std::vector<int> decided_;         // per group: face decided on the current path, or -1
  std::vector<int> hint_face_;       // per group: the hint's face, or -1
  Eigen::VectorXd incumbent_x_;      // over the continuous variables
  std::vector<double> row_value_;    // a·x of base row r at the judged point (FaceViolation)
  std::vector<unsigned> row_stamp_;  // row_value_[r] is current iff row_stamp_[r] == stamp_
  unsigned stamp_ = 0;
  std::vector<int> incumbent_faces_;
  WorkingSet initial_;                      // from Solve()'s initial_point
  const DisjunctiveQp* problem_ = nullptr;  // during Solve()
  const RootHint* root_hint_ = nullptr;     // during Solve()
  Eigen::VectorXi root_hint_values_;        // the root hint's answer
  Eigen::VectorXd root_x_;                  // the root's relaxed point
  WorkingSet cold_;                         // empty: a cold start
  bool full_hint_ = false;                  // the hint names a face for every group
  bool hint_tried_ = false;                 // the full hint's QP has been solved
  WorkingSet root_working_set_;  // the root's, kept across the hint's QP for its children
};

FaceBranchAndBound::Impl::Impl(int max_continuous, int max_rows, int max_binaries,
                               BnbSettings settings)
    : max_variables_(internal::CheckedSizes("FaceBranchAndBound", max_continuous + max_binaries,
                                            max_rows, max_binaries)),
      max_continuous_(max_continuous),
      max_constraints_(max_rows),
      max_binaries_(max_binaries),
      settings_(internal::ValidatedSettings(settings)),
      // The QP: the continuous variables; the base rows and every face row. A
      // depth-first path decides one group per level, so at most one parent per
      // group has open children (6 binaries per group).
      search_(max_continuous, max_rows, 5 * max_binaries / 6 + 2, max_binaries / 6 + 2,
              std::min(6 * settings_.max_nodes + 2, 1 << 16), settings_) {
  continuous_.reserve(static_cast<size_t>(max_continuous));
  faces_.reserve(static_cast<size_t>(max_binaries));
  group_order_.reserve(static_cast<size_t>(max_binaries));
  decided_.reserve(static_cast<size_t>(max_binaries));
  hint_face_.reserve(static_cast<size_t>(max_binaries));
  incumbent_faces_.reserve(static_cast<size_t>(max_binaries));
  incumbent_x_.resize(max_continuous);
  row_value_.resize(static_cast<size_t>(max_rows));
  row_stamp_.assign(static_cast<size_t>(max_rows), 0U);
  initial_.rows.reserve(static_cast<size_t>(max_rows));
  initial_.bounds.reserve(static_cast<size_t>(max_continuous));
  root_working_set_.rows.reserve(static_cast<size_t>(max_rows));
  root_working_set_.bounds.reserve(static_cast<size_t>(max_continuous));
}

void FaceBranchAndBound::Impl::set_settings(const BnbSettings& settings) {
  internal::ValidatedSettings(settings);
  search_.set_settings(settings);
  settings_ = settings;
}

bool FaceBranchAndBound::Impl::ApplyPath(int decision) {
  const DisjunctiveQp& problem = *problem_;
  qp_.lower = problem.base.lower;
  qp_.upper = problem.base.upper;
  std::fill(decided_.begin(), decided_.end(), -1);
  const auto activate = [&](int group, int face) {
    const FaceRows& rows = faces_[static_cast<size_t>(kFaces * group + face)];
    for (int r = rows.first_row; r < rows.first_row + rows.num_rows; ++r) {
      const int row = problem.face_row[static_cast<size_t>(r)];
      if (problem.face_sign[r] > 0.0) {
        qp_.upper[row] = std::min(qp_.upper[row], problem.face_upper[r]);
      } else {
        qp_.lower[row] = std::max(qp_.lower[row], -problem.face_upper[r]);
      }
    }
    if (decided_[static_cast<size_t>(group)] < 0) decided_[static_cast<size_t>(group)] = face;
  };
  const std::vector<internal::Decision>& decisions = search_.decisions();
  for (int d = decision; d >= 0; d = decisions[static_cast<size_t>(d)].parent) {
    activate(decisions[static_cast<size_t>(d)].item, decisions[static_cast<size_t>(d)].choice);
  }
  // Two faces that bound one row from both sides: no room is infeasibility;
  // a crossing within the primal tolerance is roundoff (the QP would accept a
  // point that violates each by less), met at the middle.
  const double tolerance = settings_.qp.primal_tolerance;
  for (Eigen::Index row = 0; row < qp_.lower.size(); ++row) {
    const double lower = qp_.lower[row], upper = qp_.upper[row];
    if (!(lower > upper)) continue;
    if (lower - upper > tolerance * (1.0 + std::max(std::abs(lower), std::abs(upper)))) {
      return false;
    }
    qp_.lower[row] = qp_.upper[row] = 0.5 * (lower + upper);
  }
  return true;
}

void FaceBranchAndBound::Impl::JudgeAt() {
  if (++stamp_ == 0) {  // wrapped: no value is current
    std::fill(row_stamp_.begin(), row_stamp_.end(), 0U);
    stamp_ = 1;
  }
}

double FaceBranchAndBound::Impl::FaceViolation(int group, int face, const Eigen::VectorXd& x) {
  const DisjunctiveQp& problem = *problem_;
  const FaceRows& rows = faces_[static_cast<size_t>(kFaces * group + face)];
  double violation = -kInfinity;
  for (int r = rows.first_row; r < rows.first_row + rows.num_rows; ++r) {
    // The faces of every box at one point and axis share the row: its value once.
    const auto row = static_cast<size_t>(problem.face_row[static_cast<size_t>(r)]);
    if (row_stamp_[row] != stamp_) {
      row_value_[row] = qp_.A.row(static_cast<Eigen::Index>(row)).dot(x);
      row_stamp_[row] = stamp_;
    }
    violation = std::max(violation, problem.face_sign[r] * row_value_[row] - problem.face_upper[r]);
  }
  return violation;
}

void FaceBranchAndBound::Impl::OfferIncumbent(bool from_hint, BnbResult* result) {
  const Eigen::VectorXd& x = search_.qp_result().x;
  // The relaxation's cost is the MIQP's: the binaries carry no cost.
  const double cost = search_.RelaxedCost();
  if (!search_.Improves(cost)) return;
  incumbent_x_.head(qp_.f.size()) = x;
  JudgeAt();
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

void FaceBranchAndBound::Impl::SetUpFaces(const DisjunctiveQp& problem) {
  const int num_groups = static_cast<int>(problem.groups.size());
  const int nc = problem.num_continuous();
  // A face is possible unless the problem says otherwise or a row of it cannot
  // hold anywhere within the variable bounds (interval test).
  faces_.assign(static_cast<size_t>(kFaces * num_groups), FaceRows{});
  const double tolerance = settings_.qp.primal_tolerance;
  for (int g = 0; g < num_groups; ++g) {
    for (int f = 0; f < kFaces; ++f) {
      const DisjunctiveFace& face =
          problem.groups[static_cast<size_t>(g)].faces[static_cast<size_t>(f)];
      FaceRows& out = faces_[static_cast<size_t>(kFaces * g + f)];
      out.first_row = face.first_row;
      out.num_rows = face.num_rows;
      out.possible = face.possible;
      for (int r = face.first_row; r < face.first_row + face.num_rows && out.possible; ++r) {
        double least = 0.0;  // min of σ a·y over the variable bounds
        const int row = problem.face_row[static_cast<size_t>(r)];
        for (int a = 0; a < nc; ++a) {
          const double coefficient = problem.face_sign[r] * problem.base.A(row, a);
          if (coefficient != 0.0) {
            least += coefficient * (coefficient > 0.0 ? qp_.x_lower[a] : qp_.x_upper[a]);
          }
        }
        out.possible = !(least > problem.face_upper[r] + tolerance);
      }
    }
  }

  group_order_.resize(static_cast<size_t>(num_groups));
  for (int g = 0; g < num_groups; ++g) group_order_[static_cast<size_t>(g)] = g;
  std::sort(group_order_.begin(), group_order_.end(), [&](int a, int b) {
    const DisjunctiveGroup& ga = problem.groups[static_cast<size_t>(a)];
    const DisjunctiveGroup& gb = problem.groups[static_cast<size_t>(b)];
    if (ga.step != gb.step) return ga.step < gb.step;
    if (ga.box != gb.box) return ga.box < gb.box;
    return a < b;
  });
}

const WorkingSet& FaceBranchAndBound::Impl::TightAt(const Eigen::VectorXd& point) {
  const int nc = static_cast<int>(point.size());
  const int num_base_rows = static_cast<int>(qp_.upper.size());
  // The base rows and bounds that the point meets with equality; the solver
  // drops the members that do not fit (dependent, wrong-sign multipliers).
  const double tight = settings_.qp.primal_tolerance;
  // The side of [lower, upper] that `value` meets within the QP's tolerance.
  const auto side_met = [&](double value, double lower, double upper) {
    if (std::abs(value - upper) <= tight * (1.0 + std::abs(upper))) return ActiveSide::kUpper;
    if (std::abs(value - lower) <= tight * (1.0 + std::abs(lower))) return ActiveSide::kLower;
    return ActiveSide::kInactive;
  };
  initial_.rows.assign(static_cast<size_t>(num_base_rows), ActiveSide::kInactive);
  initial_.bounds.assign(static_cast<size_t>(nc), ActiveSide::kInactive);
  int active = 0;
  for (int r = 0; r < num_base_rows && active < nc; ++r) {
    const ActiveSide side = side_met(qp_.A.row(r).dot(point), qp_.lower[r], qp_.upper[r]);
    initial_.rows[static_cast<size_t>(r)] = side;
    active += side != ActiveSide::kInactive;
  }
  for (int a = 0; a < nc && active < nc; ++a) {
    const ActiveSide side = side_met(point[a], qp_.x_lower[a], qp_.x_upper[a]);
    initial_.bounds[static_cast<size_t>(a)] = side;
    active += side != ActiveSide::kInactive;
  }
  return initial_;
}

BnbStatus FaceBranchAndBound::Impl::Solve(const DisjunctiveQp& problem, const BinaryHint& hint,
                                          BnbResult* result, Eigen::VectorXi* faces,
                                          const Eigen::VectorXd* initial_point,
                                          const RootHint* root_hint) {
  HMPC_THROW_UNLESS(result != nullptr, "FaceBranchAndBound::Impl::Solve: result is null");
  HMPC_THROW_UNLESS(problem.num_variables > 0,
                    "FaceBranchAndBound needs the disjunctive form of the avoid formulation "
                    "(the paper formulation has none; use BranchAndBound on its Miqp)");
  CheckShapes(problem);
  const int nb = problem.num_binaries();
  const int nc = problem.num_continuous();
  const int num_base_rows = problem.base.num_constraints();
  const int rows = num_base_rows;  // the relaxation's: face rows bound base rows
  const int num_groups = static_cast<int>(problem.groups.size());
  internal::CheckFits("FaceBranchAndBound", nc, rows, nb, max_continuous_, max_constraints_,
                      max_binaries_);
  HMPC_THROW_UNLESS(kFaces * num_groups <= nb, "problem has " + std::to_string(num_groups) +
                                                   " groups but only " + std::to_string(nb) +
                                                   " binaries");
  internal::CheckHint(hint, nb);
  search_.Begin(problem.constant, result);
  BnbInfo& info = result->info;
  const auto finish = [&](BnbStatus status) {
    search_.Finish(status, result);
    WriteSolution(problem, result, faces);
    return status;
  };
  continuous_ = problem.continuous;
  if (std::optional<std::string> error = FindDataError(problem.base)) {
    info.message = *error;
    return finish(BnbStatus::kInvalidInput);
  }
  if (!problem.face_upper.allFinite()) {
    info.message = "a face row of the DisjunctiveQp is not finite";
    return finish(BnbStatus::kInvalidInput);
  }
  if (!internal::IsSymmetric(problem.base.H)) {
    info.message = "DisjunctiveQp::base.H is not symmetric";
    return finish(BnbStatus::kInvalidInput);
  }

  // The relaxation: the base QP, whose bounds the decided faces tighten.
  qp_.H = problem.base.H;
  qp_.f = problem.base.f;
  qp_.x_lower = problem.base.x_lower;
  qp_.x_upper = problem.base.x_upper;
  qp_.A = problem.base.A;
  qp_.lower = problem.base.lower;
  qp_.upper = problem.base.upper;

  SetUpFaces(problem);
  decided_.assign(static_cast<size_t>(num_groups), -1);
  incumbent_faces_.assign(static_cast<size_t>(num_groups), -1);
  hint_face_.assign(static_cast<size_t>(num_groups), -1);
  problem_ = &problem;
  root_hint_ = root_hint;
  hint_tried_ = false;
  full_hint_ = hint.has_value() && ParseHint(*hint);  // with no groups, any hint is full

  if (initial_point != nullptr && initial_point->size() == nc && initial_point->allFinite()) {
    search_.SetInitialWorkingSet(TightAt(*initial_point));
  }

  if (full_hint_ && settings_.max_qp_solves > 0) {  // real time: the first QP gives a plan
    hint_tried_ = true;
    const std::optional<BnbStatus> stop = !ApplyPath(HintPath())
                                              ? std::nullopt
                                              : search_.TryHint(
                                                    qp_,
                                                    [&] {
                                                      OfferIncumbent(/*from_hint=*/true, result);
                                                    },
                                                    result);
    search_.ClearDecisions();
    if (stop) {
      WriteSolution(problem, result, faces);
      return *stop;
    }
  }

  search_.Run(
      qp_,
      [&](int decision) {
        return ApplyPath(decision);
      },
      [&](const internal::OpenNode& node, double cost) {
        return Expand(node, cost, result);
      },
      result);
  WriteSolution(problem, result, faces);
  return result->status;
}

internal::Expansion FaceBranchAndBound::Impl::Expand(const internal::OpenNode& node, double cost,
                                                     BnbResult* result) {
  const Eigen::VectorXd& x = search_.qp_result().x;
  const double tolerance = settings_.qp.primal_tolerance;
  JudgeAt();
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
    if (node.depth == 0 && full_hint_ && !hint_tried_) result->info.hint_skipped = true;
    OfferIncumbent(/*from_hint=*/false, result);
    return internal::Expansion::kNext;
  }
  const WorkingSet* children_start = &search_.qp_result().working_set;
  if (node.depth == 0 && (full_hint_ || root_hint_ != nullptr)) {
    // The given full hint first; if it gives no incumbent, the root hint, read
    // off this point, replaces it (for the incumbent and the children's order).
    root_working_set_ = search_.qp_result().working_set;
    root_x_ = x;
    children_start = &root_working_set_;
    if (full_hint_ && !hint_tried_) {
      const internal::Expansion hinted = TryHint(root_working_set_, result);
      if (hinted != internal::Expansion::kNext) return hinted;
    }
    // Under a QP budget every attempt is made while QPs are left, incumbent or
    // not: a given hint that is feasible (the shifted plan) can be far from the
    // step's optimum, and the budget leaves the search no room to improve on it.
    const auto qps_left = [&] {
      return settings_.max_qp_solves > 0 && result->info.qp_solves < settings_.max_qp_solves;
    };
    for (int attempt = 0; attempt < kRootHintAttempts && root_hint_ != nullptr && *root_hint_ &&
                          (!search_.has_incumbent() || qps_left());
         ++attempt) {
      if (!(*root_hint_)(root_x_, attempt, &root_hint_values_)) break;
      if (!ParseHint(root_hint_values_)) continue;  // it still orders the children
      const bool had_incumbent = search_.has_incumbent();
      const internal::Expansion hinted = TryHint(root_working_set_, result);
      if (hinted != internal::Expansion::kNext) return hinted;
      if (attempt > 0 && !had_incumbent && search_.has_incumbent()) {
        result->info.hint_repaired = true;
      }
    }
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
  search_.PushChildren(node, cost, branch, children.data(), num_children, *children_start);
  return internal::Expansion::kNext;
}

int FaceBranchAndBound::Impl::HintPath() {
  int last = -1;
  for (size_t g = 0; g < hint_face_.size(); ++g) {
    last = search_.AddDecision({last, static_cast<int>(g), hint_face_[g]});
  }
  return last;
}

bool FaceBranchAndBound::Impl::ParseHint(const Eigen::VectorXi& hint) {
  const DisjunctiveQp& problem = *problem_;
  internal::CheckHint(hint, problem.num_binaries());
  bool full = true;
  for (size_t g = 0; g < hint_face_.size(); ++g) {
    hint_face_[g] = -1;
    for (int f = 0; f < kFaces && hint_face_[g] < 0; ++f) {
      // Position of the binary in binary_indices, by binary search (they are increasing).
      const int i = problem.groups[g].faces[static_cast<size_t>(f)].binary;
      const auto it =
          std::lower_bound(problem.binary_indices.begin(), problem.binary_indices.end(), i);
      if (it == problem.binary_indices.end() || *it != i) continue;
      const Eigen::Index k = it - problem.binary_indices.begin();
      if (hint[k] == 1 && faces_[kFaces * g + static_cast<size_t>(f)].possible) hint_face_[g] = f;
    }
    full = full && hint_face_[g] >= 0;
  }
  return full;
}

internal::Expansion FaceBranchAndBound::Impl::TryHint(const WorkingSet& start, BnbResult* result) {
  hint_tried_ = true;
  if (!ApplyPath(HintPath())) return internal::Expansion::kNext;  // its faces conflict
  switch (search_.Relax(qp_, start, result)) {
    case internal::Relaxation::kSolved:
      result->info.hint_feasible = true;
      OfferIncumbent(/*from_hint=*/true, result);
      return internal::Expansion::kNext;
    case internal::Relaxation::kPruned:  // no better than the incumbent (a root hint, budgeted)
    case internal::Relaxation::kInfeasible:
    case internal::Relaxation::kQpLimit:  // the search stops at the budget next
      return internal::Expansion::kNext;
    case internal::Relaxation::kTimeLimit:
      result->info.message = "time limit reached in the hint's QP";
      return internal::Expansion::kTimeLimit;
    case internal::Relaxation::kFailed:
      return internal::Expansion::kFailed;
  }
  return internal::Expansion::kFailed;
}

void FaceBranchAndBound::Impl::WriteSolution(const DisjunctiveQp& problem, BnbResult* result,
                                             Eigen::VectorXi* faces) const {
  const int n = problem.num_variables;
  const int nb = problem.num_binaries();
  const int num_groups = static_cast<int>(problem.groups.size());
  if (search_.has_incumbent() && result->status != BnbStatus::kInvalidInput) {
    result->x.setZero(n);
    for (size_t a = 0; a < continuous_.size(); ++a) {
      result->x[continuous_[a]] = incumbent_x_[static_cast<Eigen::Index>(a)];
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
      result->delta[k] = result->x[problem.binary_indices[static_cast<size_t>(k)]] > 0.5 ? 1 : 0;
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

FaceBranchAndBound::FaceBranchAndBound(int max_continuous, int max_rows, int max_binaries,
                                       BnbSettings settings)
    : impl_(std::make_unique<Impl>(max_continuous, max_rows, max_binaries, settings)) {}
FaceBranchAndBound::~FaceBranchAndBound() = default;
FaceBranchAndBound::FaceBranchAndBound(FaceBranchAndBound&&) noexcept = default;
FaceBranchAndBound& FaceBranchAndBound::operator=(FaceBranchAndBound&&) noexcept = default;

BnbStatus FaceBranchAndBound::Solve(const DisjunctiveQp& problem, const BinaryHint& hint,
                                    BnbResult* result, Eigen::VectorXi* faces,
                                    const Eigen::VectorXd* initial_point,
                                    const RootHint* root_hint) {
  return impl_->Solve(problem, hint, result, faces, initial_point, root_hint);
}

const BnbSettings& FaceBranchAndBound::settings() const {
  return impl_->settings_;
}

void FaceBranchAndBound::set_settings(const BnbSettings& settings) {
  impl_->set_settings(settings);
}

int FaceBranchAndBound::max_variables() const {
  return impl_->max_variables_;
}

int FaceBranchAndBound::max_continuous() const {
  return impl_->max_continuous_;
}

int FaceBranchAndBound::max_constraints() const {
  return impl_->max_constraints_;
}

int FaceBranchAndBound::max_binaries() const {
  return impl_->max_binaries_;
}

}  // namespace hmpc::mpc
