#include "hmpc/geometry/collision_world.h"

#include <cmath>
#include <limits>
#include <random>
#include <stdexcept>
#include <thread>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hmpc/geometry/path_checks.h"

namespace hmpc::geometry {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kTau = kDefaultContactTolerance;
constexpr double kDistanceTolerance = 1e-12;  // closed forms of small integers
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

const Box kWorkspace{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(100, 100, 100)};
const Box kPaperBox{Eigen::Vector3d(40, 40, 40), Eigen::Vector3d(60, 60, 60)};

CollisionWorld MakePaperWorld() {
  return CollisionWorld({kPaperBox}, kWorkspace);
}

TEST(CollisionWorldTest, PointInsideOutsideAndOnAFace) {
  const CollisionWorld dut = MakePaperWorld();
  EXPECT_FALSE(dut.IsPointFree({50, 50, 50}));
  EXPECT_TRUE(dut.IsPointFree({30, 50, 50}));
  // On a face, an edge, a corner: touching is not a collision.
  EXPECT_TRUE(dut.IsPointFree({40, 50, 50}));
  EXPECT_TRUE(dut.IsPointFree({40, 40, 50}));
  EXPECT_TRUE(dut.IsPointFree({60, 60, 60}));
  // Inside by less than τ is tolerated; by 2τ it is a collision.
  EXPECT_TRUE(dut.IsPointFree({40 + 0.5 * kTau, 50, 50}));
  EXPECT_FALSE(dut.IsPointFree({40 + 2 * kTau, 50, 50}));
}

TEST(CollisionWorldTest, ZeroToleranceMakesTheBoxExactlyOpen) {
  const CollisionWorld dut({kPaperBox}, kWorkspace, /*contact_tolerance_m=*/0.0);
  EXPECT_TRUE(dut.IsPointFree({40, 50, 50}));
  EXPECT_FALSE(dut.IsPointFree({40 + 1e-9, 50, 50}));
  EXPECT_TRUE(dut.IsSegmentFree({40, 30, 50}, {40, 70, 50}));
  EXPECT_FALSE(dut.IsSegmentFree({40 + 1e-9, 30, 50}, {40 + 1e-9, 70, 50}));
}

TEST(CollisionWorldTest, SphereKnownAnswers) {
  const CollisionWorld dut = MakePaperWorld();
  // Radius 1 touching the face x = 40 from outside, and 0.5 m into it.
  EXPECT_TRUE(dut.IsSphereFree({39, 50, 50}, 1.0));
  EXPECT_FALSE(dut.IsSphereFree({39.5, 50, 50}, 1.0));
  // Near the edge x = y = 40: the center is sqrt(2) m from the edge, so a unit
  // sphere is free although it overlaps the box's bounding box grown by 1.
  EXPECT_TRUE(dut.IsSphereFree({39, 39, 50}, 1.0));
  EXPECT_FALSE(dut.IsSphereFree({39, 39, 50}, 1.5));
}

TEST(CollisionWorldTest, SegmentKnownAnswers) {
  const CollisionWorld dut = MakePaperWorld();
  EXPECT_FALSE(dut.IsSegmentFree({30, 50, 50}, {70, 50, 50}));        // through the center
  EXPECT_FALSE(dut.IsSegmentFree({30, 30, 30}, {50, 50, 50}));        // in through the corner
  EXPECT_TRUE(dut.IsSegmentFree({40, 30, 50}, {40, 70, 50}));         // in the face plane
  EXPECT_TRUE(dut.IsSegmentFree({35, 45, 50}, {45, 35, 50}));         // across the edge x = y = 40
  EXPECT_TRUE(dut.IsSegmentFree({35, 45, 40}, {45, 35, 40}));         // through the corner only
  EXPECT_TRUE(dut.IsSegmentFree({35, 44.99, 50}, {44.99, 35, 50}));   // just outside the edge
  EXPECT_FALSE(dut.IsSegmentFree({35, 45.01, 50}, {45.01, 35, 50}));  // just inside it
  EXPECT_FALSE(dut.IsSegmentFree({50, 50, 50}, {50, 50, 50}));        // zero length, inside
  EXPECT_TRUE(dut.IsSegmentFree({30, 50, 50}, {30, 50, 50}));         // zero length, outside
  // A sphere swept along a line 0.8 m in front of the face x = 40.
  EXPECT_FALSE(dut.IsSegmentFree({39.2, 30, 50}, {39.2, 70, 50}, 1.0));
  EXPECT_TRUE(dut.IsSegmentFree({39.2, 30, 50}, {39.2, 70, 50}, 0.5));
  // Both endpoints free, the middle passes through the box: no sampling gap.
  EXPECT_FALSE(dut.IsSegmentFree({0, 50, 50}, {100, 50, 50}));
}

TEST(CollisionWorldTest, DistancesKnownAnswers) {
  const Box second{Eigen::Vector3d(80, 40, 40), Eigen::Vector3d(90, 60, 60)};
  const CollisionWorld dut({kPaperBox, second}, kWorkspace);
  EXPECT_NEAR(dut.SignedDistance({50, 50, 50}), -10.0, kDistanceTolerance);
  // Between the boxes: 8 m from the paper box, 12 m from the second.
  EXPECT_NEAR(dut.SignedDistance({68, 50, 50}), 8.0, kDistanceTolerance);
  EXPECT_NEAR(dut.SphereDistance({68, 50, 50}, 1.5), 6.5, kDistanceTolerance);
  EXPECT_NEAR(dut.SignedDistance({30, 30, 50}), std::sqrt(200.0), kDistanceTolerance);
  EXPECT_NEAR(dut.SegmentSignedDistance({70, 0, 50}, {70, 100, 50}), 10.0, 1e-9);
  const CollisionWorld empty({}, kWorkspace);
  EXPECT_EQ(empty.SignedDistance({50, 50, 50}), std::numeric_limits<double>::infinity());
}

TEST(CollisionWorldTest, WorkspaceIsClosedAndGrownByTheTolerance) {
  const CollisionWorld dut = MakePaperWorld();
  EXPECT_TRUE(dut.IsInWorkspace({0, 50, 100}));
  EXPECT_TRUE(dut.IsInWorkspace({-0.5 * kTau, 50, 50}));
  EXPECT_FALSE(dut.IsInWorkspace({-2 * kTau, 50, 50}));
  EXPECT_FALSE(dut.IsInWorkspace({50, 50, 101}));
  EXPECT_FALSE(dut.IsInWorkspace({kNaN, 50, 50}));
}

TEST(CollisionWorldTest, BoxThinnerThanTwiceTheToleranceNeverCollides) {
  const Box sheet{Eigen::Vector3d(40, 40, 50), Eigen::Vector3d(60, 60, 50 + kTau)};
  const CollisionWorld dut({sheet}, kWorkspace);
  EXPECT_TRUE(dut.IsSegmentFree({50, 50, 0}, {50, 50, 100}));
  EXPECT_TRUE(dut.IsPointFree({50, 50, 50 + 0.5 * kTau}));
}

TEST(CollisionWorldTest, CheckTrajectoryCountsEverything) {
  const CollisionWorld dut = MakePaperWorld();
  // s0 free; s1 free across the box from s0; s2 at the center; s3 above the
  // workspace. Segments: 0 crosses the box, 1 and 2 touch s2.
  const std::vector<Eigen::Vector3d> path = {
      {30, 50, 50}, {70, 50, 50}, {50, 50, 50}, {50, 50, 120}};
  const TrajectoryCheck check = dut.CheckTrajectory(path);
  EXPECT_EQ(check.num_samples, 4);
  EXPECT_EQ(check.sample_collisions, 1);
  EXPECT_EQ(check.first_sample_collision, 2);
  EXPECT_EQ(check.segment_collisions, 3);
  EXPECT_EQ(check.first_segment_collision, 0);
  EXPECT_EQ(check.outside_workspace_samples, 1);
  EXPECT_EQ(check.non_finite_samples, 0);
  EXPECT_NEAR(check.min_clearance, -10.0, kDistanceTolerance);
  EXPECT_NEAR(check.min_segment_clearance, -10.0, 1e-9);
  EXPECT_FALSE(check.IsCollisionFree());
}

TEST(CollisionWorldTest, CheckTrajectoryOfAFreePath) {
  const CollisionWorld dut = MakePaperWorld();
  // Around the box at z = 65, 5 m above its top: the clearance is 5 everywhere
  // above the box, and the first and last samples are farther away.
  const std::vector<Eigen::Vector3d> path = {{30, 30, 65}, {50, 50, 65}, {70, 70, 65}};
  const TrajectoryCheck check = dut.CheckTrajectory(path, /*radius_m=*/1.0);
  EXPECT_TRUE(check.IsCollisionFree());
  EXPECT_EQ(check.first_sample_collision, -1);
  EXPECT_EQ(check.first_segment_collision, -1);
  EXPECT_NEAR(check.min_clearance, 4.0, kDistanceTolerance);
  EXPECT_NEAR(check.min_segment_clearance, 4.0, 1e-9);
}

TEST(CollisionWorldTest, CheckTrajectoryCountsNonFiniteSamplesWithoutThrowing) {
  const CollisionWorld dut = MakePaperWorld();
  const std::vector<Eigen::Vector3d> path = {{30, 50, 50}, {kNaN, 50, 50}, {70, 50, 50}};
  const TrajectoryCheck check = dut.CheckTrajectory(path);
  EXPECT_EQ(check.non_finite_samples, 1);
  EXPECT_EQ(check.segment_collisions, 0);  // neither segment has two finite ends
  EXPECT_FALSE(check.IsCollisionFree());
  EXPECT_TRUE(dut.CheckTrajectory({}).IsCollisionFree());
}

// Oracle: FCL's capsule–box test agrees with the independent slab test on
// random segments, including short ones, axis-aligned ones, and ones in the
// planes of faces (the tie cases of the convention).
TEST(CollisionWorldTest, SegmentCheckMatchesSlabTestOnRandomSegments) {
  std::mt19937 random(20261213);
  std::uniform_real_distribution<double> coordinate(0.0, 100.0);
  std::uniform_real_distribution<double> corner(10.0, 80.0);
  std::uniform_real_distribution<double> side(5.0, 35.0);
  std::vector<Box> boxes;
  for (int i = 0; i < 10; ++i) {
    const Eigen::Vector3d min_W(corner(random), corner(random), corner(random));
    const Eigen::Vector3d size(side(random), side(random), side(random));
    boxes.push_back(Box{min_W, min_W + size});
  }
  const CollisionWorld dut(boxes, kWorkspace);
  const auto random_point = [&] {
    return Eigen::Vector3d(coordinate(random), coordinate(random), coordinate(random));
  };
  int num_colliding = 0;
  constexpr int kNumSegments = 5000;
  for (int k = 0; k < kNumSegments; ++k) {
    Eigen::Vector3d a = random_point();
    Eigen::Vector3d b = random_point();
    switch (k % 5) {
      case 0:  // short
        b = a + 0.02 * (b - a);
        break;
      case 1:  // axis-aligned
        b = a;
        b(k % 3) = coordinate(random);
        break;
      case 2: {  // in the plane of a face of some box
        const Box& box = boxes[static_cast<std::size_t>(k) % boxes.size()];
        const int axis = (k / 5) % 3;
        a(axis) = b(axis) = (k % 2 == 0) ? box.min_W(axis) : box.max_W(axis);
        break;
      }
      default:
        break;
    }
    SCOPED_TRACE(testing::Message()
                 << "segment " << k << ": " << a.transpose() << " -> " << b.transpose());
    const bool expected_free = IsPathCollisionFree({a, b}, boxes);
    ASSERT_EQ(dut.IsSegmentFree(a, b), expected_free);
    if (!expected_free) ++num_colliding;
  }
  // Both answers are well represented, so the agreement means something.
  EXPECT_GT(num_colliding, kNumSegments / 4);
  EXPECT_LT(num_colliding, 3 * kNumSegments / 4);
}

// Oracle for r > 0: the swept sphere meets the open shrunk box iff the
// segment's least distance to it is below r. Cases within 1e-9 of the boundary
// are left out: there the golden-section search is not exact.
TEST(CollisionWorldTest, SweptSphereMatchesSegmentDistanceOnRandomSegments) {
  std::mt19937 random(7);
  std::uniform_real_distribution<double> coordinate(20.0, 80.0);
  std::uniform_real_distribution<double> radius(0.1, 5.0);
  const CollisionWorld dut = MakePaperWorld();
  const Box shrunk = kPaperBox.Inflated(-kTau);
  int num_colliding = 0;
  int num_compared = 0;
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Vector3d a(coordinate(random), coordinate(random), coordinate(random));
    const Eigen::Vector3d b(coordinate(random), coordinate(random), coordinate(random));
    const double r = radius(random);
    const double distance = SegmentSignedDistance(a, b, shrunk);
    if (std::abs(distance - r) < 1e-9) continue;
    ++num_compared;
    const bool expected_free = distance >= r;
    ASSERT_EQ(dut.IsSegmentFree(a, b, r), expected_free)
        << a.transpose() << " -> " << b.transpose() << ", r = " << r;
    if (!expected_free) ++num_colliding;
  }
  EXPECT_GT(num_compared, 2900);
  EXPECT_GT(num_colliding, 300);
  EXPECT_LT(num_colliding, num_compared - 300);
}

