#pragma once

/// @file
/// The condensed MIQP of one hybrid MPC step (the seed's eqs. 18-19 and its
/// Appendix 1), with the cost and constraints of DESIGN.md "Formulation
/// conventions".
///
/// Variables w (in this order; HybridMpcIndex maps them):
///   U = (u_0, …, u_{N−1})                                   always
///   Δ = (δ_s, …) for the steps s of the binaries            paper: s = 0..N−1 (the MLD's δ)
///                                                           avoid: s = 1..N (kSamples), or
///                                                           0..N−1 (kSegments, kFlownPath)
///   Z = (z_0, …, z_{N−1})                                   paper only (the MLD's z),
///                                                           unless the trap is eliminated
/// Predictions, condensed from x_0 = x0 (HybridMpcProblem::state_maps):
///   avoid:  x_{k+1} = Ad x_k + Bd u_k
///   paper:  x_{k+1} = A x_k + B1 u_k + B2 δ_k + B3 z_k       (the MLD of obstacle_encoding.h)
///   so that x_k = S_k w + c_k, affine in w.
/// Objective (Miqp::Objective(w) equals J of DESIGN.md at every w, constant included):
///   J = Σ_{k=0}^{N−1} [ w_state ‖x_k − x_f‖² + w_input ‖u_k‖² ]
///       + w_terminal ‖x_N − x_f‖²                           (terminal kCost only)
///   (with HybridMpcSpec::stage_references, x_f,k in place of x_f at stage k)
///       + Σ_{k=0}^{N−1} [ w_delta ‖δ_k − δ_f‖² + w_aux ‖z_k − z_f‖² ]   (paper only;
///                                                 PaperEncoding's delta and aux weights)
///   with δ_f, z_f the values the MLD's logic gives at (x_f, u_f = 0). The k = 0
///   term is a constant. Miqp's ½ wᵀHw convention: H = 2 Σ weight·SᵀS.
/// Constraints:
///   u_lower ≤ u_k ≤ u_upper                 variable bounds (x_lower/x_upper of U)
///   workspace.min ≤ p_k ≤ workspace.max     rows, k = 1..N
///   x_N = x_f                               nx equality rows (terminal kEquality)
///   |x_k,i| ≤ L_i                           rows, k = 1..N, every limited state i
///                                           (state_limits.h; both formulations)
///   paper: E2 δ_k + E3 z_k ≤ E1 u_k + E4 x_k + E5, k = 0..N−1  (rows), δ binary;
///          δ_0, a function of x0 alone, is also fixed by its bounds (its rows
///          would pin it anyway; fixing keeps it out of the branching);
///          state_bounds on x_k, k = 1..N−1, as rows, for every bound that the
///          workspace rows do not already imply, so that every big-M of the MLD
///          stays valid along the prediction (PaperEncoding::enforce_state_bounds).
///   avoid (AvoidEncoding): for every box j and step k (a group): face binaries
///          δ_{k,j,f}, f = 0..5, big-M rows  g_f·p_k − h_f ≤ M_f (1 − δ_{k,j,f})  with
///          M_f = max of g_f·p − h_f over the workspace (the largest violation
///          there; p_k stays in the workspace by its rows), and Σ_f δ_{k,j,f} ≥ 1.
///          kSegments: the same binary also gets the row on p_{k+1}; for k = 0
///          the p_0 row is a constant: a face that p_0 violates is impossible and
///          its binary is fixed to 0 (x_upper = 0) and gets no rows; a face p_0
///          satisfies needs no p_0 row.
///   kFlownPath (avoid; flown_path.h): every sample k = 0..N−1 is cut at the q + 1
///          points τ_i = i·Ts/q, where x_{k,i} = Φ(τ_i) x_k + Γ(τ_i) u_k is affine
///          in w. The face of group (j, k) holds at all of them, on its side of
///          the box by the margin m_a of its axis (the flown curve deviates from
///          the polyline through the points by less): g_f·p_{k,i} ≤ h_f − m_a,
///          i = 0..q, one binary for all (i = 0 is p_k; for k = 0 a constant, as
///          with kSegments). The workspace rows and the limit rows hold at every
///          point, each shrunk by the margin: |x_{k,i},s| ≤ L_s − m_s. A point
///          shared by samples k−1 and k takes the larger of their margins.
///          Margins come from AvoidEncoding::path_margins, and for sample 0 from
///          first_path_margins when that is given (the loop's first step).
///
/// The trap lemma (paper, terminal kEquality). A trapped step repeats the state,
/// x_{k+1} = z_k = x_k, so p_{k+1} = p_k is again on the inner side of all six
/// faces of the same box (a 0 proposition would need ε beyond a face), and the
/// vehicle is trapped at k + 1 too: once trapped, trapped to the end, and
/// x_N = x_k with p_k in the closed box. If x_goal's position lies outside every
/// closed box, x_N = x_goal is then impossible; if x0 is not trapped either, no
/// feasible plan is trapped at any step. Every feasible plan has in_j = trapped = 0,
/// where the MLD's rows give z_k = Ad x_k + Bd u_k = x_{k+1}. With eliminate_trap
/// the MIQP says so directly: in_j and trapped fixed at 0, no Z, x_{k+1} = Ad x_k
/// + Bd u_k, the rows of PaperObstacleModel::never_trapped_mld (the same
/// proposition, AND and OR rows), and w_aux ‖x_{k+1} − z_f‖² for the z term. The
/// feasible plans and J are the same, so is the optimum; the relaxation is the
/// big-M one of the smaller MLD, and tighter (the trap's rows and their Ms are gone).
/// Rows that the variable bounds imply (all of step 0, whose δ_0 is fixed;
/// in_j ≤ δ_{j,f} and the OR's rows, with in_j = trapped = 0) are left out.
/// Like the paper formulation itself, this needs big-Ms that hold along the plan
/// (PaperEncoding::state_bounds: ReachableStateBounds(), or enforce_state_bounds).

