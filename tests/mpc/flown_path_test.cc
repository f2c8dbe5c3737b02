#include "hmpc/mpc/flown_path.h"

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hmpc/mpc/model.h"
#include "hmpc/mpc/state_limits.h"

namespace hmpc::mpc {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kInf = std::numeric_limits<double>::infinity();

// Three double integrators: x = (p_x, p_y, p_z, v_x, v_y, v_z), u = accelerations.
// Over a sample, p(τ) = p + v τ + u τ²/2 and v(τ) = v + u τ.
SampleFlow DoubleIntegrators(double Ts) {
  Eigen::MatrixXd A = Eigen::MatrixXd::Zero(6, 6);
  A.topRightCorner(3, 3).setIdentity();
  Eigen::MatrixXd B = Eigen::MatrixXd::Zero(6, 3);
  B.bottomRows(3).setIdentity();
  return SampleFlow(A, B, Ts);
}

StateLimits VelocityLimits(double L) {
  StateLimits limits;
  limits.bound = Eigen::VectorXd::Constant(6, kInf);
  limits.bound.tail(3).setConstant(L);
  return limits;
}

SampleFlow R50Flow() {
  const LinearModel model = BuiltinModel("r50");
  return SampleFlow(model.A, model.B, 1.0);
}

StateLimits R50Limits() {
  const LinearModel model = BuiltinModel("r50");
  return MakeStateLimits(model.state_names, model.default_limits);
}

TEST(SampleFlowTest, TheWholeSampleIsTheZeroOrderHoldModel) {
  const LinearModel model = BuiltinModel("r50");
  const SampleFlow dut(model.A, model.B, 1.0);
  Eigen::MatrixXd Phi, Gamma;
  dut.Transition(1.0, &Phi, &Gamma);
  const auto [Ad, Bd] = DiscretizeZoh(model.A, model.B, 1.0);
  EXPECT_LT((Phi - Ad).cwiseAbs().maxCoeff(), 1e-12);
  EXPECT_LT((Gamma - Bd).cwiseAbs().maxCoeff(), 1e-12);
  const PathPointMaps maps = dut.PointMaps(4);
  ASSERT_EQ(maps.points, 4);
  EXPECT_LT((maps.Phi.back() - Ad).cwiseAbs().maxCoeff(), 1e-12);
  // Held input: flying 0.3 s then 0.45 s is flying 0.75 s.
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::VectorXd x(14), u(4);
  for (Eigen::Index i = 0; i < 14; ++i) x[i] = 0.1 * unit(rng);
  for (Eigen::Index i = 0; i < 4; ++i) u[i] = 0.01 * unit(rng);
  const Eigen::VectorXd direct = dut.State(x, u, 0.75);
  const Eigen::VectorXd composed = dut.State(dut.State(x, u, 0.3), u, 0.45);
  EXPECT_LT((direct - composed).cwiseAbs().maxCoeff(), 1e-10 * (1.0 + direct.norm()));
}

TEST(SampleFlowTest, DoubleIntegratorKnownAnswers) {
  const SampleFlow dut = DoubleIntegrators(2.0);
  Eigen::VectorXd x(6);
  x << 1, 2, 3, 0.5, -1, 0;
  const Eigen::Vector3d u(0.2, 0.4, -2.0);
  const double tau = 1.5;
  const Eigen::VectorXd at = dut.State(x, u, tau);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(at[a], x[a] + x[3 + a] * tau + 0.5 * u[a] * tau * tau, 1e-12);
    EXPECT_NEAR(at[3 + a], x[3 + a] + u[a] * tau, 1e-12);
  }
  // p̈ = u, v̈ = 0 everywhere: the bound is |u| on the positions (A² = 0, so the
  // series' tail is only the rounding of the tail bound).
  const Eigen::VectorXd bound = dut.SecondDerivativeBound(x, u, 0.5);
  for (int a = 0; a < 3; ++a) {
    EXPECT_NEAR(bound[a], std::abs(u[a]), 1e-9);
    EXPECT_NEAR(bound[3 + a], 0.0, 1e-9);
  }
}

