#include "hmpc/planning/guide_path_planner.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hmpc/geometry/collision_world.h"
#include "hmpc/geometry/path_checks.h"
#include "hmpc/planning/guide_path.h"
#include "hmpc/planning/guide_settings.h"

namespace hmpc::planning {
namespace {

using geometry::Box;
using geometry::CollisionWorld;
using ::testing::HasSubstr;
using V = Eigen::Vector3d;

const Box kWorkspace{V(0, 0, 0), V(100, 100, 100)};

// The seed's problem: start (5, 5, 5), target (80, 80, 80), box [40, 60]^3,
// which the straight line crosses at (50, 50, 50).
const std::vector<Box> kPaperBox = {Box{V(40, 40, 40), V(60, 60, 60)}};

// A wall 45 <= x <= 55 filling the workspace but for a window
// 40 < y < 60, 40 < z < 60, as four boxes around the window.
const std::vector<Box> kWallWithWindow = {
    Box{V(45, 0, 0), V(55, 100, 40)}, Box{V(45, 0, 60), V(55, 100, 100)},
    Box{V(45, 0, 40), V(55, 40, 60)}, Box{V(45, 60, 40), V(55, 100, 60)}};

// A 3 x 3 grid of towers, 10 m square and 90 m tall, on the diagonal's way.
std::vector<Box> MakeCity() {
  std::vector<Box> boxes;
  for (const double x : {20.0, 45.0, 70.0}) {
    for (const double y : {20.0, 45.0, 70.0})
      boxes.push_back(Box{V(x, y, 0), V(x + 10, y + 10, 90)});
  }
  return boxes;
}

// A closed shell, 2 m thick, around the cavity (42, 58)^3: the goal (50, 50, 50)
// inside it is free but unreachable.
std::vector<Box> MakeShell() {
  return {Box{V(40, 40, 40), V(42, 60, 60)}, Box{V(58, 40, 40), V(60, 60, 60)},
          Box{V(40, 40, 40), V(60, 42, 60)}, Box{V(40, 58, 40), V(60, 60, 60)},
          Box{V(40, 40, 40), V(60, 60, 42)}, Box{V(40, 40, 58), V(60, 60, 60)}};
}

std::shared_ptr<const CollisionWorld> MakeWorld(const std::vector<Box>& boxes) {
  return std::make_shared<const CollisionWorld>(boxes, kWorkspace);
}

// Iterations stop the planners; the time limit is only a generous safety net.
GuideSettings TestSettings(GuideAlgorithm algorithm) {
  GuideSettings settings;
  settings.algorithm = algorithm;
  settings.time_limit_s = 60.0;
  return settings;
}

double Length(const std::vector<V>& waypoints) {
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
    length += (waypoints[i + 1] - waypoints[i]).norm();
  }
  return length;
}

// The sampled re-check of a guide, at 10x finer resolution than the planner's.
// The planner has no validity resolution of its own to refine: its motion
// validator checks every segment exactly (FCL capsule-box, see
// planning/internal/fcl_state_validity_checker.h), so the spacing is instead
// 1/10 of the smallest dimension of any box (kFineResolutionFraction): a
// segment that crosses even the thinnest box straight through leaves about ten
// samples inside it. Every sample (both ends of every segment included) is
// checked against every box with the point test of geometry/path_checks.h
// (IsPathCollisionFree of one point: the open box shrunk by the contact
// tolerance), independently of FCL and of the slab test on whole segments.
constexpr double kFineResolutionFraction = 0.1;

void ExpectFreeAtFineResolution(const std::vector<V>& waypoints, const std::vector<Box>& boxes) {
  if (boxes.empty()) return;
  double smallest_m = std::numeric_limits<double>::infinity();
  for (const Box& box : boxes)
    smallest_m = std::min(smallest_m, (box.max_W - box.min_W).minCoeff());
  const double spacing_m = kFineResolutionFraction * smallest_m;
  ASSERT_GT(spacing_m, 0.0);
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
    const V& a = waypoints[i];
    const V& b = waypoints[i + 1];
    const int num_pieces = std::max(1, static_cast<int>(std::ceil((b - a).norm() / spacing_m)));
    for (int j = 0; j <= num_pieces; ++j) {
      const V sample = a + (static_cast<double>(j) / num_pieces) * (b - a);
      EXPECT_TRUE(geometry::IsPathCollisionFree({sample}, boxes))
          << "segment " << i << ", sample " << j << " of " << num_pieces << " at "
          << sample.transpose() << " is inside a box";
    }
  }
}

