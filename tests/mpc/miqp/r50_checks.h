#pragma once

// Checks shared by the R-50 tests of the branch and bounds
// (face_branch_and_bound_test.cc, paper_formulation_test.cc).

#include <algorithm>
#include <cmath>
#include <cstddef>

#include <gtest/gtest.h>

#include "hmpc/mpc/hybrid_mpc_problem.h"
#include "hmpc/mpc/miqp/bnb_types.h"
#include "tests/test_utilities/brute_force_miqp.h"

namespace hmpc::test {

inline constexpr double kOracleTolerance = 1e-6;  // relative: both sides solve QPs
// QP primal tolerance 1e-6 times row norms ~100.
inline constexpr double kFeasibilityTolerance = 1e-4;
inline constexpr double kCostTolerance = 1e-6;  // relative: Objective(x) vs reported cost

// The absolute tolerance of an optimum against an oracle's.
inline double Relative(double cost) {
  return kOracleTolerance * std::max(1.0, std::abs(cost));
}

// A solver's point is a point of the Miqp, with the cost it reports.
inline void ExpectValidPoint(const mpc::HybridMpcProblem& problem, const mpc::BnbResult& result) {
  ASSERT_TRUE(HasSolution(result.status));
  EXPECT_LE(MaxViolation(problem.miqp, result.x), kFeasibilityTolerance);
  EXPECT_NEAR(problem.miqp.Objective(result.x), result.info.upper_bound,
              kCostTolerance * std::abs(result.info.upper_bound));
  for (int k = 0; k < problem.miqp.num_binaries(); ++k) {
    EXPECT_EQ(result.x[problem.miqp.binary_indices[static_cast<std::size_t>(k)]], result.delta[k]);
  }
}

}  // namespace hmpc::test
