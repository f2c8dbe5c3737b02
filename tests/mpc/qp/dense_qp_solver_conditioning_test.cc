// Ill-conditioned QPs: every kSolved must pass an independent KKT check, every
// kInfeasible must carry a valid Farkas certificate, and a result that cannot be
// verified must be kNumericalError, never a wrong status.

#include <algorithm>
#include <cmath>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <Eigen/QR>
#include <gtest/gtest.h>

#include "hmpc/geometry/box.h"
#include "hmpc/mpc/hybrid_mpc_problem.h"
#include "hmpc/mpc/miqp/branch_and_bound.h"
#include "hmpc/mpc/miqp/miqp.h"
#include "hmpc/mpc/mld/obstacle_encoding.h"
#include "hmpc/mpc/model.h"
#include "hmpc/mpc/qp/dense_qp_solver.h"
#include "tests/mpc/qp/qp_test_problems.h"
#include "tests/test_utilities/brute_force_miqp.h"
#include "tests/test_utilities/random_miqp.h"

namespace hmpc::mpc {
namespace {

using testing_qp::IsInfeasibilityCertificate;
using testing_qp::kInf;
using testing_qp::KnownQp;
using testing_qp::MakeKnownQp;
using testing_qp::Random;
using testing_qp::SatisfiesKkt;
using testing_qp::Shape;

constexpr double kKktTolerance = 1e-6;  // = the default primal_tolerance

// Checks one returned status independently of the solver; kNumericalError is
// always acceptable (honest), the other statuses must be provably right.
::testing::AssertionResult IsHonest(const DenseQp& qp, const QpResult& result) {
  switch (result.status) {
    case QpStatus::kSolved:
      return SatisfiesKkt(qp, result, kKktTolerance);
    case QpStatus::kInfeasible:
      return IsInfeasibilityCertificate(qp, result);
    case QpStatus::kNumericalError:
      if (result.info.message.empty()) return ::testing::AssertionFailure() << "no message";
      return ::testing::AssertionSuccess();
    case QpStatus::kNotSolved:
    case QpStatus::kCutoff:
    case QpStatus::kIterationLimit:
    case QpStatus::kTimeLimit:
    case QpStatus::kNonConvex:
    case QpStatus::kInvalidInput:
      break;
  }
  return ::testing::AssertionFailure()
         << "unexpected status " << result.status << ": " << result.info.message;
}

// The B&B engineer's reproducer (.coordination/qp_requests.md): binaries without cost
// get H_ii = 2·1e-10·max(1, M²) with M = 10, next to big-M rows of coefficient 10.
// Enumeration over substituted (well-conditioned) QPs gives the true optimum; the
// branch and bound must either agree or fail honestly (a relaxation failure), never
// report a different "optimal".
TEST(DenseQpSolverConditioningTest, BranchAndBoundReproducerIsCorrectOrFailsHonestly) {
  const Miqp problem = test::MakeRandomMiqp(262, test::RandomOptions(262, 8));
  const test::EnumerationResult expected = test::SolveByEnumeration(problem);
  ASSERT_EQ(expected.qp_failures, 0);
  BnbSettings settings;
  settings.binary_regularization = 1e-10;
  BranchAndBound dut(problem.num_variables(), problem.num_constraints(), problem.num_binaries(),
                     settings);
  BnbResult result;
  const BnbStatus status = dut.Solve(problem, std::nullopt, &result);
  RecordProperty("bnb_status", std::string(ToString(status)));
  if (status == BnbStatus::kRelaxationFailed) {
    EXPECT_FALSE(result.info.message.empty());
    return;
  }
  if (!expected.feasible) {
    EXPECT_EQ(status, BnbStatus::kInfeasible);
    return;
  }
  ASSERT_EQ(status, BnbStatus::kOptimal) << result.info.message;
  EXPECT_NEAR(result.info.upper_bound, expected.cost, 1e-6 * (1.0 + std::abs(expected.cost)));
}

// The reproducer's node QPs one by one: the regularized relaxation with every binary
// free, fixed at 0 or fixed at 1 (all 3^8 nodes, each warm-started from the previous
// result as a depth-first search would), with and without a cutoff. Each status is
// checked independently; at the leaves (all binaries fixed, where the regularization
// ε(δ² − δ) vanishes) a kSolved cost and a kInfeasible must agree with the
// substituted QP of the enumeration oracle.
TEST(DenseQpSolverConditioningTest, ReproducerNodeQpsAreHonest) {
  const Miqp problem = test::MakeRandomMiqp(262, test::RandomOptions(262, 8));
  const int n = problem.num_variables();
  const int m = problem.num_constraints();
  const int nb = problem.num_binaries();
  DenseQp qp{problem.H,     problem.f,       problem.A,      problem.lower,
             problem.upper, problem.x_lower, problem.x_upper};
  for (const int i : problem.binary_indices) {
    const double big_m = m > 0 ? problem.A.col(i).cwiseAbs().maxCoeff() : 0.0;
    const double epsilon = 1e-10 * std::max(1.0, big_m * big_m);
    if (problem.H(i, i) < 2.0 * epsilon) {
      qp.H(i, i) += 2.0 * epsilon;
      qp.f(i) -= epsilon;
    }
  }
  const test::EnumerationResult optimum = test::SolveByEnumeration(problem);
  const double cutoff = optimum.feasible ? optimum.cost - problem.constant : kInf;
  test::FixedBinarySolver oracle(problem);
  DenseQpSolver dut(n, m);
  QpResult result;
  WorkingSet warm;
  int num_codes = 1;
  for (int k = 0; k < nb; ++k) num_codes *= 3;
  int wrong = 0;
  int numerical_errors = 0;
  for (int use_cutoff = 0; use_cutoff <= 1; ++use_cutoff) {
    for (int code = 0; code < num_codes; ++code) {
      Eigen::VectorXi delta(nb);
      bool leaf = true;
      for (int k = 0, c = code; k < nb; ++k, c /= 3) {
        const int i = problem.binary_indices[static_cast<size_t>(k)];
        // c % 3: 0 free in [0, 1], 1 fixed at 1, 2 fixed at 0.
        qp.x_lower(i) = c % 3 == 1 ? 1.0 : 0.0;
        qp.x_upper(i) = c % 3 == 2 ? 0.0 : 1.0;
        delta(k) = c % 3 == 1 ? 1 : 0;
        leaf = leaf && c % 3 != 0;
      }
      QpSolveOptions options;
      if (use_cutoff) options.cutoff = cutoff;
      dut.Solve(qp, warm, options, &result);
      SCOPED_TRACE(::testing::Message() << "node code " << code << ", cutoff " << use_cutoff);
      if (result.status == QpStatus::kCutoff) {
        // The claim is "optimum >= cutoff": a leaf must then cost at least the optimum.
        if (leaf) {
          const test::EnumerationResult truth = oracle.Solve(delta);
          if (truth.feasible && truth.cost < optimum.cost - 1e-6 * (1.0 + std::abs(optimum.cost))) {
            ADD_FAILURE() << "wrong cutoff: the leaf costs " << truth.cost;
            ++wrong;
          }
        }
      } else {
        const ::testing::AssertionResult honest = IsHonest(qp, result);
        EXPECT_TRUE(honest);
        if (!honest) ++wrong;
        if (result.status == QpStatus::kNumericalError) ++numerical_errors;
        if (leaf &&
            (result.status == QpStatus::kSolved || result.status == QpStatus::kInfeasible)) {
          const test::EnumerationResult truth = oracle.Solve(delta);
          EXPECT_EQ(truth.feasible, result.status == QpStatus::kSolved);
          if (truth.feasible && result.status == QpStatus::kSolved) {
            // Both points hold the rows only within primal_tolerance (1 + |bound|), so
            // the costs may differ by that times the multipliers' 1-norm.
            double largest_bound = 1.0;
            for (int i = 0; i < m; ++i) {
              for (const double b : {qp.lower(i), qp.upper(i)}) {
                if (std::isfinite(b)) largest_bound = std::max(largest_bound, std::abs(b));
              }
            }
            const double multipliers =
                result.row_multipliers.lpNorm<1>() + result.bound_multipliers.lpNorm<1>();
            EXPECT_NEAR(result.objective + problem.constant, truth.cost,
                        1e-6 * (1.0 + std::abs(truth.cost)) +
                            2.0 * kKktTolerance * (1.0 + largest_bound) * multipliers);
          }
        }
      }
      if (result.status == QpStatus::kSolved || result.status == QpStatus::kCutoff) {
        warm = result.working_set;
      } else {
        warm.Clear();
      }
    }
  }
  EXPECT_EQ(wrong, 0);
  RecordProperty("numerical_errors", numerical_errors);
}

// H = Q diag(λ) Qᵀ with λ log-spaced over [1/κ, 1], κ = condition number.
Eigen::MatrixXd IllConditionedHessian(Random* rng, int n, double condition_number) {
  const Eigen::HouseholderQR<Eigen::MatrixXd> qr(rng->Matrix(n, n));
  const Eigen::MatrixXd Q = qr.householderQ();
  Eigen::VectorXd lambda(n);
  for (int i = 0; i < n; ++i) {
    const double t = n > 1 ? static_cast<double>(i) / (n - 1) : 0.0;
    lambda(i) = std::pow(condition_number, -t);
  }
  Eigen::MatrixXd H = Q * lambda.asDiagonal() * Q.transpose();
  return 0.5 * (H + H.transpose());
}

// Random QPs with a known optimum and cond(H) in 1e8..1e12, feasible (f is built from
// the KKT conditions at x*) and infeasible (a row beyond what a combination of the
// finite sides allows, as in dense_qp_solver_test.cc). Every answer must be honest,
// and a feasible problem must never be called infeasible.
TEST(DenseQpSolverConditioningTest, IllConditionedRandomQpsGetHonestAnswers) {
  DenseQpSolver dut(30, 61);
  QpResult result;
  int solved = 0;
  int infeasible = 0;
  int numerical_errors = 0;
  for (int seed = 1; seed <= 300; ++seed) {
    SCOPED_TRACE(::testing::Message() << "seed = " << seed);
    Random rng(seed + 70'000);
    Shape shape;
    shape.n = rng.Int(2, 30);
    shape.m = rng.Int(1, 60);
    shape.p_equality = 0.05;
    shape.p_duplicate = 0.05;
    KnownQp base = MakeKnownQp(seed + 80'000, shape);
    DenseQp& qp = base.qp;
    const double kappa = std::pow(10.0, rng.Uniform(8.0, 12.0));
    // Keep the KKT point: f = -H x* - Aᵀy - z with the old H's gradient term replaced.
    const Eigen::VectorXd old_grad = qp.H * base.x_star;
    qp.H = IllConditionedHessian(&rng, shape.n, kappa);
    qp.f += old_grad - qp.H * base.x_star;
    const bool make_infeasible = seed % 3 == 0;
    if (make_infeasible) {
      const int n = shape.n;
      const int m = shape.m;
      Eigen::RowVectorXd combination = Eigen::RowVectorXd::Zero(n);
      double highest = 0.0;
      for (int i = 0; i < m; ++i) {
        if (!std::isfinite(qp.lower(i)) || !std::isfinite(qp.upper(i)) || !rng.Chance(0.5)) {
          continue;
        }
        const double c = rng.Uniform(-2.0, 2.0);
        combination += c * qp.A.row(i);
        highest += c > 0 ? c * qp.upper(i) : c * qp.lower(i);
      }
      qp.A.conservativeResize(m + 1, n);
      qp.A.row(m) = combination;
      qp.lower.conservativeResize(m + 1);
      qp.upper.conservativeResize(m + 1);
      qp.lower(m) = highest + rng.Uniform(0.1, 1.0);
      qp.upper(m) = kInf;
    }
    dut.Solve(qp, {}, &result);
    EXPECT_TRUE(IsHonest(qp, result));
    if (!make_infeasible) {
      EXPECT_NE(result.status, QpStatus::kInfeasible);
    }
    solved += result.status == QpStatus::kSolved ? 1 : 0;
    infeasible += result.status == QpStatus::kInfeasible ? 1 : 0;
    numerical_errors += result.status == QpStatus::kNumericalError ? 1 : 0;
  }
  // Most of them are still solved: the verification must not reject good answers.
  EXPECT_GT(solved + infeasible, 200);
  RecordProperty("solved", solved);
  RecordProperty("infeasible", infeasible);
  RecordProperty("numerical_errors", numerical_errors);
}

// scenarios/paper_box.yaml, step 0 (the seed's Section V query): the R-50 at horizon 4
// with the seed's MLD (big-M coefficients up to ~1e5) and the terminal equality. Built
// here from the mpc library as tools/query/query.cc MakeSpec() does, without the scenario
// loader.
HybridMpcProblem MakePaperBoxProblem() {
  HybridMpcSpec spec;
  spec.model = Discretize(BuiltinModel("r50"), 1.0);
  const int nx = spec.model.num_states();
  Eigen::VectorXd x0(nx);
  x0 << 5, 5, 5, 4, 0.001, 0, -0.0145, 0.0001, 0, 0, 0, 0, 0, 0;
  spec.x_goal.resize(nx);
  spec.x_goal << 80, 80, 80, 1, 0.001, 0, -0.0145, 0.0001, 0, 0, 0, 0, 0, 0;
  spec.u_lower = Eigen::VectorXd::Constant(4, -30.0);
  spec.u_upper = Eigen::VectorXd::Constant(4, 30.0);
  spec.workspace.min_W = Eigen::Vector3d::Constant(-200.0);
  spec.workspace.max_W = Eigen::Vector3d::Constant(300.0);
  geometry::Box box;
  box.min_W = Eigen::Vector3d::Constant(40.0 - 1e-4);  // the query's solver margin
  box.max_W = Eigen::Vector3d::Constant(60.0 + 1e-4);
  spec.obstacles = {box};
  spec.horizon = 4;
  spec.terminal = TerminalKind::kEquality;
  PaperEncoding paper;
  paper.state_bounds = ReachableStateBounds(spec.model, x0, spec.u_lower, spec.u_upper,
                                            spec.horizon, spec.workspace);
  paper.enforce_state_bounds = false;
  paper.eliminate_trap = false;  // the seed's MLD with its trap rows, as the failure had it
  spec.encoding = paper;
  return BuildHybridMpcProblem(spec, x0);
}

// The node relaxation of paper_box step 0 that failed with "an infeasibility claim was
// rejected: ... support 0": with δ = x43 fixed at 0, the big-M pair of rows 304 and
// 305 (c x - M x43 <= 0 and -c x - M x43 <= 0, M ~ 1e5) forces c x = 0. Row 304 is
// active; row 305 is then violated only by the roundoff of M x43 (~1e-6) and is linearly
// dependent on the working set (row 304 and the fixed bound of x43) with no blocking
// inequality, so Goldfarb-Idnani's test called it infeasible, and its Farkas vector
// (λ = 1 on 305, 1 on 304, 2M on the bound) has support value exactly 0: the row is
// implied, not infeasible. The solver must set it aside and finish with kSolved.
TEST(DenseQpSolverConditioningTest, ImpliedBigMRowIsNotInfeasible) {
  const HybridMpcProblem problem = MakePaperBoxProblem();
  const Miqp& miqp = problem.miqp;
  ASSERT_EQ(miqp.num_variables(), 100);
  DenseQp qp{miqp.H, miqp.f, miqp.A, miqp.lower, miqp.upper, miqp.x_lower, miqp.x_upper};
  // The branch and bound's relaxation (BnbSettings::binary_regularization = 1e-6).
  for (const int i : miqp.binary_indices) {
    const double big_m = qp.A.col(i).cwiseAbs().maxCoeff();
    const double epsilon = 1e-6 * std::max(1.0, big_m * big_m);
    if (miqp.H(i, i) < 2.0 * epsilon) {
      qp.H(i, i) += 2.0 * epsilon;
      qp.f(i) -= epsilon;
    }
  }
  // The failing node's fixings (variable index, value); the other binaries are free.
  const std::vector<std::pair<int, double>> fixed = {
      {16, 0.0}, {17, 1.0}, {18, 0.0}, {19, 1.0}, {20, 0.0}, {21, 1.0}, {22, 0.0},
      {26, 1.0}, {29, 0.0}, {32, 1.0}, {33, 1.0}, {36, 0.0}, {43, 0.0}};
  for (const auto& [i, value] : fixed) {
    qp.x_lower(i) = value;
    qp.x_upper(i) = value;
  }
  DenseQpSolver dut(qp.num_variables(), qp.num_constraints());
  QpResult result;
  ASSERT_EQ(dut.Solve(qp, WorkingSet{}, &result), QpStatus::kSolved) << result.info.message;
  EXPECT_TRUE(SatisfiesKkt(qp, result, kKktTolerance));
}

// The whole step-0 MIQP of paper_box: the branch and bound reaches a proven optimum.
TEST(DenseQpSolverConditioningTest, PaperBoxStepZeroIsOptimal) {
  const HybridMpcProblem problem = MakePaperBoxProblem();
  const Miqp& miqp = problem.miqp;
  BranchAndBound dut(miqp.num_variables(), miqp.num_constraints(), miqp.num_binaries());
  BnbResult result;
  EXPECT_EQ(dut.Solve(miqp, std::nullopt, &result), BnbStatus::kOptimal) << result.info.message;
}

}  // namespace
}  // namespace hmpc::mpc