// The properties every found guide must have, checked independently of the
// planner: exact endpoints, every segment free by the slab test and every
// sample free at 10x finer resolution (ExpectFreeAtFineResolution), inside the
// workspace, and a consistent length.
void ExpectValidGuide(const GuidePath& path, const V& start, const V& goal,
                      const std::vector<Box>& boxes) {
  ASSERT_EQ(path.status, GuideStatus::kFound) << path.message;
  EXPECT_TRUE(path.message.empty()) << path.message;
  ASSERT_GE(path.waypoints.size(), 2u);
  EXPECT_EQ(path.waypoints.front(), start);
  EXPECT_EQ(path.waypoints.back(), goal);
  EXPECT_TRUE(geometry::IsPathCollisionFree(path.waypoints, boxes));
  ExpectFreeAtFineResolution(path.waypoints, boxes);
  for (const V& p : path.waypoints) {
    EXPECT_TRUE(kWorkspace.Contains(p)) << p.transpose();
  }
  EXPECT_NEAR(path.length_m, Length(path.waypoints), 1e-9);
  EXPECT_GE(path.length_m, (goal - start).norm() - 1e-9);
  EXPECT_FALSE(path.time_limit_reached);
  EXPECT_GE(path.time_s, 0.0);
}

class EveryAlgorithmTest : public testing::TestWithParam<GuideAlgorithm> {};

TEST_P(EveryAlgorithmTest, AroundThePaperBox) {
  const GuidePathPlanner dut(MakeWorld(kPaperBox), TestSettings(GetParam()));
  const V start(5, 5, 5);
  const V goal(80, 80, 80);
  const GuidePath path = dut.Plan(start, goal);
  ExpectValidGuide(path, start, goal, kPaperBox);
  EXPECT_FALSE(path.direct);
  EXPECT_GT(path.iterations, 0);
  EXPECT_THAT(path.planner_log, testing::IsEmpty());
}

TEST_P(EveryAlgorithmTest, ThroughTheWindowInAWall) {
  const GuidePathPlanner dut(MakeWorld(kWallWithWindow), TestSettings(GetParam()));
  // Both high on the same side: the straight line hits the wall above the window.
  const V start(10, 20, 80);
  const V goal(90, 20, 80);
  const GuidePath path = dut.Plan(start, goal);
  ExpectValidGuide(path, start, goal, kWallWithWindow);
  // Every way across the wall goes through the window, so the guide is at
  // least the detour to the window's nearest point, (., 40, 60).
  const double detour = 2.0 * std::hypot(45.0 - 10.0, 40.0 - 20.0, 60.0 - 80.0);
  EXPECT_GE(path.length_m, detour);
}

TEST_P(EveryAlgorithmTest, AcrossTheCity) {
  const std::vector<Box> city = MakeCity();
  const GuidePathPlanner dut(MakeWorld(city), TestSettings(GetParam()));
  const V start(5, 5, 10);
  const V goal(95, 95, 10);
  ExpectValidGuide(dut.Plan(start, goal), start, goal, city);
}

INSTANTIATE_TEST_SUITE_P(Planners, EveryAlgorithmTest,
                         testing::Values(GuideAlgorithm::kRrtConnect, GuideAlgorithm::kRrtStar,
                                         GuideAlgorithm::kPrmStar, GuideAlgorithm::kBitStar,
                                         GuideAlgorithm::kInformedRrtStar),
                         [](const testing::TestParamInfo<GuideAlgorithm>& param_info) {
                           return std::string(ToString(param_info.param));
                         });

