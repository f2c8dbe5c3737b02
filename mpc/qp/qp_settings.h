#pragma once

#include <optional>
#include <string>

namespace hmpc::mpc {

/// Knobs of DenseQpSolver. The defaults suit the problems in scenarios/;
/// change one only with a benchmark that shows why. Tolerances are absolute
/// except where a field says otherwise.
struct QpSettings {
  int max_iterations = 1000;       ///< Most working-set steps (adds, drops, partial steps)
                                   ///< per Solve(). > 0.
  double time_limit_s = 0.0;       ///< Wall-clock budget per Solve() [s]; 0 = off. >= 0.
                                   ///< Leave 0 in tests so results do not depend on the machine.
  double primal_tolerance = 1e-6;  ///< Tolerated violation of lower <= A x <= upper and of
                                   ///< x_lower <= x <= x_upper, in the units of A x and x. > 0.
  double dual_tolerance = 1e-9;    ///< Tolerated wrong-sign multiplier: a warm-start multiplier
                                   ///< below -dual_tolerance is dropped. > 0.
  double dependence_tolerance = 1e-10;  ///< A constraint whose normal n satisfies
                                        ///< ‖P n‖ <= dependence_tolerance · ‖n‖ (P: projection,
                                        ///< in the H⁻¹ metric, onto the complement of the working
                                        ///< set's normals) counts as linearly dependent on the
                                        ///< working set. In (0, 1).
  double hessian_pivot_tolerance = 1e-14;  ///< H is rejected as not positive definite if a
                                           ///< Cholesky pivot Lᵢᵢ² < hessian_pivot_tolerance ·
                                           ///< H_ii (what elimination left of it). In [0, 1).
  double kkt_tolerance = 1e-9;  ///< Before kSolved, the stationarity residual
                                ///< ‖H x + f + Aᵀy + z‖∞ is recomputed from the data and must
                                ///< be <= kkt_tolerance · max(1, ‖H x‖∞, ‖f‖∞, maxᵢ |λᵢ| ‖nᵢ‖∞),
                                ///< and each active constraint must hold within
                                ///< primal_tolerance · (1 + |bound|). Relative. In (0, 1).
  double certificate_tolerance = 1e-9;  ///< Before kInfeasible, the Farkas certificate must
                                        ///< have ‖Aᵀy + z‖∞ <= certificate_tolerance · w and
                                        ///< support value < -certificate_tolerance · w, with
                                        ///< w = Σᵢ |λᵢ| (1 + ‖nᵢ‖∞). Relative. In (0, 1).

  /// std::nullopt if every field is in range; otherwise a message naming the
  /// first bad field, its value, and the rule it breaks.
  [[nodiscard]] std::optional<std::string> Validate() const;
};

}  // namespace hmpc::mpc
