#pragma once

/// @file
/// Box obstacles as logic, for a vehicle whose position is p = C x (C selects
/// three states, as the R-50's C = [I3 0]).
///
/// Faces. A closed box [min, max] has 6 faces f = 0..5, in the order of
/// geometry::BoxFaces() (geometry/box.h):
///   0: p_x ≤ min_x,  1: p_x ≥ max_x,  2: p_y ≤ min_y,  3: p_y ≥ max_y,
///   4: p_z ≤ min_z,  5: p_z ≥ max_z,
/// each the half-space "on or beyond the face", written g_f·p ≤ h_f.
/// p is outside the open box iff some face holds (the boundary is allowed).
///
/// The seed's "paper" model (Section V, eq. 20), for J boxes: inside box j all
/// six "inner side" propositions hold and the vehicle is trapped (x+ = x);
/// elsewhere x+ = Ad x + Bd u. With MldBuilder:
///   δ_{j,f} ↔ [p on the inner side of face f of box j]   (6 per box, closed)
///   in_j    = δ_{j,0} ∧ … ∧ δ_{j,5}                      (1 per box)
///   trapped = in_1 ∨ … ∨ in_J                            (only if J > 1)
///   z_i     = IF trapped THEN x_i ELSE (Ad x + Bd u)_i   (nx auxiliaries)
///   x+      = z
/// For one box and the R-50 (nx = 14, nu = 4): nδ = 7, nz = 14, and
/// 6·2 + (6 + 1) + 14·4 = 75 rows of E. The seed's Table 1 reports 26, 14, 178
/// from HYSDEL; mpc/mld/MLD_DIMENSIONS.md derives the difference.
///
/// Where every big-M comes from: the face propositions need bounds on the
/// position states only; the IF-THEN-ELSE needs bounds on every state with a
/// non-zero coefficient in (Ad − I) and on every input in Bd, i.e. on all 14
/// R-50 states. The caller gives them explicitly (StateBounds); the MIQP keeps
/// the trajectory within them with rows, so the big-Ms stay valid.

#include <array>
#include <optional>
#include <vector>

#include <Eigen/Core>

#include "hmpc/geometry/box.h"
#include "hmpc/mpc/mld/mld_builder.h"
#include "hmpc/mpc/mld/mld_system.h"
#include "hmpc/mpc/mld/pwa_system.h"
#include "hmpc/mpc/model.h"

namespace hmpc::mpc {

/// Bounds on the state, for big-Ms. Each entry may be ±∞ only where no big-M
/// needs it.
struct StateBounds {
  Eigen::VectorXd lower;  ///< nx.
  Eigen::VectorXd upper;  ///< nx.
};

// The face half-spaces live in geometry/box.h; these names keep the mpc
// callers (hybrid_mpc_problem.cc and its tests) unchanged.
using geometry::BoxFaces;
using geometry::FaceHalfSpace;

/// The index of the state that row r of C selects, for r = 0, 1, 2, if C is
/// 3×nx with a single 1 per row and zeros elsewhere; std::nullopt otherwise.
[[nodiscard]] std::optional<std::array<int, 3>> FindPositionStates(const Eigen::MatrixXd& C);
/// FindPositionStates(C), for a C that must be such a selection.
/// @throws std::invalid_argument unless C is 3×nx with one 1 per row and zeros elsewhere.
[[nodiscard]] std::array<int, 3> PositionStates(const Eigen::MatrixXd& C);

/// @throws std::invalid_argument naming the box if one is not valid
///         (geometry::Box::IsValid(): finite, min < max: a box with no
///         interior) or does not meet the workspace's interior (a box
///         outside the workspace), or if the workspace is not valid.
void CheckObstacles(const std::vector<geometry::Box>& obstacles, const geometry::Box& workspace);

/// A fixed physical envelope for the R-50's 14 states (x y z u w q θ a v p r φ b ψ):
///   positions   from `workspace` (the MIQP keeps p_k in it);
///   u, w, v     ±100 m/s   (the R-50 flies below 30 m/s);
///   q, p, r     ±10 rad/s  (rates);
///   θ, φ, ψ     ±10 rad    (the linear model means nothing beyond ±1; ψ may wind up);
///   a, b        ±10 rad    (flapping angles).
/// With enforce_state_bounds the MIQP keeps x_1..x_{N−1} inside them, so the
/// big-Ms are valid; but the bounds then constrain the plan. They bind for the
/// seed's inputs of ±30 model units at Ts = 1 s (one step of ±30 moves a rate by
/// up to ~4600), so the seed's own J needs ReachableStateBounds() instead.
/// @throws std::invalid_argument if `names` is not the R-50's 14 states in order.
[[nodiscard]] StateBounds DefaultR50StateBounds(const std::vector<std::string>& names,
                                                const geometry::Box& workspace);

/// The interval hull of x_0..x_{horizon−1} over every input sequence within
/// [u_lower, u_upper], from x0 under x+ = Ad x + Bd u: exact per state (the
/// max of a linear function of the inputs over a box), with the positions then
/// intersected with `workspace` (the MIQP's rows keep p_1..p_N there). Sound for
/// the paper model without any state-bound rows: by induction on k, x_k is a
/// state reachable at some step j ≤ k (a trapped step repeats one), so it lies
/// in the hull, the big-Ms hold there, and the rows force the consistent δ_k,
/// z_k. It does not restrict the plan, so the seed's J is reproduced; the
/// price is large Ms (for the seed's setup, N = 4: |u| up to ~5e4).
/// Recompute it for every MPC step (it depends on x0).
[[nodiscard]] StateBounds ReachableStateBounds(const DiscreteModel& model,
                                               const Eigen::VectorXd& x0,
                                               const Eigen::VectorXd& u_lower,
                                               const Eigen::VectorXd& u_upper, int horizon,
                                               const geometry::Box& workspace);

/// The paper model of the file comment, as MLD and as the equivalent PWA.
struct PaperObstacleModel {
  MldSystem mld;
  /// The same binaries and the same proposition, AND and OR rows, but the trap
  /// left out: x+ = Ad x + Bd u, no auxiliaries. It equals `mld` on every
  /// (x, u, δ) with trapped = 0 (and in_j = 0), where `mld` gives z = Ad x + Bd u;
  /// the MIQP uses it once no feasible plan can be trapped (hybrid_mpc_problem.h).
  MldSystem never_trapped_mld;
  MldBuilder builder;  ///< Its Evaluate(x, u) gives the consistent δ, z.
  PwaSystem pwa;       ///< Region j = box j (identity dynamics); otherwise Ad, Bd.
  std::vector<std::array<int, 6>> face_binaries;  ///< [j][f]: δ index of "inner side of f".
  std::vector<int> inside_binaries;               ///< [j]: δ index of in_j.
  int trapped_binary = -1;                        ///< δ index of trapped; -1 if J = 0.
};

/// Builds the paper model. Input bounds are those of the MPC.
/// @throws std::invalid_argument on bad obstacles (CheckObstacles() against the
///         box of the position bounds), sizes, or a bound a big-M needs that is
///         infinite (named: state/input and item).
[[nodiscard]] PaperObstacleModel BuildPaperObstacleModel(
    const DiscreteModel& model, const std::vector<geometry::Box>& obstacles,
    const StateBounds& state_bounds, const Eigen::VectorXd& u_lower, const Eigen::VectorXd& u_upper,
    double epsilon = 1e-6);

}  // namespace hmpc::mpc