// PRM* is left out: OMPL grows its roadmap in wall-clock slices.
class ReproducibleAlgorithmTest : public testing::TestWithParam<GuideAlgorithm> {};

TEST_P(ReproducibleAlgorithmTest, SameSeedGivesTheSamePathInOneProcess) {
  GuideSettings settings = TestSettings(GetParam());
  settings.simplify = false;  // compare OMPL's own output
  const std::vector<Box> city = MakeCity();
  const GuidePathPlanner first(MakeWorld(city), settings);
  const GuidePath a = first.Plan({5, 5, 10}, {95, 95, 10});
  const GuidePath b = first.Plan({5, 5, 10}, {95, 95, 10});
  const GuidePath c = GuidePathPlanner(MakeWorld(city), settings).Plan({5, 5, 10}, {95, 95, 10});
  ASSERT_EQ(a.status, GuideStatus::kFound);
  EXPECT_EQ(a.waypoints, b.waypoints);
  EXPECT_EQ(a.waypoints, c.waypoints);
  EXPECT_EQ(a.iterations, b.iterations);
}

INSTANTIATE_TEST_SUITE_P(Planners, ReproducibleAlgorithmTest,
                         testing::Values(GuideAlgorithm::kRrtConnect, GuideAlgorithm::kRrtStar,
                                         GuideAlgorithm::kBitStar,
                                         GuideAlgorithm::kInformedRrtStar),
                         [](const testing::TestParamInfo<GuideAlgorithm>& param_info) {
                           return std::string(ToString(param_info.param));
                         });

TEST(GuidePathPlannerTest, DifferentSeedsGiveDifferentRawPaths) {
  GuideSettings settings = TestSettings(GuideAlgorithm::kRrtConnect);
  settings.simplify = false;
  const std::vector<Box> city = MakeCity();
  const GuidePath a = GuidePathPlanner(MakeWorld(city), settings).Plan({5, 5, 10}, {95, 95, 10});
  settings.seed = 2;
  const GuidePath b = GuidePathPlanner(MakeWorld(city), settings).Plan({5, 5, 10}, {95, 95, 10});
  ASSERT_EQ(a.status, GuideStatus::kFound);
  ASSERT_EQ(b.status, GuideStatus::kFound);
  EXPECT_NE(a.waypoints, b.waypoints);
}

// Attempts: the path kept is the cheapest of the single-seed plans from seed,
// seed + 1, ... (ties: the first), by length, or by flight time at per-axis
// speeds; the same settings give the same path.
TEST(GuidePathPlannerTest, AttemptsKeepTheCheapestOfTheSeeds) {
  const std::vector<Box> city = MakeCity();
  const V start(5, 5, 10);
  const V goal(95, 95, 10);
  for (const bool timed : {false, true}) {
    SCOPED_TRACE(timed ? "flight time" : "length");
    GuideSettings settings = TestSettings(GuideAlgorithm::kRrtConnect);
    settings.seed = 3;
    if (timed) settings.axis_speed_m_s = {5.0, 5.0, 3.0};
    double least = std::numeric_limits<double>::infinity();
    std::uint32_t best_seed = 0;
    for (std::uint32_t seed = 3; seed < 3 + 6; ++seed) {
      GuideSettings one = settings;
      one.seed = seed;
      const GuidePath path = GuidePathPlanner(MakeWorld(city), one).Plan(start, goal);
      ASSERT_EQ(path.status, GuideStatus::kFound);
      EXPECT_EQ(path.attempts, 1);
      const double cost = GuideCost(settings, path.waypoints);
      if (cost < least) {
        least = cost;
        best_seed = seed;
      }
    }
    settings.attempts = 6;
    const GuidePathPlanner dut(MakeWorld(city), settings);
    const GuidePath best = dut.Plan(start, goal);
    ASSERT_EQ(best.status, GuideStatus::kFound);
    ExpectValidGuide(best, start, goal, city);
    EXPECT_EQ(best.attempts, 6);
    EXPECT_EQ(best.seed, best_seed);
    EXPECT_DOUBLE_EQ(best.cost, least);
    EXPECT_EQ(dut.Plan(start, goal).waypoints, best.waypoints);
  }
}