// Oracle: FCL's point and sphere tests agree with the closed-form distance.
TEST(CollisionWorldTest, SphereCheckMatchesSignedDistanceOnRandomPoints) {
  std::mt19937 random(11);
  std::uniform_real_distribution<double> coordinate(30.0, 70.0);
  std::uniform_real_distribution<double> radius(0.0, 4.0);
  const CollisionWorld dut = MakePaperWorld();
  const Box shrunk = kPaperBox.Inflated(-kTau);
  for (int k = 0; k < 3000; ++k) {
    const Eigen::Vector3d p(coordinate(random), coordinate(random), coordinate(random));
    const double r = (k % 3 == 0) ? 0.0 : radius(random);
    ASSERT_EQ(dut.IsSphereFree(p, r),
              !(SignedDistance(p, shrunk) < r) && !shrunk.ContainsStrictly(p))
        << p.transpose() << ", r = " << r;
  }
}

// A dense world for the broadphase: 200 random boxes with sides of 1 to 12 m
// (they may overlap), plus two sheets thinner than 2τ, which the tree must
// leave out without shifting the other boxes.
std::vector<Box> MakeManyBoxes(std::mt19937& random) {
  std::uniform_real_distribution<double> corner(0.0, 95.0);
  std::uniform_real_distribution<double> side(1.0, 12.0);
  std::vector<Box> boxes;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d min_W(corner(random), corner(random), corner(random));
    const Eigen::Vector3d size(side(random), side(random), side(random));
    boxes.push_back(Box{min_W, min_W + size});
    if (i == 50 || i == 150) {
      boxes.push_back(Box{min_W, min_W + Eigen::Vector3d(size.x(), size.y(), kTau)});
    }
  }
  return boxes;
}