#include <array>
#include <limits>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include <Eigen/Core>

#include "hmpc/geometry/box.h"
#include "hmpc/mpc/flown_path.h"
#include "hmpc/mpc/miqp/disjunctive_qp.h"
#include "hmpc/mpc/miqp/miqp.h"
#include "hmpc/mpc/mld/obstacle_encoding.h"
#include "hmpc/mpc/model.h"
#include "hmpc/mpc/state_limits.h"

namespace hmpc::mpc {

/// How the obstacles enter the MIQP.
enum class Formulation {
  kPaper,  ///< The seed's PWA trap model as MLD (obstacle_encoding.h).
  kAvoid,  ///< Hard face disjunctions with big-M (points, segment-safe or path-safe).
};

/// What the horizon must end in.
enum class TerminalKind {
  kEquality,  ///< x_N = x_goal as nx equality rows (the seed).
  kCost,      ///< w_terminal ‖x_N − x_goal‖² in the cost.
};

/// "paper" / "avoid" and "equality" / "cost": the spellings of the scenario
/// files (scenarios/FORMAT.md) and the CLI.
[[nodiscard]] std::string_view ToString(Formulation value);
[[nodiscard]] std::string_view ToString(TerminalKind value);
std::ostream& operator<<(std::ostream& out, Formulation value);
std::ostream& operator<<(std::ostream& out, TerminalKind value);

/// Weights of J (all ≥ 0, finite; state > 0 as in scenarios/FORMAT.md). The
/// paper formulation's δ and z weights are PaperEncoding's.
struct HybridMpcWeights {
  double state = 1.0;     ///< Q = state·I.
  double input = 1.0;     ///< R = input·I.
  double terminal = 1.0;  ///< P = terminal·I (terminal kCost).
};

/// Where the face of an avoid group must hold.
enum class AvoidSafety {
  kSamples,    ///< At p_k, k = 1..N: the samples alone.
  kSegments,   ///< At p_k and p_{k+1}, k = 0..N−1: the chord between samples too.
  kFlownPath,  ///< At the q + 1 points of every sample, with margins: the flown curve.
};

/// The avoid formulation: hard face disjunctions with big-M (file comment).
struct AvoidEncoding {
  AvoidSafety safety = AvoidSafety::kSegments;
  /// kFlownPath: the maps of the q points of a sample (SampleFlow::PointMaps()).
  PathPointMaps path;
  /// kFlownPath: the margins of a sample that follows a constrained sample
  /// (ComputePathMargins() without x_first); nx entries.
  PathMargins path_margins;
  /// kFlownPath: the margins of sample 0 when x0 has no constrained predecessor
  /// (the loop's first step: ComputePathMargins() with x_first = x0); empty
  /// `state` = use path_margins.
  PathMargins first_path_margins;
  /// kFlownPath: |ṗ_a| ≤ path_speed_bound[a] holds along the flown path (the
  /// velocity limits, when ṗ is those states: the R-50's u, v, w) [m/s]; +inf
  /// where unknown. A box that sample k cannot reach from p_0 at that speed
  /// (p_0 ± v (k + 1) Ts, grown by the face margins) gets no group at k: its
  /// binaries are fixed at 0 and carry no rows (HybridMpcProblem::unreachable_groups).
  Eigen::Vector3d path_speed_bound =
      Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity());
};