// The flight time of a path at per-axis speeds: each segment as long as its
// slowest axis takes; without speeds, the length.
TEST(GuidePathPlannerTest, GuideCostIsLengthOrFlightTime) {
  GuideSettings settings;
  const std::vector<V> path = {V(0, 0, 0), V(10, 10, 0), V(10, 10, 6)};
  EXPECT_DOUBLE_EQ(GuideCost(settings, path), std::sqrt(200.0) + 6.0);
  settings.axis_speed_m_s = {5.0, 2.0, 3.0};
  EXPECT_DOUBLE_EQ(GuideCost(settings, path), 10.0 / 2.0 + 6.0 / 3.0);
  settings.axis_speed_m_s = {5.0, std::numeric_limits<double>::infinity(), 3.0};
  EXPECT_DOUBLE_EQ(GuideCost(settings, path), 10.0 / 5.0 + 6.0 / 3.0);
  settings.attempts = 0;
  EXPECT_THAT(settings.Validate().value_or(""), HasSubstr("attempts = 0; must be >= 1"));
  settings.attempts = 1;
  settings.axis_speed_m_s[1] = 0.0;
  EXPECT_THAT(settings.Validate().value_or(""), HasSubstr("axis_speed_m_s[1] = 0"));
}

TEST(GuidePathPlannerTest, SimplificationShortensAndKeepsValidity) {
  GuideSettings settings = TestSettings(GuideAlgorithm::kRrtConnect);
  settings.simplify = false;
  const std::vector<Box> city = MakeCity();
  const V start(5, 5, 10);
  const V goal(95, 95, 10);
  const GuidePath raw = GuidePathPlanner(MakeWorld(city), settings).Plan(start, goal);
  settings.simplify = true;
  const GuidePath simplified = GuidePathPlanner(MakeWorld(city), settings).Plan(start, goal);
  ExpectValidGuide(raw, start, goal, city);
  ExpectValidGuide(simplified, start, goal, city);
  // The same seed gives the same raw path, which simplification only shortens.
  EXPECT_LE(simplified.length_m, raw.length_m + 1e-9);
  EXPECT_LE(simplified.waypoints.size(), raw.waypoints.size());
}

// Tautening (GuideSettings::tauten_sweeps) only ever shortens the simplified
// guide, and keeps it valid by the independent slab test. The same seed gives
// the same simplified path with and without it, so the two are comparable.
TEST(GuidePathPlannerTest, TauteningShortensAndKeepsValidity) {
  struct Fixture {
    const char* name;
    std::vector<Box> boxes;
    V start;
    V goal;
  };
  const std::vector<Fixture> fixtures = {{"box", kPaperBox, V(5, 5, 5), V(80, 80, 80)},
                                         {"wall", kWallWithWindow, V(10, 20, 80), V(90, 20, 80)},
                                         {"city", MakeCity(), V(5, 5, 10), V(95, 95, 10)}};
  for (const Fixture& fixture : fixtures) {
    for (const std::uint32_t seed : {1u, 2u, 3u}) {
      SCOPED_TRACE(testing::Message() << fixture.name << ", seed " << seed);
      GuideSettings settings = TestSettings(GuideAlgorithm::kRrtConnect);
      settings.seed = seed;
      settings.tauten_sweeps = 0;
      const GuidePath loose =
          GuidePathPlanner(MakeWorld(fixture.boxes), settings).Plan(fixture.start, fixture.goal);
      settings.tauten_sweeps = GuideSettings{}.tauten_sweeps;
      const GuidePath taut =
          GuidePathPlanner(MakeWorld(fixture.boxes), settings).Plan(fixture.start, fixture.goal);
      ExpectValidGuide(loose, fixture.start, fixture.goal, fixture.boxes);
      ExpectValidGuide(taut, fixture.start, fixture.goal, fixture.boxes);
      EXPECT_LE(taut.length_m, loose.length_m + 1e-9);
    }
  }
}

