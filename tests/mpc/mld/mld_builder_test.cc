#include "hmpc/mpc/mld/mld_builder.h"

#include <cmath>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hmpc/mpc/miqp/miqp.h"

namespace hmpc::mpc {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kTolerance = 1e-9;  // rows hold to rounding of O(10)-sized numbers

// Two states on [-1, 2] × [0, 3], one input on [-0.5, 0.5].
MldBuilder MakeBuilder() {
  return MldBuilder({"x0", "x1"}, {"u0"}, Eigen::Vector2d(-1, 0), Eigen::Vector2d(2, 3),
                    Eigen::VectorXd::Constant(1, -0.5), Eigen::VectorXd::Constant(1, 0.5));
}

Eigen::VectorXd Vec(std::initializer_list<double> v) {
  Eigen::VectorXd out(static_cast<Eigen::Index>(v.size()));
  Eigen::Index i = 0;
  for (const double e : v) out[i++] = e;
  return out;
}

// Max and min of a·x + b·u + c by enumerating the 8 corners of the bounds.
std::pair<double, double> CornerRange(const Eigen::VectorXd& a, const Eigen::VectorXd& b,
                                      double c) {
  const Eigen::Vector2d lo(-1, 0), hi(2, 3);
  double max = -kInfinity, min = kInfinity;
  for (int mask = 0; mask < 8; ++mask) {
    const Eigen::Vector2d x((mask & 1) ? hi[0] : lo[0], (mask & 2) ? hi[1] : lo[1]);
    const double u = (mask & 4) ? 0.5 : -0.5;
    const double v = a.dot(x) + b[0] * u + c;
    max = std::max(max, v);
    min = std::min(min, v);
  }
  return {max, min};
}

// f = 2 x0 − x1 + 0.5 u − 1: corners give max 2·2 − 0 + 0.25 − 1 = 3.25 and
// min 2·(−1) − 3 − 0.25 − 1 = −6.25.
TEST(MldBuilderTest, PropositionBigMsAreTheCornerExtremes) {
  MldBuilder dut = MakeBuilder();
  const Eigen::VectorXd a = Vec({2, -1}), b = Vec({0.5});
  const int delta = dut.AddProposition("p", MldExpression::Affine(a, b, -1.0));
  EXPECT_EQ(delta, 0);
  ASSERT_EQ(dut.big_ms().size(), 2u);
  const auto [max, min] = CornerRange(a, b, -1.0);
  EXPECT_DOUBLE_EQ(max, 3.25);
  EXPECT_DOUBLE_EQ(min, -6.25);
  EXPECT_DOUBLE_EQ(dut.big_ms()[0].value, max);
  EXPECT_DOUBLE_EQ(dut.big_ms()[1].value, min);
  const MldSystem mld = dut.Build();
  EXPECT_EQ(mld.num_rows(), 2);
  EXPECT_DOUBLE_EQ(mld.E2(0, 0), max);  // f + M δ ≤ M
  EXPECT_DOUBLE_EQ(mld.E5[0], 1.0 + max);
}

// Valid: the consistent δ satisfies both rows at every corner and random point.
// Exact: the other δ violates a row wherever |f| > ε. Tight: row ":true" at
// δ = 0 is active at the maximizing corner, row ":false" at δ = 1 at the minimizing one.
TEST(MldBuilderTest, PropositionRowsAreValidExactAndTight) {
  MldBuilder dut = MakeBuilder();
  const Eigen::VectorXd a = Vec({2, -1}), b = Vec({0.5});
  dut.AddProposition("p", MldExpression::Affine(a, b, -1.0));
  const MldSystem mld = dut.Build();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 2000; ++trial) {
    const bool corner = trial < 8;
    Eigen::Vector2d x;
    double u;
    if (corner) {
      x = Eigen::Vector2d((trial & 1) ? 2 : -1, (trial & 2) ? 3 : 0);
      u = (trial & 4) ? 0.5 : -0.5;
    } else {
      x = Eigen::Vector2d(-1 + 3 * unit(rng), 3 * unit(rng));
      u = -0.5 + unit(rng);
    }
    const Eigen::VectorXd uu = Eigen::VectorXd::Constant(1, u);
    const double f = a.dot(x) + 0.5 * u - 1.0;
    const MldEvaluation e = dut.Evaluate(x, uu);
    EXPECT_EQ(e.delta[0], f <= 0 ? 1.0 : 0.0);
    EXPECT_TRUE(SatisfiesRows(mld, x, uu, e.delta, e.z, kTolerance)) << "f = " << f;
    if (std::abs(f) > 2 * dut.epsilon()) {
      const Eigen::VectorXd wrong = Eigen::VectorXd::Constant(1, 1.0 - e.delta[0]);
      EXPECT_FALSE(SatisfiesRows(mld, x, uu, wrong, e.z, kTolerance)) << "f = " << f;
    }
  }
  // Tightness at the corners (x0 = 2, x1 = 0, u = 0.5) and (−1, 3, −0.5).
  const Eigen::VectorXd r_max = RowResiduals(mld, Vec({2, 0}), Vec({0.5}), Vec({0}), Vec({}));
  EXPECT_NEAR(r_max[0], 0.0, kTolerance);
  const Eigen::VectorXd r_min = RowResiduals(mld, Vec({-1, 3}), Vec({-0.5}), Vec({1}), Vec({}));
  EXPECT_NEAR(r_min[1], 0.0, kTolerance);
}