/// The paper formulation: the seed's PWA trap model as MLD (obstacle_encoding.h).
struct PaperEncoding {
  /// Required: the state bounds every big-M of the MLD is computed from (nx
  /// each, finite on every state the MLD needs; positions must be finite). Use
  /// DefaultR50StateBounds() (generous, documented) or ReachableStateBounds()
  /// (tight for this x0); they are never guessed here.
  StateBounds state_bounds;
  /// Keep x_1..x_{N−1} within state_bounds with rows (see the file comment).
  /// Turn off only with bounds that hold anyway: ReachableStateBounds() for
  /// this x0 and horizon (see its proof of soundness).
  bool enforce_state_bounds = true;
  double epsilon = 1e-6;  ///< ε of the face propositions [m], > 0.
  /// Build the MIQP without the trap when the trap lemma (file comment) shows
  /// that no feasible plan is trapped; false keeps the MLD's z.
  bool eliminate_trap = true;
  double delta_weight = 1.0;  ///< Weight of ‖δ_k − δ_f‖² in J (≥ 0).
  double aux_weight = 1.0;    ///< Weight of ‖z_k − z_f‖² in J (≥ 0).
};

/// Everything that defines one step's MIQP except x0.
struct HybridMpcSpec {
  DiscreteModel model;     ///< Ad, Bd, C (C selects the 3 positions), names.
  Eigen::VectorXd x_goal;  ///< x_f, nx: the terminal equality's x_N, and the cost's
                           ///< target unless x_reference is given.
  /// The cost's target x_ref (stage, terminal and, paper, δ_f and z_f from it),
  /// nx; empty = x_goal. A terminal equality still pins x_N = x_goal: the
  /// closed loop's guide reference moves the cost, never the arrival state.
  Eigen::VectorXd x_reference;
  /// A target per stage, x_ref,k for k = 0..N (N + 1 states of nx), replacing
  /// x_ref in the stage and terminal terms of J (the closed loop's progress
  /// reference: points moving along the guide); empty = x_ref at every stage.
  /// δ_f and z_f (paper) still come from x_ref.
  std::vector<Eigen::VectorXd> stage_references;
  Eigen::VectorXd u_lower;  ///< nu, finite.
  Eigen::VectorXd u_upper;  ///< nu, finite, ≥ u_lower.
  geometry::Box workspace;  ///< Bounds on p_1..p_N; valid box.
  std::vector<geometry::Box>
      obstacles;    ///< Already inflated by the caller; each meets the workspace.
  int horizon = 4;  ///< N ≥ 1.
  TerminalKind terminal = TerminalKind::kCost;
  HybridMpcWeights weights;
  /// |x_i| ≤ L_i on x_1..x_N (and the path points with kFlownPath); empty = none.
  StateLimits limits;
  /// How the obstacles enter, with the options of that formulation alone.
  std::variant<AvoidEncoding, PaperEncoding> encoding;

