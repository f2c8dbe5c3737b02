#include "hmpc/mpc/qp/dense_qp_solver.h"

#include <cmath>
#include <limits>
#include <stdexcept>

#include <Eigen/Core>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/mpc/qp/qp_test_problems.h"

namespace hmpc::mpc {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;
using testing_qp::IsInfeasibilityCertificate;
using testing_qp::kInf;
using testing_qp::KnownQp;
using testing_qp::MakeKnownQp;
using testing_qp::Random;
using testing_qp::SatisfiesKkt;
using testing_qp::Shape;

constexpr double kTolerance = 1e-7;     // the fixtures are well scaled
constexpr double kKktTolerance = 1e-6;  // = the default primal_tolerance
constexpr double kXTolerance = 1e-5;    // random H have condition numbers up to ~1e4

DenseQp MakeQp(const Eigen::MatrixXd& H, const Eigen::VectorXd& f, const Eigen::MatrixXd& A,
               const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
               const Eigen::VectorXd& x_lower, const Eigen::VectorXd& x_upper) {
  return DenseQp{H, f, A, lower, upper, x_lower, x_upper};
}

Eigen::VectorXd Vec(std::initializer_list<double> values) {
  Eigen::VectorXd v(static_cast<Eigen::Index>(values.size()));
  int i = 0;
  for (double value : values) v(i++) = value;
  return v;
}

Eigen::VectorXd Free(int n, double sign) {
  return Eigen::VectorXd::Constant(n, sign * kInf);
}

// minimize ½(x₀² + x₁²) - x₀ - x₁ subject to x₀ + x₁ <= 1.
// Unconstrained optimum (1, 1) violates the row; on x₀ + x₁ = 1 symmetry gives
// x = (½, ½), and H x + f + aᵀy = 0 gives -½ + y = 0, y = ½ (upper side: y >= 0).
// Objective ¼ - 1 = -¾.
TEST(DenseQpSolverTest, SolvesOneActiveRow) {
  const DenseQp qp =
      MakeQp(Eigen::MatrixXd::Identity(2, 2), Vec({-1, -1}), Eigen::RowVector2d(1, 1), Vec({-kInf}),
             Vec({1}), Free(2, -1), Free(2, 1));
  DenseQpSolver dut(2, 1);
  QpResult result;
  ASSERT_EQ(dut.Solve(qp, {}, &result), QpStatus::kSolved);
  EXPECT_NEAR(result.x(0), 0.5, kTolerance);
  EXPECT_NEAR(result.x(1), 0.5, kTolerance);
  EXPECT_NEAR(result.row_multipliers(0), 0.5, kTolerance);
  EXPECT_NEAR(result.objective, -0.75, kTolerance);
  EXPECT_EQ(result.working_set.rows[0], ActiveSide::kUpper);
  EXPECT_EQ(result.info.working_set_size, 1);
  EXPECT_TRUE(result.info.message.empty());
}

// minimize ½‖x‖² + 3x₀ subject to 0 <= x₀ <= 2, x₁ = 4 (a fixed bound), and the
// row 1 <= x₀ - x₁ (so x₀ >= 5, beyond x₀'s upper bound: infeasible? no: the
// row is a lower side 1 <= x₀ - x₁ = x₀ - 4 → x₀ >= 5 > 2: infeasible).
// Certificate: y_row = -1 (lower side), z₀ = +1 (upper bound of x₀), z₁ = -1:
// -1·(x₀ - x₁) + x₀ - x₁... the solver may find any valid one; it is checked.
TEST(DenseQpSolverTest, ReportsInfeasibleBoundsAndRowWithCertificate) {
  const DenseQp qp = MakeQp(Eigen::MatrixXd::Identity(2, 2), Vec({3, 0}), Eigen::RowVector2d(1, -1),
                            Vec({1}), Vec({kInf}), Vec({0, 4}), Vec({2, 4}));
  DenseQpSolver dut(2, 1);
  QpResult result;
  ASSERT_EQ(dut.Solve(qp, {}, &result), QpStatus::kInfeasible);
  EXPECT_TRUE(IsInfeasibilityCertificate(qp, result));
  EXPECT_FALSE(result.info.message.empty());
}

// minimize ½x² subject to 1 <= x (bound) and x + 0·... : with the bound active
// at its lower side x = 1, z = -(H x + f) = -1 (lower side: z <= 0). Objective ½.
TEST(DenseQpSolverTest, SolvesActiveLowerBound) {
  const DenseQp qp = MakeQp(Eigen::MatrixXd::Identity(1, 1), Vec({0}), Eigen::MatrixXd(0, 1),
                            Eigen::VectorXd(0), Eigen::VectorXd(0), Vec({1}), Vec({3}));
  DenseQpSolver dut(1, 0);
  QpResult result;
  ASSERT_EQ(dut.Solve(qp, {}, &result), QpStatus::kSolved);
  EXPECT_NEAR(result.x(0), 1.0, kTolerance);
  EXPECT_NEAR(result.bound_multipliers(0), -1.0, kTolerance);
  EXPECT_NEAR(result.objective, 0.5, kTolerance);
  EXPECT_EQ(result.working_set.bounds[0], ActiveSide::kLower);
}

// minimize ½‖x‖² - x₀ subject to x₀ + x₁ = 2, duplicated twice, 2x₀ + 2x₁ <= 4
// (a multiple), and a zero row with 0 in [-1, 1]. On x₀ + x₁ = 2: minimize
// ½(x₀² + (2 - x₀)²) - x₀ → 2x₀ - 2 - 1 = 0 → x₀ = 1.5, x₁ = 0.5, objective
// ½(2.25 + 0.25) - 1.5 = -0.25.
TEST(DenseQpSolverTest, SolvesDuplicatedEqualitiesAndZeroRow) {
  Eigen::MatrixXd A(4, 2);
  A << 1, 1, 1, 1, 2, 2, 0, 0;
  const DenseQp qp = MakeQp(Eigen::MatrixXd::Identity(2, 2), Vec({-1, 0}), A,
                            Vec({2, 2, -kInf, -1}), Vec({2, 2, 4, 1}), Free(2, -1), Free(2, 1));
  DenseQpSolver dut(2, 4);
  QpResult result;
  ASSERT_EQ(dut.Solve(qp, {}, &result), QpStatus::kSolved);
  EXPECT_NEAR(result.x(0), 1.5, kTolerance);
  EXPECT_NEAR(result.x(1), 0.5, kTolerance);
  EXPECT_NEAR(result.objective, -0.25, kTolerance);
  EXPECT_TRUE(SatisfiesKkt(qp, result, kKktTolerance));
}

// A zero row with 0 outside [lower, upper] (1 <= 0·x) is infeasible whatever x;
// the certificate is y = -1 on that row: Aᵀy = 0 and support -1·1 < 0.
TEST(DenseQpSolverTest, ZeroRowOutsideItsBoundsIsInfeasible) {
  const DenseQp qp = MakeQp(Eigen::MatrixXd::Identity(2, 2), Vec({1, 1}), Eigen::RowVector2d(0, 0),
                            Vec({1}), Vec({2}), Free(2, -1), Free(2, 1));
  DenseQpSolver dut(2, 1);
  QpResult result;
  ASSERT_EQ(dut.Solve(qp, {}, &result), QpStatus::kInfeasible);
  EXPECT_TRUE(IsInfeasibilityCertificate(qp, result));
  EXPECT_NEAR(result.row_multipliers(0), -1.0, kTolerance);
}

// Inconsistent equalities x₀ + x₁ = 1 and x₀ + x₁ = 2: y = (1, -1) proves it.
TEST(DenseQpSolverTest, InconsistentEqualitiesAreInfeasible) {
  Eigen::MatrixXd A(2, 2);
  A << 1, 1, 1, 1;
  const DenseQp qp = MakeQp(Eigen::MatrixXd::Identity(2, 2), Vec({0, 0}), A, Vec({1, 2}),
                            Vec({1, 2}), Free(2, -1), Free(2, 1));
  DenseQpSolver dut(2, 2);
  QpResult result;
  ASSERT_EQ(dut.Solve(qp, {}, &result), QpStatus::kInfeasible);
  EXPECT_TRUE(IsInfeasibilityCertificate(qp, result));
}

// minimize ½‖x‖² - 10·1ᵀx over the box [0, 1]³ with the rows x₀ + x₁ + x₂ <= 3 and
// x₀ - x₁ = 0: every bound's upper side, the row, and the equality are active
// at x = (1, 1, 1) (five active constraints for three variables).
TEST(DenseQpSolverTest, SolvesMoreActiveConstraintsThanVariables) {
  Eigen::MatrixXd A(2, 3);
  A << 1, 1, 1, 1, -1, 0;
  const DenseQp qp = MakeQp(Eigen::MatrixXd::Identity(3, 3), Vec({-10, -10, -10}), A,
                            Vec({-kInf, 0}), Vec({3, 0}), Vec({0, 0, 0}), Vec({1, 1, 1}));
  DenseQpSolver dut(3, 2);
  QpResult result;
  ASSERT_EQ(dut.Solve(qp, {}, &result), QpStatus::kSolved);
  EXPECT_TRUE(result.x.isApprox(Vec({1, 1, 1}), kTolerance));
  EXPECT_NEAR(result.objective, 1.5 - 30.0, kTolerance);
  EXPECT_TRUE(SatisfiesKkt(qp, result, kKktTolerance));
}

Shape RandomShape(Random& rng, int index) {
  Shape shape;
  shape.n = rng.Int(1, 30);
  shape.m = rng.Int(0, 60);
  switch (index % 5) {
    case 0:  // generic
      break;
    case 1:  // heavily active, degenerate multipliers
      shape.p_active = 0.8;
      shape.p_zero_multiplier = 0.5;
      shape.p_bound = 0.9;
      break;
    case 2:  // duplicated and zero rows
      shape.p_duplicate = 0.3;
      shape.p_zero_row = 0.1;
      break;
    case 3:  // many equalities
      shape.p_equality = 0.3;
      shape.m = rng.Int(0, shape.n + 5);
      break;
    case 4:  // everything at once, ill-conditioned H
      shape.p_active = 0.6;
      shape.p_duplicate = 0.2;
      shape.p_zero_row = 0.05;
      shape.p_equality = 0.15;
      shape.hessian_shift = 1e-3;
      break;
  }
  return shape;
}

// The oracle: 600 random QPs with a known optimum, of mixed sizes and degeneracy.
TEST(DenseQpSolverTest, MatchesKnownOptimumAndKktOnRandomProblems) {
  Random shapes(2024);
  DenseQpSolver dut(30, 60);
  QpResult result;
  int degenerate_active = 0;
  for (int seed = 1; seed <= 600; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed = " << seed);
    const KnownQp problem = MakeKnownQp(seed, RandomShape(shapes, seed));
    const QpStatus status = dut.Solve(problem.qp, {}, &result);
    ASSERT_EQ(status, QpStatus::kSolved) << result.info.message;
    EXPECT_TRUE(SatisfiesKkt(problem.qp, result, kKktTolerance));
    const double scale = 1.0 + problem.x_star.lpNorm<Eigen::Infinity>();
    EXPECT_LE((result.x - problem.x_star).lpNorm<Eigen::Infinity>(), kXTolerance * scale);
    if (result.info.working_set_size == problem.qp.num_variables()) ++degenerate_active;
  }
  EXPECT_GT(degenerate_active, 10);  // the suite does reach fully determined vertices
}

// Feasible by construction (bounds around a point), random f: only KKT is known.
TEST(DenseQpSolverTest, SatisfiesKktOnRandomGenericProblems) {
  DenseQpSolver dut(40, 100);
  QpResult result;
  for (int seed = 1; seed <= 200; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed = " << seed);
    Random rng(seed + 10'000);
    const int n = rng.Int(1, 40);
    const int m = rng.Int(0, 100);
    const Eigen::MatrixXd B = rng.Matrix(n, n);
    const Eigen::VectorXd center = rng.Vector(n);
    DenseQp qp;
    qp.H = B * B.transpose() + 0.05 * Eigen::MatrixXd::Identity(n, n);
    qp.f = rng.Vector(n, 20.0);
    qp.A = rng.Matrix(m, n);
    const Eigen::VectorXd ac = qp.A * center;
    qp.lower = ac - Eigen::VectorXd::Constant(m, 0.5);
    qp.upper = ac + Eigen::VectorXd::Constant(m, 0.5);
    for (int i = 0; i < m; ++i) {
      if (rng.Chance(0.3)) qp.lower(i) = -kInf;
    }
    qp.x_lower = center - Eigen::VectorXd::Constant(n, 1.0);
    qp.x_upper = center + Eigen::VectorXd::Constant(n, 1.0);
    ASSERT_EQ(dut.Solve(qp, {}, &result), QpStatus::kSolved) << result.info.message;
    EXPECT_TRUE(SatisfiesKkt(qp, result, kKktTolerance));
  }
}

// Infeasible by construction: a new row is a combination Σ cᵢ aᵢ of rows with
// finite bounds, and its lower bound exceeds the largest value that combination
// can take on their intersection.
TEST(DenseQpSolverTest, ReportsRandomInfeasibleProblemsWithCertificates) {
  DenseQpSolver dut(20, 41);
  QpResult result;
  for (int seed = 1; seed <= 200; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed = " << seed);
    Random rng(seed + 20'000);
    const int n = rng.Int(1, 20);
    const int m = rng.Int(1, 40);
    Shape shape;
    shape.n = n;
    shape.m = m;
    shape.p_bound = 0.7;
    KnownQp base = MakeKnownQp(seed + 30'000, shape);
    DenseQp& qp = base.qp;
    Eigen::RowVectorXd combination = Eigen::RowVectorXd::Zero(n);
    double highest = 0.0;
    int used = 0;
    for (int i = 0; i < m; ++i) {
      if (!std::isfinite(qp.lower(i)) || !std::isfinite(qp.upper(i)) || !rng.Chance(0.5)) continue;
      const double c = rng.Uniform(-2.0, 2.0);
      combination += c * qp.A.row(i);
      highest += c > 0 ? c * qp.upper(i) : c * qp.lower(i);
      ++used;
    }
    for (int j = 0; j < n; ++j) {
      if (!std::isfinite(qp.x_lower(j)) || !std::isfinite(qp.x_upper(j))) continue;
      const double c = rng.Uniform(-2.0, 2.0);
      combination(j) += c;
      highest += c > 0 ? c * qp.x_upper(j) : c * qp.x_lower(j);
      ++used;
    }
    if (used == 0) {  // a zero row out of its bounds
      highest = 0.0;
    }
    qp.A.conservativeResize(m + 1, n);
    qp.A.row(m) = combination;
    qp.lower.conservativeResize(m + 1);
    qp.upper.conservativeResize(m + 1);
    qp.lower(m) = highest + rng.Uniform(0.1, 1.0);
    qp.upper(m) = rng.Chance(0.5) ? kInf : qp.lower(m) + 1.0;
    ASSERT_EQ(dut.Solve(qp, {}, &result), QpStatus::kInfeasible) << result.info.message;
    EXPECT_TRUE(IsInfeasibilityCertificate(qp, result));
  }
}

// Warm start after one bound tightened across the optimum (a binary fixed, in the
// branch and bound): same solution as a cold start, in fewer iterations overall.
TEST(DenseQpSolverTest, WarmStartAfterTightenedBoundMatchesColdStart) {
  DenseQpSolver cold_solver(30, 60);
  DenseQpSolver warm_solver(30, 60);
  QpResult parent, cold, warm;
  int cold_iterations = 0;
  int warm_iterations = 0;
  int compared = 0;
  for (int seed = 1; seed <= 200; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed = " << seed);
    Shape shape;
    shape.n = 5 + seed % 26;
    shape.m = 2 * shape.n;
    shape.p_bound = 1.0;
    shape.p_equality = 0.0;  // equality rows would make most fixings infeasible
    KnownQp problem = MakeKnownQp(seed + 40'000, shape);
    ASSERT_EQ(warm_solver.Solve(problem.qp, {}, &parent), QpStatus::kSolved);
    // Fix the first variable strictly inside its bounds to a value away from x*.
    int j = -1;
    for (int k = 0; k < shape.n && j < 0; ++k) {
      if (parent.working_set.bounds[k] == ActiveSide::kInactive &&
          std::isfinite(problem.qp.x_lower(k)) && std::isfinite(problem.qp.x_upper(k))) {
        j = k;
      }
    }
    if (j < 0) continue;
    const double value = parent.x(j) - 0.2 * (parent.x(j) - problem.qp.x_lower(j));
    problem.qp.x_lower(j) = value;
    problem.qp.x_upper(j) = value;
    const QpStatus cold_status = cold_solver.Solve(problem.qp, {}, &cold);
    const QpStatus warm_status = warm_solver.Solve(problem.qp, parent.working_set, &warm);
    ASSERT_EQ(warm_status, cold_status);
    if (cold_status != QpStatus::kSolved) continue;
    ++compared;
    EXPECT_TRUE(SatisfiesKkt(problem.qp, warm, kKktTolerance));
    EXPECT_LE((warm.x - cold.x).lpNorm<Eigen::Infinity>(), kXTolerance * (1 + cold.x.norm()));
    EXPECT_NEAR(warm.objective, cold.objective, 1e-6 * (1 + std::abs(cold.objective)));
    EXPECT_TRUE(warm.info.factorization_reused);
    cold_iterations += cold.info.iterations;
    warm_iterations += warm.info.iterations;
  }
  EXPECT_GT(compared, 100);
  EXPECT_LT(warm_iterations, cold_iterations / 2);
}

// The same for a single known instance: the warm start needs strictly fewer iterations.
TEST(DenseQpSolverTest, WarmStartTakesFewerIterationsOnOneInstance) {
  Shape shape;
  shape.n = 20;
  shape.m = 40;
  shape.p_bound = 1.0;
  shape.p_active = 0.6;
  shape.p_equality = 0.0;
  KnownQp problem = MakeKnownQp(7, shape);
  DenseQpSolver dut(20, 40);
  QpResult parent, cold, warm;
  ASSERT_EQ(dut.Solve(problem.qp, {}, &parent), QpStatus::kSolved);
  int j = 0;
  while (parent.working_set.bounds[j] != ActiveSide::kInactive) ++j;
  problem.qp.x_upper(j) = problem.qp.x_lower(j) =
      parent.x(j) - 0.2 * (parent.x(j) - problem.qp.x_lower(j));
  ASSERT_EQ(dut.Solve(problem.qp, {}, &cold), QpStatus::kSolved);
  ASSERT_EQ(dut.Solve(problem.qp, parent.working_set, &warm), QpStatus::kSolved);
  EXPECT_LT(warm.info.iterations, cold.info.iterations);
  EXPECT_TRUE(warm.x.isApprox(cold.x, kXTolerance));
}

// Members of a warm start that make no sense are dropped, not trusted: a side that is
// infinite, duplicated rows (linearly dependent), and everything active at once.
TEST(DenseQpSolverTest, DropsInconsistentWarmStartMembers) {
  Shape shape;
  shape.n = 8;
  shape.m = 20;
  shape.p_duplicate = 0.4;
  shape.p_zero_row = 0.1;
  DenseQpSolver dut(8, 20);
  QpResult cold, warm;
  for (int seed = 1; seed <= 50; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed = " << seed);
    const KnownQp problem = MakeKnownQp(seed + 50'000, shape);
    ASSERT_EQ(dut.Solve(problem.qp, {}, &cold), QpStatus::kSolved);
    WorkingSet everything;
    everything.rows.assign(20, ActiveSide::kUpper);
    everything.bounds.assign(8, ActiveSide::kLower);
    ASSERT_EQ(dut.Solve(problem.qp, everything, &warm), QpStatus::kSolved);
    EXPECT_GT(warm.info.warm_start_dropped, 0);
    EXPECT_TRUE(SatisfiesKkt(problem.qp, warm, kKktTolerance));
    EXPECT_TRUE(warm.x.isApprox(cold.x, kXTolerance));
  }
}

// Cutoff: the dual objective is a lower bound, so a cutoff above the optimum never
// prunes, and one below always does, with a reported bound between the two.
TEST(DenseQpSolverTest, CutoffPrunesExactlyTheProblemsAboveIt) {
  DenseQpSolver dut(30, 60);
  QpResult reference, result;
  Random shapes(99);
  for (int seed = 1; seed <= 200; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed = " << seed);
    const KnownQp problem = MakeKnownQp(seed + 60'000, RandomShape(shapes, seed));
    ASSERT_EQ(dut.Solve(problem.qp, {}, &reference), QpStatus::kSolved);
    const double optimum = reference.objective;
    const double margin = 1e-6 * (1.0 + std::abs(optimum));
    QpSolveOptions options;
    options.cutoff = optimum + margin;
    ASSERT_EQ(dut.Solve(problem.qp, {}, options, &result), QpStatus::kSolved);
    EXPECT_NEAR(result.objective, optimum, margin);
    options.cutoff = optimum - margin;
    ASSERT_EQ(dut.Solve(problem.qp, {}, options, &result), QpStatus::kCutoff);
    EXPECT_GE(result.objective, options.cutoff);
    EXPECT_LE(result.objective, optimum + margin);
    EXPECT_TRUE(result.info.message.empty());
    // A cutoff far below the optimum stops before the end.
    options.cutoff = -kInf;
    ASSERT_EQ(dut.Solve(problem.qp, {}, options, &result), QpStatus::kCutoff);
  }
}

TEST(DenseQpSolverTest, ReusesTheFactorizationWhenHIsUnchanged) {
  KnownQp problem = MakeKnownQp(3, Shape{});
  DenseQpSolver dut(5, 5);
  QpResult result;
  ASSERT_EQ(dut.Solve(problem.qp, {}, &result), QpStatus::kSolved);
  EXPECT_FALSE(result.info.factorization_reused);
  problem.qp.f *= 2.0;
  ASSERT_EQ(dut.Solve(problem.qp, {}, &result), QpStatus::kSolved);
  EXPECT_TRUE(result.info.factorization_reused);
  QpSolveOptions promise;
  promise.matrices_unchanged = true;
  ASSERT_EQ(dut.Solve(problem.qp, {}, promise, &result), QpStatus::kSolved);
  EXPECT_TRUE(result.info.factorization_reused);
  problem.qp.H(0, 0) += 1.0;
  ASSERT_EQ(dut.Solve(problem.qp, {}, &result), QpStatus::kSolved);
  EXPECT_FALSE(result.info.factorization_reused);
  EXPECT_TRUE(SatisfiesKkt(problem.qp, result, kKktTolerance));
}

// --- Each status. ---

TEST(DenseQpSolverTest, DefaultResultIsNotSolved) {
  const QpResult result;
  EXPECT_EQ(result.status, QpStatus::kNotSolved);
  EXPECT_FALSE(HasSolution(result.status));
}

TEST(DenseQpSolverTest, StopsAtIterationLimit) {
  Shape shape;
  shape.n = 10;
  shape.m = 20;
  shape.p_active = 0.8;
  const KnownQp problem = MakeKnownQp(3, shape);
  DenseQpSolver reference(10, 20);
  QpResult solved;
  ASSERT_EQ(reference.Solve(problem.qp, {}, &solved), QpStatus::kSolved);
  ASSERT_GT(solved.info.iterations, 2);
  QpSettings settings;
  settings.max_iterations = 2;
  DenseQpSolver dut(10, 20, settings);
  QpResult result;
  ASSERT_EQ(dut.Solve(problem.qp, {}, &result), QpStatus::kIterationLimit);
  EXPECT_THAT(result.info.message, HasSubstr("max_iterations = 2"));
  EXPECT_EQ(result.info.iterations, 2);
  EXPECT_LE(result.objective, solved.objective + kTolerance);  // still a lower bound
  // Its working set is a valid warm start that finishes the job.
  QpResult resumed;
  ASSERT_EQ(reference.Solve(problem.qp, result.working_set, &resumed), QpStatus::kSolved);
  EXPECT_TRUE(resumed.x.isApprox(solved.x, kXTolerance));
}

TEST(DenseQpSolverTest, StopsAtTimeLimit) {
  QpSettings settings;
  settings.time_limit_s = 1e-300;  // elapsed time is always larger once the solver runs
  DenseQpSolver dut(1, 0, settings);
  const DenseQp qp = MakeQp(Eigen::MatrixXd::Identity(1, 1), Vec({0}), Eigen::MatrixXd(0, 1),
                            Eigen::VectorXd(0), Eigen::VectorXd(0), Vec({1}), Vec({3}));
  QpResult result;
  ASSERT_EQ(dut.Solve(qp, {}, &result), QpStatus::kTimeLimit);
  EXPECT_THAT(result.info.message, HasSubstr("time_limit_s"));
}

TEST(DenseQpSolverTest, StopsAtTheSoonerOfTheTwoTimeLimits) {
  const DenseQp qp = MakeQp(Eigen::MatrixXd::Identity(1, 1), Vec({0}), Eigen::MatrixXd(0, 1),
                            Eigen::VectorXd(0), Eigen::VectorXd(0), Vec({1}), Vec({3}));
  QpSolveOptions options;
  options.time_limit_s = 1e-300;  // the call's limit alone
  DenseQpSolver dut(1, 0);
  QpResult result;
  ASSERT_EQ(dut.Solve(qp, {}, options, &result), QpStatus::kTimeLimit);
  EXPECT_THAT(result.info.message, HasSubstr("QpSolveOptions::time_limit_s"));
  QpSettings settings;
  settings.time_limit_s = 1e-300;  // the settings' sooner than the call's
  options.time_limit_s = 1e6;
  DenseQpSolver both(1, 0, settings);
  ASSERT_EQ(both.Solve(qp, {}, options, &result), QpStatus::kTimeLimit);
  options.time_limit_s = 1e6;  // a generous call's limit alone: solved
  ASSERT_EQ(dut.Solve(qp, {}, options, &result), QpStatus::kSolved);
  options.time_limit_s = -1.0;
  EXPECT_EQ(dut.Solve(qp, {}, options, &result), QpStatus::kInvalidInput);
}

TEST(DenseQpSolverTest, RejectsIndefiniteHessian) {
  Eigen::MatrixXd H(2, 2);
  H << 1, 2, 2, 1;  // eigenvalues 3 and -1
  const DenseQp qp = MakeQp(H, Vec({0, 0}), Eigen::MatrixXd(0, 2), Eigen::VectorXd(0),
                            Eigen::VectorXd(0), Free(2, -1), Free(2, 1));
  DenseQpSolver dut(2, 0);
  QpResult result;
  EXPECT_EQ(dut.Solve(qp, {}, &result), QpStatus::kNonConvex);
  EXPECT_THAT(result.info.message, HasSubstr("positive definite"));
  // Positive semidefinite is not enough either.
  DenseQp semidefinite = qp;
  semidefinite.H << 1, 1, 1, 1;
  EXPECT_EQ(dut.Solve(semidefinite, {}, &result), QpStatus::kNonConvex);
}

// H = 1e-300 and f = 1e300 are finite, but x = -f/H overflows.
TEST(DenseQpSolverTest, ReportsOverflowAsNumericalError) {
  QpSettings settings;
  settings.hessian_pivot_tolerance = 0.0;
  DenseQpSolver dut(1, 0, settings);
  const DenseQp qp =
      MakeQp(Eigen::MatrixXd::Constant(1, 1, 1e-300), Vec({1e300}), Eigen::MatrixXd(0, 1),
             Eigen::VectorXd(0), Eigen::VectorXd(0), Free(1, -1), Free(1, 1));
  QpResult result;
  EXPECT_EQ(dut.Solve(qp, {}, &result), QpStatus::kNumericalError);
  EXPECT_FALSE(result.info.message.empty());
}

TEST(DenseQpSolverTest, ReportsBadValuesAsInvalidInput) {
  const DenseQp good =
      MakeQp(Eigen::MatrixXd::Identity(2, 2), Vec({-1, -1}), Eigen::RowVector2d(1, 1), Vec({-kInf}),
             Vec({1}), Free(2, -1), Free(2, 1));
  DenseQpSolver dut(2, 1);
  QpResult result;
  const double nan = std::numeric_limits<double>::quiet_NaN();
  {
    DenseQp qp = good;
    qp.H(0, 1) = nan;
    EXPECT_EQ(dut.Solve(qp, {}, &result), QpStatus::kInvalidInput);
    EXPECT_THAT(result.info.message, HasSubstr("H(0, 1)"));
  }
  {
    DenseQp qp = good;
    qp.f(1) = kInf;
    EXPECT_EQ(dut.Solve(qp, {}, &result), QpStatus::kInvalidInput);
    EXPECT_THAT(result.info.message, HasSubstr("f(1)"));
  }
  {
    DenseQp qp = good;
    qp.A(0, 0) = nan;
    EXPECT_EQ(dut.Solve(qp, {}, &result), QpStatus::kInvalidInput);
  }
  {
    DenseQp qp = good;
    qp.lower(0) = 2.0;  // > upper
    EXPECT_EQ(dut.Solve(qp, {}, &result), QpStatus::kInvalidInput);
    EXPECT_THAT(result.info.message, HasSubstr("lower(0)"));
  }
  {
    DenseQp qp = good;
    qp.x_upper(1) = nan;
    EXPECT_EQ(dut.Solve(qp, {}, &result), QpStatus::kInvalidInput);
    EXPECT_THAT(result.info.message, HasSubstr("x_upper(1)"));
  }
  {
    DenseQp qp = good;
    qp.x_lower(0) = kInf;
    EXPECT_EQ(dut.Solve(qp, {}, &result), QpStatus::kInvalidInput);
  }
  {
    QpSolveOptions options;
    options.cutoff = nan;
    EXPECT_EQ(dut.Solve(good, {}, options, &result), QpStatus::kInvalidInput);
    EXPECT_THAT(result.info.message, HasSubstr("cutoff"));
  }
  // And the solver still works afterwards.
  EXPECT_EQ(dut.Solve(good, {}, &result), QpStatus::kSolved);
  {
    // With H and A promised unchanged (checked by the solve above), f and the
    // bounds are still checked.
    QpSolveOptions promise;
    promise.matrices_unchanged = true;
    DenseQp qp = good;
    qp.f(0) = nan;
    EXPECT_EQ(dut.Solve(qp, {}, promise, &result), QpStatus::kInvalidInput);
    EXPECT_THAT(result.info.message, HasSubstr("f(0)"));
    qp = good;
    qp.x_upper(0) = -kInf;
    EXPECT_EQ(dut.Solve(qp, {}, promise, &result), QpStatus::kInvalidInput);
    EXPECT_THAT(result.info.message, HasSubstr("x_upper(0)"));
    EXPECT_EQ(FindVectorDataError(good), std::nullopt);
  }
}

TEST(DenseQpSolverTest, ThrowsOnWrongShapes) {
  const DenseQp good =
      MakeQp(Eigen::MatrixXd::Identity(2, 2), Vec({-1, -1}), Eigen::RowVector2d(1, 1), Vec({-kInf}),
             Vec({1}), Free(2, -1), Free(2, 1));
  DenseQpSolver dut(2, 1);
  QpResult result;
  DenseQp bad = good;
  bad.upper.resize(2);
  EXPECT_THAT(
      [&] {
        dut.Solve(bad, {}, &result);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("DenseQp::upper")));
  bad = good;
  bad.H.resize(3, 3);
  EXPECT_THROW(dut.Solve(bad, {}, &result), std::invalid_argument);
  WorkingSet wrong;
  wrong.rows.assign(3, ActiveSide::kInactive);
  EXPECT_THAT(
      [&] {
        dut.Solve(good, wrong, &result);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("warm_start.rows")));
  EXPECT_THROW(dut.Solve(good, {}, nullptr), std::invalid_argument);
  DenseQpSolver small(1, 1);
  EXPECT_THAT(
      [&] {
        small.Solve(good, {}, &result);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("sized for 1")));
}

TEST(DenseQpSolverTest, ConstructorRejectsNegativeSizes) {
  EXPECT_THROW(DenseQpSolver(-1, 0), std::invalid_argument);
  EXPECT_THROW(DenseQpSolver(0, -1), std::invalid_argument);
}

// A problem with no variables: each row is 0 ∈ [lower, upper] or infeasible.
TEST(DenseQpSolverTest, HandlesEmptyProblems) {
  DenseQpSolver dut(0, 1);
  QpResult result;
  DenseQp qp{Eigen::MatrixXd(0, 0), Eigen::VectorXd(0), Eigen::MatrixXd(1, 0), Vec({-1}), Vec({1}),
             Eigen::VectorXd(0),    Eigen::VectorXd(0)};
  EXPECT_EQ(dut.Solve(qp, {}, &result), QpStatus::kSolved);
  EXPECT_EQ(result.objective, 0.0);
  qp.lower(0) = 0.5;
  EXPECT_EQ(dut.Solve(qp, {}, &result), QpStatus::kInfeasible);
  EXPECT_TRUE(IsInfeasibilityCertificate(qp, result));
}

TEST(QpStatusTest, NamesEveryStatus) {
  EXPECT_EQ(ToString(QpStatus::kNotSolved), "not solved");
  EXPECT_EQ(ToString(QpStatus::kSolved), "solved");
  EXPECT_EQ(ToString(QpStatus::kInfeasible), "infeasible");
  EXPECT_EQ(ToString(QpStatus::kCutoff), "cutoff");
  EXPECT_EQ(ToString(QpStatus::kIterationLimit), "iteration limit");
  EXPECT_EQ(ToString(QpStatus::kTimeLimit), "time limit");
  EXPECT_EQ(ToString(QpStatus::kNonConvex), "non-convex");
  EXPECT_EQ(ToString(QpStatus::kNumericalError), "numerical error");
  EXPECT_EQ(ToString(QpStatus::kInvalidInput), "invalid input");
  EXPECT_EQ(::testing::PrintToString(QpStatus::kCutoff), "cutoff");
  EXPECT_TRUE(HasSolution(QpStatus::kSolved));
  EXPECT_FALSE(HasSolution(QpStatus::kCutoff));
}

}  // namespace
}  // namespace hmpc::mpc