// Oracle for the broadphase: with 202 boxes, the tree's answers equal those of
// a brute-force loop, both over one-box worlds (the same FCL narrow phase, so
// the answers must agree exactly, also for r > 0) and, for points and
// segments, over the slab test of path_checks.h (independent of FCL). Queries
// mix short and long segments, ones in the planes of faces, and spheres.
TEST(CollisionWorldTest, BroadphaseMatchesBruteForceOnManyBoxes) {
  std::mt19937 random(4242);
  const std::vector<Box> boxes = MakeManyBoxes(random);
  const CollisionWorld dut(boxes, kWorkspace);
  std::vector<CollisionWorld> singles;
  singles.reserve(boxes.size());
  for (const Box& box : boxes) singles.emplace_back(std::vector<Box>{box}, kWorkspace);
  const auto any_single = [&](const auto& collides) {
    for (const CollisionWorld& single : singles) {
      if (collides(single)) return true;
    }
    return false;
  };
  std::uniform_real_distribution<double> coordinate(0.0, 100.0);
  std::uniform_real_distribution<double> step(-8.0, 8.0);
  std::uniform_real_distribution<double> radius(0.1, 3.0);
  const auto random_point = [&] {
    return Eigen::Vector3d(coordinate(random), coordinate(random), coordinate(random));
  };
  constexpr int kNumQueries = 2000;
  int num_segment_collisions = 0;
  int num_sphere_collisions = 0;
  for (int k = 0; k < kNumQueries; ++k) {
    Eigen::Vector3d a = random_point();
    Eigen::Vector3d b = random_point();  // long: across the world
    switch (k % 4) {
      case 0:  // short
        b = a + Eigen::Vector3d(step(random), step(random), step(random));
        break;
      case 1: {  // in the plane of a face of some box
        const Box& box = boxes[static_cast<std::size_t>(k) % boxes.size()];
        const int axis = (k / 4) % 3;
        a(axis) = b(axis) = (k % 8 == 1) ? box.min_W(axis) : box.max_W(axis);
        b = a + 0.1 * (b - a);
        break;
      }
      case 2:  // a point on a face of some box
        a(k % 3) = boxes[static_cast<std::size_t>(k) % boxes.size()].min_W(k % 3);
        b = a;
        break;
      default:
        break;
    }
    SCOPED_TRACE(testing::Message()
                 << "query " << k << ": " << a.transpose() << " -> " << b.transpose());
    // Segments of radius 0, against both oracles.
    const bool segment_free = dut.IsSegmentFree(a, b);
    ASSERT_EQ(segment_free, IsPathCollisionFree({a, b}, boxes));
    ASSERT_EQ(segment_free, !any_single([&](const CollisionWorld& w) {
                return !w.IsSegmentFree(a, b);
              }));
    if (!segment_free) ++num_segment_collisions;
    // Swept spheres and spheres, against the one-box worlds.
    const double r = radius(random);
    ASSERT_EQ(dut.IsSegmentFree(a, b, r), !any_single([&](const CollisionWorld& w) {
                return !w.IsSegmentFree(a, b, r);
              }))
        << "r = " << r;
    const bool sphere_free = dut.IsSphereFree(a, r);
    ASSERT_EQ(sphere_free, !any_single([&](const CollisionWorld& w) {
                return !w.IsSphereFree(a, r);
              }))
        << "r = " << r;
    if (!sphere_free) ++num_sphere_collisions;
    // Points, against the slab oracle's point test.
    ASSERT_EQ(dut.IsPointFree(a), IsPathCollisionFree({a}, boxes));
  }
  // Both answers are well represented, so the agreement means something.
  EXPECT_GT(num_segment_collisions, kNumQueries / 10);
  EXPECT_LT(num_segment_collisions, 9 * kNumQueries / 10);
  EXPECT_GT(num_sphere_collisions, kNumQueries / 20);
  EXPECT_LT(num_sphere_collisions, 9 * kNumQueries / 10);
}

