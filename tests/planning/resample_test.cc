#include "hmpc/planning/resample.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace hmpc::planning {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kTolerance = 1e-12;  // sums and ratios of small integers
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

// An L: 10 m along x, then 10 m along y. Length 20.
const std::vector<Eigen::Vector3d> kL = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}};

MATCHER_P(IsNear, expected, "") {
  return (arg - expected).norm() < kTolerance;
}

TEST(ArcLengthPathTest, PointAtKnownAnswers) {
  const ArcLengthPath dut(kL);
  EXPECT_NEAR(dut.length_m(), 20.0, kTolerance);
  EXPECT_THAT(dut.PointAt(5.0), IsNear(Eigen::Vector3d(5, 0, 0)));
  EXPECT_THAT(dut.PointAt(10.0), IsNear(Eigen::Vector3d(10, 0, 0)));
  EXPECT_THAT(dut.PointAt(15.0), IsNear(Eigen::Vector3d(10, 5, 0)));
  // Clamped at both ends.
  EXPECT_THAT(dut.PointAt(-1.0), IsNear(Eigen::Vector3d(0, 0, 0)));
  EXPECT_THAT(dut.PointAt(25.0), IsNear(Eigen::Vector3d(10, 10, 0)));
  EXPECT_THAT(dut.PointAt(std::numeric_limits<double>::infinity()),
              IsNear(Eigen::Vector3d(10, 10, 0)));
}

TEST(ArcLengthPathTest, ZeroLengthSegmentsAndSinglePoints) {
  const ArcLengthPath repeated({{0, 0, 0}, {0, 0, 0}, {1, 0, 0}, {1, 0, 0}});
  EXPECT_NEAR(repeated.length_m(), 1.0, kTolerance);
  EXPECT_THAT(repeated.PointAt(0.5), IsNear(Eigen::Vector3d(0.5, 0, 0)));
  EXPECT_THAT(repeated.PointAt(1.0), IsNear(Eigen::Vector3d(1, 0, 0)));
  const ArcLengthPath point({{3, 4, 5}});
  EXPECT_EQ(point.length_m(), 0.0);
  EXPECT_THAT(point.PointAt(2.0), IsNear(Eigen::Vector3d(3, 4, 5)));
  const PathProjection projection = point.Project({3, 4, 7});
  EXPECT_EQ(projection.s_m, 0.0);
  EXPECT_NEAR(projection.distance_m, 2.0, kTolerance);
  EXPECT_EQ(projection.segment, 0);
  for (const Eigen::Vector3d& p : point.Sample(0.0, 1.0, 3)) {
    EXPECT_THAT(p, IsNear(Eigen::Vector3d(3, 4, 5)));
  }
}

TEST(ArcLengthPathTest, ProjectKnownAnswers) {
  const ArcLengthPath dut(kL);
  // 3 m beside the first leg.
  PathProjection projection = dut.Project({5, 3, 0});
  EXPECT_NEAR(projection.s_m, 5.0, kTolerance);
  EXPECT_THAT(projection.p_W, IsNear(Eigen::Vector3d(5, 0, 0)));
  EXPECT_NEAR(projection.distance_m, 3.0, kTolerance);
  EXPECT_EQ(projection.segment, 0);
  // 3 m beside the second leg, and above the plane: (10, 5, 0) at distance 5.
  projection = dut.Project({13, 5, 4});
  EXPECT_NEAR(projection.s_m, 15.0, kTolerance);
  EXPECT_NEAR(projection.distance_m, 5.0, kTolerance);
  EXPECT_EQ(projection.segment, 1);
  // Outside the corner: nearest is the corner, shared by both legs; the tie
  // goes to the first leg.
  projection = dut.Project({12, -2, 0});
  EXPECT_NEAR(projection.s_m, 10.0, kTolerance);
  EXPECT_NEAR(projection.distance_m, std::sqrt(8.0), kTolerance);
  EXPECT_EQ(projection.segment, 0);
  // Before the start and beyond the end.
  EXPECT_NEAR(dut.Project({-4, 0, 0}).s_m, 0.0, kTolerance);
  EXPECT_NEAR(dut.Project({10, 30, 0}).s_m, 20.0, kTolerance);
}