TEST(GuidePathPlannerTest, TauteningIsDeterministic) {
  const std::vector<Box> city = MakeCity();
  const GuidePathPlanner dut(MakeWorld(city), TestSettings(GuideAlgorithm::kRrtConnect));
  const GuidePath a = dut.Plan({5, 5, 10}, {95, 95, 10});
  const GuidePath b = dut.Plan({5, 5, 10}, {95, 95, 10});
  ASSERT_EQ(a.status, GuideStatus::kFound);
  EXPECT_EQ(a.waypoints, b.waypoints);
}

// The seed's scenario in its own wide workspace [-200, 300]^3, where RRT-Connect
// with simplification alone returns a 406 m detour for seed 1.
//
// Known answer: the straight line (length 75√3 = 129.9 m) crosses the box's
// center. The shortest way around a convex box bends over one edge (or two, over
// a face). The admissible edges join the face nearest the start (a coordinate
// = 40) to the face nearest the goal (another = 60), e.g. x = 60, y = 40,
// 40 <= z <= 60; by symmetry all six give the same length. Over that edge, at
// (60, 40, z), both legs are free and the length is
//   sqrt(55² + 35² + (z − 5)²) + sqrt(20² + 40² + (80 − z)²),
// minimized by unfolding the two legs into one plane about the edge:
//   L* = sqrt((√4250 + √2000)² + 75²) = 133.06 m, at z = 49.5 (inside the edge).
// A path over a face is longer still. So no guide is shorter than L*, and the
// tautened guide should be close to it; simplification alone is not.
TEST(GuidePathPlannerTest, TautenedGuideAroundTheSeedBoxIsNearlyShortest) {
  const double shortest = std::hypot(std::sqrt(4250.0) + std::sqrt(2000.0), 75.0);
  const auto world =
      std::make_shared<const CollisionWorld>(kPaperBox, Box{V(-200, -200, -200), V(300, 300, 300)});
  const V start(5, 5, 5);
  const V goal(80, 80, 80);
  for (const std::uint32_t seed : {1u, 2u, 3u, 4u, 5u}) {
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    GuideSettings settings = TestSettings(GuideAlgorithm::kRrtConnect);
    settings.seed = seed;
    const GuidePath path = GuidePathPlanner(world, settings).Plan(start, goal);
    ASSERT_EQ(path.status, GuideStatus::kFound) << path.message;
    EXPECT_EQ(path.waypoints.front(), start);
    EXPECT_EQ(path.waypoints.back(), goal);
    EXPECT_TRUE(geometry::IsPathCollisionFree(path.waypoints, kPaperBox));
    ExpectFreeAtFineResolution(path.waypoints, kPaperBox);
    EXPECT_GE(path.length_m, shortest - 1e-6);
    EXPECT_LT(path.length_m, 1.05 * shortest);
  }
  // Without tautening, seed 1 is far off: the pass is what brings it in.
  GuideSettings loose = TestSettings(GuideAlgorithm::kRrtConnect);
  loose.tauten_sweeps = 0;
  EXPECT_GT(GuidePathPlanner(world, loose).Plan(start, goal).length_m, 2.0 * shortest);
}

