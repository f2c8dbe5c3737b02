#include <array>
#include <string>
#include <utility>
#include <vector>

#include "hmpc/geometry/box.h"
#include "hmpc/geometry/contract.h"
#include "hmpc/mpc/internal/problem_build.h"

namespace hmpc::mpc::internal {
namespace {

using geometry::kBoxFaceNames;

// How far p_0 may be beyond a face (into the box) and still count as on it [m]:
// ten times the QP's default primal tolerance. Callers inflate the boxes by a
// larger margin (tools/query/query.cc), so the real boxes stay clear.
constexpr double kCurrentPositionTolerance_m = 1e-5;

// True if box j can matter at sample k (kFlownPath with speed bounds): the flown
// path of samples 0..k stays within p_0 ± v·(k + 1)·Ts on every axis, as
// |ṗ_a| ≤ v_a holds along it, so a box that this reach box does not meet (with
// the face margins added) is outside every feasible plan's sample k anyway.
bool MayReach(const Build& b, const geometry::Box& box, int k, const Eigen::VectorXd& margin) {
  if (!b.P.on_flown_path()) return true;
  const Eigen::Vector3d& v = b.avoid().path_speed_bound;
  if (!v.allFinite()) return true;
  const Eigen::Vector3d p0 = b.spec.model.C * b.x0;
  for (int a = 0; a < 3; ++a) {
    const double reach = v[a] * (k + 1) * b.spec.model.Ts;
    const double m = margin[b.position[static_cast<std::size_t>(a)]];
    if (box.max_W[a] + m <= p0[a] - reach || box.min_W[a] - m >= p0[a] + reach) return false;
  }
  return true;
}

// The face rows of every group that sample k can reach: per face, its rows on
// the group's points (p_k; p_k and p_{k+1} segment-safe; the q + 1 points of the
// sample path-safe), moved out by the margin of its axis, with their big-Ms,
// each a signed reference to its point's workspace row; into P.groups and
// P.disjunctive.groups, the rows into `rows`. The binaries of faces that cannot
// hold, and of boxes out of reach, get upper bound 0 in P.binary_upper. With
// the Miqp, a group's Miqp rows are numbered from `miqp_row` on (its faces'
// rows, then its at-least-one row).
void AddFaceRows(Build* bp, const PathPoints& points, const WorkspaceRows& workspace_rows,
                 int miqp_row, FaceRows* rows) {
  Build& b = *bp;
  HybridMpcProblem& P = b.P;
  const HybridMpcSpec& spec = b.spec;
  const bool with_miqp = rows->named;
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(b.nx);
  const bool on_path = P.on_flown_path();
  const int q = on_path ? b.avoid().path.points : 0;
  const int num_points = on_path ? q + 1 : (P.on_segments() ? 2 : 1);
  const int J = static_cast<int>(spec.obstacles.size());
  const int first_binary = P.index.delta_offset;  // the binaries are w's entries from here
  for (int s = 0; s < b.N; ++s) {
    const int k = s + P.index.first_delta_step;
    const Eigen::VectorXd& margins = SampleMargin(b, none, k);
    for (int j = 0; j < J; ++j) {
      const geometry::Box& box = spec.obstacles[static_cast<std::size_t>(j)];
      if (!MayReach(b, box, k, margins)) {
        for (int f = 0; f < 6; ++f) P.binary_upper[P.index.Delta(k, 6 * j + f) - first_binary] = 0;
        ++P.unreachable_groups;
        continue;
      }
      const std::array<FaceHalfSpace, 6> faces = BoxFaces(box);
      DisjunctionGroup group;
      DisjunctiveGroup compact;
      group.box = compact.box = j;
      group.step = compact.step = k;
      const std::string tag =
          with_miqp ? "k" + std::to_string(k) + "_box" + std::to_string(j) : std::string();
      for (int f = 0; f < 6; ++f) {
        const FaceHalfSpace& face = faces[static_cast<std::size_t>(f)];
        DisjunctionFace& out = group.faces[static_cast<std::size_t>(f)];
        DisjunctiveFace& row_set = compact.faces[static_cast<std::size_t>(f)];
        out.binary = row_set.binary = P.index.Delta(k, 6 * j + f);
        row_set.first_row = rows->size();
        // The face moved out by the margin of its axis (path-safe), and
        // M = max over the workspace of g·p − (h − margin) (g is ± a unit
        // vector; every point the rows constrain lies in the workspace).
        const int axis = face.g[0] != 0.0 ? 0 : (face.g[1] != 0.0 ? 1 : 2);
        const double margin = margins[b.position[static_cast<std::size_t>(axis)]];
        const double face_big_m =
            (face.g[axis] > 0.0 ? spec.workspace.max_W[axis] : -spec.workspace.min_W[axis]) -
            face.h + margin;
        HMPC_DEMAND(face_big_m > 0.0);  // the box meets the workspace's interior
        // g = ±e_axis and C selects the position states: g·p is ± one state.
        const int state = b.position[static_cast<std::size_t>(axis)];
        const double sign = face.g[axis];
        for (int e = 0; e < num_points; ++e) {
          const double offset = on_path ? points.StateOffset(k, e)[state] : b.c(k + e)[state];
          double h = face.h - margin - sign * offset;
          if (k == 0 && e == 0) {  // p_0 is a constant: no row, maybe impossible
            // In the closed loop p_0 is where the previous plan put the vehicle,
            // on its face within the QP's tolerance: count that as on the face,
            // or the plan that rides a face could not be continued.
            if (h < 0.0 && h >= -kCurrentPositionTolerance_m) h = 0.0;
            out.impossible = h < 0.0;
            if (out.impossible) P.binary_upper[out.binary - first_binary] = 0.0;
          } else if (!out.impossible) {  // a binary fixed at 0 needs no row
            if (with_miqp) out.big_m_rows.push_back(miqp_row);
            ++miqp_row;
            const std::string where = !with_miqp ? std::string()
                                      : on_path  ? std::to_string(k) + "." + std::to_string(e)
                                                 : std::to_string(k + e);
            rows->row.push_back(
                workspace_rows.OfGroupPoint(on_path, k, e)[static_cast<std::size_t>(axis)]);
            rows->sign.push_back(sign);
            rows->upper.push_back(h);
            rows->big_m.push_back(face_big_m);
            if (with_miqp) {
              rows->names.push_back(tag + "_" + kBoxFaceNames[static_cast<std::size_t>(f)] + "_p" +
                                    where);
            }
          }
          if (with_miqp) {
            HalfSpaceRow half;
            if (on_path) {
              Eigen::MatrixXd map(b.nx, b.cols);
              points.StateMap(b, k, e, &map);
              half.g = sign * map.row(state).transpose();
            } else {
              half.g = sign * b.S(k + e).row(state).transpose();
            }
            half.h = h;
            out.half_spaces.push_back(std::move(half));
          }
        }
        row_set.possible = !out.impossible;
        row_set.num_rows = rows->size() - row_set.first_row;
      }
      if (with_miqp) group.at_least_one_row = miqp_row;
      ++miqp_row;
      P.groups.push_back(std::move(group));
      P.disjunctive.groups.push_back(compact);
    }
  }
}

// The big-M Miqp over w = (U, δ) of the disjunctive form: the base rows, then
// per group its faces' rows a·U + M δ ≤ h + M and Σ_f δ ≥ 1, named.
void AssembleAvoidMiqp(const Build& b, std::vector<std::string> base_names,
                       const std::vector<std::string>& face_names) {
  HybridMpcProblem& P = b.P;
  const DisjunctiveQp& d = P.disjunctive;
  const int nc = b.cols;
  const int m_base = d.base.num_constraints();
  Miqp& miqp = P.miqp;
  const int m = m_base + d.num_face_rows() + static_cast<int>(P.groups.size());
  miqp.H = Eigen::MatrixXd::Zero(b.n, b.n);
  miqp.H.topLeftCorner(nc, nc) = d.base.H;
  miqp.f = Eigen::VectorXd::Zero(b.n);
  miqp.f.head(nc) = d.base.f;
  miqp.constant = d.constant;
  miqp.A = Eigen::MatrixXd::Zero(m, b.n);
  miqp.lower.resize(m);
  miqp.upper.resize(m);
  miqp.A.topLeftCorner(m_base, nc) = d.base.A;
  miqp.lower.head(m_base) = d.base.lower;
  miqp.upper.head(m_base) = d.base.upper;
  miqp.row_names = std::move(base_names);
  for (std::size_t g = 0; g < P.groups.size(); ++g) {
    const DisjunctiveGroup& compact = d.groups[g];
    const DisjunctionGroup& group = P.groups[g];
    for (const DisjunctiveFace& face : compact.faces) {
      for (int r = face.first_row; r < face.first_row + face.num_rows; ++r) {
        const int row = static_cast<int>(miqp.row_names.size());
        miqp.A.row(row).head(nc) =
            d.face_sign[r] * d.base.A.row(d.face_row[static_cast<std::size_t>(r)]);
        miqp.A(row, face.binary) = d.face_big_m[r];
        miqp.lower[row] = -kInfinity;
        miqp.upper[row] = d.face_upper[r] + d.face_big_m[r];
        miqp.row_names.push_back(face_names[static_cast<std::size_t>(r)]);
      }
    }
    const int row = static_cast<int>(miqp.row_names.size());
    HMPC_DEMAND(row == group.at_least_one_row);
    for (const DisjunctiveFace& face : compact.faces) miqp.A(row, face.binary) = 1.0;
    miqp.lower[row] = 1.0;
    miqp.upper[row] = kInfinity;
    miqp.row_names.push_back("k" + std::to_string(group.step) + "_box" + std::to_string(group.box) +
                             "_some_face");
  }
}

}  // namespace

void SetUpAvoid(Build* bp, WorkspaceRows* workspace_rows, std::vector<std::string>* base_names) {
  Build& b = *bp;
  HybridMpcProblem& P = b.P;
  const int nc = b.cols;  // the continuous variables are U
  DisjunctiveQp& d = P.disjunctive;
  d.num_variables = b.n;
  d.continuous.resize(static_cast<std::size_t>(nc));
  for (int i = 0; i < nc; ++i) d.continuous[static_cast<std::size_t>(i)] = i;
  d.binary_indices = P.miqp.binary_indices;
  d.base.H = std::move(b.H);
  d.base.x_lower = b.x_lower.head(nc);
  d.base.x_upper = b.x_upper.head(nc);

  const PathPoints points = MakePathPoints(b);
  Rows base(nc, b.with_miqp, NumBaseRows(b));
  AddBaseRows(b, points, &base, workspace_rows);
  HMPC_DEMAND(base.size() == NumBaseRows(b));
  d.base.lower = base.lower();
  d.base.upper = base.upper();
  d.base.A = base.TakeA();
  *base_names = std::move(base.names());
}

void FillAvoid(Build* bp, const WorkspaceRows& workspace_rows, std::vector<std::string> base_names,
               FaceRows* scratch) {
  Build& b = *bp;
  HybridMpcProblem& P = b.P;
  DisjunctiveQp& d = P.disjunctive;
  d.constant = b.constant;
  d.base.f = std::move(b.f);
  const PathPoints points = MakePathPoints(b);
  BaseRowBounds(b, points, &d.base.lower, &d.base.upper);

  // Every face binary in [0, 1], until AddFaceRows() fixes some at 0.
  P.binary_upper.setOnes();
  P.groups.clear();
  d.groups.clear();
  P.unreachable_groups = 0;
  FaceRows own;
  FaceRows& faces = scratch != nullptr ? *scratch : own;
  faces.Clear(b.with_miqp);
  AddFaceRows(&b, points, workspace_rows, d.base.num_constraints(), &faces);
  const auto vector = [](const std::vector<double>& v) {
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  };
  d.face_row = faces.row;
  d.face_sign = vector(faces.sign);
  d.face_upper = vector(faces.upper);
  d.face_big_m = vector(faces.big_m);
  if (b.with_miqp) AssembleAvoidMiqp(b, std::move(base_names), faces.names);
}

}  // namespace hmpc::mpc::internal
