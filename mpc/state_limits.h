#pragma once

/// @file
/// State limits |x_i| ≤ L_i: the envelope inside which a model linearized
/// about hover means something (the R-50's defaults and their reasoning are in
/// the README, "Flyable plans"). The MIQP keeps the plan inside them with rows
/// (hybrid_mpc_problem.h); the verification reports what the flown path did
/// (flown_path.h).
///
/// The scenario format and a model file name limits by group, each a list of
/// positive numbers in the group's unit, one per state of the group:
///
///   group          unit    states (by name)     model unit
///   velocity       m/s     u, v, w              m/s
///   attitude_deg   deg     theta, phi           rad
///   rate_deg_s     deg/s   p, q, r              rad/s
///   flapping_deg   deg     a, b                 rad
///
/// The state names are the seed's (R-50: x y z u w q θ a v p r φ b ψ, spelled
/// theta, phi, psi); a model without one of a group's states cannot take that
/// group.

#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>

namespace hmpc::mpc {

/// One group of the table in the file comment.
struct LimitGroup {
  const char* key;        ///< "velocity", "attitude_deg", "rate_deg_s", "flapping_deg".
  const char* unit;       ///< Unit of the values as written: "m/s", "deg", "deg/s".
  double to_model_units;  ///< Factor from the written unit to the state's (π/180 for deg).
  std::vector<const char*> states;  ///< The states' names, in the order of the list.
};

/// The groups, in the order of the table.
[[nodiscard]] const std::vector<LimitGroup>& LimitGroups();

/// The group with this key, or nullptr.
[[nodiscard]] const LimitGroup* FindLimitGroup(const std::string& key);

/// Limits by group, as a file writes them: (key, values in the group's unit).
using LimitValues = std::vector<std::pair<std::string, std::vector<double>>>;

/// Symmetric bounds |x_i| ≤ bound_i on the states of a model; +∞ where a state
/// has no limit. Empty `bound` means no limits at all.
struct StateLimits {
  Eigen::VectorXd bound;  ///< nx entries, each > 0 (+∞ = unlimited), or empty.

  /// True iff state i has a finite bound.
  [[nodiscard]] bool IsLimited(int i) const {
    return i >= 0 && i < bound.size() && bound[i] < std::numeric_limits<double>::infinity();
  }
  /// Number of states with a finite bound.
  [[nodiscard]] int num_limited() const;
};

/// The StateLimits of `values` for a model with these state names.
/// @throws std::invalid_argument naming the group for an unknown key, a list of
///         the wrong length, a value that is not finite and > 0, a state the
///         model does not have, or a group given twice.
[[nodiscard]] StateLimits MakeStateLimits(const std::vector<std::string>& state_names,
                                          const LimitValues& values);

/// Why x violates `limits`: the first state i with |x_i| > bound_i, or nullopt.
/// @pre x has as many entries as limits.bound (or limits is empty).
[[nodiscard]] std::optional<int> FirstViolatedState(const StateLimits& limits,
                                                    const Eigen::VectorXd& x);

}  // namespace hmpc::mpc
