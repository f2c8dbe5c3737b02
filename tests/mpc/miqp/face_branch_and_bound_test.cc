#include "hmpc/mpc/miqp/face_branch_and_bound.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hmpc/mpc/flown_path.h"
#include "hmpc/mpc/miqp/branch_and_bound.h"
#include "hmpc/mpc/model.h"
#include "hmpc/mpc/state_limits.h"
#include "hmpc/tools/benchmarks/r50_instances.h"
#include "tests/mpc/miqp/r50_checks.h"
#include "tests/test_utilities/brute_force_miqp.h"

namespace hmpc::mpc {
namespace {

using test::EnumerationResult;
using test::FixedBinarySolver;
using test::MaxViolation;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

using test::ExpectValidPoint;
using test::kFeasibilityTolerance;
using test::Relative;

// The avoid oracle: enumerate one face per group (6^G assignments; impossible
// faces skipped), solving the QP with those face binaries 1 and the others 0.
// This is the MIQP's optimum: a feasible binary assignment has at least one
// face per group, and setting the extra face binaries to 0 only drops rows, so
// some one-face-per-group assignment is at least as good.
EnumerationResult SolveByFaceEnumeration(const HybridMpcProblem& problem) {
  const Miqp& miqp = problem.miqp;
  const int num_groups = static_cast<int>(problem.groups.size());
  std::vector<int> position(static_cast<size_t>(miqp.num_variables()), -1);
  for (int k = 0; k < miqp.num_binaries(); ++k) {
    position[static_cast<size_t>(miqp.binary_indices[static_cast<size_t>(k)])] = k;
  }
  std::vector<std::vector<int>> options(static_cast<size_t>(num_groups));
  for (int g = 0; g < num_groups; ++g) {
    for (int f = 0; f < 6; ++f) {
      const DisjunctionFace& face =
          problem.groups[static_cast<size_t>(g)].faces[static_cast<size_t>(f)];
      if (!face.impossible && miqp.x_upper[face.binary] > 0.5)
        options[static_cast<size_t>(g)].push_back(f);
    }
  }
  FixedBinarySolver solver(miqp);
  EnumerationResult best;
  std::vector<size_t> choice(static_cast<size_t>(num_groups), 0);
  for (const auto& o : options) {
    if (o.empty()) return best;
  }
  while (true) {
    Eigen::VectorXi delta = Eigen::VectorXi::Zero(miqp.num_binaries());
    for (int g = 0; g < num_groups; ++g) {
      const int f = options[static_cast<size_t>(g)][choice[static_cast<size_t>(g)]];
      delta[position[static_cast<size_t>(
          problem.groups[static_cast<size_t>(g)].faces[static_cast<size_t>(f)].binary)]] = 1;
    }
    const EnumerationResult one = solver.Solve(delta);
    Accumulate(one, delta, &best);
    int g = 0;
    for (; g < num_groups; ++g) {
      if (++choice[static_cast<size_t>(g)] < options[static_cast<size_t>(g)].size()) break;
      choice[static_cast<size_t>(g)] = 0;
    }
    if (g == num_groups) break;
  }
  return best;
}

struct Solved {
  BnbResult generic;
  BnbResult face;
  Eigen::VectorXi faces;
};

Solved SolveBoth(const HybridMpcProblem& problem, int max_nodes = 100'000) {
  const Miqp& q = problem.miqp;
  BnbSettings settings;
  settings.max_nodes = max_nodes;
  BranchAndBound generic(q.num_variables(), q.num_constraints(), q.num_binaries(), settings);
  FaceBranchAndBound face(q.num_variables(), q.num_constraints(), q.num_binaries(), settings);
  Solved out;
  generic.Solve(q, std::nullopt, &out.generic);
  face.Solve(problem.disjunctive, std::nullopt, &out.face, &out.faces);
  return out;
}

std::string Describe(const r50::InstanceOptions& o) {
  return "boxes " + std::to_string(o.num_boxes) + ", horizon " + std::to_string(o.horizon) +
         (o.segment_safe ? ", segment-safe" : ", point") + ", seed " + std::to_string(o.seed);
}

// The 3-box, horizon-6 R-50 instance most tests here solve.
r50::InstanceOptions ThreeBoxes(std::uint32_t seed = 1, bool segment_safe = false) {
  r50::InstanceOptions options;
  options.num_boxes = 3;
  options.horizon = 6;
  options.segment_safe = segment_safe;
  options.seed = seed;
  return options;
}

// Small R-50 avoid instances: the face and the generic branch and bound both
// equal the enumeration of every face choice.
TEST(FaceBranchAndBoundTest, MatchesEnumerationOnSmallR50Instances) {
  struct Size {
    int boxes;
    int horizon;
  };
  int branched = 0;
  for (const Size size : {Size{1, 1}, Size{1, 2}, Size{1, 3}, Size{2, 1}, Size{2, 2}, Size{3, 1}}) {
    for (const bool segment_safe : {false, true}) {
      for (std::uint32_t seed = 1; seed <= 2; ++seed) {
        r50::InstanceOptions options;
        options.num_boxes = size.boxes;
        options.horizon = size.horizon;
        options.segment_safe = segment_safe;
        options.seed = seed;
        SCOPED_TRACE(Describe(options));
        const HybridMpcProblem problem = r50::MakeProblem(options);
        const EnumerationResult expected = SolveByFaceEnumeration(problem);
        ASSERT_EQ(expected.qp_failures, 0);
        ASSERT_TRUE(expected.feasible);  // terminal cost: always feasible
        const Solved solved = SolveBoth(problem);
        ASSERT_EQ(solved.face.status, BnbStatus::kOptimal) << solved.face.info.message;
        ASSERT_EQ(solved.generic.status, BnbStatus::kOptimal) << solved.generic.info.message;
        EXPECT_NEAR(solved.face.info.upper_bound, expected.cost, Relative(expected.cost));
        EXPECT_NEAR(solved.generic.info.upper_bound, expected.cost, Relative(expected.cost));
        ExpectValidPoint(problem, solved.face);
        ExpectValidPoint(problem, solved.generic);
        if (solved.face.info.nodes_explored > 1) ++branched;
      }
    }
  }
  EXPECT_GE(branched, 12);  // the boxes are in the way: the search has work to do
}

// Up to 3 boxes and horizon 6: the face branch and bound proves the same
// optimum as the generic one on the big-M MIQP (the reference), in nearly the
// same nodes: the generic search branches on the groups it finds in the rows.
TEST(FaceBranchAndBoundTest, MatchesGenericBranchAndBoundOnR50Instances) {
  struct Size {
    int boxes;
    int horizon;
  };
  for (const Size size : {Size{1, 6}, Size{2, 4}, Size{3, 2}}) {
    for (const bool segment_safe : {false, true}) {
      r50::InstanceOptions options;
      options.num_boxes = size.boxes;
      options.horizon = size.horizon;
      options.segment_safe = segment_safe;
      SCOPED_TRACE(Describe(options));
      const HybridMpcProblem problem = r50::MakeProblem(options);
      const Solved solved = SolveBoth(problem);
      ASSERT_EQ(solved.generic.status, BnbStatus::kOptimal) << solved.generic.info.message;
      ASSERT_EQ(solved.face.status, BnbStatus::kOptimal) << solved.face.info.message;
      EXPECT_NEAR(solved.face.info.upper_bound, solved.generic.info.upper_bound,
                  Relative(solved.generic.info.upper_bound));
      // The generic branch and bound finds the face groups in the big-M rows and
      // branches on them as the face branch and bound does: nearly the same tree
      // (a face that holds within one search's tolerance may not within the
      // other's, which measures it relative to the row's bound).
      EXPECT_EQ(solved.generic.info.binary_groups, static_cast<int>(problem.groups.size()));
      EXPECT_LE(std::abs(solved.face.info.nodes_explored - solved.generic.info.nodes_explored),
                std::max(2, solved.face.info.nodes_explored / 20));
      ExpectValidPoint(problem, solved.face);
      // One face per group, and it holds at the solution.
      ASSERT_EQ(solved.faces.size(), static_cast<Eigen::Index>(problem.groups.size()));
      for (size_t g = 0; g < problem.groups.size(); ++g) {
        const int f = solved.faces[static_cast<Eigen::Index>(g)];
        ASSERT_GE(f, 0);
        for (const HalfSpaceRow& half :
             problem.groups[g].faces[static_cast<size_t>(f)].half_spaces) {
          EXPECT_LE(half.Value(solved.face.x), half.h + kFeasibilityTolerance);
        }
      }
    }
  }
}

// With every face free, the big-M relaxation is nearly
// vacuous. The generic root bound is within 0.1% of the obstacle-free optimum
// (the QP without any box), far below the true optimum, while the face
// relaxation with no face decided is that obstacle-free QP exactly.
TEST(FaceBranchAndBoundTest, BigMRootRelaxationIsNearlyVacuous) {
  const r50::InstanceOptions options = ThreeBoxes();
  const HybridMpcProblem problem = r50::MakeProblem(options);
  const Miqp& q = problem.miqp;

  HybridMpcSpec free_spec = r50::BaseSpec(options);
  const HybridMpcProblem free_problem = BuildHybridMpcProblem(free_spec, r50::Start());
  BranchAndBound free_solver(free_problem.miqp.num_variables(), free_problem.miqp.num_constraints(),
                             0);
  BnbResult free_result;
  ASSERT_EQ(free_solver.Solve(free_problem.miqp, std::nullopt, &free_result), BnbStatus::kOptimal);
  const double free_cost = free_result.info.upper_bound;

  BnbSettings root_only;
  root_only.max_nodes = 1;
  BranchAndBound generic(q.num_variables(), q.num_constraints(), q.num_binaries(), root_only);
  FaceBranchAndBound face_root(q.num_variables(), q.num_constraints(), q.num_binaries(), root_only);
  BnbResult generic_root, face_root_result;
  EXPECT_EQ(generic.Solve(q, std::nullopt, &generic_root), BnbStatus::kLimitNoSolution);
  EXPECT_EQ(face_root.Solve(problem.disjunctive, std::nullopt, &face_root_result),
            BnbStatus::kLimitNoSolution);

  FaceBranchAndBound face(q.num_variables(), q.num_constraints(), q.num_binaries());
  BnbResult optimum;
  ASSERT_EQ(face.Solve(problem.disjunctive, std::nullopt, &optimum), BnbStatus::kOptimal);

  EXPECT_NEAR(face_root_result.info.lower_bound, free_cost, Relative(free_cost));
  EXPECT_LE(generic_root.info.lower_bound, free_cost + Relative(free_cost));
  EXPECT_GE(generic_root.info.lower_bound, free_cost * (1 - 1e-3));
  // The obstacles cost far more than what the big-M root sees.
  EXPECT_GT(optimum.info.upper_bound - free_cost, 10 * (free_cost - generic_root.info.lower_bound));
  RecordProperty("free_cost", std::to_string(free_cost));
  RecordProperty("generic_root_bound", std::to_string(generic_root.info.lower_bound));
  RecordProperty("optimum", std::to_string(optimum.info.upper_bound));
}

// Larger instances (3 boxes, horizon 6): the optimal faces as a hint never add
// nodes; a guide hint (partial: the free path crosses the boxes) and a flipped
// hint change only the work.
TEST(FaceBranchAndBoundTest, HintChangesTheWorkNeverTheAnswer) {
  for (const bool segment_safe : {false, true}) {
    for (std::uint32_t seed = 1; seed <= 3; ++seed) {
      const r50::InstanceOptions options = ThreeBoxes(seed, segment_safe);
      SCOPED_TRACE(Describe(options));
      const HybridMpcProblem problem = r50::MakeProblem(options);
      const Miqp& q = problem.miqp;
      FaceBranchAndBound dut(q.num_variables(), q.num_constraints(), q.num_binaries());
      BnbResult cold, warm, guided, flipped_result;
      ASSERT_EQ(dut.Solve(problem.disjunctive, std::nullopt, &cold), BnbStatus::kOptimal);
      ASSERT_EQ(dut.Solve(problem.disjunctive, cold.delta, &warm), BnbStatus::kOptimal);
      EXPECT_TRUE(warm.info.hint_feasible);
      EXPECT_LE(warm.info.nodes_explored, cold.info.nodes_explored);
      EXPECT_NEAR(warm.info.upper_bound, cold.info.upper_bound, Relative(cold.info.upper_bound));

      const Eigen::VectorXi guide = HintFromGuide(problem, r50::FreePath(r50::BaseSpec(options)));
      ASSERT_EQ(dut.Solve(problem.disjunctive, guide, &guided), BnbStatus::kOptimal);
      EXPECT_NEAR(guided.info.upper_bound, cold.info.upper_bound, Relative(cold.info.upper_bound));

      Eigen::VectorXi flipped = cold.delta;
      for (Eigen::Index k = 0; k < flipped.size(); ++k) flipped[k] = 1 - flipped[k];
      ASSERT_EQ(dut.Solve(problem.disjunctive, flipped, &flipped_result), BnbStatus::kOptimal);
      EXPECT_NEAR(flipped_result.info.upper_bound, cold.info.upper_bound,
                  Relative(cold.info.upper_bound));
    }
  }
}

TEST(FaceBranchAndBoundTest, NodeLimitOneNeverClaimsOptimal) {
  const r50::InstanceOptions options = ThreeBoxes();
  const HybridMpcProblem problem = r50::MakeProblem(options);
  const Miqp& q = problem.miqp;
  FaceBranchAndBound full(q.num_variables(), q.num_constraints(), q.num_binaries());
  BnbResult optimum;
  ASSERT_EQ(full.Solve(problem.disjunctive, std::nullopt, &optimum), BnbStatus::kOptimal);
  ASSERT_GT(optimum.info.nodes_explored, 1);

  BnbSettings settings;
  settings.max_nodes = 1;
  FaceBranchAndBound dut(q.num_variables(), q.num_constraints(), q.num_binaries(), settings);
  BnbResult result;
  EXPECT_EQ(dut.Solve(problem.disjunctive, std::nullopt, &result), BnbStatus::kLimitNoSolution);
  EXPECT_EQ(result.info.gap, kInfinity);
  EXPECT_LE(result.info.lower_bound, optimum.info.upper_bound);
  // Even the optimal full hint gives an incumbent but no proof: the root's
  // bound (the obstacle-free cost) is far below it.
  ASSERT_EQ(dut.Solve(problem.disjunctive, optimum.delta, &result), BnbStatus::kFeasible);
  EXPECT_TRUE(result.info.hint_feasible);
  EXPECT_NEAR(result.info.gap,
              (result.info.upper_bound - result.info.lower_bound) /
                  std::max(1.0, std::abs(result.info.upper_bound)),
              1e-15);
  EXPECT_GT(result.info.gap, 0.0);
  EXPECT_LE(result.info.lower_bound, optimum.info.upper_bound);
}

// A guide whose face assignment is feasible (here: the optimal plan's own
// positions, which clear every box) gives the incumbent before any branching:
// with a node limit of 1 the search stops at the root with the hint's point as
// incumbent, already optimal, and warm-started from there it needs no more
// nodes than cold. Point and segment-safe encodings (the segment-safe hint picks
// the face with the largest margin at both ends of each segment).
TEST(FaceBranchAndBoundTest, FeasibleGuideHintGivesIncumbentBeforeBranching) {
  for (const bool segment_safe : {false, true}) {
    for (std::uint32_t seed = 1; seed <= 4; ++seed) {
      const r50::InstanceOptions options = ThreeBoxes(seed, segment_safe);
      SCOPED_TRACE(Describe(options));
      const HybridMpcProblem problem = r50::MakeProblem(options);
      const Miqp& q = problem.miqp;
      FaceBranchAndBound full(q.num_variables(), q.num_constraints(), q.num_binaries());
      BnbResult cold;
      ASSERT_EQ(full.Solve(problem.disjunctive, std::nullopt, &cold), BnbStatus::kOptimal);
      ASSERT_GT(cold.info.nodes_explored, 1);  // the instance needs branching
      std::vector<Eigen::Vector3d> guide;
      for (int k = 0; k <= options.horizon; ++k) {
        guide.push_back(problem.PredictedState(k, cold.x).head<3>());
      }
      const Eigen::VectorXi hint = HintFromGuide(problem, guide);
      ASSERT_TRUE((hint.array() >= 0).all()) << "the plan clears every box: a full hint";

      BnbSettings settings;
      settings.max_nodes = 1;
      FaceBranchAndBound root_only(q.num_variables(), q.num_constraints(), q.num_binaries(),
                                   settings);
      BnbResult at_root;
      const BnbStatus status = root_only.Solve(problem.disjunctive, hint, &at_root);
      ASSERT_TRUE(HasSolution(status)) << at_root.info.message;
      EXPECT_TRUE(at_root.info.hint_feasible);
      EXPECT_TRUE(at_root.info.incumbent_from_hint);
      EXPECT_LE(at_root.info.nodes_explored, 1);
      EXPECT_NEAR(at_root.info.upper_bound, cold.info.upper_bound, Relative(cold.info.upper_bound));
      ExpectValidPoint(problem, at_root);

      BnbResult warm;
      ASSERT_EQ(full.Solve(problem.disjunctive, hint, &warm), BnbStatus::kOptimal);
      EXPECT_LE(warm.info.nodes_explored, cold.info.nodes_explored);
    }
  }
}

// The anytime record: the trace starts at the root's bound, its incumbents
// never rise and its bounds never fall, the last event holds the final bounds,
// and the first incumbent and the 1% moment are read off it; for cold, warm
// (the optimum as hint) and budgeted solves of random instances.
void ExpectConsistentTrace(const BnbResult& result) {
  const BnbInfo& info = result.info;
  ASSERT_FALSE(info.trace.empty());
  for (std::size_t e = 1; e < info.trace.size(); ++e) {
    EXPECT_LE(info.trace[e].incumbent, info.trace[e - 1].incumbent) << "event " << e;
    EXPECT_GE(info.trace[e].bound, info.trace[e - 1].bound) << "event " << e;
    EXPECT_GE(info.trace[e].qp_solves, info.trace[e - 1].qp_solves) << "event " << e;
    EXPECT_GE(info.trace[e].time_s, info.trace[e - 1].time_s) << "event " << e;
  }
  const BnbTraceEvent& last = info.trace.back();
  EXPECT_EQ(last.qp_solves, info.qp_solves);
  EXPECT_EQ(last.incumbent, info.upper_bound);
  if (HasSolution(result.status)) {
    EXPECT_EQ(last.bound, std::min(info.lower_bound, info.upper_bound));
    ASSERT_GE(info.first_incumbent_qp_solves, 1);
    EXPECT_LE(info.first_incumbent_qp_solves, info.qp_solves);
    EXPECT_GE(info.first_incumbent_objective, info.upper_bound);
    EXPECT_LE(info.first_incumbent_s, info.solve_time_s);
    if (result.status == BnbStatus::kOptimal) {
      ASSERT_GE(info.qp_solves_to_gap_1pct, info.first_incumbent_qp_solves);
      EXPECT_LE(info.qp_solves_to_gap_1pct, info.qp_solves);
    }
  } else {
    EXPECT_EQ(info.first_incumbent_qp_solves, -1);
    EXPECT_EQ(info.first_incumbent_objective, kInfinity);
  }
}

TEST(FaceBranchAndBoundTest, TraceIsMonotoneAndEndsAtTheFinalBounds) {
  for (const bool segment_safe : {false, true}) {
    for (std::uint32_t seed = 1; seed <= 4; ++seed) {
      const r50::InstanceOptions options = ThreeBoxes(seed, segment_safe);
      SCOPED_TRACE(Describe(options));
      const HybridMpcProblem problem = r50::MakeProblem(options);
      const Miqp& q = problem.miqp;
      FaceBranchAndBound dut(q.num_variables(), q.num_constraints(), q.num_binaries());
      BnbResult cold, warm;
      ASSERT_EQ(dut.Solve(problem.disjunctive, std::nullopt, &cold), BnbStatus::kOptimal);
      ExpectConsistentTrace(cold);
      EXPECT_FALSE(cold.info.first_incumbent_from_hint);
      ASSERT_EQ(dut.Solve(problem.disjunctive, cold.delta, &warm), BnbStatus::kOptimal);
      ExpectConsistentTrace(warm);
      EXPECT_TRUE(warm.info.first_incumbent_from_hint);
      EXPECT_NEAR(warm.info.first_incumbent_objective, cold.info.upper_bound,
                  Relative(cold.info.upper_bound));
      for (const int budget : {1, 2, 3, 7}) {
        BnbSettings settings;
        settings.max_qp_solves = budget;
        FaceBranchAndBound limited(q.num_variables(), q.num_constraints(), q.num_binaries(),
                                   settings);
        BnbResult result;
        limited.Solve(problem.disjunctive, std::nullopt, &result);
        SCOPED_TRACE("budget " + std::to_string(budget));
        ExpectConsistentTrace(result);
        EXPECT_LE(result.info.qp_solves, budget);
        EXPECT_LE(result.info.lower_bound, cold.info.upper_bound + Relative(cold.info.upper_bound));
        if (HasSolution(result.status)) ExpectValidPoint(problem, result);
      }
    }
  }
}

// The real-time budget counts every QP. Under it a full hint is the first QP,
// so a feasible one is a plan after one QP; the answer within the budget is
// the hint's point, feasible, and never claimed optimal unless proven.
TEST(FaceBranchAndBoundTest, QpBudgetTriesTheHintFirstAndStopsAtTheBudget) {
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    const r50::InstanceOptions options = ThreeBoxes(seed, /*segment_safe=*/true);
    SCOPED_TRACE(Describe(options));
    const HybridMpcProblem problem = r50::MakeProblem(options);
    const Miqp& q = problem.miqp;
    FaceBranchAndBound full(q.num_variables(), q.num_constraints(), q.num_binaries());
    BnbResult optimum;
    ASSERT_EQ(full.Solve(problem.disjunctive, std::nullopt, &optimum), BnbStatus::kOptimal);
    ASSERT_GT(optimum.info.qp_solves, 2);

    BnbSettings settings;
    settings.max_qp_solves = 1;
    FaceBranchAndBound dut(q.num_variables(), q.num_constraints(), q.num_binaries(), settings);
    BnbResult result;
    ASSERT_EQ(dut.Solve(problem.disjunctive, optimum.delta, &result), BnbStatus::kFeasible);
    EXPECT_EQ(result.info.qp_solves, 1);
    EXPECT_TRUE(result.info.hint_feasible);
    EXPECT_TRUE(result.info.first_incumbent_from_hint);
    EXPECT_EQ(result.info.first_incumbent_qp_solves, 1);
    EXPECT_EQ(result.info.message, "QP limit reached");
    EXPECT_NEAR(result.info.upper_bound, optimum.info.upper_bound,
                Relative(optimum.info.upper_bound));
    ExpectValidPoint(problem, result);

    // Cold, one QP is the root alone: it needs branching, so no plan.
    ASSERT_EQ(dut.Solve(problem.disjunctive, std::nullopt, &result), BnbStatus::kLimitNoSolution);
    EXPECT_EQ(result.info.qp_solves, 1);
    EXPECT_LE(result.info.lower_bound, optimum.info.upper_bound);

    // Unlimited with the same hint: the same optimum, proven.
    BnbResult proven;
    ASSERT_EQ(full.Solve(problem.disjunctive, optimum.delta, &proven), BnbStatus::kOptimal);
    EXPECT_NEAR(proven.info.upper_bound, optimum.info.upper_bound,
                Relative(optimum.info.upper_bound));
  }
}

// The root hint is asked once, at a root that needs branching, with the root's
// relaxed point; its full answer is tried as the incumbent (here the optimum's
// faces: the first incumbent after two QPs, the root's and its own), an answer
// that gives none is followed by one more attempt (the repair), a wrong answer
// only orders the children, and none changes the optimum.
TEST(FaceBranchAndBoundTest, RootHintIsAskedAtTheRootAndTriedAsIncumbent) {
  for (std::uint32_t seed = 1; seed <= 4; ++seed) {
    const r50::InstanceOptions options = ThreeBoxes(seed);
    SCOPED_TRACE(Describe(options));
    const HybridMpcProblem problem = r50::MakeProblem(options);
    const Miqp& q = problem.miqp;
    FaceBranchAndBound dut(q.num_variables(), q.num_constraints(), q.num_binaries());
    BnbResult cold;
    ASSERT_EQ(dut.Solve(problem.disjunctive, std::nullopt, &cold), BnbStatus::kOptimal);
    ASSERT_GT(cold.info.nodes_explored, 1);

    int calls = 0;
    Eigen::VectorXd seen;
    const RootHint optimal = [&](const Eigen::VectorXd& y, int attempt, Eigen::VectorXi* hint) {
      EXPECT_EQ(attempt, calls);
      ++calls;
      seen = y;
      *hint = cold.delta;
      return true;
    };
    BnbResult warm;
    ASSERT_EQ(dut.Solve(problem.disjunctive, std::nullopt, &warm, nullptr, nullptr, &optimal),
              BnbStatus::kOptimal);
    EXPECT_EQ(calls, 1);
    EXPECT_EQ(seen.size(), problem.disjunctive.num_continuous());
    EXPECT_TRUE(warm.info.hint_feasible);
    EXPECT_TRUE(warm.info.first_incumbent_from_hint);
    EXPECT_EQ(warm.info.first_incumbent_qp_solves, 2);
    EXPECT_NEAR(warm.info.upper_bound, cold.info.upper_bound, Relative(cold.info.upper_bound));
    EXPECT_LE(warm.info.nodes_explored, cold.info.nodes_explored);

    Eigen::VectorXi wrong = cold.delta;
    for (Eigen::Index k = 0; k < wrong.size(); ++k) wrong[k] = 1 - wrong[k];
    int wrong_calls = 0;
    const RootHint flipped = [&](const Eigen::VectorXd&, int, Eigen::VectorXi* hint) {
      ++wrong_calls;
      *hint = wrong;
      return true;
    };
    BnbResult other;
    ASSERT_EQ(dut.Solve(problem.disjunctive, std::nullopt, &other, nullptr, nullptr, &flipped),
              BnbStatus::kOptimal);
    EXPECT_NEAR(other.info.upper_bound, cold.info.upper_bound, Relative(cold.info.upper_bound));
    EXPECT_LE(wrong_calls, kRootHintAttempts);
    EXPECT_EQ(wrong_calls == kRootHintAttempts, !other.info.hint_feasible);
    ExpectValidPoint(problem, other);

    // The repair: a first answer without a face for every group is not tried,
    // the second (the optimum's faces) is, and gives the incumbent.
    std::vector<int> attempts;
    const RootHint repaired = [&](const Eigen::VectorXd&, int attempt, Eigen::VectorXi* hint) {
      attempts.push_back(attempt);
      *hint = attempt == 0 ? Eigen::VectorXi::Constant(cold.delta.size(), -1) : cold.delta;
      return true;
    };
    BnbResult second;
    ASSERT_EQ(dut.Solve(problem.disjunctive, std::nullopt, &second, nullptr, nullptr, &repaired),
              BnbStatus::kOptimal);
    EXPECT_EQ(attempts, (std::vector<int>{0, 1}));
    EXPECT_TRUE(second.info.hint_repaired);
    EXPECT_TRUE(second.info.first_incumbent_from_hint);
    EXPECT_EQ(second.info.first_incumbent_qp_solves, 2);
    EXPECT_NEAR(second.info.upper_bound, cold.info.upper_bound, Relative(cold.info.upper_bound));
  }
}

// Under a QP budget the root hint is asked even after a feasible given hint
// gave the incumbent, and its better plan replaces the hint's; unlimited, it is
// not asked once an incumbent exists. The given hint here is feasible and
// worse than the optimum: the optimum's faces with one group moved to another
// face that still gives a plan.
TEST(FaceBranchAndBoundTest, QpBudgetAsksTheRootHintAfterAFeasibleHint) {
  int checked = 0;
  for (std::uint32_t seed = 1; seed <= 8; ++seed) {
    const r50::InstanceOptions options = ThreeBoxes(seed);
    SCOPED_TRACE(Describe(options));
    const HybridMpcProblem problem = r50::MakeProblem(options);
    const Miqp& q = problem.miqp;
    const DisjunctiveQp& d = problem.disjunctive;
    FaceBranchAndBound full(q.num_variables(), q.num_constraints(), q.num_binaries());
    BnbResult optimum;
    ASSERT_EQ(full.Solve(d, std::nullopt, &optimum), BnbStatus::kOptimal);
    if (optimum.info.nodes_explored <= 1) continue;  // the root settles it: no hint is tried

    BnbSettings one_qp;
    one_qp.max_qp_solves = 1;
    FaceBranchAndBound probe(q.num_variables(), q.num_constraints(), q.num_binaries(), one_qp);
    const auto slot = [&](int binary) {
      return static_cast<Eigen::Index>(
          std::lower_bound(d.binary_indices.begin(), d.binary_indices.end(), binary) -
          d.binary_indices.begin());
    };
    // The first single move of the optimum's faces that gives a plan worse than it.
    Eigen::VectorXi worse;
    double worse_cost = 0.0;
    for (std::size_t g = 0; g < d.groups.size() && worse.size() == 0; ++g) {
      for (const DisjunctiveFace& face : d.groups[g].faces) {
        if (!face.possible || optimum.delta[slot(face.binary)] == 1) continue;
        Eigen::VectorXi moved = optimum.delta;
        for (const DisjunctiveFace& other : d.groups[g].faces) moved[slot(other.binary)] = 0;
        moved[slot(face.binary)] = 1;
        BnbResult plan;
        probe.Solve(d, moved, &plan);
        if (HasSolution(plan.status) &&
            plan.info.upper_bound > optimum.info.upper_bound + Relative(optimum.info.upper_bound)) {
          worse = moved;
          worse_cost = plan.info.upper_bound;
          break;
        }
      }
    }
    if (worse.size() == 0) continue;
    ++checked;

    int calls = 0;
    const RootHint best = [&](const Eigen::VectorXd&, int, Eigen::VectorXi* hint) {
      ++calls;
      *hint = optimum.delta;
      return true;
    };
    BnbSettings budget;
    budget.max_qp_solves = 3;  // the hint, the root, the root hint
    FaceBranchAndBound dut(q.num_variables(), q.num_constraints(), q.num_binaries(), budget);
    BnbResult result;
    dut.Solve(d, worse, &result, nullptr, nullptr, &best);
    ASSERT_TRUE(HasSolution(result.status));
    EXPECT_EQ(calls, 1);
    EXPECT_EQ(result.info.first_incumbent_qp_solves, 1);
    EXPECT_TRUE(result.info.first_incumbent_from_hint);
    EXPECT_FALSE(result.info.hint_repaired);
    EXPECT_NEAR(result.info.upper_bound, optimum.info.upper_bound,
                Relative(optimum.info.upper_bound));
    EXPECT_LT(result.info.upper_bound, worse_cost);
    ExpectValidPoint(problem, result);

    calls = 0;
    BnbResult unlimited;
    ASSERT_EQ(full.Solve(d, worse, &unlimited, nullptr, nullptr, &best), BnbStatus::kOptimal);
    EXPECT_EQ(calls, 0);
    EXPECT_NEAR(unlimited.info.upper_bound, optimum.info.upper_bound,
                Relative(optimum.info.upper_bound));
  }
  EXPECT_GE(checked, 2);
}

// A hint is tried only when the root needs branching: without groups (no box,
// or every box out of reach) the root settles the problem in one QP.
TEST(FaceBranchAndBoundTest, HintIsNotSolvedWhenTheRootSettlesTheProblem) {
  r50::InstanceOptions options;
  options.num_boxes = 0;
  options.horizon = 5;
  const HybridMpcProblem problem = r50::MakeProblem(options);
  ASSERT_TRUE(problem.disjunctive.groups.empty());
  const Miqp& q = problem.miqp;
  FaceBranchAndBound dut(q.num_variables(), q.num_constraints(), q.num_binaries());
  BnbResult cold, warm;
  ASSERT_EQ(dut.Solve(problem.disjunctive, std::nullopt, &cold), BnbStatus::kOptimal);
  const Eigen::VectorXi hint = Eigen::VectorXi::Zero(problem.disjunctive.num_binaries());
  ASSERT_EQ(dut.Solve(problem.disjunctive, hint, &warm), BnbStatus::kOptimal);
  EXPECT_EQ(cold.info.qp_solves, 1);
  EXPECT_EQ(warm.info.qp_solves, 1);
  EXPECT_FALSE(cold.info.hint_skipped);
  EXPECT_TRUE(warm.info.hint_skipped);
  EXPECT_FALSE(warm.info.hint_feasible);
  EXPECT_NEAR(warm.info.upper_bound, cold.info.upper_bound, Relative(cold.info.upper_bound));
  ExpectValidPoint(problem, warm);
}

TEST(FaceBranchAndBoundTest, ReportsInfeasible) {
  // Terminal equality in 2 steps: the goal is out of reach, with or without boxes.
  r50::InstanceOptions options;
  options.horizon = 2;
  options.terminal = TerminalKind::kEquality;
  options.seed_box = true;
  const HybridMpcProblem problem = r50::MakeProblem(options);
  const Solved solved = SolveBoth(problem);
  EXPECT_EQ(solved.face.status, BnbStatus::kInfeasible);
  EXPECT_EQ(solved.generic.status, BnbStatus::kInfeasible);
  EXPECT_EQ(solved.face.info.lower_bound, kInfinity);
}

// Path-safe R-50 steps among pillars scattered over a 100 m square: with the
// velocity limits holding along the flown path, a pillar out of reach of
// sample k (p_0 ± v (k + 1) Ts) needs no group at k. Leaving those groups out
// must not change the answer: the same optimum, and the pruned solution keeps
// every pillar of the full problem out (some face of every group holds).
TEST(FaceBranchAndBoundTest, GroupsOutOfReachCanBeLeftOut) {
  const LinearModel model = BuiltinModel("r50");
  const SampleFlow flow(model.A, model.B, 1.0);
  HybridMpcSpec spec;
  spec.model = Discretize(model, 1.0);
  spec.x_goal = Eigen::VectorXd::Zero(14);
  spec.x_goal.head(3) = Eigen::Vector3d(90, 90, 15);
  spec.u_lower = Eigen::VectorXd::Constant(4, -1);
  spec.u_upper = Eigen::VectorXd::Constant(4, 1);
  spec.workspace = geometry::Box{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(100, 100, 30)};
  spec.horizon = 6;
  spec.limits = MakeStateLimits(model.state_names, model.default_limits);
  AvoidEncoding avoid;
  avoid.safety = AvoidSafety::kFlownPath;
  avoid.path = flow.PointMaps(6);
  const Eigen::VectorXd upper = Eigen::VectorXd::Ones(4);
  avoid.path_margins = ComputePathMargins(flow, 6, -upper, upper, spec.limits, {0, 1, 2});
  spec.encoding = avoid;
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(14);
  x0.head(3) = Eigen::Vector3d(10, 10, 15);
  x0[3] = 4.0;  // flying along x at 4 m/s
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> where(12.0, 95.0);
  int pruned_somewhere = 0;
  for (int trial = 0; trial < 6; ++trial) {
    SCOPED_TRACE(testing::Message() << "trial " << trial);
    spec.obstacles.clear();
    while (spec.obstacles.size() < 12) {
      const Eigen::Vector3d c(where(rng), where(rng), 15);
      const geometry::Box box{c - Eigen::Vector3d(2, 2, 20), c + Eigen::Vector3d(2, 2, 20)};
      if (box.Inflated(3.0).ContainsStrictly(x0.head<3>())) continue;
      spec.obstacles.push_back(box);
    }
    HybridMpcSpec reach = spec;
    reach.avoid()->path_speed_bound = Eigen::Vector3d(5, 5, 3);
    const HybridMpcProblem full = BuildHybridMpcProblem(spec, x0);  // with the half-spaces
    const HybridMpcProblem pruned = BuildHybridMpcProblem(reach, x0, false);
    EXPECT_EQ(full.unreachable_groups, 0);
    EXPECT_EQ(static_cast<int>(full.groups.size()),
              static_cast<int>(pruned.groups.size()) + pruned.unreachable_groups);
    pruned_somewhere += pruned.unreachable_groups;
    FaceBranchAndBound dut(
        full.disjunctive.num_continuous(),
        full.disjunctive.base.num_constraints() + full.disjunctive.num_face_rows(),
        full.disjunctive.num_binaries());
    BnbResult a, b;
    ASSERT_EQ(dut.Solve(full.disjunctive, std::nullopt, &a), BnbStatus::kOptimal);
    ASSERT_EQ(dut.Solve(pruned.disjunctive, std::nullopt, &b), BnbStatus::kOptimal);
    EXPECT_NEAR(a.info.upper_bound, b.info.upper_bound, Relative(a.info.upper_bound));
    for (const DisjunctionGroup& group : full.groups) {
      bool some_face = false;
      for (const DisjunctionFace& face : group.faces) {
        bool holds = !face.impossible;
        for (const HalfSpaceRow& half : face.half_spaces) {
          holds = holds && half.Value(b.x) <= half.h + kFeasibilityTolerance;
        }
        some_face = some_face || holds;
      }
      EXPECT_TRUE(some_face) << "box " << group.box << " step " << group.step;
    }
  }
  EXPECT_GT(pruned_somewhere, 6 * 12);  // most (box, step) pairs are out of reach
}

TEST(FaceBranchAndBoundTest, ContractViolationsThrow) {
  r50::InstanceOptions options;
  options.horizon = 2;
  options.seed_box = true;
  options.formulation = Formulation::kPaper;
  const HybridMpcProblem paper = r50::MakeProblem(options);
  const Miqp& q = paper.miqp;
  FaceBranchAndBound dut(q.num_variables(), q.num_constraints(), q.num_binaries());
  BnbResult result;
  EXPECT_THAT(
      [&] {
        dut.Solve(paper.disjunctive, std::nullopt, &result);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("disjunctive form")));

  options.formulation = Formulation::kAvoid;
  HybridMpcProblem avoid = r50::MakeProblem(options);
  EXPECT_THAT(
      [&] {
        dut.Solve(avoid.disjunctive, std::nullopt, nullptr);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("result is null")));
  FaceBranchAndBound sized(avoid.miqp.num_variables(), avoid.miqp.num_constraints(),
                           avoid.miqp.num_binaries());
  DisjunctiveQp short_rows = avoid.disjunctive;
  short_rows.face_big_m.resize(0);
  EXPECT_THAT(
      [&] {
        sized.Solve(short_rows, std::nullopt, &result);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("face_big_m")));
  ASSERT_GT(avoid.disjunctive.num_face_rows(), 0);
  DisjunctiveQp stray_row = avoid.disjunctive;
  stray_row.face_row[0] = stray_row.base.num_constraints();
  EXPECT_THAT(
      [&] {
        sized.Solve(stray_row, std::nullopt, &result);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("bounds base row")));
  DisjunctiveQp bad_sign = avoid.disjunctive;
  bad_sign.face_sign[0] = 0.5;
  EXPECT_THAT(
      [&] {
        sized.Solve(bad_sign, std::nullopt, &result);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("face_sign(0) must be +1 or -1")));
  DisjunctiveQp overlapping = avoid.disjunctive;
  overlapping.binary_indices[0] = overlapping.continuous[0];
  EXPECT_THAT(
      [&] {
        sized.Solve(overlapping, std::nullopt, &result);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("used twice")));
  FaceBranchAndBound tiny(4, 1, 0);
  EXPECT_THAT(
      [&] {
        tiny.Solve(avoid.disjunctive, std::nullopt, &result);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("FaceBranchAndBound")));
}

}  // namespace
}  // namespace hmpc::mpc