  [[nodiscard]] Formulation formulation() const {
    return std::holds_alternative<PaperEncoding>(encoding) ? Formulation::kPaper
                                                           : Formulation::kAvoid;
  }
  /// The formulation's options; nullptr for the other formulation.
  [[nodiscard]] const AvoidEncoding* avoid() const { return std::get_if<AvoidEncoding>(&encoding); }
  [[nodiscard]] AvoidEncoding* avoid() { return std::get_if<AvoidEncoding>(&encoding); }
  [[nodiscard]] const PaperEncoding* paper() const { return std::get_if<PaperEncoding>(&encoding); }
  [[nodiscard]] PaperEncoding* paper() { return std::get_if<PaperEncoding>(&encoding); }
};

/// @throws std::invalid_argument naming the first bad field (sizes, non-finite
///         values, horizon < 1, u_lower > u_upper, a negative weight, bad boxes,
///         missing state bounds for the paper formulation).
void Validate(const HybridMpcSpec& spec);

/// Where each group of variables sits in w (see the file comment).
struct HybridMpcIndex {
  int horizon = 0;
  int num_inputs = 0;
  int num_deltas_per_step = 0;  ///< paper: MLD nδ; avoid: 6·(number of boxes).
  int num_aux_per_step = 0;     ///< paper: MLD nz; avoid: 0.
  int first_delta_step = 0;     ///< Step of the first δ block (avoid point form: 1).
  int delta_offset = 0;         ///< Index of the first δ in w.
  int aux_offset = 0;           ///< Index of the first z in w.
  int num_variables = 0;

  /// Index of u_k[i] in w. @throws std::invalid_argument out of range.
  [[nodiscard]] int Input(int k, int i) const;
  /// Index of δ_k[which] in w (avoid: which = 6 j + f). @throws out of range.
  [[nodiscard]] int Delta(int k, int which) const;
  /// Index of z_k[which] in w. @throws out of range.
  [[nodiscard]] int Aux(int k, int which) const;
};

/// One half-space g·w ≤ h over the Miqp's variables w.
struct HalfSpaceRow {
  /// The coefficients of w's leading entries (the inputs U); w's later entries
  /// have coefficient 0. Zero for a constant row on p_0. At most n entries.
  Eigen::VectorXd g;
  double h = 0.0;

  /// g·w over the leading entries. @pre w has at least g.size() entries.
  [[nodiscard]] double Value(const Eigen::VectorXd& w) const { return g.dot(w.head(g.size())); }
};

/// One face of a group: what its binary = 1 imposes, without big-M.
struct DisjunctionFace {
  int binary = -1;  ///< Index of the face binary in w.
  /// Point form: the row on p_k. Segment-safe: the rows on p_k and p_{k+1}, in
  /// that order; path-safe: the rows on p_{k,0} = p_k, …, p_{k,q} = p_{k+1}.
  /// For k = 0 the first is constant (g = 0, h = h_f − g_f·p_0). Filled when
  /// the Miqp is built (BuildHybridMpcProblem's with_miqp); the disjunctive
  /// form holds the same rows either way.
  std::vector<HalfSpaceRow> half_spaces;
  /// Miqp rows that encode it, filled when the Miqp is built (as half_spaces):
  /// none for the constant p_0 row, none at all for an impossible face (its
  /// binary is fixed at 0).
  std::vector<int> big_m_rows;
  bool impossible = false;  ///< p_0 violates it (segment-safe, k = 0): binary fixed to 0.
};

/// The disjunction "p_k (and p_{k+1}) outside box j": exactly the 6 faces, at
/// least one of which must hold. For a specialized branch and bound.
struct DisjunctionGroup {
  int box = 0;                           ///< j, index into HybridMpcSpec::obstacles.
  int step = 0;                          ///< k (point form 1..N, segment-safe 0..N−1).
  std::array<DisjunctionFace, 6> faces;  ///< Face order of obstacle_encoding.h.
  int at_least_one_row = -1;             ///< Miqp row Σ_f δ ≥ 1 (−1 without the Miqp).
};

/// Which step and which entry a binary of the Miqp is (in binary_indices order).
struct BinaryLabel {
  int step = 0;   ///< k of δ_k.
  int which = 0;  ///< Index within the step's δ block.
};

