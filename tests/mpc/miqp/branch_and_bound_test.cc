#include "hmpc/mpc/miqp/branch_and_bound.h"

#include <algorithm>
#include <cmath>
#include <iostream>
#include <limits>
#include <random>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hmpc/tools/benchmarks/r50_instances.h"
#include "tests/test_utilities/brute_force_miqp.h"
#include "tests/test_utilities/random_miqp.h"

namespace hmpc::mpc {
namespace {

using test::EnumerationResult;
using test::MakeRandomMiqp;
using test::MaxViolation;
using test::RandomMiqpOptions;
using test::RandomOptions;
using test::SolveByEnumeration;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kCostTolerance = 1e-8;         // the fixtures are well scaled
constexpr double kOracleTolerance = 1e-6;       // relative: both sides solve QPs
constexpr double kFeasibilityTolerance = 1e-5;  // QP primal tolerance 1e-6 times row norms

// minimize ½x² − x + 2δ  subject to  x − 3δ ≤ 0,  δ ∈ {0, 1}.
// The binary has no quadratic cost: H = diag(1, 0) is singular, so this also
// exercises the ε(δ² − δ) regularization.
// Root relaxation: with x = 3δ active, 4.5δ² − δ is least at δ = 1/9, x = 1/3,
// cost −1/18: fractional, so the solver must branch.
// δ = 0 gives x = 0, cost 0; δ = 1 gives x = 1, cost −½ + 2 = 1.5. Optimum: δ = 0.
Miqp MakeTwoLeafMiqp() {
  Miqp p;
  p.H = Eigen::Matrix2d(Eigen::Vector2d(1, 0).asDiagonal());
  p.f = Eigen::Vector2d(-1, 2);
  p.A = Eigen::RowVector2d(1, -3);
  p.lower = Eigen::VectorXd::Constant(1, -kInfinity);
  p.upper = Eigen::VectorXd::Constant(1, 0.0);
  p.x_lower = Eigen::Vector2d(-kInfinity, 0);
  p.x_upper = Eigen::Vector2d(kInfinity, 1);
  p.binary_indices = {1};
  return p;
}

// δ ∈ {0, 1} with 0.3 ≤ δ ≤ 0.7 (as a row), minimize ½x² + δ. The root
// relaxation is feasible (δ = 0.3, cost 0.3), both children are not.
Miqp MakeInfeasibleMiqp() {
  Miqp p;
  p.H = Eigen::Matrix2d(Eigen::Vector2d(1, 0).asDiagonal());
  p.f = Eigen::Vector2d(0, 1);
  p.A = Eigen::RowVector2d(0, 1);
  p.lower = Eigen::VectorXd::Constant(1, 0.3);
  p.upper = Eigen::VectorXd::Constant(1, 0.7);
  p.x_lower = Eigen::Vector2d(-kInfinity, 0);
  p.x_upper = Eigen::Vector2d(kInfinity, 1);
  p.binary_indices = {1};
  return p;
}

BranchAndBound MakeSolverFor(const Miqp& problem, const BnbSettings& settings = {}) {
  return BranchAndBound(problem.num_variables(), problem.num_constraints(), problem.num_binaries(),
                        settings);
}

// Checks status and cost against the oracle, and that the point is what it claims.
void ExpectMatchesOracle(const Miqp& problem, const EnumerationResult& expected,
                         const BnbResult& result) {
  if (!expected.feasible) {
    EXPECT_EQ(result.status, BnbStatus::kInfeasible);
    EXPECT_EQ(result.info.lower_bound, kInfinity);
    return;
  }
  ASSERT_EQ(result.status, BnbStatus::kOptimal) << result.info.message;
  EXPECT_NEAR(result.info.upper_bound, expected.cost,
              kOracleTolerance * std::max(1.0, std::abs(expected.cost)));
  EXPECT_NEAR(problem.Objective(result.x), result.info.upper_bound, kCostTolerance);
  EXPECT_LE(MaxViolation(problem, result.x), kFeasibilityTolerance);
  for (int k = 0; k < problem.num_binaries(); ++k) {
    EXPECT_EQ(result.x[problem.binary_indices[static_cast<size_t>(k)]], result.delta[k]);
  }
  EXPECT_LE(result.info.lower_bound, result.info.upper_bound);
  // Pruning stops at absolute_gap 1e-6 (relative_gap 1e-9 is smaller here).
  EXPECT_LE(result.info.gap, 1e-6 * (1 + 1e-9));
}

TEST(BranchAndBoundTest, SolvesTwoLeafProblem) {
  const Miqp problem = MakeTwoLeafMiqp();
  BranchAndBound dut = MakeSolverFor(problem);
  BnbResult result;
  ASSERT_EQ(dut.Solve(problem, std::nullopt, &result), BnbStatus::kOptimal);
  EXPECT_NEAR(result.info.upper_bound, 0.0, kCostTolerance);
  EXPECT_EQ(result.delta(0), 0);
  EXPECT_NEAR(result.x(0), 0.0, kCostTolerance);
  EXPECT_EQ(result.info.nodes_explored, 3);  // root, then δ = 0 (rounding) and δ = 1
  EXPECT_EQ(result.info.max_depth, 1);
  EXPECT_FALSE(result.info.hint_feasible);
  EXPECT_TRUE(result.info.message.empty());
}

TEST(BranchAndBoundTest, FullHintBecomesFirstIncumbent) {
  const Miqp problem = MakeTwoLeafMiqp();
  BranchAndBound dut = MakeSolverFor(problem);
  BnbResult result;
  // The optimal hint δ = 0: root (cost −1/18 < 0) must still be branched; δ = 1 is pruned.
  ASSERT_EQ(dut.Solve(problem, Eigen::VectorXi::Constant(1, 0), &result), BnbStatus::kOptimal);
  EXPECT_TRUE(result.info.hint_feasible);
  EXPECT_TRUE(result.info.incumbent_from_hint);
  EXPECT_EQ(result.info.incumbent_updates, 1);
  EXPECT_NEAR(result.info.upper_bound, 0.0, kCostTolerance);
  // A worse hint, δ = 1 (cost 1.5): feasible, then improved on.
  ASSERT_EQ(dut.Solve(problem, Eigen::VectorXi::Constant(1, 1), &result), BnbStatus::kOptimal);
  EXPECT_TRUE(result.info.hint_feasible);
  EXPECT_FALSE(result.info.incumbent_from_hint);
  EXPECT_EQ(result.info.incumbent_updates, 2);
  EXPECT_NEAR(result.info.upper_bound, 0.0, kCostTolerance);
}

TEST(BranchAndBoundTest, ReportsInfeasible) {
  const Miqp problem = MakeInfeasibleMiqp();
  BranchAndBound dut = MakeSolverFor(problem);
  BnbResult result;
  ASSERT_EQ(dut.Solve(problem, std::nullopt, &result), BnbStatus::kInfeasible);
  EXPECT_EQ(result.info.nodes_explored, 3);
  EXPECT_EQ(result.info.nodes_infeasible, 2);
  EXPECT_EQ(result.info.upper_bound, kInfinity);
  EXPECT_EQ(result.info.lower_bound, kInfinity);
  EXPECT_EQ(result.info.gap, 0.0);
  EXPECT_FALSE(HasSolution(result.status));
}

TEST(BranchAndBoundTest, BinaryWithoutIntegerValueIsInfeasible) {
  Miqp problem = MakeTwoLeafMiqp();
  problem.x_lower[1] = 0.2;
  problem.x_upper[1] = 0.8;
  BranchAndBound dut = MakeSolverFor(problem);
  BnbResult result;
  EXPECT_EQ(dut.Solve(problem, std::nullopt, &result), BnbStatus::kInfeasible);
  EXPECT_THAT(result.info.message, HasSubstr("no integer value"));
}

TEST(BranchAndBoundTest, ContinuousQpWithoutBinariesIsOneNode) {
  // minimize ½x² − x: x = 1, cost −½.
  Miqp problem;
  problem.H = Eigen::MatrixXd::Identity(1, 1);
  problem.f = Eigen::VectorXd::Constant(1, -1);
  problem.A.resize(0, 1);
  problem.x_lower = Eigen::VectorXd::Constant(1, -kInfinity);
  problem.x_upper = Eigen::VectorXd::Constant(1, kInfinity);
  BranchAndBound dut(1, 0, 0);
  BnbResult result;
  ASSERT_EQ(dut.Solve(problem, std::nullopt, &result), BnbStatus::kOptimal);
  EXPECT_NEAR(result.info.upper_bound, -0.5, kCostTolerance);
  EXPECT_EQ(result.info.nodes_explored, 1);
  // No rows may also come as a 0×0 A (CheckShapes allows it), with a binary fixed.
  problem.H = Eigen::MatrixXd::Identity(2, 2);
  problem.f = Eigen::Vector2d(-1, -1);
  problem.A.resize(0, 0);
  problem.x_lower = Eigen::Vector2d(-kInfinity, 1);
  problem.x_upper = Eigen::Vector2d(kInfinity, 1);
  problem.binary_indices = {1};
  BranchAndBound two(2, 0, 1);
  ASSERT_EQ(two.Solve(problem, std::nullopt, &result), BnbStatus::kOptimal) << result.info.message;
  EXPECT_NEAR(result.info.upper_bound, -1.0, kCostTolerance);  // −½ for x, ½ − 1 for δ = 1
  EXPECT_EQ(result.delta[0], 1);
}

// The oracle: the tree search agrees with enumerating every assignment, on
// 330 random problems of mixed sizes (1 to 8 binaries, and 30 with up to 12),
// feasible and infeasible, with and without binary costs, for both node
// selection rules.
TEST(BranchAndBoundTest, MatchesEnumerationOnRandomProblems) {
  int feasible = 0;
  int infeasible = 0;
  int branched = 0;
  for (std::uint32_t seed = 1; seed <= 330; ++seed) {
    SCOPED_TRACE(testing::Message() << "seed = " << seed);
    const int max_binaries = seed <= 300 ? 8 : 12;
    const Miqp problem = MakeRandomMiqp(seed, RandomOptions(seed, max_binaries));
    const EnumerationResult expected = SolveByEnumeration(problem);
    ASSERT_EQ(expected.qp_failures, 0);
    (expected.feasible ? feasible : infeasible) += 1;
    for (const BnbNodeSelection selection :
         {BnbNodeSelection::kBestBoundAfterDive, BnbNodeSelection::kDepthFirst}) {
      BnbSettings settings;
      settings.node_selection = selection;
      BranchAndBound dut = MakeSolverFor(problem, settings);
      BnbResult result;
      dut.Solve(problem, std::nullopt, &result);
      ExpectMatchesOracle(problem, expected, result);
      if (result.info.nodes_explored > 1) ++branched;
    }
  }
  // The mix is what the test claims it is.
  EXPECT_GE(feasible, 150);
  EXPECT_GE(infeasible, 30);
  EXPECT_GE(branched, 200);
}

// How a random disjunctive problem's groups are written (MakeDisjunctiveMiqp).
enum class GroupForm {
  kAtLeastOne,      // Σ δ ≥ 1: groups
  kExactlyOne,      // Σ δ = 1: groups
  kMemberWithCost,  // as kAtLeastOne, but one member of group 0 costs: group 0 is none
  kTwoSidedRow,     // as kAtLeastOne, but one face row of group 0 has a lower side: none
};

// Two points p, q in the plane (x = (p, q), then the binaries) near random
// targets, with ½‖p − t_p‖² + ½‖q − t_q‖² + ½ w ‖p − q‖², each outside two
// random boxes (one group per point and box, of 4 face binaries, big-M rows
// a·p + M δ ≤ b + M), the points within [−5, 5]². 16 binaries; the groups'
// form as `form` says.
Miqp MakeDisjunctiveMiqp(std::uint32_t seed, GroupForm form) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  constexpr int kPoints = 2, kBoxes = 2, kFaces = 4, kContinuous = 2 * kPoints;
  constexpr int kGroups = kPoints * kBoxes, kBinaries = kGroups * kFaces;
  constexpr double kBigM = 30.0;  // |a·p − b| ≤ 10 + 6 within the bounds
  const int n = kContinuous + kBinaries;
  const int m = kGroups * (kFaces + 1);
  Miqp p;
  const double w = 0.5 + 0.5 * (unit(rng) + 1.0);
  p.H = Eigen::MatrixXd::Zero(n, n);
  p.f = Eigen::VectorXd::Zero(n);
  for (int d = 0; d < 2; ++d) {
    p.H(d, d) = p.H(2 + d, 2 + d) = 1.0 + w;
    p.H(d, 2 + d) = p.H(2 + d, d) = -w;
    p.f[d] = -3.0 * unit(rng);
    p.f[2 + d] = -3.0 * unit(rng);
  }
  p.A = Eigen::MatrixXd::Zero(m, n);
  p.lower = Eigen::VectorXd::Constant(m, -kInfinity);
  p.upper = Eigen::VectorXd::Constant(m, kInfinity);
  p.x_lower = Eigen::VectorXd::Zero(n);
  p.x_upper = Eigen::VectorXd::Ones(n);
  p.x_lower.head(kContinuous).setConstant(-5.0);
  p.x_upper.head(kContinuous).setConstant(5.0);
  for (int i = kContinuous; i < n; ++i) p.binary_indices.push_back(i);
  std::vector<Eigen::Vector2d> centres(kBoxes);
  std::vector<Eigen::Vector2d> halves(kBoxes);
  for (int b = 0; b < kBoxes; ++b) {
    centres[static_cast<size_t>(b)] = Eigen::Vector2d(3.0 * unit(rng), 3.0 * unit(rng));
    halves[static_cast<size_t>(b)] = Eigen::Vector2d(1.0 + 0.8 * unit(rng), 1.0 + 0.8 * unit(rng));
  }
  int row = 0;
  for (int point = 0; point < kPoints; ++point) {
    for (int b = 0; b < kBoxes; ++b) {
      const int g = point * kBoxes + b;
      for (int face = 0; face < kFaces; ++face) {
        // Face (axis d, side s): s·p_d ≥ s·c_d + h_d, i.e. −s·p_d ≤ −(s·c_d + h_d).
        const int d = face / 2;
        const double side = face % 2 == 0 ? 1.0 : -1.0;
        const int binary = kContinuous + g * kFaces + face;
        p.A(row, 2 * point + d) = -side;
        p.A(row, binary) = kBigM;
        p.upper[row] =
            -(side * centres[static_cast<size_t>(b)][d] + halves[static_cast<size_t>(b)][d]) +
            kBigM;
        if (form == GroupForm::kTwoSidedRow && g == 0 && face == 0) p.lower[row] = -100.0;
        ++row;
      }
      for (int face = 0; face < kFaces; ++face) p.A(row, kContinuous + g * kFaces + face) = 1.0;
      p.lower[row] = 1.0;
      p.upper[row] = form == GroupForm::kExactlyOne ? 1.0 : kInfinity;
      ++row;
    }
  }
  if (form == GroupForm::kMemberWithCost) p.f[kContinuous] = 0.25;
  return p;
}

// Group branching (branch_and_bound.h) finds exactly the groups that qualify
// and agrees with enumeration, with and without a hint, in either node order.
TEST(BranchAndBoundTest, GroupBranchingMatchesEnumeration) {
  int branched = 0;
  for (std::uint32_t seed = 1; seed <= 16; ++seed) {
    const auto form = static_cast<GroupForm>(seed % 4);
    SCOPED_TRACE(testing::Message() << "seed = " << seed << ", form " << static_cast<int>(form));
    const Miqp problem = MakeDisjunctiveMiqp(seed, form);
    const EnumerationResult expected = SolveByEnumeration(problem);
    ASSERT_EQ(expected.qp_failures, 0);
    ASSERT_TRUE(expected.feasible);
    const int groups =
        form == GroupForm::kMemberWithCost || form == GroupForm::kTwoSidedRow ? 3 : 4;
    Eigen::VectorXi hint(problem.num_binaries());
    std::mt19937 rng(seed);
    for (int k = 0; k < hint.size(); ++k) hint[k] = static_cast<int>(rng() % 2);
    for (const BnbNodeSelection selection :
         {BnbNodeSelection::kBestBoundAfterDive, BnbNodeSelection::kDepthFirst}) {
      for (const BinaryHint& given : {BinaryHint{}, BinaryHint{hint}, BinaryHint{expected.delta}}) {
        BnbSettings settings;
        settings.node_selection = selection;
        BranchAndBound dut = MakeSolverFor(problem, settings);
        BnbResult result;
        dut.Solve(problem, given, &result);
        ExpectMatchesOracle(problem, expected, result);
        EXPECT_EQ(result.info.binary_groups, groups);
        if (result.info.nodes_explored > 1) ++branched;
      }
    }
  }
  EXPECT_GE(branched, 40);  // most of them branch: the targets sit in boxes
}

// A group's completion is checked against each row as the QP with its
// binaries fixed would hold it, not relative to a bound that still holds the
// big-M: with M = 100 a point 1e-4 beyond a face is not on it (the problem is
// infeasible), and with M = 1e6 the point between two faces is not a solution.
TEST(BranchAndBoundTest, GroupCompletionIsCheckedWithoutTheBigM) {
  // y ∈ [1.0001, 10], δ1 + δ2 ≥ 1, δ1 → y ≤ 1, δ2 → y ≤ −3: infeasible.
  Miqp p;
  p.H = Eigen::Matrix3d(Eigen::Vector3d(2, 0, 0).asDiagonal());
  p.f = Eigen::Vector3d::Zero();
  p.A.resize(3, 3);
  p.A << 0, 1, 1, 1, 100, 0, 1, 0, 100;
  p.lower = Eigen::Vector3d(1, -kInfinity, -kInfinity);
  p.upper = Eigen::Vector3d(kInfinity, 101, 97);
  p.x_lower = Eigen::Vector3d(1.0001, 0, 0);
  p.x_upper = Eigen::Vector3d(10, 1, 1);
  p.binary_indices = {1, 2};
  BranchAndBound dut = MakeSolverFor(p);
  BnbResult result;
  EXPECT_EQ(dut.Solve(p, std::nullopt, &result), BnbStatus::kInfeasible);
  EXPECT_EQ(result.info.binary_groups, 1);

  // minimize (y − 2)² with y ≤ 1 or y ≥ 3 (M = 1e6), y ∈ [−10, 10]: optimum 1.
  constexpr double kBigM = 1e6;
  Miqp q = p;
  q.f = Eigen::Vector3d(-4, 0, 0);
  q.constant = 4.0;
  q.A << 0, 1, 1, 1, kBigM, 0, -1, 0, kBigM;
  q.upper = Eigen::Vector3d(kInfinity, 1 + kBigM, -3 + kBigM);
  q.x_lower[0] = -10;
  BranchAndBound second = MakeSolverFor(q);
  ASSERT_EQ(second.Solve(q, std::nullopt, &result), BnbStatus::kOptimal);
  EXPECT_NEAR(result.info.upper_bound, 1.0, 1e-6);
  EXPECT_LE(MaxViolation(q, result.x), kFeasibilityTolerance);
}

// The seed's step 0 (paper_box, as `hmpc plan` and `hmpc export` build it: the
// trap eliminated; no groups in its MLD): the root's rounding gives the first
// incumbent within 10% of the optimum, the search proves it in at most 30 QP
// solves, and under a 20-node limit the incumbent is as good; with the rounding
// off, the same optimum. On the seed's full MLD (the trap's z rows) the
// rounded point's QP is infeasible: the rounding costs its one QP and changes
// nothing else.
TEST(BranchAndBoundTest, RootRoundingGivesTheSeedsOptimumEarly) {
  for (const bool eliminate_trap : {true, false}) {
    SCOPED_TRACE(eliminate_trap ? "trap eliminated" : "the seed's MLD");
    r50::InstanceOptions options;
    options.formulation = Formulation::kPaper;
    options.terminal = TerminalKind::kEquality;
    options.seed_box = true;
    options.eliminate_trap = eliminate_trap;
    const Miqp problem = r50::MakeProblem(options).miqp;
    BnbSettings off;
    off.root_rounding = false;
    BranchAndBound plain = MakeSolverFor(problem, off);
    BnbResult reference;
    ASSERT_EQ(plain.Solve(problem, std::nullopt, &reference), BnbStatus::kOptimal);
    const double optimum = reference.info.upper_bound;
    EXPECT_GT(reference.info.first_incumbent_objective, 1.1 * optimum);  // the dive's

    BranchAndBound dut = MakeSolverFor(problem);
    BnbResult result;
    ASSERT_EQ(dut.Solve(problem, std::nullopt, &result), BnbStatus::kOptimal);
    EXPECT_EQ(result.info.binary_groups, 0);
    EXPECT_NEAR(result.info.upper_bound, optimum, 1e-9 * optimum);
    EXPECT_EQ(result.info.rounding_attempts, 1);
    if (!eliminate_trap) {
      EXPECT_FALSE(result.info.rounding_incumbent);
      EXPECT_EQ(result.info.qp_solves, reference.info.qp_solves + 1);
      continue;
    }
    EXPECT_TRUE(result.info.rounding_incumbent);
    EXPECT_LE(result.info.first_incumbent_objective, 1.1 * optimum);
    EXPECT_LE(result.info.qp_solves, 30);
    EXPECT_LT(result.info.qp_solves, reference.info.qp_solves);

    BnbSettings limited;
    limited.max_nodes = 20;
    BranchAndBound budget = MakeSolverFor(problem, limited);
    BnbResult early;
    budget.Solve(problem, std::nullopt, &early);
    ASSERT_TRUE(HasSolution(early.status));
    EXPECT_LE(early.info.upper_bound, 1.1 * optimum);
  }
}

// The progress callback sees the search as it goes (counts that never fall, a
// bound below the incumbent) and does not change it.
TEST(BranchAndBoundTest, ProgressReportsTheSearchWithoutChangingIt) {
  int reports = 0;
  for (std::uint32_t seed = 1; seed <= 40; ++seed) {
    SCOPED_TRACE(testing::Message() << "seed = " << seed);
    const Miqp problem = MakeRandomMiqp(seed, RandomOptions(seed, 8));
    BranchAndBound plain = MakeSolverFor(problem, BnbSettings{});
    BnbResult expected;
    plain.Solve(problem, std::nullopt, &expected);

    std::vector<BnbProgress> seen;
    BnbSettings settings;
    settings.progress_interval_s = 1e-12;  // every node
    settings.progress = [&seen](const BnbProgress& progress) {
      seen.push_back(progress);
    };
    BranchAndBound dut = MakeSolverFor(problem, settings);
    BnbResult result;
    dut.Solve(problem, std::nullopt, &result);
    EXPECT_EQ(result.status, expected.status);
    EXPECT_EQ(result.info.nodes_explored, expected.info.nodes_explored);
    EXPECT_EQ(result.info.qp_solves, expected.info.qp_solves);
    if (HasSolution(expected.status)) {
      EXPECT_EQ(result.info.upper_bound, expected.info.upper_bound);
    }
    for (std::size_t i = 0; i < seen.size(); ++i) {
      EXPECT_LE(seen[i].nodes_explored, result.info.nodes_explored);
      EXPECT_LE(seen[i].bound, seen[i].incumbent);
      EXPECT_GE(seen[i].elapsed_s, 0.0);
      if (i == 0) continue;
      EXPECT_GE(seen[i].nodes_explored, seen[i - 1].nodes_explored);
      EXPECT_GE(seen[i].qp_solves, seen[i - 1].qp_solves);
      EXPECT_LE(seen[i].incumbent, seen[i - 1].incumbent);
      EXPECT_GE(seen[i].bound, seen[i - 1].bound);
    }
    reports += static_cast<int>(seen.size());
  }
  EXPECT_GE(reports, 40);  // at least one a solve
}

// A memory limit stops the search as a node limit does, with its incumbent; a
// generous one changes nothing.
TEST(BranchAndBoundTest, MemoryLimitStopsTheSearchCleanly) {
  int stopped = 0;
  for (std::uint32_t seed = 1; seed <= 60; ++seed) {
    SCOPED_TRACE(testing::Message() << "seed = " << seed);
    const Miqp problem = MakeRandomMiqp(seed, RandomOptions(seed, 8));
    BranchAndBound plain = MakeSolverFor(problem, BnbSettings{});
    BnbResult expected;
    plain.Solve(problem, std::nullopt, &expected);

    BnbSettings generous;
    generous.max_search_bytes = std::size_t{1} << 30;
    BranchAndBound roomy = MakeSolverFor(problem, generous);
    BnbResult same;
    roomy.Solve(problem, std::nullopt, &same);
    EXPECT_EQ(same.status, expected.status);
    EXPECT_EQ(same.info.nodes_explored, expected.info.nodes_explored);

    BnbSettings tight;
    tight.max_search_bytes = 1;  // less than one open node
    BranchAndBound cramped = MakeSolverFor(problem, tight);
    BnbResult result;
    cramped.Solve(problem, std::nullopt, &result);
    if (expected.info.nodes_explored <= 1) continue;  // the root decided it
    ++stopped;
    EXPECT_THAT(result.status, testing::AnyOf(BnbStatus::kFeasible, BnbStatus::kLimitNoSolution));
    EXPECT_THAT(result.info.message, HasSubstr("memory limit"));
    EXPECT_LT(result.info.nodes_explored, expected.info.nodes_explored);
    EXPECT_LE(result.info.lower_bound, expected.info.upper_bound + 1e-6);  // still a valid bound
    if (result.status == BnbStatus::kFeasible) {
      EXPECT_GE(result.info.upper_bound, expected.info.upper_bound - 1e-6);
    }
  }
  EXPECT_GE(stopped, 20);
}

// Variables fixed by their bounds (continuous ones at a value, binaries at 0 or 1)
// leave the relaxation QPs; the answer must not change. One solver, sized for
// the largest problem, solves them all in turn, sizes going up and down, cold
// and with the optimum as the hint.
TEST(BranchAndBoundTest, FixedVariablesAndOneSolverForManySizesMatchEnumeration) {
  std::vector<Miqp> problems;
  for (std::uint32_t seed = 1; seed <= 120; ++seed) {
    Miqp problem = MakeRandomMiqp(seed, RandomOptions(seed, 8));
    std::mt19937 rng(seed);
    for (int i = 0; i < problem.num_variables(); ++i) {
      if (rng() % 4 != 0) continue;  // about a quarter fixed
      const bool binary = std::find(problem.binary_indices.begin(), problem.binary_indices.end(),
                                    i) != problem.binary_indices.end();
      double value = binary ? static_cast<double>(rng() % 2) : 0.0;
      if (!binary) {
        const double lo = std::max(problem.x_lower[i], -1.0),
                     up = std::min(problem.x_upper[i], 1.0);
        value = lo <= up ? 0.5 * (lo + up) : problem.x_lower[i];
      }
      problem.x_lower[i] = value;
      problem.x_upper[i] = value;
    }
    problems.push_back(std::move(problem));
  }
  int max_n = 0, max_m = 0, max_b = 0;
  for (const Miqp& p : problems) {
    max_n = std::max(max_n, p.num_variables());
    max_m = std::max(max_m, p.num_constraints());
    max_b = std::max(max_b, p.num_binaries());
  }
  // In turn, sizes going up and down: one solver must not keep a previous size.
  std::vector<size_t> by_size(problems.size());
  for (size_t t = 0; t < by_size.size(); ++t) by_size[t] = t;
  std::stable_sort(by_size.begin(), by_size.end(), [&](size_t a, size_t b) {
    return problems[a].num_variables() < problems[b].num_variables();
  });
  std::vector<size_t> order;  // smallest, largest, second smallest, second largest, ...
  for (size_t lo = 0, hi = by_size.size(); lo < hi;) {
    order.push_back(by_size[lo++]);
    if (lo < hi) order.push_back(by_size[--hi]);
  }
  BranchAndBound dut(max_n, max_m, max_b);
  int feasible = 0, sizes_below_the_maximum = 0, larger_than_the_last = 0;
  for (size_t t = 0; t < order.size(); ++t) {
    const Miqp& problem = problems[order[t]];
    SCOPED_TRACE(testing::Message() << "problem " << order[t]);
    if (t > 0 && problem.num_variables() > problems[order[t - 1]].num_variables()) {
      ++larger_than_the_last;
    }
    const EnumerationResult expected = SolveByEnumeration(problem);
    ASSERT_EQ(expected.qp_failures, 0);
    BnbResult result;
    dut.Solve(problem, std::nullopt, &result);
    ExpectMatchesOracle(problem, expected, result);
    if (!expected.feasible) continue;
    ++feasible;
    if (problem.num_variables() < max_n) ++sizes_below_the_maximum;
    // The optimum as a full hint: the same answer from the hint's incumbent.
    dut.Solve(problem, result.delta, &result);
    ExpectMatchesOracle(problem, expected, result);
  }
  EXPECT_GE(feasible, 50);
  EXPECT_GE(sizes_below_the_maximum, 30);
  EXPECT_GE(larger_than_the_last, 30);
}

// The hint orders children but never changes the branching variable, so the
// optimal assignment as a hint can only shrink the tree, and never changes
// the optimum. Any other hint (partial, random, infeasible) changes only the work.
TEST(BranchAndBoundTest, HintChangesTheWorkNeverTheAnswer) {
  int compared = 0;
  for (std::uint32_t seed = 1; seed <= 120; ++seed) {
    SCOPED_TRACE(testing::Message() << "seed = " << seed);
    const Miqp problem = MakeRandomMiqp(seed, RandomOptions(seed, 8));
    const EnumerationResult optimum = SolveByEnumeration(problem);
    BranchAndBound dut = MakeSolverFor(problem);
    BnbResult cold;
    dut.Solve(problem, std::nullopt, &cold);
    ExpectMatchesOracle(problem, optimum, cold);
    const int nb = problem.num_binaries();
    if (optimum.feasible) {
      BnbResult warm;
      ASSERT_EQ(dut.Solve(problem, optimum.delta, &warm), BnbStatus::kOptimal);
      EXPECT_TRUE(warm.info.hint_feasible);
      EXPECT_LE(warm.info.nodes_explored, cold.info.nodes_explored);
      EXPECT_NEAR(warm.info.upper_bound, cold.info.upper_bound,
                  kOracleTolerance * std::max(1.0, std::abs(cold.info.upper_bound)));
      ++compared;
    }
    // Partial and wrong hints.
    Eigen::VectorXi partial = Eigen::VectorXi::Constant(nb, -1);
    Eigen::VectorXi flipped(nb);
    for (int k = 0; k < nb; ++k) {
      const int value = optimum.feasible ? optimum.delta[k] : static_cast<int>(seed >> k) & 1;
      if (k % 2 == 0) partial[k] = value;
      flipped[k] = 1 - value;
    }
    for (const Eigen::VectorXi& hint : {partial, flipped}) {
      BnbResult hinted;
      dut.Solve(problem, hint, &hinted);
      ExpectMatchesOracle(problem, optimum, hinted);
    }
  }
  EXPECT_GE(compared, 60);
}

// A full hint whose QP is feasible gives the first incumbent and no longer
// orders the children (its leaf is already evaluated), so a depth-first search
// is the cold one with an upper bound from the start and relaxes no node that
// the cold one would not: each node it skips is one whose bound is already beaten.
// Best-bound order has no such guarantee (a weak incumbent lets it expand nodes
// that a lucky cold dive never creates): there the answer is checked, the work
// is counted in the log. Hints are random assignments, feasible but mostly not
// optimal.
TEST(BranchAndBoundTest, FeasibleHintNeverAddsNodesDepthFirst) {
  for (const BnbNodeSelection selection :
       {BnbNodeSelection::kDepthFirst, BnbNodeSelection::kBestBoundAfterDive}) {
    BnbSettings settings;
    settings.node_selection = selection;
    const bool depth_first = selection == BnbNodeSelection::kDepthFirst;
    int compared = 0, suboptimal = 0, more_nodes = 0;
    for (std::uint32_t seed = 1; seed <= 150; ++seed) {
      SCOPED_TRACE(testing::Message() << "seed = " << seed << (depth_first ? ", depth-first" : ""));
      const Miqp problem = MakeRandomMiqp(seed, RandomOptions(seed, 8));
      BranchAndBound dut = MakeSolverFor(problem, settings);
      BnbResult cold;
      dut.Solve(problem, std::nullopt, &cold);
      if (cold.status != BnbStatus::kOptimal) continue;
      const int nb = problem.num_binaries();
      for (std::uint32_t variant = 0; variant < 4; ++variant) {
        Eigen::VectorXi hint(nb);
        for (int k = 0; k < nb; ++k) {
          hint[k] = static_cast<int>(((seed * 2654435761U) >> (k + 3 * variant)) & 1U);
        }
        BnbResult warm;
        ASSERT_EQ(dut.Solve(problem, hint, &warm), BnbStatus::kOptimal);
        EXPECT_NEAR(warm.info.upper_bound, cold.info.upper_bound,
                    kOracleTolerance * std::max(1.0, std::abs(cold.info.upper_bound)));
        if (!warm.info.hint_feasible) continue;
        if (depth_first) {
          EXPECT_LE(warm.info.nodes_explored, cold.info.nodes_explored);
        }
        more_nodes += warm.info.nodes_explored > cold.info.nodes_explored ? 1 : 0;
        ++compared;
        suboptimal += warm.info.incumbent_from_hint ? 0 : 1;
      }
    }
    EXPECT_GE(compared, 40);
    EXPECT_GE(suboptimal, 20);  // the property is not only about optimal hints
    std::cout << (depth_first ? "depth-first" : "best-bound after dive") << ": " << more_nodes
              << " of " << compared << " feasible hints took more nodes than cold\n";
  }
}

// Node limit 1: only the root is relaxed, so a problem that needs branching
// ends at the limit, with an incumbent only if the hint gave one, and a correct
// gap. (With the optimal hint the root itself may be cut off by the hint's
// cost; then the tree is exhausted and kOptimal is right.)
TEST(BranchAndBoundTest, NodeLimitOneNeverClaimsOptimal) {
  int limited = 0;
  int with_incumbent = 0;
  for (std::uint32_t seed = 1; seed <= 150; ++seed) {
    SCOPED_TRACE(testing::Message() << "seed = " << seed);
    const Miqp problem = MakeRandomMiqp(seed, RandomOptions(seed, 8));
    const EnumerationResult optimum = SolveByEnumeration(problem);
    BranchAndBound full = MakeSolverFor(problem);
    BnbResult reference;
    full.Solve(problem, std::nullopt, &reference);
    if (reference.info.nodes_explored <= 1) continue;
    BnbSettings settings;
    settings.max_nodes = 1;
    BranchAndBound dut = MakeSolverFor(problem, settings);
    for (const bool hinted : {false, true}) {
      if (hinted && !optimum.feasible) continue;
      BnbResult result;
      const BnbStatus status =
          dut.Solve(problem, hinted ? BinaryHint(optimum.delta) : std::nullopt, &result);
      EXPECT_EQ(result.info.nodes_explored, 1);
      if (hinted && status == BnbStatus::kOptimal) {
        // The optimal hint's cost cut the root off: the tree really is exhausted.
        EXPECT_EQ(result.info.nodes_pruned_by_bound, 1);
        EXPECT_LE(result.info.gap, 1e-6);
        continue;
      }
      EXPECT_THAT(result.info.message, HasSubstr("node limit"));
      ++limited;
      const BnbInfo& info = result.info;
      if (status == BnbStatus::kFeasible) {
        ++with_incumbent;
        ASSERT_TRUE(optimum.feasible);
        EXPECT_NEAR(problem.Objective(result.x), info.upper_bound, kCostTolerance);
        EXPECT_LE(MaxViolation(problem, result.x), kFeasibilityTolerance);
        EXPECT_GE(info.upper_bound, optimum.cost - kOracleTolerance * std::abs(optimum.cost));
        EXPECT_DOUBLE_EQ(info.gap, (info.upper_bound - info.lower_bound) /
                                       std::max(1.0, std::abs(info.upper_bound)));
      } else {
        ASSERT_EQ(status, BnbStatus::kLimitNoSolution);
        EXPECT_EQ(info.upper_bound, kInfinity);
        EXPECT_EQ(info.gap, kInfinity);
      }
      // The proven bound is a bound: the root relaxation's cost.
      if (optimum.feasible) {
        EXPECT_LE(info.lower_bound, optimum.cost + kCostTolerance);
      }
      EXPECT_GT(info.lower_bound, -kInfinity);
    }
  }
  EXPECT_GE(limited, 50);
  EXPECT_GE(with_incumbent, 20);
}

TEST(BranchAndBoundTest, TimeLimitStopsWithoutSolution) {
  const Miqp problem = MakeTwoLeafMiqp();
  BnbSettings settings;
  settings.time_limit_s = 1e-12;  // already over when the first node is due
  BranchAndBound dut = MakeSolverFor(problem, settings);
  BnbResult result;
  EXPECT_EQ(dut.Solve(problem, std::nullopt, &result), BnbStatus::kLimitNoSolution);
  EXPECT_EQ(result.info.nodes_explored, 0);
  EXPECT_EQ(result.info.lower_bound, -kInfinity);
  EXPECT_THAT(result.info.message, HasSubstr("time limit"));
}

TEST(BranchAndBoundTest, QpIterationLimitIsRelaxationFailure) {
  Miqp problem = MakeRandomMiqp(3, RandomMiqpOptions{});
  BnbSettings settings;
  settings.qp.max_iterations = 1;
  BranchAndBound dut = MakeSolverFor(problem, settings);
  BnbResult result;
  EXPECT_EQ(dut.Solve(problem, std::nullopt, &result), BnbStatus::kRelaxationFailed);
  EXPECT_THAT(result.info.message, HasSubstr("iteration limit"));
  EXPECT_FALSE(HasSolution(result.status));
}

TEST(BranchAndBoundTest, BadValuesAreInvalidInput) {
  BnbResult result;
  {
    Miqp problem = MakeTwoLeafMiqp();
    problem.f[0] = std::numeric_limits<double>::quiet_NaN();
    BranchAndBound dut = MakeSolverFor(problem);
    EXPECT_EQ(dut.Solve(problem, std::nullopt, &result), BnbStatus::kInvalidInput);
    EXPECT_THAT(result.info.message, HasSubstr("Miqp::f"));
  }
  {
    Miqp problem = MakeTwoLeafMiqp();
    problem.H(0, 1) = 0.5;  // H(1, 0) stays 0
    BranchAndBound dut = MakeSolverFor(problem);
    EXPECT_EQ(dut.Solve(problem, std::nullopt, &result), BnbStatus::kInvalidInput);
    EXPECT_THAT(result.info.message, HasSubstr("symmetric"));
  }
  {
    // Singular on the continuous variable: outside the contract, said clearly.
    Miqp problem = MakeTwoLeafMiqp();
    problem.H(0, 0) = 0.0;
    problem.x_lower[0] = -1;
    problem.x_upper[0] = 1;
    BranchAndBound dut = MakeSolverFor(problem);
    EXPECT_EQ(dut.Solve(problem, std::nullopt, &result), BnbStatus::kInvalidInput);
    EXPECT_THAT(result.info.message, HasSubstr("not positive definite"));
  }
  {
    Miqp problem = MakeTwoLeafMiqp();
    problem.lower[0] = 1;
    problem.upper[0] = 0;
    BranchAndBound dut = MakeSolverFor(problem);
    EXPECT_EQ(dut.Solve(problem, std::nullopt, &result), BnbStatus::kInvalidInput);
    EXPECT_FALSE(HasSolution(result.status));
  }
}

TEST(BranchAndBoundTest, ContractViolationsThrow) {
  const Miqp problem = MakeTwoLeafMiqp();
  BranchAndBound dut = MakeSolverFor(problem);
  BnbResult result;
  EXPECT_THAT(
      [&] {
        dut.Solve(problem, std::nullopt, nullptr);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("result is null")));
  EXPECT_THAT(
      [&] {
        dut.Solve(problem, Eigen::VectorXi::Zero(2), &result);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("hint has 2 entries")));
  EXPECT_THAT(
      [&] {
        dut.Solve(problem, Eigen::VectorXi::Constant(1, 2), &result);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("hint[0] = 2")));
  BranchAndBound small(1, 1, 1);
  EXPECT_THAT(
      [&] {
        small.Solve(problem, std::nullopt, &result);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("this BranchAndBound holds")));
  Miqp bad = problem;
  bad.f.resize(3);
  EXPECT_THROW(dut.Solve(bad, std::nullopt, &result), std::invalid_argument);
  EXPECT_THAT(
      [&] {
        BranchAndBound(1, 1, 2);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("max_binaries <= max_variables")));
}

TEST(BranchAndBoundTest, IsDeterministic) {
  const Miqp problem = MakeRandomMiqp(11, RandomOptions(11, 10));
  BranchAndBound a = MakeSolverFor(problem);
  BranchAndBound b = MakeSolverFor(problem);
  BnbResult first, second, again;
  a.Solve(problem, std::nullopt, &first);
  b.Solve(problem, std::nullopt, &second);
  a.Solve(problem, std::nullopt, &again);  // a reused instance
  for (const BnbResult* other : {&second, &again}) {
    EXPECT_EQ(first.status, other->status);
    EXPECT_EQ(first.info.nodes_explored, other->info.nodes_explored);
    EXPECT_EQ(first.info.qp_iterations, other->info.qp_iterations);
    EXPECT_EQ(first.info.upper_bound, other->info.upper_bound);
  }
}

}  // namespace
}  // namespace hmpc::mpc
