#include "hmpc/geometry/path_checks.h"

#include <cmath>
#include <limits>
#include <stdexcept>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace hmpc::geometry {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kDistanceTolerance = 1e-12;  // closed forms of small integers
constexpr double kSearchTolerance = 1e-9;     // golden section, segments of ~50 m

// The seed's obstacle: [40, 60]^3.
const Box kPaperBox{Eigen::Vector3d(40, 40, 40), Eigen::Vector3d(60, 60, 60)};

TEST(SignedDistanceTest, KnownAnswers) {
  // Center: 10 m to every face.
  EXPECT_NEAR(SignedDistance({50, 50, 50}, kPaperBox), -10.0, kDistanceTolerance);
  // 10 m in front of the x = 40 face.
  EXPECT_NEAR(SignedDistance({30, 50, 50}, kPaperBox), 10.0, kDistanceTolerance);
  // Beyond the edge x = y = 40: distance to the edge, sqrt(10^2 + 10^2).
  EXPECT_NEAR(SignedDistance({30, 30, 50}, kPaperBox), std::sqrt(200.0), kDistanceTolerance);
  // Beyond the corner (60, 60, 60): sqrt(3 * 10^2).
  EXPECT_NEAR(SignedDistance({70, 70, 70}, kPaperBox), std::sqrt(300.0), kDistanceTolerance);
  // On a face, and 1 m inside the nearest face.
  EXPECT_NEAR(SignedDistance({40, 50, 50}, kPaperBox), 0.0, kDistanceTolerance);
  EXPECT_NEAR(SignedDistance({41, 45, 55}, kPaperBox), -1.0, kDistanceTolerance);
}

TEST(SegmentSignedDistanceTest, KnownAnswers) {
  // Parallel to the x = 40 face, 10 m in front of it, passing its whole width.
  EXPECT_NEAR(SegmentSignedDistance({30, 30, 50}, {30, 70, 50}, kPaperBox), 10.0, kSearchTolerance);
  // Through the center: the deepest point is the center, -10.
  EXPECT_NEAR(SegmentSignedDistance({30, 50, 50}, {70, 50, 50}, kPaperBox), -10.0,
              kSearchTolerance);
  // Parallel to the edge y = z = 40 at (., 30, 30): sqrt(200) all along the box.
  EXPECT_NEAR(SegmentSignedDistance({20, 30, 30}, {80, 30, 30}, kPaperBox), std::sqrt(200.0),
              kSearchTolerance);
  // The minimum at an endpoint: pointing away from the box.
  EXPECT_NEAR(SegmentSignedDistance({35, 50, 50}, {0, 50, 50}, kPaperBox), 5.0, kSearchTolerance);
  // Zero length: the point's distance.
  EXPECT_NEAR(SegmentSignedDistance({30, 50, 50}, {30, 50, 50}, kPaperBox), 10.0,
              kDistanceTolerance);
}

TEST(SegmentIntersectsOpenBoxTest, ThroughTheBox) {
  EXPECT_TRUE(SegmentIntersectsOpenBox({30, 50, 50}, {70, 50, 50}, kPaperBox));
  EXPECT_TRUE(SegmentIntersectsOpenBox({70, 50, 50}, {30, 50, 50}, kPaperBox));
  // Starting inside, ending inside (zero length too).
  EXPECT_TRUE(SegmentIntersectsOpenBox({45, 50, 50}, {55, 52, 58}, kPaperBox));
  EXPECT_TRUE(SegmentIntersectsOpenBox({45, 50, 50}, {45, 50, 50}, kPaperBox));
  // Along the diagonal, entering through the corner (40, 40, 40).
  EXPECT_TRUE(SegmentIntersectsOpenBox({30, 30, 30}, {50, 50, 50}, kPaperBox));
}

TEST(SegmentIntersectsOpenBoxTest, TouchingIsNotIntersecting) {
  // In the plane of the face x = 40.
  EXPECT_FALSE(SegmentIntersectsOpenBox({40, 30, 50}, {40, 70, 50}, kPaperBox));
  // Ending on the face.
  EXPECT_FALSE(SegmentIntersectsOpenBox({30, 50, 50}, {40, 50, 50}, kPaperBox));
  // Crossing the edge x = y = 40 at (40, 40, 50): x + y = 80 on the segment.
  EXPECT_FALSE(SegmentIntersectsOpenBox({35, 45, 50}, {45, 35, 50}, kPaperBox));
  // Through the corner (40, 40, 40) only, along (1, -1, 0).
  EXPECT_FALSE(SegmentIntersectsOpenBox({35, 45, 40}, {45, 35, 40}, kPaperBox));
  // A point on a corner.
  EXPECT_FALSE(SegmentIntersectsOpenBox({40, 40, 40}, {40, 40, 40}, kPaperBox));
}