/// The paper formulation's part of one step's problem.
struct PaperStep {
  PaperObstacleModel model;  ///< The MLD and its logic.
  /// The trap lemma applied (file comment): no Z block, rows and dynamics from
  /// model.never_trapped_mld, in_j and trapped fixed at 0.
  bool trap_eliminated = false;
  Eigen::VectorXd delta_goal;  ///< δ_f.
  Eigen::VectorXd aux_goal;    ///< z_f.

  /// The MLD of the predictions and rows: the never-trapped one when the trap
  /// is eliminated.
  [[nodiscard]] const MldSystem& dynamics() const {
    return trap_eliminated ? model.never_trapped_mld : model.mld;
  }
};

/// One step's MIQP with its index map (see the file comment).
struct HybridMpcProblem {
  Miqp miqp;
  HybridMpcIndex index;
  /// Avoid: where the faces hold (AvoidEncoding::safety). Paper: kSamples, the
  /// seed's MLD sees the samples alone.
  AvoidSafety safety = AvoidSafety::kSamples;
  Eigen::VectorXd x0;
  std::vector<BinaryLabel> binaries;  ///< One per binary, in binary_indices order.
  /// The binaries' indices in w (increasing) and bounds, whether or not `miqp`
  /// is built (an impossible face, or a box out of reach, has upper bound 0).
  std::vector<int> binary_indices;
  Eigen::VectorXd binary_lower, binary_upper;
  /// x_k = state_maps[k] · w.head(c) + state_offsets[k], k = 0..N, where c =
  /// state_maps[k].cols() is the number of leading entries of w that move the
  /// state (avoid: the inputs U; paper: all of w).
  std::vector<Eigen::MatrixXd> state_maps;
  std::vector<Eigen::VectorXd> state_offsets;
  std::vector<DisjunctionGroup> groups;  ///< Avoid only: ordered by step, then box.
  /// Avoid only: the MIQP without binaries and big-M rows, as FaceBranchAndBound
  /// takes it (disjunctive_qp.h); its groups are `groups` (same order).
  DisjunctiveQp disjunctive;
  int unreachable_groups = 0;  ///< (box, step) pairs left out (AvoidEncoding::path_speed_bound).
  std::vector<geometry::Box> obstacles;  ///< As in the spec.
  std::optional<PaperStep> paper;        ///< Paper only.

  [[nodiscard]] Formulation formulation() const {
    return paper.has_value() ? Formulation::kPaper : Formulation::kAvoid;
  }
  /// Groups on segments (k = 0..N−1): kSegments or kFlownPath.
  [[nodiscard]] bool on_segments() const { return safety != AvoidSafety::kSamples; }
  [[nodiscard]] bool on_flown_path() const { return safety == AvoidSafety::kFlownPath; }
  [[nodiscard]] int num_binaries() const { return static_cast<int>(binary_indices.size()); }

  /// The predicted x_k at w, k = 0..N.
  [[nodiscard]] Eigen::VectorXd PredictedState(int k, const Eigen::VectorXd& w) const;
};

/// Builds the condensed MIQP of one step from x0. Allocates; not for the inner loop.
/// @param with_miqp avoid only: false leaves `miqp` empty (its dense big-M rows
///        and the Hessian over all of w cost memory that grows with the square of
///        boxes × N) and builds the disjunctive form alone, all that
///        FaceBranchAndBound needs; true builds both (export, the generic solver).
/// @throws std::invalid_argument from Validate(), for x0 of the wrong size or
///         non-finite, and (paper) x0 outside the state bounds.
[[nodiscard]] HybridMpcProblem BuildHybridMpcProblem(const HybridMpcSpec& spec,
                                                     const Eigen::VectorXd& x0,
                                                     bool with_miqp = true);

