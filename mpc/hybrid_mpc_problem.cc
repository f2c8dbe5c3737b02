#include "mpc/hybrid_mpc_problem.h"

#include <cmath>
#include <sstream>

#include "geometry/contract.h"

namespace hmpc::mpc {
namespace {

// How far p_0 may be beyond a face (into the box) and still count as on it [m]:
// ten times the QP's default primal tolerance. Callers inflate the boxes by a
// larger margin (tools/pipeline.cc), so the real boxes stay clear.
constexpr double kCurrentPositionTolerance_m = 1e-5;

// How far a guide sample may be inside a box and still select the face it is
// nearest to, rather than "no opinion" [m]. A taut guide touches the boxes it is
// planned against (inflated by the clearance), and the MPC grows them by a
// further 1e-4 m (tools/pipeline.cc): such a sample is on a face, not inside.
constexpr double kGuideFaceTolerance_m = 1e-3;

constexpr std::array<const char*, 6> kFaceNames = {"x_min", "x_max", "y_min",
                                                   "y_max", "z_min", "z_max"};

std::string Number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// Rows of the Miqp as they are made; assembled once at the end.
struct Rows {
  std::vector<Eigen::VectorXd> a;
  std::vector<double> lower, upper;
  std::vector<std::string> names;

  int Add(Eigen::VectorXd row, double lo, double up, std::string name) {
    a.push_back(std::move(row));
    lower.push_back(lo);
    upper.push_back(up);
    names.push_back(std::move(name));
    return static_cast<int>(a.size()) - 1;
  }
};

// weight·‖S w + c‖² in the ½ wᵀHw + fᵀw + constant convention.
void AddSquared(const Eigen::MatrixXd& S, const Eigen::VectorXd& c, double weight, Miqp* q) {
  if (weight == 0.0) return;
  q->H.noalias() += 2.0 * weight * S.transpose() * S;
  q->f.noalias() += 2.0 * weight * S.transpose() * c;
  q->constant += weight * c.squaredNorm();
}

// The rows of w that hold a block of `size` consecutive variables from `offset`.
Eigen::MatrixXd Selection(int size, int offset, int n) {
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(size, n);
  for (int i = 0; i < size; ++i) S(i, offset + i) = 1.0;
  return S;
}

bool IsFiniteNonNegative(double v) {
  return std::isfinite(v) && v >= 0.0;
}

// True if a·w ≤ upper holds for every w within the variable bounds of q (the
// maximum of a·w over them is at most upper): the row adds nothing.
bool ImpliedByBounds(const Eigen::VectorXd& a, double upper, const Miqp& q) {
  double most = 0.0;
  for (Eigen::Index i = 0; i < a.size(); ++i) {
    if (a[i] > 0.0) most += a[i] * q.x_upper[i];
    if (a[i] < 0.0) most += a[i] * q.x_lower[i];
  }
  return most <= upper;  // +inf (an unbounded variable) never passes
}

// The trap lemma of the header: with x_N = x_goal pinned, a goal position outside
// every closed box and x0 not trapped, no feasible plan is ever trapped.
bool NoPlanIsTrapped(const HybridMpcSpec& spec, const PaperObstacleModel& paper,
                     const Eigen::VectorXd& x0, const std::array<int, 3>& position) {
  if (spec.terminal != TerminalKind::kEquality || paper.trapped_binary < 0) return false;
  Eigen::Vector3d goal;
  for (int r = 0; r < 3; ++r) goal[r] = spec.x_goal[position[static_cast<std::size_t>(r)]];
  for (const geometry::Box& box : spec.obstacles) {
    if (box.Contains(goal)) return false;
  }
  const MldEvaluation at_x0 =
      paper.builder.Evaluate(x0, Eigen::VectorXd::Zero(paper.mld.num_inputs()));
  return at_x0.delta[paper.trapped_binary] == 0.0;
}

}  // namespace

int HybridMpcIndex::Input(int k, int i) const {
  HMPC_THROW_UNLESS(0 <= k && k < horizon && 0 <= i && i < num_inputs,
                    "u_" + std::to_string(k) + "[" + std::to_string(i) + "] is out of range");
  return k * num_inputs + i;
}

int HybridMpcIndex::Delta(int k, int which) const {
  const int s = k - first_delta_step;
  HMPC_THROW_UNLESS(
      0 <= s && s < horizon && 0 <= which && which < num_deltas_per_step,
      "delta_" + std::to_string(k) + "[" + std::to_string(which) + "] is out of range");
  return delta_offset + s * num_deltas_per_step + which;
}

int HybridMpcIndex::Aux(int k, int which) const {
  HMPC_THROW_UNLESS(0 <= k && k < horizon && 0 <= which && which < num_aux_per_step,
                    "z_" + std::to_string(k) + "[" + std::to_string(which) + "] is out of range");
  return aux_offset + k * num_aux_per_step + which;
}

Eigen::VectorXd HybridMpcProblem::PredictedState(int k, const Eigen::VectorXd& w) const {
  HMPC_THROW_UNLESS(0 <= k && k < static_cast<int>(state_maps.size()),
                    "step " + std::to_string(k) + " is outside 0..N");
  HMPC_THROW_UNLESS(w.size() == miqp.num_variables(), "w has " + std::to_string(w.size()) +
                                                          " entries; expected " +
                                                          std::to_string(miqp.num_variables()));
  return state_maps[static_cast<std::size_t>(k)] * w + state_offsets[static_cast<std::size_t>(k)];
}

void Validate(const HybridMpcSpec& spec) {
  const DiscreteModel& m = spec.model;
  const int nx = m.num_states(), nu = m.num_inputs();
  HMPC_THROW_UNLESS(nx >= 3 && m.Ad.cols() == nx && m.Bd.rows() == nx && nu >= 1 &&
                        m.C.rows() == 3 && m.C.cols() == nx,
                    "HybridMpcSpec::model: Ad " + std::to_string(m.Ad.rows()) + "x" +
                        std::to_string(m.Ad.cols()) + ", Bd " + std::to_string(m.Bd.rows()) + "x" +
                        std::to_string(nu) + ", C " + std::to_string(m.C.rows()) + "x" +
                        std::to_string(m.C.cols()) + " are inconsistent");
  HMPC_THROW_UNLESS(m.Ad.allFinite() && m.Bd.allFinite() && m.C.allFinite(),
                    "HybridMpcSpec::model has a non-finite entry");
  HMPC_THROW_UNLESS(
      static_cast<int>(m.state_names.size()) == nx && static_cast<int>(m.input_names.size()) == nu,
      "HybridMpcSpec::model needs nx state names and nu input names");
  (void)PositionStates(m.C);
  HMPC_THROW_UNLESS(spec.x_goal.size() == nx && spec.x_goal.allFinite(),
                    "HybridMpcSpec::x_goal has " + std::to_string(spec.x_goal.size()) +
                        " entries; expected " + std::to_string(nx) + ", finite");
  HMPC_THROW_UNLESS(spec.x_reference.size() == 0 ||
                        (spec.x_reference.size() == nx && spec.x_reference.allFinite()),
                    "HybridMpcSpec::x_reference has " + std::to_string(spec.x_reference.size()) +
                        " entries; expected 0 (the goal) or " + std::to_string(nx) + ", finite");
  HMPC_THROW_UNLESS(
      spec.u_lower.size() == nu && spec.u_upper.size() == nu && spec.u_lower.allFinite() &&
          spec.u_upper.allFinite(),
      "HybridMpcSpec::u_lower/u_upper must be finite with " + std::to_string(nu) + " entries");
  for (int i = 0; i < nu; ++i) {
    HMPC_THROW_UNLESS(spec.u_lower[i] <= spec.u_upper[i],
                      "HybridMpcSpec::u_lower[" + std::to_string(i) + "] = " +
                          Number(spec.u_lower[i]) + " > u_upper = " + Number(spec.u_upper[i]));
  }
  HMPC_THROW_UNLESS(spec.horizon >= 1,
                    "HybridMpcSpec::horizon = " + std::to_string(spec.horizon) + "; must be >= 1");
  CheckObstacles(spec.obstacles, spec.workspace);
  const HybridMpcWeights& w = spec.weights;
  HMPC_THROW_UNLESS(std::isfinite(w.state) && w.state > 0.0,
                    "HybridMpcSpec::weights.state = " + Number(w.state) + "; must be > 0");
  HMPC_THROW_UNLESS(IsFiniteNonNegative(w.input),
                    "HybridMpcSpec::weights.input = " + Number(w.input) + "; must be >= 0");
  HMPC_THROW_UNLESS(IsFiniteNonNegative(w.delta),
                    "HybridMpcSpec::weights.delta = " + Number(w.delta) + "; must be >= 0");
  HMPC_THROW_UNLESS(IsFiniteNonNegative(w.aux),
                    "HybridMpcSpec::weights.aux = " + Number(w.aux) + "; must be >= 0");
  HMPC_THROW_UNLESS(IsFiniteNonNegative(w.terminal),
                    "HybridMpcSpec::weights.terminal = " + Number(w.terminal) + "; must be >= 0");
  if (spec.formulation == Formulation::kPaper) {
    HMPC_THROW_UNLESS(spec.state_bounds.lower.size() == nx && spec.state_bounds.upper.size() == nx,
                      "HybridMpcSpec::state_bounds has sizes " +
                          std::to_string(spec.state_bounds.lower.size()) + "/" +
                          std::to_string(spec.state_bounds.upper.size()) +
                          "; the paper "
                          "formulation needs " +
                          std::to_string(nx) +
                          " lower and upper bounds for its big-Ms (see DefaultR50StateBounds(), "
                          "ReachableStateBounds())");
    HMPC_THROW_UNLESS(std::isfinite(spec.epsilon) && spec.epsilon > 0.0,
                      "HybridMpcSpec::epsilon = " + Number(spec.epsilon) + "; must be > 0");
  }
}

HybridMpcProblem BuildHybridMpcProblem(const HybridMpcSpec& spec, const Eigen::VectorXd& x0) {
  Validate(spec);
  const DiscreteModel& model = spec.model;
  const int nx = model.num_states(), nu = model.num_inputs(), N = spec.horizon;
  const int J = static_cast<int>(spec.obstacles.size());
  const bool paper = spec.formulation == Formulation::kPaper;
  HMPC_THROW_UNLESS(x0.size() == nx && x0.allFinite(), "x0 has " + std::to_string(x0.size()) +
                                                           " entries; expected " +
                                                           std::to_string(nx) + ", finite");
  const std::array<int, 3> position = PositionStates(model.C);
  const Eigen::VectorXd& x_ref = spec.x_reference.size() > 0 ? spec.x_reference : spec.x_goal;

  HybridMpcProblem P;
  P.formulation = spec.formulation;
  P.segment_safe = !paper && spec.segment_safe;
  P.x0 = x0;
  P.obstacles = spec.obstacles;
  int nd = 0, nz = 0;
  if (paper) {
    for (int i = 0; i < nx; ++i) {
      HMPC_THROW_UNLESS(
          spec.state_bounds.lower[i] <= x0[i] && x0[i] <= spec.state_bounds.upper[i],
          "x0[" + std::to_string(i) + "] ('" + model.state_names[static_cast<std::size_t>(i)] +
              "') = " + Number(x0[i]) + " is outside the state bounds [" +
              Number(spec.state_bounds.lower[i]) + ", " + Number(spec.state_bounds.upper[i]) +
              "] that the paper formulation's big-Ms assume");
    }
    P.paper = BuildPaperObstacleModel(model, spec.obstacles, spec.state_bounds, spec.u_lower,
                                      spec.u_upper, spec.epsilon);
    nd = P.paper->mld.num_binaries();
    nz = P.paper->mld.num_auxiliaries();
    const MldEvaluation goal = P.paper->builder.Evaluate(x_ref, Eigen::VectorXd::Zero(nu));
    P.delta_goal = goal.delta;
    P.aux_goal = goal.z;
    P.trap_eliminated = spec.eliminate_trap && NoPlanIsTrapped(spec, *P.paper, x0, position);
    if (P.trap_eliminated) nz = 0;
  } else {
    nd = 6 * J;
  }

  HybridMpcIndex& index = P.index;
  index.horizon = N;
  index.num_inputs = nu;
  index.num_deltas_per_step = nd;
  index.num_aux_per_step = nz;
  index.first_delta_step = (paper || P.segment_safe) ? 0 : 1;
  index.delta_offset = N * nu;
  index.aux_offset = index.delta_offset + N * nd;
  index.num_variables = index.aux_offset + N * nz;
  const int n = index.num_variables;

  Miqp& q = P.miqp;
  q.H = Eigen::MatrixXd::Zero(n, n);
  q.f = Eigen::VectorXd::Zero(n);
  q.x_lower = Eigen::VectorXd::Constant(n, -kInfinity);
  q.x_upper = Eigen::VectorXd::Constant(n, kInfinity);
  q.variable_names.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < N; ++k) {
    for (int i = 0; i < nu; ++i) {
      const int v = index.Input(k, i);
      q.x_lower[v] = spec.u_lower[i];
      q.x_upper[v] = spec.u_upper[i];
      q.variable_names[static_cast<std::size_t>(v)] =
          "u" + std::to_string(k) + "_" + model.input_names[static_cast<std::size_t>(i)];
    }
  }
  for (int s = 0; s < N; ++s) {
    const int k = s + index.first_delta_step;
    for (int d = 0; d < nd; ++d) {
      const int v = index.Delta(k, d);
      q.x_lower[v] = 0.0;
      q.x_upper[v] = 1.0;
      q.binary_indices.push_back(v);
      P.binaries.push_back(BinaryLabel{k, d});
      const std::string what =
          paper ? P.paper->mld.binary_names[static_cast<std::size_t>(d)]
                : "box" + std::to_string(d / 6) + "_" + kFaceNames[static_cast<std::size_t>(d % 6)];
      q.variable_names[static_cast<std::size_t>(v)] = "d" + std::to_string(k) + "_" + what;
    }
    for (int a = 0; a < nz; ++a) {
      const int v = index.Aux(s, a);
      q.variable_names[static_cast<std::size_t>(v)] =
          "z" + std::to_string(s) + "_" + P.paper->mld.auxiliary_names[static_cast<std::size_t>(a)];
    }
  }