// |ẍ| by central differences on a fine grid of [τ, τ + w] never exceeds the bound.
TEST(SampleFlowTest, SecondDerivativeBoundHoldsOnTheR50) {
  const SampleFlow dut = R50Flow();
  const StateLimits limits = R50Limits();
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 20; ++trial) {
    Eigen::VectorXd x = Eigen::VectorXd::Zero(14), u(4);
    for (int i = 0; i < 14; ++i) x[i] = (limits.IsLimited(i) ? limits.bound[i] : 0.01) * unit(rng);
    for (int i = 0; i < 4; ++i) u[i] = 0.05 * unit(rng);
    const double width = trial % 2 == 0 ? 1.0 / 64 : 0.01;
    const Eigen::VectorXd bound = dut.SecondDerivativeBound(x, u, width);
    const double h = width / 200;
    for (int j = 1; j < 200; ++j) {
      const Eigen::VectorXd before = dut.State(x, u, (j - 1) * h);
      const Eigen::VectorXd at = dut.State(x, u, j * h);
      const Eigen::VectorXd after = dut.State(x, u, (j + 1) * h);
      const Eigen::VectorXd second = (before - 2.0 * at + after) / (h * h);
      for (int i = 0; i < 14; ++i) {
        EXPECT_LE(std::abs(second[i]), bound[i] * (1.0 + 1e-4) + 1e-6)
            << "trial " << trial << ", state " << i << ", tau " << j * h;
      }
    }
  }
}

// The certified maximum brackets the densely sampled maximum.
TEST(MaximumOverSampleTest, BracketsTheSampledMaximum) {
  const SampleFlow dut = R50Flow();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int trial = 0; trial < 12; ++trial) {
    Eigen::VectorXd x(14), u(4);
    for (int i = 0; i < 14; ++i) x[i] = 0.2 * unit(rng);
    for (int i = 0; i < 4; ++i) u[i] = 0.02 * unit(rng);
    for (const int s : {3, 6, 9, 11}) {  // u, θ, p, φ
      const double tolerance = 1e-6;
      const SampleMaximum maximum = MaximumOverSample(dut, x, u, s, tolerance);
      double sampled = 0.0;
      for (int j = 0; j <= 2000; ++j)
        sampled = std::max(sampled, std::abs(dut.State(x, u, j / 2000.0)[s]));
      EXPECT_GE(maximum.bound, sampled - 1e-12) << "trial " << trial << ", state " << s;
      EXPECT_LE(maximum.value, maximum.bound);
      EXPECT_LE(maximum.bound - maximum.value, tolerance * (1.0 + 1e-9));
      EXPECT_NEAR(std::abs(dut.State(x, u, maximum.tau)[s]), maximum.value, 1e-9);
      EXPECT_GE(maximum.value, sampled - 1e-6);  // the sampled max is attained, to the tolerance
    }
  }
}

// Double integrators, |v| ≤ L at the points, |u| ≤ U, q points per sample of Ts.
// The deviation of p from its interpolation on a piece of width h = Ts/q is
// u (τ − τ_i)(τ − τ_{i+1})/2, at most |u| h²/8. After a constrained sample the
// largest |u| the rows admit is min(U, 2L/Ts) (from v = −L to v = +L within the
// sample, a v the previous sample can end at); from rest, min(U, L/Ts). The
// grid adds δ²/8 · max|u| with δ = h/(G + 1). v is linear in τ: margin 0.
TEST(ComputePathMarginsTest, DoubleIntegratorKnownAnswer) {
  const double Ts = 1.0, L = 5.0;
  const int q = 4;
  const PathMarginSettings settings;
  const double h = Ts / q, delta = h / (settings.grid + 1);
  for (const double U : {100.0, 3.0}) {
    SCOPED_TRACE(testing::Message() << "U = " << U);
    const SampleFlow flow = DoubleIntegrators(Ts);
    const Eigen::VectorXd upper = Eigen::VectorXd::Constant(3, U);
    const PathMargins after = ComputePathMargins(flow, q, -upper, upper, VelocityLimits(L),
                                                 {0, 1, 2}, {}, nullptr, settings);
    const double a_after = std::min(U, 2.0 * L / Ts);
    ASSERT_TRUE(after.feasible);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(after.state[a], a_after * (h * h + delta * delta) / 8.0, 1e-6 * a_after);
      EXPECT_NEAR(after.state[3 + a], 0.0, 1e-9);
    }
    const Eigen::VectorXd rest = Eigen::VectorXd::Zero(6);
    const PathMargins first = ComputePathMargins(flow, q, -upper, upper, VelocityLimits(L),
                                                 {0, 1, 2}, {}, &rest, settings);
    const double a_first = std::min(U, L / Ts);
    ASSERT_TRUE(first.feasible);
    for (int a = 0; a < 3; ++a) {
      EXPECT_NEAR(first.state[a], a_first * (h * h + delta * delta) / 8.0, 1e-6 * a_first);
    }
  }
}

