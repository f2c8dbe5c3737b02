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

// Rows of the Miqp as they are made; assembled once at the end. A row is its
// leading coefficients (over w's first entries; the rest 0) plus a few single
// entries further on (a face's binary, the binaries of an at-least-one row).
struct Rows {
  std::vector<Eigen::VectorXd> a;
  std::vector<std::vector<std::pair<int, double>>> extra;
  std::vector<double> lower, upper;
  std::vector<std::string> names;

  int Add(Eigen::VectorXd leading, double lo, double up, std::string name,
          std::vector<std::pair<int, double>> entries = {}) {
    a.push_back(std::move(leading));
    extra.push_back(std::move(entries));
    lower.push_back(lo);
    upper.push_back(up);
    names.push_back(std::move(name));
    return static_cast<int>(a.size()) - 1;
  }
};

// weight·‖S w + c‖² in the ½ wᵀHw + fᵀw + constant convention, for S = the
// state map's leading columns (the rest of the map is 0).
void AddSquared(const Eigen::Ref<const Eigen::MatrixXd>& S, const Eigen::VectorXd& c, double weight,
                Miqp* q) {
  if (weight == 0.0) return;
  const Eigen::Index cols = S.cols();
  q->H.topLeftCorner(cols, cols).noalias() += 2.0 * weight * S.transpose() * S;
  q->f.head(cols).noalias() += 2.0 * weight * S.transpose() * c;
  q->constant += weight * c.squaredNorm();
}