  if (paper && nd > 0) {
    // δ_0 is a function of x0 alone (the propositions involve positions only), so
    // its rows pin it anyway; fixing it keeps it out of the branching.
    const MldEvaluation at_x0 = P.paper->builder.Evaluate(x0, Eigen::VectorXd::Zero(nu));
    for (int d = 0; d < nd; ++d) {
      q.x_lower[index.Delta(0, d)] = at_x0.delta[d];
      q.x_upper[index.Delta(0, d)] = at_x0.delta[d];
    }
  }
  if (P.trap_eliminated) {  // in_j = trapped = 0 at every step (NoPlanIsTrapped())
    std::vector<int> never = P.paper->inside_binaries;
    never.push_back(P.paper->trapped_binary);
    for (int k = 0; k < N; ++k) {
      for (const int d : never) q.x_upper[index.Delta(k, d)] = 0.0;
    }
  }
  // The MLD whose rows and dynamics the MIQP uses (paper only).
  const MldSystem* mld = nullptr;
  if (paper) mld = P.trap_eliminated ? &P.paper->never_trapped_mld : &P.paper->mld;

  // Predictions x_k = S_k w + c_k.
  P.state_maps.assign(static_cast<std::size_t>(N + 1), Eigen::MatrixXd::Zero(nx, n));
  P.state_offsets.assign(static_cast<std::size_t>(N + 1), x0);
  for (int k = 0; k < N; ++k) {
    const Eigen::MatrixXd& S = P.state_maps[static_cast<std::size_t>(k)];
    Eigen::MatrixXd& next = P.state_maps[static_cast<std::size_t>(k + 1)];
    if (paper) {
      next = mld->A * S;
      next.middleCols(index.Input(k, 0), nu) += mld->B1;
      if (nd > 0) next.middleCols(index.Delta(k, 0), nd) += mld->B2;
      if (nz > 0) next.middleCols(index.Aux(k, 0), nz) += mld->B3;
      P.state_offsets[static_cast<std::size_t>(k + 1)] =
          mld->A * P.state_offsets[static_cast<std::size_t>(k)];
    } else {
      next = model.Ad * S;
      next.middleCols(index.Input(k, 0), nu) += model.Bd;
      P.state_offsets[static_cast<std::size_t>(k + 1)] =
          model.Ad * P.state_offsets[static_cast<std::size_t>(k)];
    }
  }
  const auto S = [&](int k) -> const Eigen::MatrixXd& {
    return P.state_maps[static_cast<std::size_t>(k)];
  };
  const auto c = [&](int k) -> const Eigen::VectorXd& {
    return P.state_offsets[static_cast<std::size_t>(k)];
  };