// CheckTrajectory() goes through the same tree: on a random polyline among
// many boxes it counts the segments the slab oracle counts.
TEST(CollisionWorldTest, CheckTrajectoryMatchesSlabCountOnManyBoxes) {
  std::mt19937 random(99);
  const std::vector<Box> boxes = MakeManyBoxes(random);
  const CollisionWorld dut(boxes, kWorkspace);
  std::uniform_real_distribution<double> coordinate(0.0, 100.0);
  std::vector<Eigen::Vector3d> path;
  for (int i = 0; i < 300; ++i) {
    path.emplace_back(coordinate(random), coordinate(random), coordinate(random));
  }
  const TrajectoryCheck check = dut.CheckTrajectory(path);
  const int expected = CountSegmentCollisions(path, boxes);
  EXPECT_EQ(check.segment_collisions, expected);
  EXPECT_GT(expected, 0);
  EXPECT_LT(expected, 299);
}

TEST(CollisionWorldTest, QueriesFromSeveralThreadsAgree) {
  const CollisionWorld dut = MakePaperWorld();
  std::vector<Eigen::Vector3d> points;
  for (int i = 0; i <= 100; ++i) points.emplace_back(i, 50, 50);
  const auto count_free = [&] {
    int count = 0;
    for (int repeat = 0; repeat < 20; ++repeat) {
      for (std::size_t i = 0; i + 1 < points.size(); ++i) {
        count += dut.IsSegmentFree(points[i], points[i + 1]) ? 1 : 0;
      }
    }
    return count;
  };
  int counts[2] = {0, 0};
  std::thread other([&] {
    counts[1] = count_free();
  });
  counts[0] = count_free();
  other.join();
  // Segments [i, i+1] with i in 40..59 meet the box: 80 free per repeat.
  EXPECT_EQ(counts[0], 20 * 80);
  EXPECT_EQ(counts[1], 20 * 80);
}

