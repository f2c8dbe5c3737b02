#include "hmpc/geometry/curve_check.h"

#include <cmath>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace hmpc::geometry {
namespace {

using V = Eigen::Vector3d;

const Box kWorkspace{V(-100, -100, -100), V(100, 100, 100)};

// p(t) = (t, c − a t², 0) on [−1, 1]: a parabola whose apex is (0, c, 0), with
// |p̈| = (0, 2a, 0) everywhere.
Curve Parabola(double c, double a) {
  Curve curve;
  curve.duration_s = 2.0;
  curve.position = [c, a](double t) {
    const double s = t - 1.0;
    return V(s, c - a * s * s, 0.0);
  };
  curve.acceleration_bound = [a](double, double) {
    return V(0.0, 2.0 * a, 0.0);
  };
  return curve;
}

// A wide box above the parabola, its bottom face at y = 0.5: the closest point
// is the apex (t = 1), 0.2 m below the face.
const Box kAbove{V(-5, 0.5, -1), V(5, 5, 1)};

TEST(CheckCurveTest, ClearanceOfAParabolaUnderABox) {
  const CurveCheck dut = CheckCurve(Parabola(0.3, 0.5), {kAbove}, kWorkspace);
  EXPECT_FALSE(dut.collides);
  EXPECT_NEAR(dut.min_signed_distance, 0.2, 1e-3);
  EXPECT_LE(dut.min_signed_distance_bound, dut.min_signed_distance);
  EXPECT_GE(dut.min_signed_distance_bound, 0.2 - 1e-3 - 1e-12);
  EXPECT_NEAR(dut.t_min_s, 1.0, 0.05);
}

// The curve's ends (y = 0.3 − 0.5 = −0.2) and the chord between them lie below
// a box whose bottom face is at y = 0.2; the parabola's apex at y = 0.3 reaches
// 0.1 m into it.
TEST(CheckCurveTest, FindsAPenetrationThatTheChordMisses) {
  const Box above{V(-0.2, 0.2, -1), V(0.2, 5, 1)};
  const Curve curve = Parabola(0.3, 0.5);
  // The end points and the chord between them miss the box entirely.
  EXPECT_FALSE(SegmentIntersectsOpenBox(curve.position(0.0), curve.position(2.0), above));
  const CurveCheck dut = CheckCurve(curve, {above}, kWorkspace);
  EXPECT_TRUE(dut.collides);
  EXPECT_NEAR(dut.min_signed_distance, -0.1, 1e-3);
}

TEST(CheckCurveTest, TouchingIsNotACollision) {
  // The apex exactly on the bottom face.
  const CurveCheck dut = CheckCurve(Parabola(0.5, 0.5), {kAbove}, kWorkspace);
  EXPECT_FALSE(dut.collides);
  EXPECT_NEAR(dut.min_signed_distance, 0.0, 1e-9);
}

TEST(CheckCurveTest, WorkspaceExcess) {
  const Box tight{V(-2, -2, -1), V(2, 0.25, 1)};  // the apex at y = 0.3 is 5 cm beyond
  const CurveCheck dut = CheckCurve(Parabola(0.3, 0.5), {}, tight);
  EXPECT_TRUE(dut.leaves_workspace);
  EXPECT_NEAR(dut.workspace_excess, 0.05, 1e-3);
  EXPECT_GE(dut.workspace_excess_bound, dut.workspace_excess);
  EXPECT_LE(dut.workspace_excess_bound, 0.05 + 1e-3 + 1e-12);
  EXPECT_EQ(dut.min_signed_distance, std::numeric_limits<double>::infinity());
  const CurveCheck inside = CheckCurve(Parabola(0.3, 0.5), {}, kWorkspace);
  EXPECT_FALSE(inside.leaves_workspace);
  EXPECT_EQ(inside.workspace_excess, 0.0);
}

TEST(CheckCurveTest, AStraightCurveIsItsChord) {
  Curve line;
  line.duration_s = 1.0;
  line.position = [](double t) {
    return V(-1.0 + 2.0 * t, 1.0, 0.5);
  };
  line.acceleration_bound = [](double, double) {
    return V::Zero();
  };
  const Box box{V(-0.2, -5, -1), V(0.2, 0, 1)};
  const CurveCheck dut = CheckCurve(line, {box}, kWorkspace);
  EXPECT_NEAR(dut.min_signed_distance, SegmentSignedDistance(V(-1, 1, 0.5), V(1, 1, 0.5), box),
              1e-9);
  EXPECT_NEAR(dut.min_signed_distance_bound, dut.min_signed_distance, 1e-3);
}

TEST(CheckCurveTest, RejectsBadArguments) {
  Curve curve = Parabola(0.3, 0.5);
  curve.duration_s = 0.0;
  EXPECT_THROW((void)CheckCurve(curve, {}, kWorkspace), std::invalid_argument);
  curve = Parabola(0.3, 0.5);
  curve.position = nullptr;
  EXPECT_THROW((void)CheckCurve(curve, {}, kWorkspace), std::invalid_argument);
  EXPECT_THROW((void)CheckCurve(Parabola(0.3, 0.5), {Box{V(0, 0, 0), V(0, 1, 1)}}, kWorkspace),
               std::invalid_argument);
  EXPECT_THROW((void)CheckCurve(Parabola(0.3, 0.5), {}, kWorkspace, -1.0), std::invalid_argument);
  EXPECT_THROW((void)CheckCurve(Parabola(0.3, 0.5), {}, kWorkspace, 1e-6, 0.0),
               std::invalid_argument);
}

}  // namespace
}  // namespace hmpc::geometry
