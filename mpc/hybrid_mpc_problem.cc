#include "hmpc/mpc/hybrid_mpc_problem.h"

#include <algorithm>
#include <cmath>
#include <functional>
#include <sstream>

#include "hmpc/geometry/contract.h"
#include "hmpc/mpc/internal/problem_build.h"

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

// The flown path's maps and margins (AvoidSafety::kFlownPath).
void ValidateFlownPath(const HybridMpcSpec& spec, const AvoidEncoding& avoid) {
  const DiscreteModel& m = spec.model;
  const int nx = m.num_states(), nu = m.num_inputs();
  const PathPointMaps& path = avoid.path;
  HMPC_THROW_UNLESS(path.points >= 1 && static_cast<int>(path.Phi.size()) == path.points &&
                        static_cast<int>(path.Gamma.size()) == path.points,
                    "AvoidEncoding::path must hold q >= 1 point maps (SampleFlow::PointMaps())");
  for (int i = 0; i < path.points; ++i) {
    HMPC_THROW_UNLESS(
        path.Phi[static_cast<std::size_t>(i)].rows() == nx &&
            path.Phi[static_cast<std::size_t>(i)].cols() == nx &&
            path.Gamma[static_cast<std::size_t>(i)].rows() == nx &&
            path.Gamma[static_cast<std::size_t>(i)].cols() == nu,
        "AvoidEncoding::path point " + std::to_string(i + 1) + " has maps of the wrong size");
  }
  for (const PathMargins* margins : {&avoid.path_margins, &avoid.first_path_margins}) {
    const bool optional = margins == &avoid.first_path_margins && margins->state.size() == 0;
    HMPC_THROW_UNLESS(optional || (margins->state.size() == nx && margins->state.allFinite() &&
                                   (margins->state.array() >= 0.0).all()),
                      "AvoidEncoding::path_margins and first_path_margins must hold nx finite "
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

void ValidatePaper(const HybridMpcSpec& spec, const PaperEncoding& paper) {
  const int nx = spec.model.num_states();
  HMPC_THROW_UNLESS(paper.state_bounds.lower.size() == nx && paper.state_bounds.upper.size() == nx,
                    "PaperEncoding::state_bounds has sizes " +
                        std::to_string(paper.state_bounds.lower.size()) + "/" +
                        std::to_string(paper.state_bounds.upper.size()) +
                        "; the paper formulation needs " + std::to_string(nx) +
                        " lower and upper bounds for its big-Ms (see DefaultR50StateBounds(), "
                        "ReachableStateBounds())");
  HMPC_THROW_UNLESS(std::isfinite(paper.epsilon) && paper.epsilon > 0.0,
                    "PaperEncoding::epsilon = " + Number(paper.epsilon) + "; must be > 0");
  HMPC_THROW_UNLESS(
      IsFiniteNonNegative(paper.delta_weight),
      "PaperEncoding::delta_weight = " + Number(paper.delta_weight) + "; must be >= 0");
  HMPC_THROW_UNLESS(IsFiniteNonNegative(paper.aux_weight),
                    "PaperEncoding::aux_weight = " + Number(paper.aux_weight) + "; must be >= 0");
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
  if (const AvoidEncoding* avoid = spec.avoid()) {
    if (avoid->safety == AvoidSafety::kFlownPath) ValidateFlownPath(spec, *avoid);
  } else {
    ValidatePaper(spec, *spec.paper());
  }
}

namespace {

using internal::Build;

// weight·‖S w + c‖² into the leading block of (H, f, constant).
void AddSquared(const Eigen::Ref<const Eigen::MatrixXd>& S, const Eigen::VectorXd& c, double weight,
                Build* b) {
  if (weight == 0.0) return;
  const Eigen::Index cols = S.cols();
  if (b->structure) b->H.topLeftCorner(cols, cols).noalias() += 2.0 * weight * S.transpose() * S;
  b->f.head(cols).noalias() += 2.0 * weight * S.transpose() * c;
  b->constant += weight * c.squaredNorm();
}

// weight·‖w_block − target‖² for the `size` variables of w from `offset`.
void AddSquaredBlock(int offset, int size, const Eigen::VectorXd& target, double weight, Build* b) {
  if (weight == 0.0) return;
  for (int i = 0; i < size; ++i) {
    if (b->structure) b->H(offset + i, offset + i) += 2.0 * weight;
    b->f[offset + i] -= 2.0 * weight * target[i];
  }
  b->constant += weight * target.squaredNorm();
}

// The index of w (file comment): nd binaries and nz auxiliaries per step, the
// binaries' steps from first_delta_step.
HybridMpcIndex MakeIndex(int N, int nu, int nd, int nz, int first_delta_step) {
  HybridMpcIndex index;
  index.horizon = N;
  index.num_inputs = nu;
  index.num_deltas_per_step = nd;
  index.num_aux_per_step = nz;
  index.first_delta_step = first_delta_step;
  index.delta_offset = N * nu;
  index.aux_offset = index.delta_offset + N * nd;
  index.num_variables = index.aux_offset + N * nz;
  return index;
}

// The variables' bounds (inputs; binaries in [0, 1]), the binaries' labels and,
// with the Miqp, every variable's name: δ_k[d] is "d<k>_<delta_names[d]>", z_k[a]
// "z<k>_<aux_names[a]>".
void SetUpVariables(const std::vector<std::string>& delta_names,
                    const std::vector<std::string>& aux_names, Build* bp) {
  Build& b = *bp;
  HybridMpcProblem& P = b.P;
  const HybridMpcIndex& index = P.index;
  const DiscreteModel& model = b.spec.model;
  const int nd = index.num_deltas_per_step, nz = index.num_aux_per_step;
  b.x_lower = Eigen::VectorXd::Constant(b.n, -kInfinity);
  b.x_upper = Eigen::VectorXd::Constant(b.n, kInfinity);
  if (b.with_miqp) b.names.resize(static_cast<std::size_t>(b.n));
  const auto name = [&](int v, const char* kind, int k, const std::string& what) {
    if (b.with_miqp) b.names[static_cast<std::size_t>(v)] = kind + std::to_string(k) + "_" + what;
  };
  for (int k = 0; k < b.N; ++k) {
    for (int i = 0; i < b.nu; ++i) {
      const int v = index.Input(k, i);
      b.x_lower[v] = b.spec.u_lower[i];
      b.x_upper[v] = b.spec.u_upper[i];
      name(v, "u", k, model.input_names[static_cast<std::size_t>(i)]);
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
      if (b.with_miqp) name(v, "d", k, delta_names[static_cast<std::size_t>(d)]);
    }
    for (int a = 0; a < nz; ++a)
      name(index.Aux(s, a), "z", s, aux_names[static_cast<std::size_t>(a)]);
  }
}

// The predictions x_k = S_k w + c_k: the model's, or the MLD's when given
// (the offsets c_k alone unless b.structure).
void Predict(const MldSystem* mld, Build* bp) {
  Build& b = *bp;
  HybridMpcProblem& P = b.P;
  const HybridMpcIndex& index = P.index;
  const int nd = index.num_deltas_per_step, nz = index.num_aux_per_step;
  P.state_offsets.resize(static_cast<std::size_t>(b.N + 1));
  P.state_offsets[0] = b.x0;
  if (!b.structure) {
    const Eigen::MatrixXd& A = mld != nullptr ? mld->A : b.spec.model.Ad;
    for (int k = 0; k < b.N; ++k) {
      P.state_offsets[static_cast<std::size_t>(k + 1)].noalias() =
          A * P.state_offsets[static_cast<std::size_t>(k)];
    }
    return;
  }
  P.state_maps.assign(static_cast<std::size_t>(b.N + 1), Eigen::MatrixXd::Zero(b.nx, b.cols));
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

// The state, input and terminal terms of J (file comment of
// hybrid_mpc_problem.h) over the leading `cols` variables, toward x_ref (or the
// stage references), and the encoding's own terms of stage k from
// stage_terms(k) after stage k's (if set), symmetrized.
void AddCost(const Eigen::VectorXd& x_ref, const std::function<void(int k)>& stage_terms,
             Build* bp) {
  Build& b = *bp;
  const HybridMpcSpec& spec = b.spec;
  const HybridMpcIndex& index = b.P.index;
  if (b.structure) b.H = Eigen::MatrixXd::Zero(b.cols, b.cols);
  b.f = Eigen::VectorXd::Zero(b.cols);
  b.constant = 0.0;
  const HybridMpcWeights& wt = spec.weights;
  const auto stage_target = [&](int k) -> const Eigen::VectorXd& {
    return spec.stage_references.empty() ? x_ref
                                         : spec.stage_references[static_cast<std::size_t>(k)];
  };
  for (int k = 0; k < b.N; ++k) {
    AddSquared(b.S(k), b.c(k) - stage_target(k), wt.state, &b);
    AddSquaredBlock(index.Input(k, 0), b.nu, Eigen::VectorXd::Zero(b.nu), wt.input, &b);
    if (stage_terms) stage_terms(k);
  }
  if (spec.terminal == TerminalKind::kCost) {
    AddSquared(b.S(b.N), b.c(b.N) - stage_target(b.N), wt.terminal, &b);
  }
  if (b.structure) b.H = 0.5 * (b.H + b.H.transpose());  // exact symmetry for solvers and QPS
}

// The binaries' indices and bounds on the problem, from the variables' bounds.
void RecordBinaries(const Build& b, HybridMpcProblem* P) {
  P->binary_indices = P->miqp.binary_indices;
  P->binary_lower.resize(P->num_binaries());
  P->binary_upper.resize(P->num_binaries());
  for (int k = 0; k < P->num_binaries(); ++k) {
    P->binary_lower[k] = b.x_lower[P->binary_indices[static_cast<std::size_t>(k)]];
    P->binary_upper[k] = b.x_upper[P->binary_indices[static_cast<std::size_t>(k)]];
  }
}

// The Build of an avoid step on *P, whose index is set. Without the MLD's δ and
// z in the dynamics, the state maps are zero beyond the inputs U: the work runs
// on their leading N·nu columns.
Build AvoidBuild(const HybridMpcSpec& spec, const Eigen::VectorXd& x0,
                 const std::array<int, 3>& position, bool with_miqp, HybridMpcProblem* P) {
  const int nu = spec.model.num_inputs(), N = spec.horizon;
  return Build{spec,
               x0,
               *P,
               spec.model.num_states(),
               nu,
               N,
               P->index.num_variables,
               N * nu,
               position,
               {},
               {},
               {},
               {},
               {},
               0.0,
               with_miqp};
}

// The part of an avoid step that x0 moves, on P as BuildAvoidProblem() set it
// up (b.structure) or left it for the same structure (!b.structure): the state
// offsets, f and the constant, the base rows' bounds, the faces and groups,
// the binaries' bounds; with_miqp, the big-M Miqp.
void FillAvoidProblem(const Eigen::VectorXd& x_ref, const internal::WorkspaceRows& workspace_rows,
                      std::vector<std::string> base_names, Build* bp,
                      internal::FaceRows* scratch = nullptr) {
  Build& b = *bp;
  HybridMpcProblem& P = b.P;
  P.x0 = b.x0;
  P.obstacles = b.spec.obstacles;
  Predict(nullptr, &b);
  AddCost(x_ref, {}, &b);
  internal::FillAvoid(&b, workspace_rows, std::move(base_names), scratch);
  if (b.with_miqp) {
    P.miqp.x_lower = b.x_lower;
    P.miqp.x_upper = b.x_upper;
    for (int i = 0; i < P.num_binaries(); ++i) {
      P.miqp.x_upper[P.binary_indices[static_cast<std::size_t>(i)]] = P.binary_upper[i];
    }
    P.miqp.variable_names = std::move(b.names);
    CheckShapes(P.miqp);
  }
}

// The avoid formulation: the disjunctive form and, with_miqp, its big-M Miqp;
// where its workspace rows are into *workspace_rows; the face rows made in
// *scratch if given (HybridMpcBuilder: the later steps reuse its memory).
HybridMpcProblem BuildAvoidProblem(const HybridMpcSpec& spec, const AvoidEncoding& avoid,
                                   const Eigen::VectorXd& x0, const std::array<int, 3>& position,
                                   const Eigen::VectorXd& x_ref, bool with_miqp,
                                   internal::WorkspaceRows* workspace_rows,
                                   internal::FaceRows* scratch = nullptr) {
  const int J = static_cast<int>(spec.obstacles.size());
  HybridMpcProblem P;
  P.safety = avoid.safety;
  P.index = MakeIndex(spec.horizon, spec.model.num_inputs(), 6 * J, 0, P.on_segments() ? 0 : 1);
  Build b = AvoidBuild(spec, x0, position, with_miqp, &P);
  std::vector<std::string> face_names;
  if (with_miqp) {
    for (int d = 0; d < 6 * J; ++d) {
      face_names.push_back("box" + std::to_string(d / 6) + "_" +
                           kBoxFaceNames[static_cast<std::size_t>(d % 6)]);
    }
  }
  SetUpVariables(face_names, {}, &b);
  Predict(nullptr, &b);
  AddCost(x_ref, {}, &b);
  std::vector<std::string> base_names;
  internal::SetUpAvoid(&b, workspace_rows, &base_names);
  RecordBinaries(b, &P);
  b.structure = false;  // the rest is what x0 moves (its offsets and f again: a few products)
  FillAvoidProblem(x_ref, *workspace_rows, std::move(base_names), &b, scratch);
  if (!with_miqp) P.miqp = Miqp();  // the disjunctive form alone (the closed loop's avoid steps)
  // A whole build checks its parts; HybridMpcBuilder's refills rewrite values
  // into these checked shapes (and FaceBranchAndBound::Solve checks again).
  CheckShapes(P.disjunctive);
  return P;
}

// The seed's MLD for the paper formulation (x0 within the state bounds its
// big-Ms assume), its values at the reference, and whether the trap lemma
// removes the trap.
PaperStep SetUpPaper(const HybridMpcSpec& spec, const PaperEncoding& paper,
                     const Eigen::VectorXd& x0, const std::array<int, 3>& position,
                     const Eigen::VectorXd& x_ref) {
  const DiscreteModel& model = spec.model;
  for (int i = 0; i < model.num_states(); ++i) {
    HMPC_THROW_UNLESS(paper.state_bounds.lower[i] <= x0[i] && x0[i] <= paper.state_bounds.upper[i],
                      "x0[" + std::to_string(i) + "] ('" +
                          model.state_names[static_cast<std::size_t>(i)] + "') = " + Number(x0[i]) +
                          " is outside the state bounds [" + Number(paper.state_bounds.lower[i]) +
                          ", " + Number(paper.state_bounds.upper[i]) +
                          "] that the paper formulation's big-Ms assume");
  }
  PaperStep step{BuildPaperObstacleModel(model, spec.obstacles, paper.state_bounds, spec.u_lower,
                                         spec.u_upper, paper.epsilon),
                 false, Eigen::VectorXd(), Eigen::VectorXd()};
  const MldEvaluation goal =
      step.model.builder.Evaluate(x_ref, Eigen::VectorXd::Zero(model.num_inputs()));
  step.delta_goal = goal.delta;
  step.aux_goal = goal.z;
  step.trap_eliminated = paper.eliminate_trap && NoPlanIsTrapped(spec, step.model, x0, position);
  return step;
}

// The paper formulation's binaries that x0 decides: δ_0, a function of x0 alone
// (the propositions involve positions only), whose rows pin it anyway: fixing
// keeps it out of the branching; and in_j = trapped = 0 at every step when the
// trap is eliminated (NoPlanIsTrapped()).
void FixDecidedBinaries(Build* bp) {
  Build& b = *bp;
  const PaperStep& paper = *b.P.paper;
  const HybridMpcIndex& index = b.P.index;
  const int nd = index.num_deltas_per_step;
  if (nd > 0) {
    const MldEvaluation at_x0 = paper.model.builder.Evaluate(b.x0, Eigen::VectorXd::Zero(b.nu));
    for (int d = 0; d < nd; ++d) {
      b.x_lower[index.Delta(0, d)] = at_x0.delta[d];
      b.x_upper[index.Delta(0, d)] = at_x0.delta[d];
    }
  }
  if (paper.trap_eliminated) {
    std::vector<int> never = paper.model.inside_binaries;
    never.push_back(paper.model.trapped_binary);
    for (int k = 0; k < b.N; ++k) {
      for (const int d : never) b.x_upper[index.Delta(k, d)] = 0.0;
    }
  }
}

// The δ and z terms of J at stage k: w_delta ‖δ_k − δ_f‖² + w_aux ‖z_k − z_f‖².
void AddPaperStageCost(const PaperEncoding& encoding, int k, Build* bp) {
  Build& b = *bp;
  const PaperStep& paper = *b.P.paper;
  const HybridMpcIndex& index = b.P.index;
  const int nd = index.num_deltas_per_step, nz = index.num_aux_per_step;
  if (nd > 0) AddSquaredBlock(index.Delta(k, 0), nd, paper.delta_goal, encoding.delta_weight, &b);
  if (nz > 0) AddSquaredBlock(index.Aux(k, 0), nz, paper.aux_goal, encoding.aux_weight, &b);
  // Never trapped, z_k = Ad x_k + Bd u_k = x_{k+1}: the same term on x_{k+1}.
  if (paper.trap_eliminated) {
    AddSquared(b.S(k + 1), b.c(k + 1) - paper.aux_goal, encoding.aux_weight, &b);
  }
}

// The paper formulation: a dense Miqp over U, Δ and Z.
HybridMpcProblem BuildPaperProblem(const HybridMpcSpec& spec, const PaperEncoding& encoding,
                                   const Eigen::VectorXd& x0, const std::array<int, 3>& position,
                                   const Eigen::VectorXd& x_ref) {
  const int nx = spec.model.num_states(), nu = spec.model.num_inputs(), N = spec.horizon;
  HybridMpcProblem P;
  P.x0 = x0;
  P.obstacles = spec.obstacles;
  P.paper = SetUpPaper(spec, encoding, x0, position, x_ref);
  const MldSystem& mld = P.paper->model.mld;
  const int nz = P.paper->trap_eliminated ? 0 : mld.num_auxiliaries();
  P.index = MakeIndex(N, nu, mld.num_binaries(), nz, 0);
  const int n = P.index.num_variables;
  Build b{spec, x0, P, nx, nu, N, n, n, position, {}, {}, {}, {}, {}, 0.0, true};
  SetUpVariables(mld.binary_names, mld.auxiliary_names, &b);
  FixDecidedBinaries(&b);
  Predict(&P.paper->dynamics(), &b);
  AddCost(
      x_ref,
      [&](int k) {
        AddPaperStageCost(encoding, k, &b);
      },
      &b);
  internal::BuildPaper(&b);
  RecordBinaries(b, &P);
  P.miqp.variable_names = std::move(b.names);
  CheckShapes(P.miqp);
  return P;
}

// x0 of the spec's size and finite. @throws std::invalid_argument otherwise.
void CheckStart(const HybridMpcSpec& spec, const Eigen::VectorXd& x0) {
  const int nx = spec.model.num_states();
  HMPC_THROW_UNLESS(x0.size() == nx && x0.allFinite(), "x0 has " + std::to_string(x0.size()) +
                                                           " entries; expected " +
                                                           std::to_string(nx) + ", finite");
}

// The cost's target x_ref: x_reference, or x_goal.
const Eigen::VectorXd& Reference(const HybridMpcSpec& spec) {
  return spec.x_reference.size() > 0 ? spec.x_reference : spec.x_goal;
}

}  // namespace

HybridMpcProblem BuildHybridMpcProblem(const HybridMpcSpec& spec, const Eigen::VectorXd& x0,
                                       bool with_miqp) {
  Validate(spec);
  CheckStart(spec, x0);
  const std::array<int, 3> position = PositionStates(spec.model.C);
  if (const PaperEncoding* paper = spec.paper()) {
    return BuildPaperProblem(spec, *paper, x0, position, Reference(spec));
  }
  internal::WorkspaceRows workspace_rows;
  return BuildAvoidProblem(spec, *spec.avoid(), x0, position, Reference(spec), with_miqp,
                           &workspace_rows);
}

namespace {

// True iff a problem set up for `built` has the structure `spec` needs
// (HybridMpcBuilder): everything BuildAvoidProblem() writes before its
// FillAvoidProblem() depends on these fields alone.
bool SameStructure(const HybridMpcSpec& built, const HybridMpcSpec& spec) {
  const auto same = [](const auto& a, const auto& b) {
    return a.rows() == b.rows() && a.cols() == b.cols() && a == b;
  };
  const auto limited = [](const StateLimits& limits) {
    std::vector<bool> pattern(static_cast<std::size_t>(limits.bound.size()));
    for (int i = 0; i < limits.bound.size(); ++i) {
      pattern[static_cast<std::size_t>(i)] = limits.IsLimited(i);
    }
    return pattern;
  };
  const AvoidEncoding* a = built.avoid();
  const AvoidEncoding* b = spec.avoid();
  if (a == nullptr || b == nullptr || a->safety != b->safety || a->path.points != b->path.points ||
      a->path.Phi.size() != b->path.Phi.size() || a->path.Gamma.size() != b->path.Gamma.size()) {
    return false;
  }
  for (std::size_t i = 0; i < a->path.Phi.size(); ++i) {
    if (!same(a->path.Phi[i], b->path.Phi[i])) return false;
  }
  for (std::size_t i = 0; i < a->path.Gamma.size(); ++i) {
    if (!same(a->path.Gamma[i], b->path.Gamma[i])) return false;
  }
  return same(built.model.Ad, spec.model.Ad) && same(built.model.Bd, spec.model.Bd) &&
         same(built.model.C, spec.model.C) && built.horizon == spec.horizon &&
         built.terminal == spec.terminal && built.weights.state == spec.weights.state &&
         built.weights.input == spec.weights.input &&
         built.weights.terminal == spec.weights.terminal && same(built.u_lower, spec.u_lower) &&
         same(built.u_upper, spec.u_upper) && limited(built.limits) == limited(spec.limits) &&
         built.obstacles.size() == spec.obstacles.size();
}

}  // namespace

struct HybridMpcBuilder::Impl {
  // The spec `problem` was set up for (avoid; its structure is what counts),
  // or nullopt (the paper formulation, or a call that threw).
  std::optional<HybridMpcSpec> built;
  internal::WorkspaceRows workspace_rows;
  internal::FaceRows face_rows;  // scratch, capacity kept
  HybridMpcProblem problem;
  bool reused = false;
};

HybridMpcBuilder::HybridMpcBuilder() : impl_(std::make_unique<Impl>()) {}
HybridMpcBuilder::~HybridMpcBuilder() = default;
HybridMpcBuilder::HybridMpcBuilder(HybridMpcBuilder&&) noexcept = default;
HybridMpcBuilder& HybridMpcBuilder::operator=(HybridMpcBuilder&&) noexcept = default;

bool HybridMpcBuilder::reused() const {
  return impl_->reused;
}

const HybridMpcProblem& HybridMpcBuilder::Build(const HybridMpcSpec& spec,
                                                const Eigen::VectorXd& x0) {
  Impl& impl = *impl_;
  const bool reuse = impl.built.has_value() && SameStructure(*impl.built, spec);
  impl.reused = false;
  std::optional<HybridMpcSpec> built = std::move(impl.built);  // back once this call has finished
  impl.built.reset();
  Validate(spec);
  CheckStart(spec, x0);
  const std::array<int, 3> position = PositionStates(spec.model.C);
  if (!reuse) {
    if (const AvoidEncoding* avoid = spec.avoid()) {
      impl.problem = BuildAvoidProblem(spec, *avoid, x0, position, Reference(spec),
                                       /*with_miqp=*/false, &impl.workspace_rows, &impl.face_rows);
      impl.built = spec;
    } else {
      impl.problem = BuildPaperProblem(spec, *spec.paper(), x0, position, Reference(spec));
    }
    return impl.problem;
  }
  internal::Build b = AvoidBuild(spec, x0, position, /*with_miqp=*/false, &impl.problem);
  b.structure = false;
  FillAvoidProblem(Reference(spec), impl.workspace_rows, {}, &b, &impl.face_rows);
  impl.built = std::move(built);
  impl.reused = true;
  return impl.problem;
}

namespace {

// Avoid: per group, the face the guide clears by the most (HintFromGuide()).
void FaceHint(const HybridMpcProblem& problem, const std::vector<Eigen::Vector3d>& p_guide,
              bool every_group, Eigen::VectorXi* hint_out) {
  Eigen::VectorXi& hint = *hint_out;
  const auto slot = [&](int variable) {
    return variable - problem.index.delta_offset;
  };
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
      if (problem.on_segments()) {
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
}

// Paper: the MLD's logic at the guide's samples (HintFromGuide()).
void MldHint(const HybridMpcProblem& problem, const std::vector<Eigen::Vector3d>& p_guide,
             Eigen::VectorXi* hint_out) {
  Eigen::VectorXi& hint = *hint_out;
  const HybridMpcIndex& index = problem.index;
  const int N = index.horizon;
  const auto slot = [&](int variable) {
    return variable - index.delta_offset;
  };
  // δ_0 from x0 itself, which the rows pin.
  const PaperObstacleModel& paper = problem.paper->model;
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
}

}  // namespace

Eigen::VectorXi HintFromGuide(const HybridMpcProblem& problem,
                              const std::vector<Eigen::Vector3d>& p_guide, bool every_group) {
  const int N = problem.index.horizon;
  HMPC_THROW_UNLESS(static_cast<int>(p_guide.size()) == N + 1,
                    "p_guide has " + std::to_string(p_guide.size()) +
                        " points; expected horizon + 1 = " + std::to_string(N + 1));
  for (std::size_t k = 0; k < p_guide.size(); ++k) {
    HMPC_THROW_UNLESS(p_guide[k].allFinite(), "p_guide[" + std::to_string(k) + "] is not finite");
  }
  Eigen::VectorXi hint = Eigen::VectorXi::Constant(problem.num_binaries(), -1);
  if (problem.paper) {
    MldHint(problem, p_guide, &hint);
  } else {
    FaceHint(problem, p_guide, every_group, &hint);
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