TEST(ComputePathMarginsTest, AStartOutsideTheLimitsLeavesNoFeasibleSample) {
  const SampleFlow flow = DoubleIntegrators(1.0);
  Eigen::VectorXd fast = Eigen::VectorXd::Zero(6);
  fast[3] = 9.0;  // |v_x| = 9 > 5, and |u| ≤ 1 cannot bring it under 5 within the first piece
  const Eigen::VectorXd upper = Eigen::VectorXd::Ones(3);
  const PathMargins dut =
      ComputePathMargins(flow, 4, -upper, upper, VelocityLimits(5.0), {0, 1, 2}, {}, &fast);
  EXPECT_FALSE(dut.feasible);
  EXPECT_EQ(dut.state, Eigen::VectorXd::Zero(6));
}

// The oracle: for (x_{k−1}, u_{k−1}, u_k) drawn at random and kept when the
// limits hold at the points of both samples (the rows the margins assume),
// the deviation of every limited state and position from its interpolation
// between the points, on a fine grid, stays within the margin.
TEST(ComputePathMarginsTest, R50MarginsBoundTheDeviationOfRandomFeasibleSamples) {
  const LinearModel model = BuiltinModel("r50");
  const SampleFlow flow = R50Flow();
  const StateLimits limits = R50Limits();
  const int q = 6;
  const Eigen::VectorXd upper = Eigen::VectorXd::Ones(4);
  const PathMargins margins =
      ComputePathMargins(flow, q, -upper, upper, limits, {0, 1, 2}, model.state_names);
  ASSERT_TRUE(margins.feasible);
  const PathPointMaps maps = flow.PointMaps(q);
  const auto within = [&](const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
    for (int i = 0; i < q; ++i) {
      const Eigen::VectorXd at =
          maps.Phi[static_cast<std::size_t>(i)] * x + maps.Gamma[static_cast<std::size_t>(i)] * u;
      if (FirstViolatedState(limits, at)) return false;
    }
    return true;
  };
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  int accepted = 0;
  Eigen::VectorXd worst = Eigen::VectorXd::Zero(14);
  for (int trial = 0; trial < 20000 && accepted < 60; ++trial) {
    Eigen::VectorXd previous(14), u_previous(4), u(4);
    for (int i = 0; i < 14; ++i) {
      previous[i] = (limits.IsLimited(i) ? limits.bound[i] : 0.005) * unit(rng);
    }
    // Inputs of the size flyable plans use (the limits admit little more).
    for (int i = 0; i < 4; ++i) u_previous[i] = 0.003 * unit(rng);
    for (int i = 0; i < 4; ++i) u[i] = 0.003 * unit(rng);
    if (FirstViolatedState(limits, previous) || !within(previous, u_previous)) continue;
    const Eigen::VectorXd x = maps.Phi.back() * previous + maps.Gamma.back() * u_previous;
    if (!within(x, u)) continue;
    ++accepted;
    for (int piece = 0; piece < q; ++piece) {
      const Eigen::VectorXd a = flow.State(x, u, piece / static_cast<double>(q));
      const Eigen::VectorXd b = flow.State(x, u, (piece + 1) / static_cast<double>(q));
      for (int j = 1; j < 40; ++j) {
        const double f = j / 40.0;
        const Eigen::VectorXd at = flow.State(x, u, (piece + f) / q);
        worst = worst.cwiseMax((at - ((1.0 - f) * a + f * b)).cwiseAbs());
      }
    }
  }
  ASSERT_GE(accepted, 30);
  for (int i = 0; i < 14; ++i) {
    if (!limits.IsLimited(i) && i > 2) continue;
    EXPECT_LE(worst[i], margins.state[i]) << model.state_names[static_cast<std::size_t>(i)];
    EXPECT_GT(margins.state[i], 0.0);
  }
  // Positions to within a few centimetres, the attitudes within a few degrees.
  EXPECT_LT(margins.state.head(3).maxCoeff(), 0.05);
  EXPECT_LT(margins.state[6], 3.0 * 3.14159265 / 180);
}