// Known answer: through the window the shortest way bends over its edge
// y = 40, z = 60 (the window's corner nearest the start and the goal), at
// x = 45 and x = 55: 2 * |(35, 20, -20)| + 10 = 2 * 45 + 10 = 100 m.
TEST(GuidePathPlannerTest, TautenedGuideThroughTheWindowIsNearlyShortest) {
  const V start(10, 20, 80);
  const V goal(90, 20, 80);
  for (const std::uint32_t seed : {1u, 2u, 3u}) {
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    GuideSettings settings = TestSettings(GuideAlgorithm::kRrtConnect);
    settings.seed = seed;
    const GuidePath path = GuidePathPlanner(MakeWorld(kWallWithWindow), settings).Plan(start, goal);
    ExpectValidGuide(path, start, goal, kWallWithWindow);
    EXPECT_GE(path.length_m, 100.0 - 1e-6);
    EXPECT_LT(path.length_m, 1.02 * 100.0);
  }
}

TEST(GuidePathPlannerTest, FreeStraightLineIsReturnedDirectly) {
  const GuidePathPlanner dut(MakeWorld(kPaperBox), TestSettings(GuideAlgorithm::kBitStar));
  // Passes over the box's top face, 5 m above it.
  const GuidePath path = dut.Plan({5, 5, 65}, {95, 95, 65});
  ExpectValidGuide(path, {5, 5, 65}, {95, 95, 65}, kPaperBox);
  EXPECT_TRUE(path.direct);
  EXPECT_EQ(path.waypoints.size(), 2u);
  EXPECT_EQ(path.iterations, 0);
  // Touching a face is not a collision: riding the top face z = 60 is direct too.
  EXPECT_TRUE(dut.Plan({5, 50, 60}, {95, 50, 60}).direct);
}

TEST(GuidePathPlannerTest, RobotRadiusKeepsItsClearance) {
  GuideSettings settings = TestSettings(GuideAlgorithm::kRrtConnect);
  settings.robot_radius_m = 3.0;
  const auto world = MakeWorld(kWallWithWindow);
  const GuidePathPlanner dut(world, settings);
  const GuidePath path = dut.Plan({10, 20, 80}, {90, 20, 80});
  ASSERT_EQ(path.status, GuideStatus::kFound) << path.message;
  const geometry::TrajectoryCheck check = world->CheckTrajectory(path.waypoints, 3.0);
  EXPECT_TRUE(check.IsCollisionFree());
  EXPECT_GE(check.min_segment_clearance, -2.0 * geometry::kDefaultContactTolerance);
  // Independent of FCL: the closed-form distance from every segment to every
  // box is at least the radius (up to the contact tolerance, by which the boxes
  // are shrunk for the collision test, times sqrt(3) at a corner).
  for (std::size_t i = 0; i + 1 < path.waypoints.size(); ++i) {
    for (const Box& box : kWallWithWindow) {
      EXPECT_GE(geometry::SegmentSignedDistance(path.waypoints[i], path.waypoints[i + 1], box),
                3.0 - 2.0 * geometry::kDefaultContactTolerance)
          << "segment " << i;
    }
  }
}

TEST(GuidePathPlannerTest, StartOrGoalInCollision) {
  const GuidePathPlanner dut(MakeWorld(kPaperBox), TestSettings(GuideAlgorithm::kRrtConnect));
  GuidePath path = dut.Plan({50, 50, 50}, {80, 80, 80});
  EXPECT_EQ(path.status, GuideStatus::kInvalidStart);
  EXPECT_THAT(path.message, HasSubstr("start (50, 50, 50) is in collision"));
  EXPECT_TRUE(path.waypoints.empty());
  path = dut.Plan({5, 5, 5}, {45, 50, 50});
  EXPECT_EQ(path.status, GuideStatus::kInvalidGoal);
  EXPECT_THAT(path.message, HasSubstr("goal (45, 50, 50) is in collision"));
  EXPECT_TRUE(path.waypoints.empty());
}