TEST(SegmentIntersectsOpenBoxTest, NearTheEdge) {
  // x + y = 80 - 0.01 passes 0.01/sqrt(2) outside the edge; x + y = 80 + 0.01 cuts it.
  EXPECT_FALSE(SegmentIntersectsOpenBox({35, 44.99, 50}, {44.99, 35, 50}, kPaperBox));
  EXPECT_TRUE(SegmentIntersectsOpenBox({35, 45.01, 50}, {45.01, 35, 50}, kPaperBox));
  // Stopping short of the box, and on the far side of it.
  EXPECT_FALSE(SegmentIntersectsOpenBox({30, 50, 50}, {39.9, 50, 50}, kPaperBox));
  EXPECT_FALSE(SegmentIntersectsOpenBox({61, 50, 50}, {90, 50, 50}, kPaperBox));
}

TEST(SegmentIntersectsOpenBoxTest, EmptyInteriorIsNeverMet) {
  const Box flat{Eigen::Vector3d(40, 40, 50), Eigen::Vector3d(60, 60, 50)};
  EXPECT_FALSE(SegmentIntersectsOpenBox({50, 50, 0}, {50, 50, 100}, flat));
  const Box inverted{Eigen::Vector3d(60, 60, 60), Eigen::Vector3d(40, 40, 40)};
  EXPECT_FALSE(SegmentIntersectsOpenBox({0, 0, 0}, {100, 100, 100}, inverted));
}

TEST(CountSegmentCollisionsTest, CountsEachSegmentOnce) {
  const std::vector<Box> boxes = {kPaperBox,
                                  Box{Eigen::Vector3d(45, 45, 0), Eigen::Vector3d(55, 55, 45)}};
  // Segment 0 crosses both boxes (counted once); segment 1 rides the top face
  // z = 60; segment 2 is far away.
  const std::vector<Eigen::Vector3d> path = {
      {50, 50, 10}, {50, 50, 60}, {50, 70, 60}, {90, 90, 90}};
  EXPECT_EQ(CountSegmentCollisions(path, boxes), 1);
  EXPECT_FALSE(IsPathCollisionFree(path, boxes));
  EXPECT_TRUE(IsPathCollisionFree({path[1], path[2], path[3]}, boxes));
}

TEST(CountSegmentCollisionsTest, ToleranceAllowsShallowPenetration) {
  // Rides 1e-7 m inside the face x = 40: within the default τ = 1e-6, beyond τ = 0.
  const std::vector<Eigen::Vector3d> path = {{40 + 1e-7, 30, 50}, {40 + 1e-7, 70, 50}};
  EXPECT_EQ(CountSegmentCollisions(path, {kPaperBox}), 0);
  EXPECT_EQ(CountSegmentCollisions(path, {kPaperBox}, 0.0), 1);
}

TEST(IsPathCollisionFreeTest, SinglePointAndEmptyPath) {
  EXPECT_FALSE(IsPathCollisionFree({{50, 50, 50}}, {kPaperBox}));
  EXPECT_TRUE(IsPathCollisionFree({{40, 50, 50}}, {kPaperBox}));
  EXPECT_TRUE(IsPathCollisionFree({}, {kPaperBox}));
}

TEST(CountSegmentCollisionsTest, RejectsBadTolerance) {
  const std::vector<Eigen::Vector3d> path = {{0, 0, 0}, {1, 1, 1}};
  EXPECT_THAT(
      [&] {
        (void)CountSegmentCollisions(path, {kPaperBox}, -1.0);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("contact_tolerance_m = -1")));
  EXPECT_THAT(
      [&] {
        (void)IsPathCollisionFree(path, {kPaperBox}, std::numeric_limits<double>::quiet_NaN());
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("contact_tolerance_m = nan")));
}

}  // namespace
}  // namespace hmpc::geometry