TEST(ComputePathMarginsTest, WithoutStateLimitsTheDeviationIsUnbounded) {
  const LinearModel model = BuiltinModel("r50");
  const Eigen::VectorXd upper = Eigen::VectorXd::Ones(4);
  StateLimits none;
  none.bound = Eigen::VectorXd::Constant(14, kInf);
  EXPECT_THAT(
      [&] {
        (void)ComputePathMargins(R50Flow(), 6, -upper, upper, none, {0, 1, 2}, model.state_names);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("unbounded")));
}

TEST(ComputePathMarginsTest, RejectsBadArguments) {
  const SampleFlow flow = DoubleIntegrators(1.0);
  const Eigen::VectorXd upper = Eigen::VectorXd::Ones(3);
  EXPECT_THROW((void)ComputePathMargins(flow, 0, -upper, upper, VelocityLimits(1), {0, 1, 2}),
               std::invalid_argument);
  EXPECT_THROW((void)ComputePathMargins(flow, 2, upper, -upper, VelocityLimits(1), {0, 1, 2}),
               std::invalid_argument);
  EXPECT_THROW((void)ComputePathMargins(flow, 2, -upper, upper, VelocityLimits(1), {0, 1, 9}),
               std::invalid_argument);
  PathMarginSettings bad;
  bad.grid = 0;
  EXPECT_THROW((void)ComputePathMargins(flow, 2, -upper, upper, VelocityLimits(1), {0, 1, 2}, {},
                                        nullptr, bad),
               std::invalid_argument);
  EXPECT_THROW((void)SampleFlow(Eigen::MatrixXd::Zero(2, 3), Eigen::MatrixXd::Zero(2, 1), 1.0),
               std::invalid_argument);
  EXPECT_THROW((void)SampleFlow(Eigen::MatrixXd::Zero(2, 2), Eigen::MatrixXd::Zero(2, 1), 0.0),
               std::invalid_argument);
}

TEST(StateLimitsTest, GroupsMapToNamedStatesInModelUnits) {
  const LinearModel model = BuiltinModel("r50");
  const StateLimits dut =
      MakeStateLimits(model.state_names, {{"velocity", {5, 4, 3}}, {"attitude_deg", {10, 20}}});
  const auto index = [&](const std::string& name) {
    return static_cast<int>(std::find(model.state_names.begin(), model.state_names.end(), name) -
                            model.state_names.begin());
  };
  EXPECT_EQ(dut.bound[index("u")], 5.0);
  EXPECT_EQ(dut.bound[index("v")], 4.0);
  EXPECT_EQ(dut.bound[index("w")], 3.0);
  EXPECT_NEAR(dut.bound[index("theta")], 10.0 * 3.14159265358979 / 180, 1e-12);
  EXPECT_NEAR(dut.bound[index("phi")], 20.0 * 3.14159265358979 / 180, 1e-12);
  EXPECT_FALSE(dut.IsLimited(index("p")));
  EXPECT_EQ(dut.num_limited(), 5);
  Eigen::VectorXd x = Eigen::VectorXd::Zero(14);
  EXPECT_FALSE(FirstViolatedState(dut, x).has_value());
  x[index("w")] = -3.5;
  EXPECT_EQ(FirstViolatedState(dut, x), index("w"));
}

TEST(StateLimitsTest, RejectsWhatTheModelCannotTake) {
  const LinearModel model = BuiltinModel("r50");
  EXPECT_THAT(
      [&] {
        (void)MakeStateLimits(model.state_names, {{"speed", {5}}});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("unknown group \"speed\"")));
  EXPECT_THAT(
      [&] {
        (void)MakeStateLimits(model.state_names, {{"velocity", {5, 5}}});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("has 2 values; expected 3")));
  EXPECT_THAT(
      [&] {
        (void)MakeStateLimits(model.state_names, {{"velocity", {5, 0, 3}}});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("limits.velocity[1] = 0")));
  EXPECT_THAT(
      [&] {
        (void)MakeStateLimits({"x", "y", "z", "u"}, {{"velocity", {5, 5, 3}}});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("state 'v', which the model does not have")));
  EXPECT_THAT(
      [&] {
        (void)MakeStateLimits(model.state_names,
                              {{"rate_deg_s", {1, 1, 1}}, {"rate_deg_s", {2, 2, 2}}});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("given twice")));
}

}  // namespace
}  // namespace hmpc::mpc