  // Cost J (file comment).
  const HybridMpcWeights& wt = spec.weights;
  for (int k = 0; k < N; ++k) {
    AddSquared(S(k), c(k) - x_ref, wt.state, &q);
    AddSquared(Selection(nu, index.Input(k, 0), n), Eigen::VectorXd::Zero(nu), wt.input, &q);
    if (paper) {
      if (nd > 0) AddSquared(Selection(nd, index.Delta(k, 0), n), -P.delta_goal, wt.delta, &q);
      if (nz > 0) AddSquared(Selection(nz, index.Aux(k, 0), n), -P.aux_goal, wt.aux, &q);
      // Never trapped, z_k = Ad x_k + Bd u_k = x_{k+1}: the same term on x_{k+1}.
      if (P.trap_eliminated) AddSquared(S(k + 1), c(k + 1) - P.aux_goal, wt.aux, &q);
    }
  }
  if (spec.terminal == TerminalKind::kCost) AddSquared(S(N), c(N) - x_ref, wt.terminal, &q);
  q.H = 0.5 * (q.H + q.H.transpose());  // exact symmetry for solvers and QPS

  Rows rows;
  // Workspace, k = 1..N.
  const char* axis_names[3] = {"x", "y", "z"};
  for (int k = 1; k <= N; ++k) {
    for (int r = 0; r < 3; ++r) {
      const Eigen::VectorXd a = S(k).row(position[static_cast<std::size_t>(r)]).transpose();
      const double offset = c(k)[position[static_cast<std::size_t>(r)]];
      rows.Add(a, spec.workspace.min_W[r] - offset, spec.workspace.max_W[r] - offset,
               "ws" + std::to_string(k) + "_" + axis_names[r]);
    }
  }
  if (spec.terminal == TerminalKind::kEquality) {
    for (int i = 0; i < nx; ++i) {
      const double rhs = spec.x_goal[i] - c(N)[i];
      rows.Add(S(N).row(i).transpose(), rhs, rhs,
               "goal_" + model.state_names[static_cast<std::size_t>(i)]);
    }
  }
  if (paper) {
    for (int k = 0; k < N; ++k) {
      for (int r = 0; r < mld->num_rows(); ++r) {
        // E2 δ_k + E3 z_k − E1 u_k − E4 (S_k w + c_k) ≤ E5
        Eigen::VectorXd a = -(mld->E4.row(r) * S(k)).transpose();
        a.segment(index.Input(k, 0), nu) -= mld->E1.row(r).transpose();
        if (nd > 0) a.segment(index.Delta(k, 0), nd) += mld->E2.row(r).transpose();
        if (nz > 0) a.segment(index.Aux(k, 0), nz) += mld->E3.row(r).transpose();
        const double upper = mld->E5[r] + mld->E4.row(r).dot(c(k));
        // Without the trap, the rows of fixed binaries (all of step 0, in_j ≤ δ_{j,f}
        // and the OR's) hold by the bounds; the seed's MLD keeps every row.
        if (P.trap_eliminated && ImpliedByBounds(a, upper, q)) continue;
        rows.Add(a, -kInfinity, upper,
                 "k" + std::to_string(k) + "_" + mld->row_names[static_cast<std::size_t>(r)]);
      }
    }
    if (spec.enforce_state_bounds) {
      for (int k = 1; k < N; ++k) {
        for (int i = 0; i < nx; ++i) {
          double lo = spec.state_bounds.lower[i];
          double up = spec.state_bounds.upper[i];
          for (int r = 0; r < 3; ++r) {  // the workspace rows already imply these
            if (position[static_cast<std::size_t>(r)] != i) continue;
            if (lo <= spec.workspace.min_W[r]) lo = -kInfinity;
            if (up >= spec.workspace.max_W[r]) up = kInfinity;
          }
          if (!std::isfinite(lo) && !std::isfinite(up)) continue;
          rows.Add(S(k).row(i).transpose(), lo - c(k)[i], up - c(k)[i],
                   "xb" + std::to_string(k) + "_" + model.state_names[static_cast<std::size_t>(i)]);
        }
      }
    }
  } else {
    const Eigen::MatrixXd C = model.C;
    for (int s = 0; s < N; ++s) {
      const int k = s + index.first_delta_step;
      for (int j = 0; j < J; ++j) {
        const std::array<FaceHalfSpace, 6> faces =
            BoxFaces(spec.obstacles[static_cast<std::size_t>(j)]);
        DisjunctionGroup group;
        group.box = j;
        group.step = k;
        Eigen::VectorXd sum = Eigen::VectorXd::Zero(n);
        const std::string tag = "k" + std::to_string(k) + "_box" + std::to_string(j);
        for (int f = 0; f < 6; ++f) {
          const FaceHalfSpace& face = faces[static_cast<std::size_t>(f)];
          DisjunctionFace& out = group.faces[static_cast<std::size_t>(f)];
          out.binary = index.Delta(k, 6 * j + f);
          sum[out.binary] = 1.0;
          // M = max over the workspace of g·p − h (g is ± a unit vector).
          const int axis = face.g[0] != 0.0 ? 0 : (face.g[1] != 0.0 ? 1 : 2);
          const double big_m =
              (face.g[axis] > 0.0 ? spec.workspace.max_W[axis] : -spec.workspace.min_W[axis]) -
              face.h;
          HMPC_DEMAND(big_m > 0.0);  // the box meets the workspace's interior
          const int last = P.segment_safe ? k + 1 : k;
          for (int e = k; e <= last; ++e) {
            HalfSpaceRow half;
            half.g = (face.g.transpose() * C * S(e)).transpose();
            half.h = face.h - face.g.dot(C * c(e));
            if (e == 0) {  // p_0 is a constant: no row, maybe impossible
              // In the closed loop p_0 is where the previous plan put the vehicle,
              // on its face within the QP's tolerance: count that as on the face,
              // or the plan that rides a face could not be continued.
              if (half.h < 0.0 && half.h >= -kCurrentPositionTolerance_m) half.h = 0.0;
              out.impossible = half.h < 0.0;
              if (out.impossible) q.x_upper[out.binary] = 0.0;
            } else if (!out.impossible) {  // a binary fixed at 0 needs no row
              Eigen::VectorXd a = half.g;
              a[out.binary] += big_m;
              out.big_m_rows.push_back(rows.Add(
                  a, -kInfinity, half.h + big_m,
                  tag + "_" + kFaceNames[static_cast<std::size_t>(f)] + "_p" + std::to_string(e)));
            }
            out.half_spaces.push_back(std::move(half));
          }
        }
        group.at_least_one_row = rows.Add(sum, 1.0, kInfinity, tag + "_some_face");
        P.groups.push_back(std::move(group));
      }
    }
  }

