#include "mpc/hybrid_mpc_problem.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "geometry/contract.h"
#include "mpc/internal/problem_build.h"

namespace hmpc::mpc {
namespace {

// How far a guide sample may be inside a box and still select the face it is
// nearest to, rather than "no opinion" [m]. A taut guide touches the boxes it is
// planned against (inflated by the clearance), and the MPC grows them by a
// further 1e-4 m (tools/query/query.cc): such a sample is on a face, not inside.
constexpr double kGuideFaceTolerance_m = 1e-3;

using geometry::kBoxFaceNames;

std::string Number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

bool IsFiniteNonNegative(double v) {
  return std::isfinite(v) && v >= 0.0;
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

std::string_view ToString(Formulation value) {
  switch (value) {  // no default: a new enumerator must be named here
    case Formulation::kPaper:
      return "paper";
    case Formulation::kAvoid:
      return "avoid";
  }
  return "?";
}

std::string_view ToString(TerminalKind value) {
  switch (value) {
    case TerminalKind::kEquality:
      return "equality";
    case TerminalKind::kCost:
      return "cost";
  }
  return "?";
}

std::ostream& operator<<(std::ostream& out, Formulation value) {
  return out << ToString(value);
}
std::ostream& operator<<(std::ostream& out, TerminalKind value) {
  return out << ToString(value);
}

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
  HMPC_THROW_UNLESS(w.size() == index.num_variables, "w has " + std::to_string(w.size()) +
                                                         " entries; expected " +
                                                         std::to_string(index.num_variables));
  const Eigen::MatrixXd& map = state_maps[static_cast<std::size_t>(k)];
  return map * w.head(map.cols()) + state_offsets[static_cast<std::size_t>(k)];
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

namespace {

using internal::Build;

// weight·‖S w + c‖² into the leading block of (H, f, constant).
void AddSquared(const Eigen::Ref<const Eigen::MatrixXd>& S, const Eigen::VectorXd& c, double weight,
                Build* b) {
  if (weight == 0.0) return;
  const Eigen::Index cols = S.cols();
  b->H.topLeftCorner(cols, cols).noalias() += 2.0 * weight * S.transpose() * S;
  b->f.head(cols).noalias() += 2.0 * weight * S.transpose() * c;
  b->constant += weight * c.squaredNorm();
}

// weight·‖w_block − target‖² for the `size` variables of w from `offset`.
void AddSquaredBlock(int offset, int size, const Eigen::VectorXd& target, double weight, Build* b) {
  if (weight == 0.0) return;
  for (int i = 0; i < size; ++i) {
    b->H(offset + i, offset + i) += 2.0 * weight;
    b->f[offset + i] -= 2.0 * weight * target[i];
  }
  b->constant += weight * target.squaredNorm();
}

// The seed's MLD for the paper formulation (x0 within the state bounds its
// big-Ms assume), its values at the reference, and whether the trap lemma
// removes the trap; *nd and *nz are the MLD's binaries and auxiliaries per step.
void SetUpPaper(const HybridMpcSpec& spec, const Eigen::VectorXd& x0,
                const std::array<int, 3>& position, const Eigen::VectorXd& x_ref,
                HybridMpcProblem* P, int* nd, int* nz) {
  const DiscreteModel& model = spec.model;
  for (int i = 0; i < model.num_states(); ++i) {
    HMPC_THROW_UNLESS(spec.state_bounds.lower[i] <= x0[i] && x0[i] <= spec.state_bounds.upper[i],
                      "x0[" + std::to_string(i) + "] ('" +
                          model.state_names[static_cast<std::size_t>(i)] + "') = " + Number(x0[i]) +
                          " is outside the state bounds [" + Number(spec.state_bounds.lower[i]) +
                          ", " + Number(spec.state_bounds.upper[i]) +
                          "] that the paper formulation's big-Ms assume");
  }
  P->paper = BuildPaperObstacleModel(model, spec.obstacles, spec.state_bounds, spec.u_lower,
                                     spec.u_upper, spec.epsilon);
  *nd = P->paper->mld.num_binaries();
  *nz = P->paper->mld.num_auxiliaries();
  const MldEvaluation goal =
      P->paper->builder.Evaluate(x_ref, Eigen::VectorXd::Zero(model.num_inputs()));
  P->delta_goal = goal.delta;
  P->aux_goal = goal.z;
  P->trap_eliminated = spec.eliminate_trap && NoPlanIsTrapped(spec, *P->paper, x0, position);
  if (P->trap_eliminated) *nz = 0;
}

// The variables' bounds (inputs; binaries in [0, 1], δ_0 fixed by x0 and the
// trap's fixed at 0 for the paper formulation), the binaries' labels and, with
// the Miqp, every variable's name.
void SetUpVariables(Build* bp) {
  Build& b = *bp;
  HybridMpcProblem& P = b.P;
  const HybridMpcIndex& index = P.index;
  const DiscreteModel& model = b.spec.model;
  const bool paper = P.formulation == Formulation::kPaper;
  const int nd = index.num_deltas_per_step, nz = index.num_aux_per_step;
  b.x_lower = Eigen::VectorXd::Constant(b.n, -kInfinity);
  b.x_upper = Eigen::VectorXd::Constant(b.n, kInfinity);
  if (b.with_miqp) b.names.resize(static_cast<std::size_t>(b.n));
  const auto name = [&](int v, std::string text) {
    if (b.with_miqp) b.names[static_cast<std::size_t>(v)] = std::move(text);
  };
  for (int k = 0; k < b.N; ++k) {
    for (int i = 0; i < b.nu; ++i) {
      const int v = index.Input(k, i);
      b.x_lower[v] = b.spec.u_lower[i];
      b.x_upper[v] = b.spec.u_upper[i];
      name(v, "u" + std::to_string(k) + "_" + model.input_names[static_cast<std::size_t>(i)]);
    }
  }
  for (int s = 0; s < b.N; ++s) {
    const int k = s + index.first_delta_step;
    for (int d = 0; d < nd; ++d) {
      const int v = index.Delta(k, d);
      b.x_lower[v] = 0.0;
      b.x_upper[v] = 1.0;
      P.miqp.binary_indices.push_back(v);
      P.binaries.push_back(BinaryLabel{k, d});
      if (!b.with_miqp) continue;
      const std::string what = paper ? P.paper->mld.binary_names[static_cast<std::size_t>(d)]
                                     : "box" + std::to_string(d / 6) + "_" +
                                           kBoxFaceNames[static_cast<std::size_t>(d % 6)];
      name(v, "d" + std::to_string(k) + "_" + what);
    }
    for (int a = 0; a < nz; ++a) {
      name(index.Aux(s, a), "z" + std::to_string(s) + "_" +
                                P.paper->mld.auxiliary_names[static_cast<std::size_t>(a)]);
    }
  }
  if (paper && nd > 0) {
    // δ_0 is a function of x0 alone (the propositions involve positions only), so
    // its rows pin it anyway; fixing it keeps it out of the branching.
    const MldEvaluation at_x0 = P.paper->builder.Evaluate(b.x0, Eigen::VectorXd::Zero(b.nu));
    for (int d = 0; d < nd; ++d) {
      b.x_lower[index.Delta(0, d)] = at_x0.delta[d];
      b.x_upper[index.Delta(0, d)] = at_x0.delta[d];
    }
  }
  if (P.trap_eliminated) {  // in_j = trapped = 0 at every step (NoPlanIsTrapped())
    std::vector<int> never = P.paper->inside_binaries;
    never.push_back(P.paper->trapped_binary);
    for (int k = 0; k < b.N; ++k) {
      for (const int d : never) b.x_upper[index.Delta(k, d)] = 0.0;
    }
  }
}

// The predictions x_k = S_k w + c_k (the MLD's dynamics for the paper
// formulation, the model's for avoid).
void Predict(Build* bp) {
  Build& b = *bp;
  HybridMpcProblem& P = b.P;
  const HybridMpcIndex& index = P.index;
  const int nd = index.num_deltas_per_step, nz = index.num_aux_per_step;
  const MldSystem* mld = nullptr;
  if (P.formulation == Formulation::kPaper) {
    mld = P.trap_eliminated ? &P.paper->never_trapped_mld : &P.paper->mld;
  }
  P.state_maps.assign(static_cast<std::size_t>(b.N + 1), Eigen::MatrixXd::Zero(b.nx, b.cols));
  P.state_offsets.assign(static_cast<std::size_t>(b.N + 1), b.x0);
  for (int k = 0; k < b.N; ++k) {
    const Eigen::MatrixXd& S = P.state_maps[static_cast<std::size_t>(k)];
    Eigen::MatrixXd& next = P.state_maps[static_cast<std::size_t>(k + 1)];
    const Eigen::VectorXd& c = P.state_offsets[static_cast<std::size_t>(k)];
    Eigen::VectorXd& next_c = P.state_offsets[static_cast<std::size_t>(k + 1)];
    if (mld != nullptr) {
      next = mld->A * S;
      next.middleCols(index.Input(k, 0), b.nu) += mld->B1;
      if (nd > 0) next.middleCols(index.Delta(k, 0), nd) += mld->B2;
      if (nz > 0) next.middleCols(index.Aux(k, 0), nz) += mld->B3;
      next_c = mld->A * c;
    } else {
      next.noalias() = b.spec.model.Ad * S;
      next.middleCols(index.Input(k, 0), b.nu) += b.spec.model.Bd;
      next_c = b.spec.model.Ad * c;
    }
  }
}

// The cost J (file comment of hybrid_mpc_problem.h) over the leading `cols`
// variables, toward x_ref (or the stage references).
void AddCost(const Eigen::VectorXd& x_ref, Build* bp) {
  Build& b = *bp;
  const HybridMpcSpec& spec = b.spec;
  HybridMpcProblem& P = b.P;
  const HybridMpcIndex& index = P.index;
  const int nd = index.num_deltas_per_step, nz = index.num_aux_per_step;
  b.H = Eigen::MatrixXd::Zero(b.cols, b.cols);
  b.f = Eigen::VectorXd::Zero(b.cols);
  const HybridMpcWeights& wt = spec.weights;
  const auto stage_target = [&](int k) -> const Eigen::VectorXd& {
    return spec.stage_references.empty() ? x_ref
                                         : spec.stage_references[static_cast<std::size_t>(k)];
  };
  for (int k = 0; k < b.N; ++k) {
    AddSquared(b.S(k), b.c(k) - stage_target(k), wt.state, &b);
    AddSquaredBlock(index.Input(k, 0), b.nu, Eigen::VectorXd::Zero(b.nu), wt.input, &b);
    if (P.formulation == Formulation::kPaper) {
      if (nd > 0) AddSquaredBlock(index.Delta(k, 0), nd, P.delta_goal, wt.delta, &b);
      if (nz > 0) AddSquaredBlock(index.Aux(k, 0), nz, P.aux_goal, wt.aux, &b);
      // Never trapped, z_k = Ad x_k + Bd u_k = x_{k+1}: the same term on x_{k+1}.
      if (P.trap_eliminated) AddSquared(b.S(k + 1), b.c(k + 1) - P.aux_goal, wt.aux, &b);
    }
  }
  if (spec.terminal == TerminalKind::kCost) {
    AddSquared(b.S(b.N), b.c(b.N) - stage_target(b.N), wt.terminal, &b);
  }
  b.H = 0.5 * (b.H + b.H.transpose());  // exact symmetry for solvers and QPS
}

}  // namespace

HybridMpcProblem BuildHybridMpcProblem(const HybridMpcSpec& spec, const Eigen::VectorXd& x0,
                                       bool with_miqp) {
  Validate(spec);
  const DiscreteModel& model = spec.model;
  const int nx = model.num_states(), nu = model.num_inputs(), N = spec.horizon;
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
  int nd = 6 * static_cast<int>(spec.obstacles.size()), nz = 0;
  if (paper) SetUpPaper(spec, x0, position, x_ref, &P, &nd, &nz);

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

  // Without the MLD's δ and z in the dynamics (avoid), the state maps are zero
  // beyond the inputs U: the work below runs on their leading `cols` columns.
  Build b{spec,     x0, P,  nx, nu, N,  n,   paper ? n : N * nu,
          position, {}, {}, {}, {}, {}, 0.0, with_miqp || paper};
  SetUpVariables(&b);
  Predict(&b);
  AddCost(x_ref, &b);
  Miqp& q = P.miqp;
  if (paper) {
    internal::BuildPaper(&b);
  } else {
    internal::BuildAvoid(&b, with_miqp);
    if (with_miqp) {
      q.x_lower = b.x_lower;
      q.x_upper = b.x_upper;
    }
  }
  q.variable_names = std::move(b.names);
  P.binary_indices = q.binary_indices;
  P.binary_lower.resize(P.num_binaries());
  P.binary_upper.resize(P.num_binaries());
  for (int k = 0; k < P.num_binaries(); ++k) {
    P.binary_lower[k] = b.x_lower[P.binary_indices[static_cast<std::size_t>(k)]];
    P.binary_upper[k] = b.x_upper[P.binary_indices[static_cast<std::size_t>(k)]];
  }
  if (!paper && !with_miqp) {
    q = Miqp();  // the disjunctive form alone (the closed loop's avoid steps)
  } else {
    CheckShapes(q);
  }
  if (!paper) CheckShapes(P.disjunctive);
  return P;
}

Eigen::VectorXi HintFromGuide(const HybridMpcProblem& problem,
                              const std::vector<Eigen::Vector3d>& p_guide, bool every_group) {
  const int N = problem.index.horizon;
  HMPC_THROW_UNLESS(static_cast<int>(p_guide.size()) == N + 1,
                    "p_guide has " + std::to_string(p_guide.size()) +
                        " points; expected horizon + 1 = " + std::to_string(N + 1));
  for (std::size_t k = 0; k < p_guide.size(); ++k) {
    HMPC_THROW_UNLESS(p_guide[k].allFinite(), "p_guide[" + std::to_string(k) + "] is not finite");
  }
  const HybridMpcIndex& index = problem.index;
  Eigen::VectorXi hint = Eigen::VectorXi::Constant(problem.num_binaries(), -1);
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
      if (best < 0 || (best_margin < -kGuideFaceTolerance_m && !every_group)) {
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

std::vector<Eigen::Vector3d> TimeGuideByPlan(const std::vector<Eigen::Vector3d>& path,
                                             const std::vector<Eigen::Vector3d>& positions) {
  HMPC_THROW_UNLESS(!path.empty(), "TimeGuideByPlan: the path is empty");
  std::vector<double> arc(path.size(), 0.0);  // arc length at each vertex
  for (std::size_t i = 1; i < path.size(); ++i) {
    arc[i] = arc[i - 1] + (path[i] - path[i - 1]).norm();
  }
  const auto point_at = [&](double s) -> Eigen::Vector3d {
    for (std::size_t i = 1; i < path.size(); ++i) {
      if (s <= arc[i] || i + 1 == path.size()) {
        const double length = arc[i] - arc[i - 1];
        const double t = length > 0.0 ? std::clamp((s - arc[i - 1]) / length, 0.0, 1.0) : 0.0;
        return path[i - 1] + t * (path[i] - path[i - 1]);
      }
    }
    return path.front();
  };
  std::vector<Eigen::Vector3d> timed;
  timed.reserve(positions.size());
  double projected = 0.0;  // arc length of the last nearest point taken
  double flown = 0.0;      // length of the plan so far
  for (std::size_t k = 0; k < positions.size(); ++k) {
    const Eigen::Vector3d& p = positions[k];
    if (k > 0) flown += (p - positions[k - 1]).norm();
    double best = kInfinity;
    double best_s = projected;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      if (arc[i + 1] < projected) continue;
      const Eigen::Vector3d d = path[i + 1] - path[i];
      const double length = arc[i + 1] - arc[i];
      double t = length > 0.0 ? (p - path[i]).dot(d) / (length * length) : 0.0;
      t = std::clamp(t, length > 0.0 ? std::max(0.0, (projected - arc[i]) / length) : 0.0, 1.0);
      const double distance = (path[i] + t * d - p).norm();
      if (distance < best) {
        best = distance;
        best_s = arc[i] + t * length;
      }
    }
    projected = best_s;
    timed.push_back(point_at(std::min(projected, flown)));
  }
  return timed;
}

Eigen::VectorXi ShiftBinaryAssignment(const HybridMpcProblem& problem,
                                      const Eigen::VectorXi& previous,
                                      const Eigen::VectorXi& guide_hint) {
  const int nb = problem.num_binaries();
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
    if (value == 1 && problem.binary_upper[b] < 1.0) value = 0;
    if (value == 0 && problem.binary_lower[b] > 0.0) value = 1;
    out[b] = value;
  }
  return out;
}

}  // namespace hmpc::mpc
