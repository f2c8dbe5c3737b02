#pragma once

/// @file
/// The QP benchmark cases, shared by tools/benchmarks/qp_benchmark.cc (Google
/// Benchmark) and `hmpc bench qp`, and reusable by later benchmarks (bench bnb).
///
/// MPC cases: the condensed R-50 MPC QP over the inputs U = (u₀, ..., u_{N-1})
/// at Ts = 1 s, with the cost of DESIGN.md (Q = R = P = I, x_f = (80, 80, 80, 0...)):
///   X = Sx x₀ + Su U,  H = 2 (Suᵀ Su + I),  f = 2 Suᵀ (Sx x₀ - X_f),
/// input bounds ±30, workspace rows −200 ≤ p_k ≤ 300 (k = 1..N, three rows per
/// step), and three obstacle half-spaces per step (the face x ≤ 40 of the seed's
/// box [40, 60]³, a slanted wall y − x ≤ 15, the ground z ≥ 2). Random cases:
/// the same n and m, H = B Bᵀ + I, rows around a feasible point.
/// The warm start re-solves after one bound changed: the upper bound of the first
/// variable that is inactive at the optimum moves below its optimal value.

#include <string>
#include <vector>

#include "hmpc/mpc/qp/dense_qp.h"

namespace hmpc::tools {

/// One benchmark problem and its one-bound change.
struct QpBenchmarkCase {
  std::string name;      ///< "mpc_h10", "random_h10", ...
  mpc::DenseQp qp;       ///< The problem solved cold.
  mpc::DenseQp changed;  ///< qp with one bound moved; re-solved warm.
};

/// The condensed R-50 MPC QP at the given horizon (> 0).
/// @throws std::invalid_argument for horizon <= 0; mpc::ModelError if the built-in model fails.
[[nodiscard]] mpc::DenseQp MakeMpcQp(int horizon);

/// A random strictly convex QP with n variables (bounded) and m two-sided rows.
[[nodiscard]] mpc::DenseQp MakeRandomQp(int n, int m, unsigned seed);

/// MPC and random cases at horizons 4, 10, 20 (the changed bound already chosen).
[[nodiscard]] std::vector<QpBenchmarkCase> MakeQpBenchmarkCases();

/// Medians over `repeats` solves [µs] and the iterations of one solve.
struct QpCaseTiming {
  std::string name;
  int variables = 0;
  int rows = 0;
  double cold_median_us = 0.0;  ///< Empty working set, H not seen before (Cholesky included).
  double cold_cached_median_us = 0.0;   ///< Empty working set, H factored by an earlier call.
  double warm_median_us = 0.0;          ///< `changed` from the parent's working set, right after
                                        ///< the parent's solve (the branch and bound's dive).
  double warm_rebuild_median_us = 0.0;  ///< The same warm start after an unrelated solve, so the
                                        ///< working set's factorization is rebuilt.
  int cold_iterations = 0;
  int warm_iterations = 0;
  std::string cold_status;
  std::string warm_status;
};

/// Times one case with std::chrono (each solve timed alone, median over repeats).
/// @throws std::invalid_argument for repeats <= 0.
[[nodiscard]] QpCaseTiming TimeQpCase(const QpBenchmarkCase& benchmark_case, int repeats);

}  // namespace hmpc::tools