// For every assignment of the operands, exactly the right output satisfies the rows.
TEST(MldBuilderTest, ConnectivesHaveExactlyTheirTruthTables) {
  MldBuilder dut = MakeBuilder();
  const int a = dut.AddFreeBinary("a");
  const int b = dut.AddFreeBinary("b");
  const int c = dut.AddFreeBinary("c");
  const int conj = dut.AddAnd("and", {a, b, c});
  const int disj = dut.AddOr("or", {a, b, c});
  const int neg = dut.AddNot("not", a);
  const MldSystem mld = dut.Build();
  ASSERT_EQ(mld.num_binaries(), 6);
  EXPECT_EQ(mld.num_rows(), 4 + 4 + 2);
  const Eigen::VectorXd x = Eigen::VectorXd::Zero(2), u = Eigen::VectorXd::Zero(1);
  for (int mask = 0; mask < 64; ++mask) {
    Eigen::VectorXd d(6);
    for (int i = 0; i < 6; ++i) d[i] = (mask >> i) & 1;
    const bool expected = d[conj] == (d[a] * d[b] * d[c]) &&
                          d[disj] == std::max({d[a], d[b], d[c]}) && d[neg] == 1 - d[a];
    EXPECT_EQ(SatisfiesRows(mld, x, u, d, Eigen::VectorXd(), kTolerance), expected)
        << "mask " << mask;
  }
}

// z = IF [x0 ≤ 0.5] THEN 3 x1 − u ELSE x0 + x1 + 2: the rows pin z to the
// chosen branch; D = max(f2 − f1) over the corners.
TEST(MldBuilderTest, IfThenElsePinsTheAuxiliaryAndItsBigMIsTight) {
  MldBuilder dut = MakeBuilder();
  const int d = dut.AddProposition("left", MldExpression::Affine(Vec({1, 0}), {}, -0.5));
  const MldExpression f1 = MldExpression::Affine(Vec({0, 3}), Vec({-1}), 0.0);
  const MldExpression f2 = MldExpression::Affine(Vec({1, 1}), {}, 2.0);
  const int z = dut.AddIfThenElse("z", d, f1, f2);
  const MldSystem mld = dut.Build();
  // f2 − f1 = x0 − 2 x1 + u + 2.
  const auto [dmax, dmin] = CornerRange(Vec({1, -2}), Vec({1}), 2.0);
  EXPECT_DOUBLE_EQ(dut.big_ms()[2].value, dmax);
  EXPECT_DOUBLE_EQ(dut.big_ms()[3].value, dmin);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  for (int trial = 0; trial < 1000; ++trial) {
    const Eigen::Vector2d x(-1 + 3 * unit(rng), 3 * unit(rng));
    const Eigen::VectorXd u = Eigen::VectorXd::Constant(1, -0.5 + unit(rng));
    const MldEvaluation e = dut.Evaluate(x, u);
    const double expected = x[0] <= 0.5 ? 3 * x[1] - u[0] : x[0] + x[1] + 2;
    EXPECT_NEAR(e.z[z], expected, 1e-12);
    EXPECT_TRUE(SatisfiesRows(mld, x, u, e.delta, e.z, kTolerance));
    for (const double step : {-1e-3, 1e-3}) {
      Eigen::VectorXd off = e.z;
      off[z] += step;
      EXPECT_FALSE(SatisfiesRows(mld, x, u, e.delta, off, kTolerance));
    }
  }
}

TEST(MldBuilderTest, MissingBoundIsNamed) {
  MldBuilder dut({"x", "speed"}, {"thrust"}, Eigen::Vector2d(0, -kInfinity),
                 Eigen::Vector2d(1, kInfinity), Eigen::VectorXd::Constant(1, -1),
                 Eigen::VectorXd::Constant(1, 1));
  EXPECT_THAT(
      [&] {
        (void)dut.AddProposition("too_fast", MldExpression::Affine(Vec({0, 1}), {}, -3));
      },
      ThrowsMessage<std::invalid_argument>(
          AllOf(HasSubstr("proposition 'too_fast'"), HasSubstr("state 'speed'"))));
  // A zero coefficient needs no bound.
  EXPECT_NO_THROW((void)dut.AddProposition("right", MldExpression::Affine(Vec({1, 0}), {}, -0.5)));
}

TEST(MldBuilderTest, RejectsBadConstruction) {
  EXPECT_THAT(
      [] {
        MldBuilder dut({"x"}, {}, Eigen::VectorXd::Constant(1, 2), Eigen::VectorXd::Constant(1, 1),
                       Eigen::VectorXd(), Eigen::VectorXd());
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("state 'x' has bounds [2, 1]")));
  EXPECT_THAT(
      [] {
        MldBuilder dut({"x"}, {}, Eigen::VectorXd::Zero(1), Eigen::VectorXd::Ones(1),
                       Eigen::VectorXd(), Eigen::VectorXd(), 0.0);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("epsilon = 0")));
  MldBuilder dut = MakeBuilder();
  EXPECT_THROW((void)dut.AddAnd("empty", {}), std::invalid_argument);
  EXPECT_THROW((void)dut.AddNot("dangling", 3), std::invalid_argument);
}

}  // namespace
}  // namespace hmpc::mpc
