#include "hmpc/mpc/mld/pwa_system.h"

#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hmpc/mpc/miqp/miqp.h"

namespace hmpc::mpc {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kTolerance = 1e-9;  // rows of O(10)-sized numbers

// True iff every row that involves no auxiliary holds: a wrong δ must fail one
// of these, whatever z is.
bool ZFreeRowsHold(const MldSystem& mld, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
                   const Eigen::VectorXd& delta) {
  const Eigen::VectorXd r =
      RowResiduals(mld, x, u, delta, Eigen::VectorXd::Zero(mld.num_auxiliaries()));
  for (int i = 0; i < mld.num_rows(); ++i) {
    if (mld.E3.row(i).cwiseAbs().sum() == 0.0 && r[i] > kTolerance) return false;
  }
  return true;
}

AffineDynamics RandomDynamics(std::mt19937* rng) {
  std::uniform_real_distribution<double> coef(-1.0, 1.0);
  AffineDynamics d;
  d.A = Eigen::MatrixXd::NullaryExpr(2, 2, [&] {
    return coef(*rng);
  });
  d.B = Eigen::MatrixXd::NullaryExpr(2, 1, [&] {
    return coef(*rng);
  });
  d.f = Eigen::VectorXd::NullaryExpr(2, [&] {
    return coef(*rng);
  });
  return d;
}

// Three regions on x ∈ [−2, 3]², u ∈ [−1, 1]: a box, a general polytope that
// involves u (overlapping the box: the box wins), and a half-plane.
PwaSystem MakeSystem(bool with_otherwise, std::mt19937* rng) {
  PwaSystem s;
  s.state_names = {"x0", "x1"};
  s.input_names = {"u"};
  PwaRegion box{"box", Eigen::MatrixXd(4, 2), Eigen::MatrixXd::Zero(4, 1), Eigen::VectorXd(4), {}};
  box.Hx << 1, 0, -1, 0, 0, 1, 0, -1;
  box.K << 1, 0, 1, 0;  // [0, 1]²
  box.dynamics = RandomDynamics(rng);
  PwaRegion wedge{"wedge", Eigen::MatrixXd(3, 2), Eigen::MatrixXd(3, 1), Eigen::VectorXd(3), {}};
  wedge.Hx << 1, 1, -1, 1, 0, 0;
  wedge.Hu << 0, 0, -1;
  wedge.K << 1.5, 0.5, 0;  // x0 + x1 ≤ 1.5, x1 − x0 ≤ 0.5, u ≥ 0
  wedge.dynamics = RandomDynamics(rng);
  PwaRegion top{"top", Eigen::MatrixXd(1, 2), Eigen::MatrixXd::Zero(1, 1), Eigen::VectorXd(1), {}};
  top.Hx << 0, -1;
  top.K << -2;  // x1 ≥ 2
  top.dynamics = RandomDynamics(rng);
  s.regions = {box, wedge, top};
  if (with_otherwise) s.otherwise = RandomDynamics(rng);
  return s;
}

const Eigen::Vector2d kXLower(-2, -2), kXUpper(3, 3);
const Eigen::VectorXd kULower = Eigen::VectorXd::Constant(1, -1.0);
const Eigen::VectorXd kUUpper = Eigen::VectorXd::Constant(1, 1.0);

// For random (x, u): the PWA's next state equals the MLD's with the δ, z of the
// logic; that (δ, z) satisfies every row; every other δ breaks a z-free row;
// and z is pinned (moving any component breaks a row).
TEST(PwaSystemTest, MldAgreesWithPwaAndPinsDeltaAndZ) {
  for (const bool with_otherwise : {true, false}) {
    SCOPED_TRACE(with_otherwise ? "with otherwise" : "without otherwise");
    std::mt19937 rng(3);
    const PwaSystem pwa = MakeSystem(with_otherwise, &rng);
    const PwaMld dut = ToMld(pwa, kXLower, kXUpper, kULower, kUUpper);
    const int nd = dut.mld.num_binaries();
    ASSERT_LE(nd, 12);
    std::uniform_real_distribution<double> unit(0.0, 1.0);
    int checked = 0;
    for (int trial = 0; trial < 400; ++trial) {
      const Eigen::Vector2d x(-2 + 5 * unit(rng), -2 + 5 * unit(rng));
      const Eigen::VectorXd u = Eigen::VectorXd::Constant(1, -1 + 2 * unit(rng));
      const std::optional<Eigen::VectorXd> next = NextState(pwa, x, u);
      const MldEvaluation e = dut.builder.Evaluate(x, u);
      if (!next) {  // no region, no otherwise: the MLD admits no δ at all
        for (int mask = 0; mask < (1 << nd); ++mask) {
          Eigen::VectorXd d(nd);
          for (int i = 0; i < nd; ++i) d[i] = (mask >> i) & 1;
          EXPECT_FALSE(ZFreeRowsHold(dut.mld, x, u, d));
        }
        continue;
      }
      ++checked;
      EXPECT_TRUE(SatisfiesRows(dut.mld, x, u, e.delta, e.z, kTolerance));
      EXPECT_TRUE(NextState(dut.mld, x, u, e.delta, e.z).isApprox(*next, 1e-12));
      for (int mask = 0; mask < (1 << nd); ++mask) {
        Eigen::VectorXd d(nd);
        for (int i = 0; i < nd; ++i) d[i] = (mask >> i) & 1;
        if (d == e.delta) continue;
        EXPECT_FALSE(ZFreeRowsHold(dut.mld, x, u, d)) << "mask " << mask;
      }
      for (int j = 0; j < dut.mld.num_auxiliaries(); ++j) {
        for (const double step : {-1e-4, 1e-4}) {
          Eigen::VectorXd z = e.z;
          z[j] += step;
          EXPECT_FALSE(SatisfiesRows(dut.mld, x, u, e.delta, z, kTolerance));
        }
      }
    }
    EXPECT_GT(checked, 100);
  }
}

TEST(PwaSystemTest, FirstRegionWinsOnOverlap) {
  std::mt19937 rng(3);
  const PwaSystem pwa = MakeSystem(true, &rng);
  // (0.5, 0.5, u = 0.5) lies in the box and in the wedge.
  EXPECT_EQ(FindRegion(pwa, Eigen::Vector2d(0.5, 0.5), Eigen::VectorXd::Constant(1, 0.5)), 0);
  EXPECT_EQ(FindRegion(pwa, Eigen::Vector2d(1.2, 0.2), Eigen::VectorXd::Constant(1, 0.5)), 1);
  EXPECT_EQ(FindRegion(pwa, Eigen::Vector2d(1.2, 0.2), Eigen::VectorXd::Constant(1, -0.5)), -1);
  EXPECT_EQ(FindRegion(pwa, Eigen::Vector2d(-1.5, 0.5), Eigen::VectorXd::Constant(1, 0.5)), -1);
}

TEST(PwaSystemTest, RejectsRegionWithoutInterior) {
  std::mt19937 rng(3);
  PwaSystem flat = MakeSystem(true, &rng);
  flat.regions[0].K << 1, 0, 0, 0;  // x1 ∈ [0, 0]
  EXPECT_THAT(
      [&] {
        CheckPwaSystem(flat, kXLower, kXUpper, kULower, kUUpper);
      },
      ThrowsMessage<std::invalid_argument>(
          AllOf(HasSubstr("region 'box'"), HasSubstr("no interior"), HasSubstr("'x1'"))));
  PwaSystem outside = MakeSystem(true, &rng);
  outside.regions[2].K << -5;  // x1 ≥ 5, beyond the bound 3
  EXPECT_THAT(
      [&] {
        CheckPwaSystem(outside, kXLower, kXUpper, kULower, kUUpper);
      },
      ThrowsMessage<std::invalid_argument>(
          AllOf(HasSubstr("region 'top'"), HasSubstr("no interior"))));
}

TEST(PwaSystemTest, MissingBoundIsNamed) {
  std::mt19937 rng(3);
  const PwaSystem pwa = MakeSystem(true, &rng);
  const Eigen::Vector2d upper(3, kInfinity);
  EXPECT_THAT(
      [&] {
        (void)ToMld(pwa, kXLower, upper, kULower, kUUpper);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("state 'x1'")));
}

}  // namespace
}  // namespace hmpc::mpc
