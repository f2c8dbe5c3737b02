#include "mpc/hybrid_mpc_problem.h"

#include <algorithm>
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

using geometry::kBoxFaceNames;

std::string Number(double v) {
  std::ostringstream out;
  out << v;
  return out.str();
}

// Rows of a QP as they are made: their leading coefficients (over w's first
// `width` entries; the rest 0) written into one column-major block, sized for
// `capacity` rows (doubled if more come), so that a row costs no allocation of
// its own and a block filled exactly is moved out, not copied; names only if
// asked.
class Rows {
 public:
  Rows(int width, bool named, int capacity = 16) : a_(std::max(capacity, 1), width), named_(named) {
    lower_.reserve(static_cast<std::size_t>(capacity));
    upper_.reserve(static_cast<std::size_t>(capacity));
  }

  template <typename Row>
  void Add(const Row& leading, double lo, double up, const std::string& name = {}) {
    if (size_ == a_.rows()) a_.conservativeResize(2 * size_, Eigen::NoChange);
    a_.row(size_++) = leading;
    lower_.push_back(lo);
    upper_.push_back(up);
    if (named_) names_.push_back(name);
  }
  [[nodiscard]] bool named() const { return named_; }
  [[nodiscard]] int size() const { return size_; }
  // The rows as a matrix; the block is moved out when it holds exactly them.
  [[nodiscard]] Eigen::MatrixXd TakeA() {
    if (a_.rows() != size_) a_.conservativeResize(size_, Eigen::NoChange);
    return std::move(a_);
  }
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> lower() const {
    return {lower_.data(), static_cast<Eigen::Index>(lower_.size())};
  }
  [[nodiscard]] Eigen::Map<const Eigen::VectorXd> upper() const {
    return {upper_.data(), static_cast<Eigen::Index>(upper_.size())};
  }
  [[nodiscard]] std::vector<std::string>& names() { return names_; }

 private:
  Eigen::MatrixXd a_;
  int size_ = 0;
  std::vector<double> lower_, upper_;
  std::vector<std::string> names_;
  bool named_;
};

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

// The pieces of one step's problem that both formulations share, built by
// BuildHybridMpcProblem() and handed to the formulation's rows.
struct Build {
  const HybridMpcSpec& spec;
  const Eigen::VectorXd& x0;
  HybridMpcProblem& P;
  int nx, nu, N, n;
  int cols;  // leading columns of w where the state maps can be non-zero
  std::array<int, 3> position;
  Eigen::VectorXd x_lower, x_upper;  // over w
  std::vector<std::string> names;    // over w
  Eigen::MatrixXd H;                 // cols × cols (paper: n × n)
  Eigen::VectorXd f;                 // cols
  double constant = 0.0;
  bool with_miqp = true;  // the Miqp, its names and the groups' half-spaces too

  [[nodiscard]] auto S(int k) const {
    return P.state_maps[static_cast<std::size_t>(k)].leftCols(cols);
  }
  [[nodiscard]] const Eigen::VectorXd& c(int k) const {
    return P.state_offsets[static_cast<std::size_t>(k)];
  }
};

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

// The points x_{k,i} of every sample (path_safe), affine in w; i = 0 is x_k and
// i = q is x_{k+1}. The offsets of all of them are kept (nx each); a map is
// formed when asked (nx × cols), so that the points cost no more memory than
// the rows written from them.
struct PathPoints {
  int per_sample = 0;  // q + 1
  int nx = 0;
  Eigen::VectorXd offsets;  // N (q + 1) nx

  [[nodiscard]] auto StateOffset(int k, int i) const {
    return offsets.segment((k * per_sample + i) * nx, nx);
  }
  // The map of point (k, i) into *map (sized nx × cols).
  void StateMap(const Build& b, int k, int i, Eigen::MatrixXd* map) const {
    if (i == 0 || i == per_sample - 1) {
      *map = b.S(k + (i == 0 ? 0 : 1));
      return;
    }
    const Eigen::MatrixXd& Phi = b.spec.path.Phi[static_cast<std::size_t>(i - 1)];
    map->noalias() = Phi * b.S(k);
    map->middleCols(b.P.index.Input(k, 0), b.nu) +=
        b.spec.path.Gamma[static_cast<std::size_t>(i - 1)];
  }
};