  const int m = static_cast<int>(rows.a.size());
  q.A = Eigen::MatrixXd::Zero(m, n);
  q.lower.resize(m);
  q.upper.resize(m);
  for (int r = 0; r < m; ++r) {
    q.A.row(r) = rows.a[static_cast<std::size_t>(r)].transpose();
    q.lower[r] = rows.lower[static_cast<std::size_t>(r)];
    q.upper[r] = rows.upper[static_cast<std::size_t>(r)];
  }
  q.row_names = std::move(rows.names);
  CheckShapes(q);
  return P;
}

Eigen::VectorXi HintFromGuide(const HybridMpcProblem& problem,
                              const std::vector<Eigen::Vector3d>& p_guide) {
  const int N = problem.index.horizon;
  HMPC_THROW_UNLESS(static_cast<int>(p_guide.size()) == N + 1,
                    "p_guide has " + std::to_string(p_guide.size()) +
                        " points; expected horizon + 1 = " + std::to_string(N + 1));
  for (std::size_t k = 0; k < p_guide.size(); ++k) {
    HMPC_THROW_UNLESS(p_guide[k].allFinite(), "p_guide[" + std::to_string(k) + "] is not finite");
  }
  const HybridMpcIndex& index = problem.index;
  Eigen::VectorXi hint = Eigen::VectorXi::Constant(problem.miqp.num_binaries(), -1);
  const auto slot = [&](int variable) {
    return variable - index.delta_offset;
  };
  if (problem.formulation == Formulation::kAvoid) {
    for (const DisjunctionGroup& group : problem.groups) {
      const std::array<FaceHalfSpace, 6> faces =
          BoxFaces(problem.obstacles[static_cast<std::size_t>(group.box)]);
      int best = -1;
      double best_margin = -kInfinity;
      for (int f = 0; f < 6; ++f) {
        const FaceHalfSpace& face = faces[static_cast<std::size_t>(f)];
        const DisjunctionFace& df = group.faces[static_cast<std::size_t>(f)];
        hint[slot(df.binary)] = 0;
        if (df.impossible) continue;
        double margin = face.h - face.g.dot(p_guide[static_cast<std::size_t>(group.step)]);
        if (problem.segment_safe) {
          margin = std::min(margin,
                            face.h - face.g.dot(p_guide[static_cast<std::size_t>(group.step + 1)]));
        }
        if (margin > best_margin) {  // strict: ties keep the lowest face
          best_margin = margin;
          best = f;
        }
      }
      if (best < 0 || best_margin < -kGuideFaceTolerance_m) {
        for (const DisjunctionFace& df : group.faces) {
          if (!df.impossible) hint[slot(df.binary)] = -1;
        }
      } else {
        hint[slot(group.faces[static_cast<std::size_t>(best)].binary)] = 1;
      }
    }
    return hint;
  }
  // Paper: the logic at the sample; δ_0 from x0 itself, which the rows pin.
  const PaperObstacleModel& paper = *problem.paper;
  const int nx = paper.mld.num_states(), nu = paper.mld.num_inputs();
  const std::array<int, 3> position = PositionStates(paper.mld.C);
  for (int k = 0; k < N; ++k) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(nx);
    if (k == 0) {
      x = problem.x0;
    } else {
      for (int r = 0; r < 3; ++r) {
        x[position[static_cast<std::size_t>(r)]] = p_guide[static_cast<std::size_t>(k)][r];
      }
    }
    const MldEvaluation e = paper.builder.Evaluate(x, Eigen::VectorXd::Zero(nu));
    for (int d = 0; d < index.num_deltas_per_step; ++d) {
      hint[slot(index.Delta(k, d))] = static_cast<int>(e.delta[d]);
    }
  }
  return hint;
}