/// Builds the problems of a sequence of steps (the closed loop's), each equal
/// to BuildHybridMpcProblem(spec, x0, /*with_miqp=*/false)'s, entry for entry.
/// An avoid step whose spec has the structure of the previous call's (the
/// same model matrices, horizon, terminal kind, weights, input bounds, limited
/// states, number of boxes, safety and path-point maps) keeps what x0 does not
/// move: the variables, the state maps, H and the base rows' coefficients, and
/// writes again only the state offsets, f, the rows' bounds, the face rows and
/// the groups. So a step costs its bounds and faces, not its dense rows, and
/// the first Build() of a loop, done before its first step, is that loop's
/// set-up. The paper formulation (whose MLD moves with the state bounds the
/// loop gives each step) is built whole, with its Miqp, every time.
class HybridMpcBuilder {
 public:
  HybridMpcBuilder();
  ~HybridMpcBuilder();
  HybridMpcBuilder(HybridMpcBuilder&&) noexcept;
  HybridMpcBuilder& operator=(HybridMpcBuilder&&) noexcept;
  HybridMpcBuilder(const HybridMpcBuilder&) = delete;
  HybridMpcBuilder& operator=(const HybridMpcBuilder&) = delete;

  /// The problem of spec at x0, valid until the next call. After a throw the
  /// next call builds whole. A moved-from builder may only be assigned to or
  /// destroyed.
  /// @throws std::invalid_argument as BuildHybridMpcProblem().
  const HybridMpcProblem& Build(const HybridMpcSpec& spec, const Eigen::VectorXd& x0);
  /// True iff the last Build() kept the structure of the call before it.
  [[nodiscard]] bool reused() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// A binary hint from guide positions p_0..p_N (horizon + 1 points, p_0 the
/// current position), one entry per Miqp binary (binary_indices order):
///   avoid: per group, the face with the largest margin h_f − g_f·p_k
///          (segment-safe: the largest min of the margins at p_k and p_{k+1})
///          gets 1, the others 0; ties go to the lowest face index. If even the
///          best margin is below −1 mm (the guide is inside the box there, not
///          just touching it) the group gets −1 ("no opinion"). Impossible faces
///          get 0.
///   paper: the logic of the MLD evaluated at p_k (k = 0..N−1) with the other
///          states and the inputs 0 (the propositions involve positions only):
///          face indicators from the sample, in-box indicators 0 for a guide
///          outside the boxes.
///   every_group: avoid only, a face for every group even where the guide
///          is inside (or, segment-safe, cuts across) the box: the best margin
///          is taken however negative, so the hint is full and can be tried
///          as an incumbent.
/// @throws std::invalid_argument if the count is not horizon + 1 or a point is not finite.
[[nodiscard]] Eigen::VectorXi HintFromGuide(const HybridMpcProblem& problem,
                                            const std::vector<Eigen::Vector3d>& p_guide,
                                            bool every_group = false);

/// The guide timed by a plan p_0..p_N: sample k goes to arc length
/// min(σ_k, L_k) along the polyline `path` (from its start), where σ_k is the
/// arc length of the nearest point of `path` at or after σ_{k−1} (σ_0 from the
/// start) and L_k the length the plan has flown by p_k. A plan that flies at
/// the model's own pace (the root relaxation, which ignores the boxes) thereby
/// says where on the guide the vehicle can be at each sample: projected where
/// it keeps to the guide, no farther than it has flown where it cuts across a
/// bend (the projection of a chord across a weaving guide runs ahead).
/// HintFromGuide() on these points gives faces the dynamics can meet, where the
/// guide's own samples run ahead of a vehicle that starts from rest.
/// @throws std::invalid_argument if `path` is empty.
[[nodiscard]] std::vector<Eigen::Vector3d> TimeGuideByPlan(
    const std::vector<Eigen::Vector3d>& path, const std::vector<Eigen::Vector3d>& positions);

/// The shift warm start: binary (k, which) takes the previous step's value of
/// (k + 1, which); binaries of the last step take `guide_hint` (same layout as
/// the result). Values are clipped to the binary's bounds in `problem` (an
/// impossible face stays 0). −1 entries pass through.
/// @pre `previous` and `guide_hint` come from a problem of the same spec shape.
/// @throws std::invalid_argument on sizes other than problem.miqp.num_binaries().
[[nodiscard]] Eigen::VectorXi ShiftBinaryAssignment(const HybridMpcProblem& problem,
                                                    const Eigen::VectorXi& previous,
                                                    const Eigen::VectorXi& guide_hint);

}  // namespace hmpc::mpc
