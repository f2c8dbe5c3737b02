#pragma once

/// @file
/// Discrete-time piecewise affine (PWA) systems (the seed's eqs. 13-14; Sontag
/// 1981; Bemporad, Ferrari-Trecate & Morari 2000):
///
///   x[k+1] = A_i x[k] + B_i u[k] + f_i   if (x[k], u[k]) ∈ Ω_i,
///   Ω_i = { (x, u) : Hx_i x + Hu_i u ≤ K_i },   i = 1..s,
///
/// and, optionally, an `otherwise` dynamics for the points in no Ω_i (the seed's
/// "normal area" is the complement of a box, which is not convex). On a shared
/// boundary the first region in the list wins, so the map is a function.
///
/// ToMld() converts a PWA system to an equivalent MLD with MldBuilder: one
/// proposition per row of every Ω_i, an AND per region, and a chain of
/// IF-THEN-ELSE auxiliaries nx at a time, last region first:
///   z_s = IF δ_s THEN A_s x + B_s u + f_s ELSE (otherwise, or a second copy of region s),
///   z_i = IF δ_i THEN A_i x + B_i u + f_i ELSE z_{i+1},     x+ = z_1.
/// Without `otherwise` it adds "some region holds" (OR of the δ_i = 1).

#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "hmpc/mpc/mld/mld_builder.h"
#include "hmpc/mpc/mld/mld_system.h"

namespace hmpc::mpc {

/// x+ = A x + B u + f.
struct AffineDynamics {
  Eigen::MatrixXd A;  ///< nx×nx.
  Eigen::MatrixXd B;  ///< nx×nu.
  Eigen::VectorXd f;  ///< nx.
};

/// One polyhedral region Ω = { Hx x + Hu u ≤ K } with its dynamics.
struct PwaRegion {
  std::string name;    ///< For messages and the MLD's binary names.
  Eigen::MatrixXd Hx;  ///< r×nx.
  Eigen::MatrixXd Hu;  ///< r×nu.
  Eigen::VectorXd K;   ///< r, finite.
  AffineDynamics dynamics;
};

/// A PWA system (see the file comment).
struct PwaSystem {
  std::vector<std::string> state_names;     ///< nx names.
  std::vector<std::string> input_names;     ///< nu names.
  std::vector<PwaRegion> regions;           ///< In priority order.
  std::optional<AffineDynamics> otherwise;  ///< Dynamics outside every region, if any.

  [[nodiscard]] int num_states() const { return static_cast<int>(state_names.size()); }
  [[nodiscard]] int num_inputs() const { return static_cast<int>(input_names.size()); }
};

/// Checks shapes, finiteness, and that every region has an interior within the
/// bounds [x_lower, x_upper] × [u_lower, u_upper]: every row must hold strictly
/// somewhere within the bounds (interval arithmetic), and a region whose rows
/// are all axis-aligned (one non-zero each) must be a box of positive width on
/// every constrained axis. A general polyhedron whose rows hold one at a time but
/// not together is not detected (that needs an LP).
/// @throws std::invalid_argument naming the region and the rule.
void CheckPwaSystem(const PwaSystem& system, const Eigen::VectorXd& x_lower,
                    const Eigen::VectorXd& x_upper, const Eigen::VectorXd& u_lower,
                    const Eigen::VectorXd& u_upper);

/// Index of the first region that holds (x, u), or -1 (otherwise / undefined).
[[nodiscard]] int FindRegion(const PwaSystem& system, const Eigen::VectorXd& x,
                             const Eigen::VectorXd& u);

/// The next state, or std::nullopt if (x, u) is in no region and there is no
/// `otherwise`.
[[nodiscard]] std::optional<Eigen::VectorXd> NextState(const PwaSystem& system,
                                                       const Eigen::VectorXd& x,
                                                       const Eigen::VectorXd& u);

/// An MLD equivalent to the PWA within the bounds (see the file comment), with
/// the builder that made it (for MldBuilder::Evaluate()).
struct PwaMld {
  MldSystem mld;
  MldBuilder builder;
  std::vector<int> region_binaries;  ///< δ index of every region's AND.
};

/// Converts with big-Ms from the bounds. @throws std::invalid_argument from
/// CheckPwaSystem() or from MldBuilder (a missing bound, named).
[[nodiscard]] PwaMld ToMld(const PwaSystem& system, const Eigen::VectorXd& x_lower,
                           const Eigen::VectorXd& x_upper, const Eigen::VectorXd& u_lower,
                           const Eigen::VectorXd& u_upper, double epsilon = 1e-6);

}  // namespace hmpc::mpc