// weight·‖w_block − target‖² for the `size` variables of w from `offset`.
void AddSquaredBlock(int offset, int size, const Eigen::VectorXd& target, double weight, Miqp* q) {
  if (weight == 0.0) return;
  for (int i = 0; i < size; ++i) {
    q->H(offset + i, offset + i) += 2.0 * weight;
    q->f[offset + i] -= 2.0 * weight * target[i];
  }
  q->constant += weight * target.squaredNorm();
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
  HMPC_THROW_UNLESS(spec.stage_references.empty() ||
                        static_cast<int>(spec.stage_references.size()) == spec.horizon + 1,
                    "HybridMpcSpec::stage_references has " +
                        std::to_string(spec.stage_references.size()) +
                        " states; expected 0 or horizon + 1 = " + std::to_string(spec.horizon + 1));
  for (const Eigen::VectorXd& r : spec.stage_references) {
    HMPC_THROW_UNLESS(r.size() == nx && r.allFinite(),
                      "HybridMpcSpec::stage_references holds a state that is not finite with " +
                          std::to_string(nx) + " entries");
  }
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
  HMPC_THROW_UNLESS(spec.limits.bound.size() == 0 || spec.limits.bound.size() == nx,
                    "HybridMpcSpec::limits has " + std::to_string(spec.limits.bound.size()) +
                        " entries; expected 0 or " + std::to_string(nx));
  for (Eigen::Index i = 0; i < spec.limits.bound.size(); ++i) {
    HMPC_THROW_UNLESS(spec.limits.bound[i] > 0.0,
                      "HybridMpcSpec::limits.bound[" + std::to_string(i) +
                          "] = " + Number(spec.limits.bound[i]) + "; must be > 0 (+inf: no limit)");
  }
  if (spec.path_safe) {
    HMPC_THROW_UNLESS(spec.formulation == Formulation::kAvoid,
                      "HybridMpcSpec::path_safe needs the avoid formulation");
    const PathPointMaps& path = spec.path;
    HMPC_THROW_UNLESS(path.points >= 1 && static_cast<int>(path.Phi.size()) == path.points &&
                          static_cast<int>(path.Gamma.size()) == path.points,
                      "HybridMpcSpec::path must hold q >= 1 point maps (SampleFlow::PointMaps())");
    for (int i = 0; i < path.points; ++i) {
      HMPC_THROW_UNLESS(
          path.Phi[static_cast<std::size_t>(i)].rows() == nx &&
              path.Phi[static_cast<std::size_t>(i)].cols() == nx &&
              path.Gamma[static_cast<std::size_t>(i)].rows() == nx &&
              path.Gamma[static_cast<std::size_t>(i)].cols() == nu,
          "HybridMpcSpec::path point " + std::to_string(i + 1) + " has maps of the wrong size");
    }
    for (const PathMargins* margins : {&spec.path_margins, &spec.first_path_margins}) {
      const bool optional = margins == &spec.first_path_margins && margins->state.size() == 0;
      HMPC_THROW_UNLESS(optional || (margins->state.size() == nx && margins->state.allFinite() &&
                                     (margins->state.array() >= 0.0).all()),
                        "HybridMpcSpec::path_margins and first_path_margins must hold nx finite "
                        "margins >= 0 (first_path_margins may be empty)");
      if (optional) continue;
      for (int i = 0; i < nx; ++i) {
        if (spec.limits.bound.size() == 0 || !spec.limits.IsLimited(i)) continue;
        HMPC_THROW_UNLESS(margins->state[i] < spec.limits.bound[i],
                          "the flown path's margin of state '" +
                              m.state_names[static_cast<std::size_t>(i)] + "' (" +
                              Number(margins->state[i]) + ") is not below its limit (" +
                              Number(spec.limits.bound[i]) + "): more path points are needed");
      }
    }
  }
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
  P.path_safe = !paper && spec.path_safe;
  P.segment_safe = !paper && (spec.segment_safe || P.path_safe);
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

  // Predictions x_k = S_k w + c_k. Without the MLD's δ and z in the dynamics
  // (avoid), S_k is zero beyond the inputs U: the work below runs on its
  // leading `cols` columns.
  const int cols = paper ? n : N * nu;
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
      next.leftCols(cols).noalias() = model.Ad * S.leftCols(cols);
      next.middleCols(index.Input(k, 0), nu) += model.Bd;
      P.state_offsets[static_cast<std::size_t>(k + 1)] =
          model.Ad * P.state_offsets[static_cast<std::size_t>(k)];
    }
  }
  const auto S = [&](int k) {
    return P.state_maps[static_cast<std::size_t>(k)].leftCols(cols);
  };
  const auto c = [&](int k) -> const Eigen::VectorXd& {
    return P.state_offsets[static_cast<std::size_t>(k)];
  };

  // Cost J (file comment).
  const HybridMpcWeights& wt = spec.weights;
  const auto stage_target = [&](int k) -> const Eigen::VectorXd& {
    return spec.stage_references.empty() ? x_ref
                                         : spec.stage_references[static_cast<std::size_t>(k)];
  };
  for (int k = 0; k < N; ++k) {
    AddSquared(S(k), c(k) - stage_target(k), wt.state, &q);
    AddSquaredBlock(index.Input(k, 0), nu, Eigen::VectorXd::Zero(nu), wt.input, &q);
    if (paper) {
      if (nd > 0) AddSquaredBlock(index.Delta(k, 0), nd, P.delta_goal, wt.delta, &q);
      if (nz > 0) AddSquaredBlock(index.Aux(k, 0), nz, P.aux_goal, wt.aux, &q);
      // Never trapped, z_k = Ad x_k + Bd u_k = x_{k+1}: the same term on x_{k+1}.
      if (P.trap_eliminated) AddSquared(S(k + 1), c(k + 1) - P.aux_goal, wt.aux, &q);
    }
  }
  if (spec.terminal == TerminalKind::kCost) {
    AddSquared(S(N), c(N) - stage_target(N), wt.terminal, &q);
  }
  q.H = 0.5 * (q.H + q.H.transpose());  // exact symmetry for solvers and QPS

  // Path points (path_safe): x_{k,i} = Φ(τ_i) x_k + Γ(τ_i) u_k, affine in w;
  // i = 0 is x_k and i = q is x_{k+1}.
  const int path_points = P.path_safe ? spec.path.points : 0;
  std::vector<std::vector<Eigen::MatrixXd>> point_maps(static_cast<std::size_t>(N));
  std::vector<std::vector<Eigen::VectorXd>> point_offsets(static_cast<std::size_t>(N));
  for (int k = 0; k < N && P.path_safe; ++k) {
    for (int i = 0; i <= path_points; ++i) {
      if (i == 0 || i == path_points) {
        point_maps[static_cast<std::size_t>(k)].emplace_back(S(k + (i == 0 ? 0 : 1)));
        point_offsets[static_cast<std::size_t>(k)].push_back(c(k + (i == 0 ? 0 : 1)));
        continue;
      }
      const Eigen::MatrixXd& Phi = spec.path.Phi[static_cast<std::size_t>(i - 1)];
      Eigen::MatrixXd map = Phi * S(k);
      map.middleCols(index.Input(k, 0), nu) += spec.path.Gamma[static_cast<std::size_t>(i - 1)];
      point_maps[static_cast<std::size_t>(k)].push_back(std::move(map));
      point_offsets[static_cast<std::size_t>(k)].push_back(Phi * c(k));
    }
  }
  const auto point = [&](int k, int i, Eigen::MatrixXd* map, Eigen::VectorXd* offset) {
    *map = point_maps[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)];
    *offset = point_offsets[static_cast<std::size_t>(k)][static_cast<std::size_t>(i)];
  };
  // The margins of sample k's points, and of the sample point x_k shared by
  // samples k − 1 and k (the larger); zero without path points.
  const Eigen::VectorXd no_margin = Eigen::VectorXd::Zero(nx);
  const auto sample_margin = [&](int k) -> const Eigen::VectorXd& {
    if (!P.path_safe) return no_margin;
    if (k == 0 && spec.first_path_margins.state.size() > 0) return spec.first_path_margins.state;
    return spec.path_margins.state;
  };
  const auto shared_margin = [&](int k) -> Eigen::VectorXd {
    return k < N ? sample_margin(k - 1).cwiseMax(sample_margin(k)) : sample_margin(k - 1);
  };

  Rows rows;
  // Workspace at p_1..p_N and, with path_safe, at the points between.
  const char* axis_names[3] = {"x", "y", "z"};
  const auto add_workspace = [&](const Eigen::MatrixXd& map, const Eigen::VectorXd& offset,
                                 const Eigen::VectorXd& margin, const std::string& tag) {
    for (int r = 0; r < 3; ++r) {
      const int i = position[static_cast<std::size_t>(r)];
      rows.Add(map.row(i).transpose(), spec.workspace.min_W[r] + margin[i] - offset[i],
               spec.workspace.max_W[r] - margin[i] - offset[i], "ws" + tag + "_" + axis_names[r]);
    }
  };
  // |x_s| ≤ L_s − margin at the same points.
  const auto add_limits = [&](const Eigen::MatrixXd& map, const Eigen::VectorXd& offset,
                              const Eigen::VectorXd& margin, const std::string& tag) {
    for (int i = 0; i < spec.limits.bound.size(); ++i) {
      if (!spec.limits.IsLimited(i)) continue;
      const double L = spec.limits.bound[i] - margin[i];
      rows.Add(map.row(i).transpose(), -L - offset[i], L - offset[i],
               "lim" + tag + "_" + model.state_names[static_cast<std::size_t>(i)]);
    }
  };
  Eigen::MatrixXd point_map;
  Eigen::VectorXd offset;
  for (int k = 1; k <= N; ++k) {
    const Eigen::VectorXd margin = shared_margin(k);
    add_workspace(S(k), c(k), margin, std::to_string(k));
    add_limits(S(k), c(k), margin, std::to_string(k));
  }
  for (int k = 0; k < N; ++k) {
    for (int i = 1; i < path_points; ++i) {
      point(k, i, &point_map, &offset);
      const std::string tag = std::to_string(k) + "." + std::to_string(i);
      add_workspace(point_map, offset, sample_margin(k), tag);
      add_limits(point_map, offset, sample_margin(k), tag);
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
        std::vector<std::pair<int, double>> sum;  // Σ_f δ_{k,j,f}
        const std::string tag = "k" + std::to_string(k) + "_box" + std::to_string(j);
        for (int f = 0; f < 6; ++f) {
          const FaceHalfSpace& face = faces[static_cast<std::size_t>(f)];
          DisjunctionFace& out = group.faces[static_cast<std::size_t>(f)];
          out.binary = index.Delta(k, 6 * j + f);
          sum.emplace_back(out.binary, 1.0);
          // The face moved out by the margin of its axis (path-safe), and
          // M = max over the workspace of g·p − (h − margin) (g is ± a unit
          // vector; every point the rows constrain lies in the workspace).
          const int axis = face.g[0] != 0.0 ? 0 : (face.g[1] != 0.0 ? 1 : 2);
          const double margin = sample_margin(k)[position[static_cast<std::size_t>(axis)]];
          const double big_m =
              (face.g[axis] > 0.0 ? spec.workspace.max_W[axis] : -spec.workspace.min_W[axis]) -
              face.h + margin;
          HMPC_DEMAND(big_m > 0.0);  // the box meets the workspace's interior
          // The points of the group: p_k (point form), p_k and p_{k+1}
          // (segment-safe), or the q + 1 points of sample k (path-safe).
          const int num_points = P.path_safe ? path_points + 1 : (P.segment_safe ? 2 : 1);
          for (int e = 0; e < num_points; ++e) {
            if (P.path_safe) {
              point(k, e, &point_map, &offset);
            } else {
              point_map = S(k + e);
              offset = c(k + e);
            }
            HalfSpaceRow half;
            half.g = (face.g.transpose() * C * point_map).transpose();
            half.h = face.h - margin - face.g.dot(C * offset);
            if (k == 0 && e == 0) {  // p_0 is a constant: no row, maybe impossible
              // In the closed loop p_0 is where the previous plan put the vehicle,
              // on its face within the QP's tolerance: count that as on the face,
              // or the plan that rides a face could not be continued.
              if (half.h < 0.0 && half.h >= -kCurrentPositionTolerance_m) half.h = 0.0;
              out.impossible = half.h < 0.0;
              if (out.impossible) q.x_upper[out.binary] = 0.0;
            } else if (!out.impossible) {  // a binary fixed at 0 needs no row
              const std::string where =
                  P.path_safe ? std::to_string(k) + "." + std::to_string(e) : std::to_string(k + e);
              out.big_m_rows.push_back(
                  rows.Add(half.g, -kInfinity, half.h + big_m,
                           tag + "_" + kFaceNames[static_cast<std::size_t>(f)] + "_p" + where,
                           {{out.binary, big_m}}));
            }
            out.half_spaces.push_back(std::move(half));
          }
        }
        group.at_least_one_row =
            rows.Add(Eigen::VectorXd(), 1.0, kInfinity, tag + "_some_face", std::move(sum));
        P.groups.push_back(std::move(group));
      }
    }
  }

  const int m = static_cast<int>(rows.a.size());
  q.A = Eigen::MatrixXd::Zero(m, n);
  q.lower.resize(m);
  q.upper.resize(m);
  for (int r = 0; r < m; ++r) {
    const Eigen::VectorXd& leading = rows.a[static_cast<std::size_t>(r)];
    q.A.row(r).head(leading.size()) = leading.transpose();
    for (const auto& [column, value] : rows.extra[static_cast<std::size_t>(r)]) {
      q.A(r, column) += value;
    }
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