TEST(GuidePathPlannerTest, StartOrGoalOutsideTheWorkspaceOrNotFinite) {
  const GuidePathPlanner dut(MakeWorld(kPaperBox), TestSettings(GuideAlgorithm::kRrtConnect));
  GuidePath path = dut.Plan({5, 5, -1}, {80, 80, 80});
  EXPECT_EQ(path.status, GuideStatus::kInvalidStart);
  EXPECT_THAT(path.message, HasSubstr("outside the workspace"));
  path = dut.Plan({5, 5, 5}, {80, 80, std::numeric_limits<double>::quiet_NaN()});
  EXPECT_EQ(path.status, GuideStatus::kInvalidGoal);
  EXPECT_THAT(path.message, HasSubstr("is not finite"));
  // A start on the workspace's boundary is valid.
  EXPECT_EQ(dut.Plan({0, 0, 0}, {80, 80, 80}).status, GuideStatus::kFound);
}

TEST(GuidePathPlannerTest, UnreachableGoalIsNotFoundByBitStar) {
  // BIT* reports no approximate solution: OMPL's TIMEOUT.
  GuideSettings settings = TestSettings(GuideAlgorithm::kBitStar);
  settings.max_iterations = 500;
  const GuidePath path =
      GuidePathPlanner(MakeWorld(MakeShell()), settings).Plan({5, 5, 5}, {50, 50, 50});
  EXPECT_EQ(path.status, GuideStatus::kNotFound);
  EXPECT_THAT(path.message, HasSubstr("iteration limit"));
  EXPECT_TRUE(path.waypoints.empty());
  EXPECT_EQ(path.length_m, 0.0);
  EXPECT_FALSE(path.time_limit_reached);
  EXPECT_EQ(path.iterations, 501);  // the evaluation that said "stop" counts
}

// RRT-Connect (OMPL 1.5) and RRT* return the path to the state nearest the goal.
class ApproximateAlgorithmTest : public testing::TestWithParam<GuideAlgorithm> {};

TEST_P(ApproximateAlgorithmTest, UnreachableGoalGivesAnApproximatePath) {
  GuideSettings settings = TestSettings(GetParam());
  settings.max_iterations = 500;
  const std::vector<Box> shell = MakeShell();
  const V start(5, 5, 5);
  const GuidePath path = GuidePathPlanner(MakeWorld(shell), settings).Plan(start, {50, 50, 50});
  ASSERT_EQ(path.status, GuideStatus::kApproximate);
  EXPECT_FALSE(HasSolution(path.status));
  EXPECT_THAT(path.message, HasSubstr("approximate"));
  ASSERT_GE(path.waypoints.size(), 2u);
  EXPECT_EQ(path.waypoints.front(), start);
  EXPECT_TRUE(geometry::IsPathCollisionFree(path.waypoints, shell));
  ExpectFreeAtFineResolution(path.waypoints, shell);
  // It ends outside the shell, which is closed.
  const Box outer{V(40, 40, 40), V(60, 60, 60)};
  EXPECT_FALSE(outer.ContainsStrictly(path.waypoints.back()));
}

INSTANTIATE_TEST_SUITE_P(Planners, ApproximateAlgorithmTest,
                         testing::Values(GuideAlgorithm::kRrtConnect, GuideAlgorithm::kRrtStar),
                         [](const testing::TestParamInfo<GuideAlgorithm>& param_info) {
                           return std::string(ToString(param_info.param));
                         });

TEST(GuidePathPlannerTest, TimeLimitIsASafetyNet) {
  GuideSettings settings = TestSettings(GuideAlgorithm::kRrtStar);
  settings.max_iterations = std::numeric_limits<std::int64_t>::max();
  settings.time_limit_s = 0.05;
  const GuidePath path =
      GuidePathPlanner(MakeWorld(kPaperBox), settings).Plan({5, 5, 5}, {80, 80, 80});
  // Whatever the machine, the time limit and nothing else stopped RRT*.
  EXPECT_TRUE(path.time_limit_reached);
  EXPECT_TRUE(path.status == GuideStatus::kFound || path.status == GuideStatus::kNotFound ||
              path.status == GuideStatus::kApproximate)
      << path.status;
}

}  // namespace
}  // namespace hmpc::planning