PathPoints MakePathPoints(const Build& b) {
  PathPoints points;
  if (!b.P.path_safe) return points;
  const int q = b.spec.path.points;
  points.per_sample = q + 1;
  points.nx = b.nx;
  points.offsets.resize(b.N * (q + 1) * b.nx);
  for (int k = 0; k < b.N; ++k) {
    for (int i = 0; i <= q; ++i) {
      auto offset = points.offsets.segment((k * points.per_sample + i) * b.nx, b.nx);
      if (i == 0 || i == q) {
        offset = b.c(k + (i == 0 ? 0 : 1));
      } else {
        offset.noalias() = b.spec.path.Phi[static_cast<std::size_t>(i - 1)] * b.c(k);
      }
    }
  }
  return points;
}

// The base rows AddBaseRows() writes (its capacity, exact for the avoid
// formulation).
int NumBaseRows(const Build& b) {
  int limited = 0;
  for (int i = 0; i < b.spec.limits.bound.size(); ++i) limited += b.spec.limits.IsLimited(i);
  const int points = b.N + (b.P.path_safe ? b.N * (b.spec.path.points - 1) : 0);
  return points * (3 + limited) + (b.spec.terminal == TerminalKind::kEquality ? b.nx : 0);
}

// The margins of sample k's points, and of the sample point x_k shared by
// samples k − 1 and k (the larger); zero without path points.
const Eigen::VectorXd& SampleMargin(const Build& b, const Eigen::VectorXd& none, int k) {
  if (!b.P.path_safe) return none;
  if (k == 0 && b.spec.first_path_margins.state.size() > 0) {
    return b.spec.first_path_margins.state;
  }
  return b.spec.path_margins.state;
}

// Where AddBaseRows() put the workspace rows: per point, the base row of each
// axis (−1: none; p_0 is a constant).
struct WorkspaceRows {
  std::vector<std::array<int, 3>> at_sample;  // x_k, k = 0..N
  std::vector<std::array<int, 3>> at_point;   // path point (k, i) at k (q + 1) + i
  int per_sample = 0;                         // q + 1 (path-safe)

  // The rows of point e of the group at step k (DisjunctionFace::half_spaces).
  [[nodiscard]] const std::array<int, 3>& OfGroupPoint(bool path_safe, int k, int e) const {
    if (!path_safe) return at_sample[static_cast<std::size_t>(k + e)];
    if (e == 0 || e == per_sample - 1) {
      return at_sample[static_cast<std::size_t>(k + (e == 0 ? 0 : 1))];
    }
    return at_point[static_cast<std::size_t>(k * per_sample + e)];
  }
};