Eigen::VectorXi ShiftBinaryAssignment(const HybridMpcProblem& problem,
                                      const Eigen::VectorXi& previous,
                                      const Eigen::VectorXi& guide_hint) {
  const int nb = problem.miqp.num_binaries();
  HMPC_THROW_UNLESS(previous.size() == nb && guide_hint.size() == nb,
                    "previous and guide_hint have " + std::to_string(previous.size()) + " and " +
                        std::to_string(guide_hint.size()) + " entries; expected " +
                        std::to_string(nb));
  const HybridMpcIndex& index = problem.index;
  const int last_step = index.first_delta_step + index.horizon - 1;
  Eigen::VectorXi out(nb);
  for (int b = 0; b < nb; ++b) {
    const BinaryLabel& label = problem.binaries[static_cast<std::size_t>(b)];
    int value = guide_hint[b];
    if (label.step < last_step) {
      value = previous[index.Delta(label.step + 1, label.which) - index.delta_offset];
    }
    const int variable = problem.miqp.binary_indices[static_cast<std::size_t>(b)];
    if (value == 1 && problem.miqp.x_upper[variable] < 1.0) value = 0;
    if (value == 0 && problem.miqp.x_lower[variable] > 0.0) value = 1;
    out[b] = value;
  }
  return out;
}

}  // namespace hmpc::mpc