TEST(ArcLengthPathTest, ProjectWithMinimumArcLengthKeepsProgressMonotone) {
  // A U-turn: out along y = 0, back along y = 1. Length 10 + 1 + 10 = 21.
  const ArcLengthPath dut({{0, 0, 0}, {10, 0, 0}, {10, 1, 0}, {0, 1, 0}});
  const Eigen::Vector3d p(2, 0.4, 0);
  // Unconstrained: the outbound leg, 0.4 m away, at s = 2.
  EXPECT_NEAR(dut.Project(p).s_m, 2.0, kTolerance);
  // From s = 15 on only the return leg counts: x = 2 there is s = 11 + 8 = 19.
  const PathProjection later = dut.Project(p, /*min_s_m=*/15.0);
  EXPECT_NEAR(later.s_m, 19.0, kTolerance);
  EXPECT_NEAR(later.distance_m, 0.6, kTolerance);
  EXPECT_EQ(later.segment, 2);
  // A floor beyond the nearest point of a leg holds the projection at the floor.
  EXPECT_NEAR(dut.Project({12, 0, 0}, 5.0).s_m, 10.0, kTolerance);
  // Back at the start, (0, 0, 0): the end of the return leg, (0, 1, 0), is
  // nearer than the floor's point (3, 0, 0).
  EXPECT_NEAR(dut.Project({0, 0, 0}, 3.0).s_m, 21.0, kTolerance);
  EXPECT_NEAR(ArcLengthPath(kL).Project({0, 0, 0}, 3.0).s_m, 3.0, kTolerance);
  EXPECT_NEAR(dut.Project({0, 0, 0}, 100.0).s_m, 21.0, kTolerance);  // clamped to L
}

TEST(ArcLengthPathTest, ProjectAheadStopsAtTheFirstLocalMinimum) {
  // A hairpin: out along y = 0, back along y = 1 (as round the end of a thin
  // wall between the legs). Length 10 + 1 + 10 = 21.
  const ArcLengthPath dut({{0, 0, 0}, {10, 0, 0}, {10, 1, 0}, {0, 1, 0}});
  // Nearer the return leg (0.2 m) than the outbound one (0.8 m).
  const Eigen::Vector3d p(4, 0.8, 0);
  EXPECT_NEAR(dut.Project(p, 1.0).s_m, 11.0 + 6.0, kTolerance);
  // Walking on from s = 1, the outbound leg's nearest point is the first minimum.
  const PathProjection ahead = dut.ProjectAhead(p, 1.0);
  EXPECT_NEAR(ahead.s_m, 4.0, kTolerance);
  EXPECT_NEAR(ahead.distance_m, 0.8, kTolerance);
  EXPECT_EQ(ahead.segment, 0);
  // Past the outbound leg's nearest point the walk goes on to the next minimum:
  // from s = 9, the leg's rest gets farther, so the floor itself (9, 0, 0) is it.
  EXPECT_NEAR(dut.ProjectAhead(p, 9.0).s_m, 9.0, kTolerance);
  // Where distances only fall along the path, ProjectAhead is Project.
  const ArcLengthPath straight(kL);
  for (const Eigen::Vector3d& q : {Eigen::Vector3d(3, 2, 0), Eigen::Vector3d(12, 7, 1)}) {
    EXPECT_NEAR(straight.ProjectAhead(q).s_m, straight.Project(q).s_m, kTolerance);
  }
  EXPECT_THROW((void)dut.ProjectAhead({std::nan(""), 0, 0}), std::invalid_argument);
}

