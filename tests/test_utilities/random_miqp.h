#pragma once

/// @file
/// Seeded random MIQPs for the branch-and-bound oracle tests. The same seed and
/// options give the same problem on every platform (the generator uses only
/// std::mt19937's raw output).

#include <cstdint>

#include "hmpc/mpc/miqp/miqp.h"

namespace hmpc::test {

/// Shape of a random MIQP. A reference point x_ref (random binaries, continuous
/// values in [-2, 2]) anchors the rows: each row holds at x_ref with a random
/// slack in [-tightness, 1], so small tightness gives feasible problems and
/// larger tightness more infeasible ones; enumeration decides which.
struct RandomMiqpOptions {
  int num_continuous = 3;   ///< >= 1.
  int num_binaries = 4;     ///< >= 0.
  int num_rows = 6;         ///< General rows (coupled continuous and binary coefficients).
  int num_big_m_rows = 4;   ///< Implications a_cᵀx_c ≤ b + M (1 − δ_j) (avoid-like rows).
  int num_equalities = 0;   ///< Equality rows over the continuous variables and binaries.
  bool binary_cost = true;  ///< false: H and f are zero on the binaries (H singular there).
  double tightness = 0.3;   ///< See above; >= 0.
};

/// A random MIQP: H positive definite on the continuous variables; binaries
/// interleaved with the continuous variables (binary_indices increasing).
[[nodiscard]] mpc::Miqp MakeRandomMiqp(std::uint32_t seed, const RandomMiqpOptions& options);

/// Options drawn from the seed: mixed sizes up to `max_binaries` binaries, with
/// and without binary costs, equalities and tightness.
[[nodiscard]] RandomMiqpOptions RandomOptions(std::uint32_t seed, int max_binaries);

}  // namespace hmpc::test
