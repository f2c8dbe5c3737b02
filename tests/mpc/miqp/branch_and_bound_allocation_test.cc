// A second Solve() of the same problem allocates nothing (STYLE.md 7): a
// counting global operator new, in its own executable. Both solvers, both
// node-selection rules, cold and with a full hint.

#include <gtest/gtest.h>

#include "hmpc/mpc/miqp/branch_and_bound.h"
#include "hmpc/mpc/miqp/face_branch_and_bound.h"
#include "hmpc/tools/benchmarks/r50_instances.h"
#include "tests/test_utilities/counting_new.h"
#include "tests/test_utilities/random_miqp.h"

namespace hmpc::mpc {
namespace {

// Solves `problem` cold, then with its optimum as the hint, then both again:
// the second two solves allocate nothing. `check` sees the first cold result.
template <typename Check>
void ExpectRepeatedSolvesDoNotAllocate(const Miqp& problem, const BnbSettings& settings,
                                       Check&& check) {
  BranchAndBound dut(problem.num_variables(), problem.num_constraints(), problem.num_binaries(),
                     settings);
  BnbResult result;
  ASSERT_EQ(dut.Solve(problem, std::nullopt, &result), BnbStatus::kOptimal);
  ASSERT_GT(result.info.nodes_explored, 1);
  check(result);
  const Eigen::VectorXi hint = result.delta;
  ASSERT_EQ(dut.Solve(problem, hint, &result), BnbStatus::kOptimal);
  const long before = test::AllocationCount();
  EXPECT_EQ(dut.Solve(problem, std::nullopt, &result), BnbStatus::kOptimal);
  EXPECT_EQ(dut.Solve(problem, hint, &result), BnbStatus::kOptimal);
  EXPECT_EQ(test::AllocationCount() - before, 0);
}

TEST(BranchAndBoundAllocationTest, SecondSolveDoesNotAllocate) {
  for (const BnbNodeSelection selection :
       {BnbNodeSelection::kBestBoundAfterDive, BnbNodeSelection::kDepthFirst}) {
    BnbSettings settings;
    settings.node_selection = selection;
    ExpectRepeatedSolvesDoNotAllocate(test::MakeRandomMiqp(5, test::RandomOptions(5, 10)), settings,
                                      [](const BnbResult&) {});
  }
}

// The generic search on the big-M MIQP of the avoid formulation, which it
// branches on as groups (found again at every Solve()), and on the seed's MLD,
// where it rounds the root.
TEST(BranchAndBoundAllocationTest, SecondSolveWithGroupsOrRoundingDoesNotAllocate) {
  r50::InstanceOptions avoid;
  avoid.num_boxes = 3;
  avoid.horizon = 4;
  r50::InstanceOptions paper;
  paper.formulation = Formulation::kPaper;
  paper.terminal = TerminalKind::kEquality;
  paper.seed_box = true;
  paper.eliminate_trap = true;
  for (const r50::InstanceOptions& options : {avoid, paper}) {
    ExpectRepeatedSolvesDoNotAllocate(
        r50::MakeProblem(options).miqp, BnbSettings{}, [](const BnbResult& first) {
          ASSERT_TRUE(first.info.binary_groups > 0 || first.info.rounding_attempts > 0);
        });
  }
}

TEST(FaceBranchAndBoundAllocationTest, SecondSolveDoesNotAllocate) {
  r50::InstanceOptions options;
  options.num_boxes = 3;
  options.horizon = 6;
  options.segment_safe = true;
  const HybridMpcProblem problem = r50::MakeProblem(options);
  const Miqp& q = problem.miqp;
  FaceBranchAndBound dut(q.num_variables(), q.num_constraints(), q.num_binaries());
  BnbResult result;
  Eigen::VectorXi faces;
  ASSERT_EQ(dut.Solve(problem.disjunctive, std::nullopt, &result, &faces), BnbStatus::kOptimal);
  ASSERT_GT(result.info.nodes_explored, 1);
  const Eigen::VectorXi hint = result.delta;
  ASSERT_EQ(dut.Solve(problem.disjunctive, hint, &result, &faces), BnbStatus::kOptimal);
  const long before = test::AllocationCount();
  EXPECT_EQ(dut.Solve(problem.disjunctive, std::nullopt, &result, &faces), BnbStatus::kOptimal);
  EXPECT_EQ(dut.Solve(problem.disjunctive, hint, &result, &faces), BnbStatus::kOptimal);
  EXPECT_EQ(test::AllocationCount() - before, 0);
}

}  // namespace
}  // namespace hmpc::mpc