TEST(ResampleGuideTest, SamplesOnTheTimeGridClampedAtTheEnd) {
  // Current position 1 m beside the start: s_0 = 0. Steps of 4 m, horizon 6:
  // s = 0, 4, 8, 12, 16, 20, 24 -> the last two at the end of the L.
  const std::vector<Eigen::Vector3d> samples = ResampleGuide(kL, {0, 1, 0}, 4.0, 6);
  ASSERT_EQ(samples.size(), 7u);
  EXPECT_THAT(samples[0], IsNear(Eigen::Vector3d(0, 0, 0)));
  EXPECT_THAT(samples[1], IsNear(Eigen::Vector3d(4, 0, 0)));
  EXPECT_THAT(samples[2], IsNear(Eigen::Vector3d(8, 0, 0)));
  EXPECT_THAT(samples[3], IsNear(Eigen::Vector3d(10, 2, 0)));
  EXPECT_THAT(samples[4], IsNear(Eigen::Vector3d(10, 6, 0)));
  EXPECT_THAT(samples[5], IsNear(Eigen::Vector3d(10, 10, 0)));
  EXPECT_THAT(samples[6], IsNear(Eigen::Vector3d(10, 10, 0)));
}

TEST(ResampleGuideTest, StartsAtTheProjectionOfTheCurrentPosition) {
  // (7, -1, 0) projects to s = 7; steps of 2.5 m, horizon 2: s = 7, 9.5, 12.
  const std::vector<Eigen::Vector3d> samples = ResampleGuide(kL, {7, -1, 0}, 2.5, 2);
  ASSERT_EQ(samples.size(), 3u);
  EXPECT_THAT(samples[0], IsNear(Eigen::Vector3d(7, 0, 0)));
  EXPECT_THAT(samples[1], IsNear(Eigen::Vector3d(9.5, 0, 0)));
  EXPECT_THAT(samples[2], IsNear(Eigen::Vector3d(10, 2, 0)));
  // Zero speed: hover at the projection.
  for (const Eigen::Vector3d& p : ResampleGuide(kL, {7, -1, 0}, 0.0, 4)) {
    EXPECT_THAT(p, IsNear(Eigen::Vector3d(7, 0, 0)));
  }
}

TEST(ArcLengthPathTest, SampleReusesTheOutputVector) {
  const ArcLengthPath dut(kL);
  std::vector<Eigen::Vector3d> samples;
  samples.reserve(16);
  const Eigen::Vector3d* data = samples.data();
  dut.Sample(0.0, 1.0, 10, &samples);
  EXPECT_EQ(samples.size(), 11u);
  EXPECT_EQ(samples.data(), data);
  dut.Sample(0.0, 1.0, 0, &samples);
  ASSERT_EQ(samples.size(), 1u);
  EXPECT_THAT(samples[0], IsNear(Eigen::Vector3d(0, 0, 0)));
}

TEST(ArcLengthPathTest, RejectsBadInput) {
  EXPECT_THAT(
      [] {
        ArcLengthPath dut({});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("waypoints must not be empty")));
  EXPECT_THAT(
      [] {
        ArcLengthPath dut({{0, 0, 0}, {kNaN, 0, 0}});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("waypoints[1] is not finite")));
  const ArcLengthPath dut(kL);
  EXPECT_THAT(
      [&] {
        (void)dut.PointAt(kNaN);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("s_m = nan")));
  EXPECT_THAT(
      [&] {
        (void)dut.Project({kNaN, 0, 0});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("p_W is not finite")));
  EXPECT_THAT(
      [&] {
        (void)dut.Project({0, 0, 0}, kNaN);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("min_s_m = nan")));
  EXPECT_THAT(
      [&] {
        (void)dut.Sample(0.0, -1.0, 3);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("step_m = -1")));
  EXPECT_THAT(
      [&] {
        (void)dut.Sample(0.0, 1.0, -1);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("horizon = -1")));
  EXPECT_THAT(
      [&] {
        dut.Sample(0.0, 1.0, 3, nullptr);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("p_W must not be null")));
}

}  // namespace
}  // namespace hmpc::planning
