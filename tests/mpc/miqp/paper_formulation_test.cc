// The paper formulation (the seed's PWA trap as MLD) on the R-50, solved by the
// generic branch and bound against enumeration, and the trap lemma
// (mpc/hybrid_mpc_problem.h) against the seed's full MLD.
#include <cstdint>
#include <optional>
#include <random>
#include <vector>

#include <gtest/gtest.h>

#include "hmpc/mpc/hybrid_mpc_problem.h"
#include "hmpc/mpc/miqp/branch_and_bound.h"
#include "hmpc/tools/benchmarks/r50_instances.h"
#include "tests/mpc/miqp/r50_checks.h"
#include "tests/test_utilities/brute_force_miqp.h"

namespace hmpc::mpc {
namespace {

using test::EnumerationResult;
using test::ExpectValidPoint;
using test::kFeasibilityTolerance;
using test::MaxViolation;
using test::Relative;

// The paper formulation (the seed's PWA trap as MLD) is the generic branch and
// bound's job: it equals enumeration of all 2^(7N) binaries for N = 1, 2, and
// solves the seed's own instance (scenarios/paper_box.yaml: horizon 4, terminal
// equality) to optimality.
TEST(BranchAndBoundR50Test, PaperFormulationMatchesEnumeration) {
  for (const int horizon : {1, 2}) {
    r50::InstanceOptions options;
    options.horizon = horizon;
    options.formulation = Formulation::kPaper;
    options.seed_box = true;
    SCOPED_TRACE(horizon);
    const HybridMpcProblem problem = r50::MakeProblem(options);
    const EnumerationResult expected = test::SolveByEnumeration(problem.miqp);
    ASSERT_EQ(expected.qp_failures, 0);
    ASSERT_TRUE(expected.feasible);
    const Miqp& q = problem.miqp;
    BranchAndBound dut(q.num_variables(), q.num_constraints(), q.num_binaries());
    BnbResult result;
    ASSERT_EQ(dut.Solve(q, std::nullopt, &result), BnbStatus::kOptimal) << result.info.message;
    EXPECT_NEAR(result.info.upper_bound, expected.cost, Relative(expected.cost));
    ExpectValidPoint(problem, result);
  }
  r50::InstanceOptions seed_instance;
  seed_instance.formulation = Formulation::kPaper;
  seed_instance.seed_box = true;
  seed_instance.terminal = TerminalKind::kEquality;
  const HybridMpcProblem problem = r50::MakeProblem(seed_instance);
  const Miqp& q = problem.miqp;
  BranchAndBound dut(q.num_variables(), q.num_constraints(), q.num_binaries());
  BnbResult result;
  ASSERT_EQ(dut.Solve(q, std::nullopt, &result), BnbStatus::kOptimal) << result.info.message;
  ExpectValidPoint(problem, result);
}

// Boxes across the seed's start-to-goal line (centers at 30% to 70% of it, half
// sizes 5 to 15 m), none holding the start or the goal.
std::vector<geometry::Box> BoxesAcrossTheLine(int num_boxes, std::uint32_t seed) {
  std::mt19937 engine(seed);
  std::uniform_real_distribution<double> along(0.3, 0.7), offset(-10.0, 10.0), half(5.0, 15.0);
  const Eigen::Vector3d start = r50::Start().head<3>(), goal = r50::Goal().head<3>();
  std::vector<geometry::Box> boxes;
  while (static_cast<int>(boxes.size()) < num_boxes) {
    Eigen::Vector3d center = start + along(engine) * (goal - start), extent;
    for (int a = 0; a < 3; ++a) {
      center[a] += offset(engine);
      extent[a] = half(engine);
    }
    const geometry::Box box{center - extent, center + extent};
    if (!box.Contains(start) && !box.Contains(goal)) boxes.push_back(box);
  }
  return boxes;
}

// The trap lemma (hybrid_mpc_problem.h), checked against the seed's MLD as the
// oracle: with a terminal equality outside the boxes, the MIQP without the trap
// has the status and the optimum of the one with it, and its solution, with
// z_k = x_{k+1}, is a feasible point of the full MIQP at the same cost. Half the
// instances move the cost's reference off the goal and keep state-bound rows.
TEST(BranchAndBoundR50Test, TrapEliminationKeepsTheOptimum) {
  int optimal = 0, infeasible = 0;
  for (const int horizon : {3, 4, 5}) {
    for (const int boxes : {1, 2, 3}) {
      if (horizon == 5 && boxes == 3) continue;  // the full MLD's search grows too long
      for (std::uint32_t seed = 1; seed <= 2; ++seed) {
        SCOPED_TRACE(testing::Message()
                     << "horizon " << horizon << ", boxes " << boxes << ", seed " << seed);
        r50::InstanceOptions options;
        options.formulation = Formulation::kPaper;
        options.terminal = TerminalKind::kEquality;
        options.horizon = horizon;
        HybridMpcSpec spec = r50::BaseSpec(options);
        spec.obstacles = BoxesAcrossTheLine(boxes, seed);
        if (seed == 2) {  // δ_f and z_f from a reference off the goal; state-bound rows
          spec.x_reference = spec.x_goal;
          spec.x_reference.head<3>() += Eigen::Vector3d(-20, 10, 5);
          spec.paper()->enforce_state_bounds = true;
        }
        const HybridMpcProblem reduced = BuildHybridMpcProblem(spec, r50::Start());
        spec.paper()->eliminate_trap = false;
        const HybridMpcProblem full = BuildHybridMpcProblem(spec, r50::Start());
        ASSERT_TRUE(reduced.paper->trap_eliminated);
        ASSERT_FALSE(full.paper->trap_eliminated);
        EXPECT_EQ(reduced.miqp.num_binaries(), full.miqp.num_binaries());

        const auto solve = [](const HybridMpcProblem& problem) {
          const Miqp& q = problem.miqp;
          BranchAndBound solver(q.num_variables(), q.num_constraints(), q.num_binaries());
          BnbResult result;
          solver.Solve(q, std::nullopt, &result);
          return result;
        };
        const BnbResult r = solve(reduced);
        const BnbResult f = solve(full);
        ASSERT_EQ(r.status, f.status) << r.info.message << " / " << f.info.message;
        if (r.status == BnbStatus::kInfeasible) ++infeasible;
        if (r.status != BnbStatus::kOptimal) continue;
        ++optimal;
        EXPECT_NEAR(r.info.upper_bound, f.info.upper_bound, Relative(f.info.upper_bound));
        ExpectValidPoint(reduced, r);

        Eigen::VectorXd w = Eigen::VectorXd::Zero(full.miqp.num_variables());
        const HybridMpcIndex& ix = full.index;
        for (int k = 0; k < ix.horizon; ++k) {
          for (int i = 0; i < ix.num_inputs; ++i) {
            w[ix.Input(k, i)] = r.x[reduced.index.Input(k, i)];
          }
          for (int d = 0; d < ix.num_deltas_per_step; ++d) {
            w[ix.Delta(k, d)] = r.x[reduced.index.Delta(k, d)];
          }
          const Eigen::VectorXd next = reduced.PredictedState(k + 1, r.x);
          for (int a = 0; a < ix.num_aux_per_step; ++a) w[ix.Aux(k, a)] = next[a];
        }
        EXPECT_LE(MaxViolation(full.miqp, w), kFeasibilityTolerance);
        EXPECT_NEAR(full.miqp.Objective(w), r.info.upper_bound, Relative(r.info.upper_bound));
      }
    }
  }
  EXPECT_GE(optimal, 8);
  EXPECT_GE(infeasible, 2);  // horizon 3 cannot reach the goal from the start
}

// The lemma needs a terminal equality, a goal outside every closed box and an
// untrapped x0; without any of them the seed's MLD is kept.
TEST(BranchAndBoundR50Test, TrapIsKeptWhenTheLemmaDoesNotApply) {
  r50::InstanceOptions options;
  options.formulation = Formulation::kPaper;
  options.terminal = TerminalKind::kEquality;
  options.seed_box = true;
  HybridMpcSpec spec = r50::BaseSpec(options);
  spec.obstacles = {geometry::Box{Eigen::Vector3d::Constant(40), Eigen::Vector3d::Constant(60)}};
  EXPECT_TRUE(BuildHybridMpcProblem(spec, r50::Start()).paper->trap_eliminated);

  HybridMpcSpec cost = spec;
  cost.terminal = TerminalKind::kCost;
  EXPECT_FALSE(BuildHybridMpcProblem(cost, r50::Start()).paper->trap_eliminated);

  HybridMpcSpec goal_on_face = spec;  // the closed box holds its faces
  goal_on_face.obstacles = {
      geometry::Box{Eigen::Vector3d::Constant(60), Eigen::Vector3d::Constant(80)}};
  EXPECT_FALSE(BuildHybridMpcProblem(goal_on_face, r50::Start()).paper->trap_eliminated);

  HybridMpcSpec start_inside = spec;  // trapped from the start: infeasible, said by the MLD
  start_inside.obstacles = {
      geometry::Box{Eigen::Vector3d::Constant(0), Eigen::Vector3d::Constant(10)}};
  const HybridMpcProblem trapped = BuildHybridMpcProblem(start_inside, r50::Start());
  EXPECT_FALSE(trapped.paper->trap_eliminated);
  const Miqp& q = trapped.miqp;
  BranchAndBound solver(q.num_variables(), q.num_constraints(), q.num_binaries());
  BnbResult result;
  EXPECT_EQ(solver.Solve(q, std::nullopt, &result), BnbStatus::kInfeasible);

  HybridMpcSpec off = spec;
  off.paper()->eliminate_trap = false;
  EXPECT_FALSE(BuildHybridMpcProblem(off, r50::Start()).paper->trap_eliminated);
}

}  // namespace
}  // namespace hmpc::mpc