TEST(CollisionWorldTest, MovedWorldAnswersTheSame) {
  CollisionWorld source = MakePaperWorld();
  const CollisionWorld dut(std::move(source));
  EXPECT_FALSE(dut.IsPointFree({50, 50, 50}));
  EXPECT_EQ(dut.obstacles().size(), 1u);
}

TEST(CollisionWorldTest, ConstructorRejectsBadInput) {
  const Box inverted{Eigen::Vector3d(60, 40, 40), Eigen::Vector3d(40, 60, 60)};
  EXPECT_THAT(
      [&] {
        CollisionWorld dut({kPaperBox, inverted}, kWorkspace);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("obstacles[1] = Box{")));
  const Box nan_box{Eigen::Vector3d(kNaN, 40, 40), Eigen::Vector3d(60, 60, 60)};
  EXPECT_THAT(
      [&] {
        CollisionWorld dut({nan_box}, kWorkspace);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("obstacles[0]")));
  EXPECT_THAT(
      [&] {
        CollisionWorld dut({kPaperBox}, inverted);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("workspace = Box{")));
  EXPECT_THAT(
      [&] {
        CollisionWorld dut({kPaperBox}, kWorkspace, -1e-3);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("contact_tolerance_m = -0.001")));
  EXPECT_THAT(
      [&] {
        CollisionWorld dut({kPaperBox}, kWorkspace, kNaN);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("contact_tolerance_m = nan")));
}

TEST(CollisionWorldTest, QueriesRejectBadInput) {
  const CollisionWorld dut = MakePaperWorld();
  EXPECT_THAT(
      [&] {
        (void)dut.IsPointFree({kNaN, 0, 0});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("p_W = Eigen::Vector3d(nan")));
  EXPECT_THAT(
      [&] {
        (void)dut.IsSphereFree({0, 0, 0}, -1.0);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("radius_m = -1")));
  EXPECT_THAT(
      [&] {
        (void)dut.IsSegmentFree({0, 0, 0}, {kNaN, 0, 0});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("p_W_end")));
  EXPECT_THAT(
      [&] {
        (void)dut.SignedDistance({0, kNaN, 0});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("p_W")));
  EXPECT_THAT(
      [&] {
        (void)dut.CheckTrajectory({}, kNaN);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("radius_m = nan")));
}

}  // namespace
}  // namespace hmpc::geometry
