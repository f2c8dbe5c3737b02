// Solve() allocates nothing on its success path once the result has its
// capacity: a counting global operator new, in its own executable.

#include <gtest/gtest.h>

#include "hmpc/mpc/qp/dense_qp_solver.h"
#include "tests/mpc/qp/qp_test_problems.h"
#include "tests/test_utilities/counting_new.h"

namespace hmpc::mpc {
namespace {

TEST(DenseQpSolverAllocationTest, SolveDoesNotAllocateOnSuccessPaths) {
  testing_qp::Shape shape;
  shape.n = 25;
  shape.m = 50;
  shape.p_equality = 0.1;
  shape.p_duplicate = 0.1;
  testing_qp::KnownQp problem = testing_qp::MakeKnownQp(5, shape);
  testing_qp::KnownQp other = testing_qp::MakeKnownQp(6, shape);
  DenseQpSolver dut(30, 60);
  QpResult result, parent;
  ASSERT_EQ(dut.Solve(problem.qp, {}, &parent), QpStatus::kSolved);  // sizes `parent`
  ASSERT_EQ(dut.Solve(problem.qp, {}, &result), QpStatus::kSolved);  // sizes `result`
  WorkingSet warm = parent.working_set;
  QpSolveOptions cutoff;
  cutoff.cutoff = -testing_qp::kInf;
  const long before = test::AllocationCount();
  // Cold with a cached factorization; warm (hot) start; a new H; a bound change; a cutoff.
  EXPECT_EQ(dut.Solve(problem.qp, {}, &result), QpStatus::kSolved);
  EXPECT_EQ(dut.Solve(problem.qp, warm, &result), QpStatus::kSolved);
  EXPECT_EQ(dut.Solve(other.qp, {}, &result), QpStatus::kSolved);
  // Fixing x₀ at its optimal value and scaling f keep the problem feasible.
  problem.qp.x_upper(0) = problem.qp.x_lower(0) = problem.x_star(0);
  problem.qp.f *= 1.5;
  EXPECT_EQ(dut.Solve(problem.qp, warm, &result), QpStatus::kSolved);
  EXPECT_EQ(dut.Solve(problem.qp, result.working_set, &parent), QpStatus::kSolved);
  EXPECT_EQ(dut.Solve(problem.qp, warm, cutoff, &result), QpStatus::kCutoff);
  const long after = test::AllocationCount();
  EXPECT_EQ(after - before, 0);
}

}  // namespace
}  // namespace hmpc::mpc