// The rows that hold whatever the binaries: workspace and limits at p_1..p_N
// (and at the path points between), and the terminal equality; over w's
// leading `cols` entries. The workspace rows' places go to `workspace_rows`.
void AddBaseRows(const Build& b, const PathPoints& points, Rows* rows,
                 WorkspaceRows* workspace_rows) {
  const std::array<int, 3> none_yet = {-1, -1, -1};
  workspace_rows->per_sample = points.per_sample;
  workspace_rows->at_sample.assign(static_cast<std::size_t>(b.N + 1), none_yet);
  workspace_rows->at_point.assign(static_cast<std::size_t>(b.N * points.per_sample), none_yet);
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(b.nx);
  const auto shared_margin = [&](int k) -> Eigen::VectorXd {
    return k < b.N ? SampleMargin(b, none, k - 1).cwiseMax(SampleMargin(b, none, k))
                   : SampleMargin(b, none, k - 1);
  };
  const char* axis_names[3] = {"x", "y", "z"};
  // `tag` names the point (k, or k.i) when the rows are named.
  const auto add_workspace = [&](const auto& map, const auto& offset, const Eigen::VectorXd& margin,
                                 const std::string& tag, std::array<int, 3>* where) {
    for (int r = 0; r < 3; ++r) {
      const int i = b.position[static_cast<std::size_t>(r)];
      (*where)[static_cast<std::size_t>(r)] = rows->size();
      rows->Add(map.row(i), b.spec.workspace.min_W[r] + margin[i] - offset[i],
                b.spec.workspace.max_W[r] - margin[i] - offset[i],
                rows->named() ? "ws" + tag + "_" + axis_names[r] : std::string());
    }
  };
  const auto add_limits = [&](const auto& map, const auto& offset, const Eigen::VectorXd& margin,
                              const std::string& tag) {
    for (int i = 0; i < b.spec.limits.bound.size(); ++i) {
      if (!b.spec.limits.IsLimited(i)) continue;
      const double L = b.spec.limits.bound[i] - margin[i];
      rows->Add(map.row(i), -L - offset[i], L - offset[i],
                rows->named()
                    ? "lim" + tag + "_" + b.spec.model.state_names[static_cast<std::size_t>(i)]
                    : std::string());
    }
  };
  for (int k = 1; k <= b.N; ++k) {
    const Eigen::VectorXd margin = shared_margin(k);
    const std::string tag = rows->named() ? std::to_string(k) : std::string();
    add_workspace(b.S(k), b.c(k), margin, tag,
                  &workspace_rows->at_sample[static_cast<std::size_t>(k)]);
    add_limits(b.S(k), b.c(k), margin, tag);
  }
  Eigen::MatrixXd map(b.nx, b.cols);
  for (int k = 0; k < b.N && b.P.path_safe; ++k) {
    const Eigen::VectorXd& margin = SampleMargin(b, none, k);
    for (int i = 1; i < b.spec.path.points; ++i) {
      points.StateMap(b, k, i, &map);
      const std::string tag =
          rows->named() ? std::to_string(k) + "." + std::to_string(i) : std::string();
      add_workspace(map, points.StateOffset(k, i), margin, tag,
                    &workspace_rows->at_point[static_cast<std::size_t>(k * points.per_sample + i)]);
      add_limits(map, points.StateOffset(k, i), margin, tag);
    }
  }
  if (b.spec.terminal == TerminalKind::kEquality) {
    for (int i = 0; i < b.nx; ++i) {
      const double rhs = b.spec.x_goal[i] - b.c(b.N)[i];
      rows->Add(b.S(b.N).row(i), rhs, rhs,
                "goal_" + b.spec.model.state_names[static_cast<std::size_t>(i)]);
    }
  }
}

// True if box j can matter at sample k (path_safe with speed bounds): the flown
// path of samples 0..k stays within p_0 ± v·(k + 1)·Ts on every axis, as
// |ṗ_a| ≤ v_a holds along it, so a box that this reach box does not meet (with
// the face margins added) is outside every feasible plan's sample k anyway.
bool MayReach(const Build& b, const geometry::Box& box, int k, const Eigen::VectorXd& margin) {
  const Eigen::Vector3d& v = b.spec.path_speed_bound;
  if (!b.P.path_safe || !v.allFinite()) return true;
  const Eigen::Vector3d p0 = b.spec.model.C * b.x0;
  for (int a = 0; a < 3; ++a) {
    const double reach = v[a] * (k + 1) * b.spec.model.Ts;
    const double m = margin[b.position[static_cast<std::size_t>(a)]];
    if (box.max_W[a] + m <= p0[a] - reach || box.min_W[a] - m >= p0[a] + reach) return false;
  }
  return true;
}

// The face rows as they are made (DisjunctiveQp's face_row, face_sign,
// face_upper, face_big_m) and, with the Miqp, their names.
struct FaceRows {
  explicit FaceRows(bool with_names) : named(with_names) {}
  [[nodiscard]] int size() const { return static_cast<int>(row.size()); }

  bool named;
  std::vector<int> row;
  std::vector<double> sign, upper, big_m;
  std::vector<std::string> names;
};

