// Solve() allocates nothing on its success path once the result has its
// capacity: a counting global operator new, in its own executable.

#include <atomic>
#include <cstdlib>
#include <new>

#include <gtest/gtest.h>

#include "mpc/qp/dense_qp_solver.h"
#include "tests/mpc/qp/qp_test_problems.h"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t size) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(size == 0 ? 1 : size)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t size) {
  return operator new(size);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete[](void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::size_t) noexcept {
  std::free(p);
}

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
  const long before = g_allocations.load();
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
  const long after = g_allocations.load();
  EXPECT_EQ(after - before, 0);
}

}  // namespace
}  // namespace hmpc::mpc