// The face rows of every group that sample k can reach: per face, its rows on
// the group's points (p_k; p_k and p_{k+1} segment-safe; the q + 1 points of the
// sample path-safe), moved out by the margin of its axis, with their big-Ms,
// each a signed reference to its point's workspace row; into P.groups and
// P.disjunctive.groups, the rows into `rows`. A group's Miqp rows are numbered
// from `miqp_row` on (its faces' rows, then its at-least-one row), whether or
// not the Miqp is built.
void AddFaceRows(Build* bp, const PathPoints& points, const WorkspaceRows& workspace_rows,
                 int miqp_row, FaceRows* rows) {
  Build& b = *bp;
  HybridMpcProblem& P = b.P;
  const HybridMpcSpec& spec = b.spec;
  const bool with_miqp = rows->named;
  const Eigen::VectorXd none = Eigen::VectorXd::Zero(b.nx);
  const int q = P.path_safe ? spec.path.points : 0;
  const int num_points = P.path_safe ? q + 1 : (P.segment_safe ? 2 : 1);
  const int J = static_cast<int>(spec.obstacles.size());
  for (int s = 0; s < b.N; ++s) {
    const int k = s + P.index.first_delta_step;
    const Eigen::VectorXd& margins = SampleMargin(b, none, k);
    for (int j = 0; j < J; ++j) {
      const geometry::Box& box = spec.obstacles[static_cast<std::size_t>(j)];
      if (!MayReach(b, box, k, margins)) {
        for (int f = 0; f < 6; ++f) b.x_upper[P.index.Delta(k, 6 * j + f)] = 0.0;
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
          const double offset = P.path_safe ? points.StateOffset(k, e)[state] : b.c(k + e)[state];
          double h = face.h - margin - sign * offset;
          if (k == 0 && e == 0) {  // p_0 is a constant: no row, maybe impossible
            // In the closed loop p_0 is where the previous plan put the vehicle,
            // on its face within the QP's tolerance: count that as on the face,
            // or the plan that rides a face could not be continued.
            if (h < 0.0 && h >= -kCurrentPositionTolerance_m) h = 0.0;
            out.impossible = h < 0.0;
            if (out.impossible) b.x_upper[out.binary] = 0.0;
          } else if (!out.impossible) {  // a binary fixed at 0 needs no row
            out.big_m_rows.push_back(miqp_row++);
            const std::string where = !with_miqp    ? std::string()
                                      : P.path_safe ? std::to_string(k) + "." + std::to_string(e)
                                                    : std::to_string(k + e);
            rows->row.push_back(
                workspace_rows.OfGroupPoint(P.path_safe, k, e)[static_cast<std::size_t>(axis)]);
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
            if (P.path_safe) {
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
      group.at_least_one_row = miqp_row++;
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
  miqp.H.topLeftCorner(nc, nc) = b.H;
  miqp.f = Eigen::VectorXd::Zero(b.n);
  miqp.f.head(nc) = b.f;
  miqp.constant = b.constant;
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

// The avoid formulation as a DisjunctiveQp, with the groups' richer view, and
// (with_miqp) its big-M Miqp.
void BuildAvoid(Build* bp, bool with_miqp) {
  Build& b = *bp;
  HybridMpcProblem& P = b.P;
  const int nc = b.cols;  // the continuous variables are U
  DisjunctiveQp& d = P.disjunctive;
  d.num_variables = b.n;
  d.continuous.resize(static_cast<std::size_t>(nc));
  for (int i = 0; i < nc; ++i) d.continuous[static_cast<std::size_t>(i)] = i;
  d.binary_indices = P.miqp.binary_indices;
  d.constant = b.constant;
  d.base.H = b.H;
  d.base.f = b.f;
  d.base.x_lower = b.x_lower.head(nc);
  d.base.x_upper = b.x_upper.head(nc);

  const PathPoints points = MakePathPoints(b);
  Rows base(nc, with_miqp, NumBaseRows(b));
  WorkspaceRows workspace_rows;
  AddBaseRows(b, points, &base, &workspace_rows);
  HMPC_DEMAND(base.size() == NumBaseRows(b));
  d.base.lower = base.lower();
  d.base.upper = base.upper();
  d.base.A = base.TakeA();

  FaceRows faces(with_miqp);
  AddFaceRows(&b, points, workspace_rows, base.size(), &faces);
  const auto vector = [](const std::vector<double>& v) {
    return Eigen::Map<const Eigen::VectorXd>(v.data(), static_cast<Eigen::Index>(v.size()));
  };
  d.face_row = std::move(faces.row);
  d.face_sign = vector(faces.sign);
  d.face_upper = vector(faces.upper);
  d.face_big_m = vector(faces.big_m);
  if (with_miqp) AssembleAvoidMiqp(b, std::move(base.names()), faces.names);
}

// The paper formulation's rows: the MLD's (or the never-trapped MLD's) rows on
// every step and the state-bound rows, on top of the base rows; a dense Miqp.
void BuildPaper(Build* bp) {
  Build& b = *bp;
  HybridMpcProblem& P = b.P;
  const HybridMpcSpec& spec = b.spec;
  const MldSystem* mld = P.trap_eliminated ? &P.paper->never_trapped_mld : &P.paper->mld;
  const int nd = P.index.num_deltas_per_step, nz = P.index.num_aux_per_step;
  Miqp& q = P.miqp;
  q.H = b.H;
  q.f = b.f;
  q.constant = b.constant;
  q.x_lower = b.x_lower;
  q.x_upper = b.x_upper;
  Rows rows(b.n, /*named=*/true);
  WorkspaceRows workspace_rows;
  AddBaseRows(b, PathPoints{}, &rows, &workspace_rows);
  for (int k = 0; k < b.N; ++k) {
    for (int r = 0; r < mld->num_rows(); ++r) {
      // E2 δ_k + E3 z_k − E1 u_k − E4 (S_k w + c_k) ≤ E5
      Eigen::VectorXd a = -(mld->E4.row(r) * b.S(k)).transpose();
      a.segment(P.index.Input(k, 0), b.nu) -= mld->E1.row(r).transpose();
      if (nd > 0) a.segment(P.index.Delta(k, 0), nd) += mld->E2.row(r).transpose();
      if (nz > 0) a.segment(P.index.Aux(k, 0), nz) += mld->E3.row(r).transpose();
      const double upper = mld->E5[r] + mld->E4.row(r).dot(b.c(k));
      // Without the trap, the rows of fixed binaries (all of step 0, in_j ≤ δ_{j,f}
      // and the OR's) hold by the bounds; the seed's MLD keeps every row.
      if (P.trap_eliminated && ImpliedByBounds(a, upper, q)) continue;
      rows.Add(a.transpose(), -kInfinity, upper,
               "k" + std::to_string(k) + "_" + mld->row_names[static_cast<std::size_t>(r)]);
    }
  }
  if (spec.enforce_state_bounds) {
    for (int k = 1; k < b.N; ++k) {
      for (int i = 0; i < b.nx; ++i) {
        double lo = spec.state_bounds.lower[i];
        double up = spec.state_bounds.upper[i];
        for (int r = 0; r < 3; ++r) {  // the workspace rows already imply these
          if (b.position[static_cast<std::size_t>(r)] != i) continue;
          if (lo <= spec.workspace.min_W[r]) lo = -kInfinity;
          if (up >= spec.workspace.max_W[r]) up = kInfinity;
        }
        if (!std::isfinite(lo) && !std::isfinite(up)) continue;
        rows.Add(
            b.S(k).row(i), lo - b.c(k)[i], up - b.c(k)[i],
            "xb" + std::to_string(k) + "_" + spec.model.state_names[static_cast<std::size_t>(i)]);
      }
    }
  }
  q.A = rows.TakeA();
  q.lower = rows.lower();
  q.upper = rows.upper();
  q.row_names = std::move(rows.names());
}

}  // namespace

HybridMpcProblem BuildHybridMpcProblem(const HybridMpcSpec& spec, const Eigen::VectorXd& x0,
                                       bool with_miqp) {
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

  // Without the MLD's δ and z in the dynamics (avoid), the state maps are zero
  // beyond the inputs U: the work below runs on their leading `cols` columns.
  Build b{spec,     x0, P,  nx, nu, N,  n,   paper ? n : N * nu,
          position, {}, {}, {}, {}, {}, 0.0, with_miqp || paper};
  b.x_lower = Eigen::VectorXd::Constant(n, -kInfinity);
  b.x_upper = Eigen::VectorXd::Constant(n, kInfinity);
  b.names.resize(static_cast<std::size_t>(n));
  for (int k = 0; k < N; ++k) {
    for (int i = 0; i < nu; ++i) {
      const int v = index.Input(k, i);
      b.x_lower[v] = spec.u_lower[i];
      b.x_upper[v] = spec.u_upper[i];
      b.names[static_cast<std::size_t>(v)] =
          "u" + std::to_string(k) + "_" + model.input_names[static_cast<std::size_t>(i)];
    }
  }
  Miqp& q = P.miqp;
  for (int s = 0; s < N; ++s) {
    const int k = s + index.first_delta_step;
    for (int d = 0; d < nd; ++d) {
      const int v = index.Delta(k, d);
      b.x_lower[v] = 0.0;
      b.x_upper[v] = 1.0;
      q.binary_indices.push_back(v);
      P.binaries.push_back(BinaryLabel{k, d});
      const std::string what = paper ? P.paper->mld.binary_names[static_cast<std::size_t>(d)]
                                     : "box" + std::to_string(d / 6) + "_" +
                                           kBoxFaceNames[static_cast<std::size_t>(d % 6)];
      b.names[static_cast<std::size_t>(v)] = "d" + std::to_string(k) + "_" + what;
    }
    for (int a = 0; a < nz; ++a) {
      const int v = index.Aux(s, a);
      b.names[static_cast<std::size_t>(v)] =
          "z" + std::to_string(s) + "_" + P.paper->mld.auxiliary_names[static_cast<std::size_t>(a)];
    }
  }
  if (paper && nd > 0) {
    // δ_0 is a function of x0 alone (the propositions involve positions only), so
    // its rows pin it anyway; fixing it keeps it out of the branching.
    const MldEvaluation at_x0 = P.paper->builder.Evaluate(x0, Eigen::VectorXd::Zero(nu));
    for (int d = 0; d < nd; ++d) {
      b.x_lower[index.Delta(0, d)] = at_x0.delta[d];
      b.x_upper[index.Delta(0, d)] = at_x0.delta[d];
    }
  }
  if (P.trap_eliminated) {  // in_j = trapped = 0 at every step (NoPlanIsTrapped())
    std::vector<int> never = P.paper->inside_binaries;
    never.push_back(P.paper->trapped_binary);
    for (int k = 0; k < N; ++k) {
      for (const int d : never) b.x_upper[index.Delta(k, d)] = 0.0;
    }
  }
  // The MLD whose rows and dynamics the MIQP uses (paper only).
  const MldSystem* mld = nullptr;
  if (paper) mld = P.trap_eliminated ? &P.paper->never_trapped_mld : &P.paper->mld;

  // Predictions x_k = S_k w + c_k.
  P.state_maps.assign(static_cast<std::size_t>(N + 1), Eigen::MatrixXd::Zero(nx, b.cols));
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
      next.noalias() = model.Ad * S;
      next.middleCols(index.Input(k, 0), nu) += model.Bd;
      P.state_offsets[static_cast<std::size_t>(k + 1)] =
          model.Ad * P.state_offsets[static_cast<std::size_t>(k)];
    }
  }

  // Cost J (file comment), over the leading `cols` variables.
  b.H = Eigen::MatrixXd::Zero(b.cols, b.cols);
  b.f = Eigen::VectorXd::Zero(b.cols);
  const HybridMpcWeights& wt = spec.weights;
  const auto stage_target = [&](int k) -> const Eigen::VectorXd& {
    return spec.stage_references.empty() ? x_ref
                                         : spec.stage_references[static_cast<std::size_t>(k)];
  };
  for (int k = 0; k < N; ++k) {
    AddSquared(b.S(k), b.c(k) - stage_target(k), wt.state, &b);
    AddSquaredBlock(index.Input(k, 0), nu, Eigen::VectorXd::Zero(nu), wt.input, &b);
    if (paper) {
      if (nd > 0) AddSquaredBlock(index.Delta(k, 0), nd, P.delta_goal, wt.delta, &b);
      if (nz > 0) AddSquaredBlock(index.Aux(k, 0), nz, P.aux_goal, wt.aux, &b);
      // Never trapped, z_k = Ad x_k + Bd u_k = x_{k+1}: the same term on x_{k+1}.
      if (P.trap_eliminated) AddSquared(b.S(k + 1), b.c(k + 1) - P.aux_goal, wt.aux, &b);
    }
  }
  if (spec.terminal == TerminalKind::kCost) {
    AddSquared(b.S(N), b.c(N) - stage_target(N), wt.terminal, &b);
  }
  b.H = 0.5 * (b.H + b.H.transpose());  // exact symmetry for solvers and QPS

  if (paper) {
    BuildPaper(&b);
  } else {
    BuildAvoid(&b, with_miqp);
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
