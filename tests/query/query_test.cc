// The query's own pieces (tools/query/query.h): the guide sampler's progress,
// spacing and reference rules on hand-made guides, and the verification of an
// executed trajectory against the obstacles as given.

#include "hmpc/tools/query/query.h"

#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hmpc/geometry/box.h"
#include "hmpc/geometry/collision_world.h"
#include "hmpc/geometry/path_checks.h"
#include "hmpc/mpc/closed_loop.h"
#include "hmpc/mpc/hybrid_mpc_problem.h"
#include "hmpc/mpc/miqp/face_branch_and_bound.h"
#include "hmpc/planning/guide_path.h"
#include "hmpc/scenarios/load_scenario.h"
#include "hmpc/scenarios/scenario.h"

namespace hmpc::query {
namespace {

using geometry::Box;
using geometry::CollisionWorld;
using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;
using V = Eigen::Vector3d;

constexpr double kTolerance = 1e-12;  // the sampler's arithmetic is exact up to rounding

const Box kWorkspace{V(0, 0, 0), V(100, 100, 100)};
// A pillar through the whole height: a guide at z = 50 must go round it in x–y.
const Box kPillar{V(40, 40, 0), V(60, 60, 100)};

std::shared_ptr<const CollisionWorld> MakePillarWorld() {
  return std::make_shared<const CollisionWorld>(std::vector<Box>{kPillar}, kWorkspace);
}

planning::GuidePath MakeGuide(std::vector<V> waypoints) {
  planning::GuidePath guide;
  guide.status = planning::GuideStatus::kFound;
  guide.waypoints = std::move(waypoints);
  return guide;
}

// A point mass whose position moves by the input each step: x+ = x + u,
// p = x (nx = nu = 3, Ad = Bd = C = I). Then G_j = C Ad^j Bd = I for every j,
// and from hover the reach along a unit d in N steps is
//   D_N(d) = N Σ_i (|d_i| (upper_i − lower_i)/2 + d_i (upper_i + lower_i)/2),
// so NominalStepLength = D_N / N has a closed form. Only the sampler's fields
// (model, input bounds, terminal) are filled.
mpc::HybridMpcSpec MakeIntegratorSpec(mpc::TerminalKind terminal, const V& u_lower = V(-1, -1, -1),
                                      const V& u_upper = V(1, 1, 1)) {
  mpc::HybridMpcSpec spec;
  spec.model.Ad = Eigen::Matrix3d::Identity();
  spec.model.Bd = Eigen::Matrix3d::Identity();
  spec.model.C = Eigen::Matrix3d::Identity();
  spec.model.Ts = 1.0;
  spec.u_lower = u_lower;
  spec.u_upper = u_upper;
  spec.horizon = 4;
  spec.terminal = terminal;
  spec.workspace = kWorkspace;
  return spec;
}

// The state of the integrator at position p.
Eigen::VectorXd At(const V& p) {
  return Eigen::VectorXd(p);
}

void ExpectPositions(const std::vector<V>& actual, const std::vector<V>& expected) {
  ASSERT_EQ(actual.size(), expected.size());
  for (std::size_t k = 0; k < expected.size(); ++k) {
    EXPECT_NEAR((actual[k] - expected[k]).norm(), 0.0, 1e-9)
        << "sample " << k << ": " << actual[k].transpose() << " vs " << expected[k].transpose();
  }
}

// --- (1) Progress follows the vehicle, not the clock --------------------------

// Straight guide (0, 10, 50) → (100, 10, 50), L = 100, terminal equality, so
// step = (L − s_0) / N with N = 4.
//   x at (10, 10, 50): s_0 = 10, step = 22.5, samples at x = 32.5, 55, 77.5, 100.
//   x at (30, 12, 50) (2 m off the guide): s_0 = 30, step = 17.5, x = 47.5, 65, 82.5, 100.
//   x back at (10, 10, 50): the nearest point not behind s_0 = 30 is s = 30 again.
TEST(MakeGuideSamplerTest, ProgressFollowsTheVehicleNotTheStepIndex) {
  const mpc::GuideSampler dut =
      MakeGuideSampler(MakeGuide({V(0, 10, 50), V(100, 10, 50)}),
                       MakeIntegratorSpec(mpc::TerminalKind::kEquality), MakePillarWorld());
  const V start(10, 10, 50);
  const std::vector<V> at_start = {start, V(32.5, 10, 50), V(55, 10, 50), V(77.5, 10, 50),
                                   V(100, 10, 50)};
  // The same state at later steps: the same samples.
  for (const int k : {0, 1, 5, 40}) {
    SCOPED_TRACE(testing::Message() << "k = " << k);
    ExpectPositions(dut(At(start), k, 4).positions, at_start);
  }
  // Forward along the guide: the samples move forward with it.
  const V ahead(30, 12, 50);
  ExpectPositions(dut(At(ahead), 6, 4).positions,
                  {ahead, V(47.5, 10, 50), V(65, 10, 50), V(82.5, 10, 50), V(100, 10, 50)});
  // Backward: progress stays at s = 30; only p_0 (the vehicle itself) moves.
  ExpectPositions(dut(At(start), 7, 4).positions,
                  {start, V(47.5, 10, 50), V(65, 10, 50), V(82.5, 10, 50), V(100, 10, 50)});
}

// A guide up the west side of a thin wall (x in [9, 11], y in [0, 50]), round
// its end and back down the east side. The integrator with inputs of ±20 and
// horizon 8 spaces the samples L/N = 110/8 = 13.75 m apart. From (7, 40):
// s = 40, 53.75 (on the top, (8.75, 52)), 67.5 (east side, (13, 42.5)), ...
// The east-side samples are hidden behind the wall, and their arc length
// (27.5 m and more) is over 1.5 times the straight distance (6.9 m): they stay
// at the last sample before them. Without the wall they are kept.
TEST(MakeGuideSamplerTest, SamplesBehindAHairpinOfTheGuideStayAtTheBend) {
  const planning::GuidePath guide =
      MakeGuide({V(7, 0, 50), V(7, 52, 50), V(13, 52, 50), V(13, 0, 50)});
  const mpc::HybridMpcSpec spec =
      MakeIntegratorSpec(mpc::TerminalKind::kCost, V(-20, -20, -20), V(20, 20, 20));
  const auto walled = std::make_shared<const CollisionWorld>(
      std::vector<Box>{Box{V(9, 0, 0), V(11, 50, 100)}}, kWorkspace);
  const auto open = std::make_shared<const CollisionWorld>(std::vector<Box>{}, kWorkspace);
  const V here(7, 40, 50);
  const V bend(8.75, 52, 50);
  std::vector<V> expected(9, bend);
  expected[0] = here;
  ExpectPositions(MakeGuideSampler(guide, spec, walled)(At(here), 3, 8).positions, expected);
  const std::vector<V> unwalled = MakeGuideSampler(guide, spec, open)(At(here), 3, 8).positions;
  ASSERT_EQ(unwalled.size(), 9u);
  EXPECT_NEAR((unwalled[2] - V(13, 42.5, 50)).norm(), 0.0, kTolerance);
}

// --- (2) The spacing rule -----------------------------------------------------

// Integrator, inputs ±1: D_N(±e_x) = N · 1, so v_nom·Ts = 1 m per step.
// Diagonal d = (1, 1, 0)/√2: D_N = N (1/√2 + 1/√2) = N √2.
// Asymmetric u_x ∈ [−0.5, 2] (half 1.25, mid 0.75): D_N(+e_x) = N (1.25 + 0.75)
// = 2N and D_N(−e_x) = N (1.25 − 0.75) = 0.5 N. Each is then divided by N.
TEST(NominalStepLengthTest, KnownAnswersForAnIntegrator) {
  const mpc::HybridMpcSpec spec = MakeIntegratorSpec(mpc::TerminalKind::kCost);
  for (const int horizon : {1, 4, 9}) {
    SCOPED_TRACE(testing::Message() << "N = " << horizon);
    EXPECT_NEAR(NominalStepLength(spec.model, spec.u_lower, spec.u_upper, V(1, 0, 0), horizon), 1.0,
                kTolerance);
    EXPECT_NEAR(NominalStepLength(spec.model, spec.u_lower, spec.u_upper, V(0, 0, -3), horizon),
                1.0, kTolerance);
    EXPECT_NEAR(NominalStepLength(spec.model, spec.u_lower, spec.u_upper, V(2, 2, 0), horizon),
                std::sqrt(2.0), kTolerance);
  }
  const V lower(-0.5, -1, -1);
  const V upper(2, 1, 1);
  EXPECT_NEAR(NominalStepLength(spec.model, lower, upper, V(1, 0, 0), 4), 2.0, kTolerance);
  EXPECT_NEAR(NominalStepLength(spec.model, lower, upper, V(-1, 0, 0), 4), 0.5, kTolerance);
}

// The claim of the header: the R-50 at Ts = 1 s with the suite's ±1 inputs
// reaches at least 399 m per step along every axis for N ≥ 4 (the suite's
// guide steps are at most ~21 m, so the nominal speed never binds there).
TEST(NominalStepLengthTest, R50WithTheSuiteInputsIsFarFasterThanAnyGuideStep) {
  const scenarios::Scenario scenario =
      scenarios::LoadScenario(std::string(HMPC_SOURCE_DIR) + "/scenarios/box.yaml");
  const mpc::HybridMpcSpec spec = MakeSpec(scenario);
  for (const int horizon : {4, 6, 8}) {
    for (const V& d : {V(1, 0, 0), V(-1, 0, 0), V(0, 1, 0), V(0, -1, 0), V(0, 0, 1), V(0, 0, -1)}) {
      EXPECT_GE(NominalStepLength(spec.model, spec.u_lower, spec.u_upper, d, horizon), 399.0)
          << "N = " << horizon << ", d = " << d.transpose();
    }
  }
}

TEST(NominalStepLengthTest, RejectsBadArguments) {
  const mpc::HybridMpcSpec spec = MakeIntegratorSpec(mpc::TerminalKind::kCost);
  EXPECT_THAT(
      [&] {
        (void)NominalStepLength(spec.model, spec.u_lower, spec.u_upper, V(1, 0, 0), 0);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("horizon = 0")));
  EXPECT_THAT(
      [&] {
        (void)NominalStepLength(spec.model, spec.u_lower, spec.u_upper, V(0, 0, 0), 4);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("direction")));
  EXPECT_THAT(
      [&] {
        (void)NominalStepLength(spec.model, Eigen::VectorXd::Zero(2), spec.u_upper, V(1, 0, 0), 4);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("input bounds")));
  EXPECT_THAT(
      [&] {
        (void)NominalStepLength(spec.model, spec.u_upper, spec.u_lower, V(1, 0, 0), 4);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("input bounds")));
  mpc::DiscreteModel bad = spec.model;
  bad.C = Eigen::MatrixXd::Identity(2, 3);
  EXPECT_THAT(
      [&] {
        (void)NominalStepLength(bad, spec.u_lower, spec.u_upper, V(1, 0, 0), 4);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("C 2x3")));
}

// Straight guide (0, 10, 50) → (100, 10, 50), L = 100, N = 4, integrator.
//   terminal cost, ±1 inputs: step = min(100/4, 1) = 1 → x = 1, 2, 3, 4.
//   terminal cost, 2 m before the end: the same step, clamped → 99, 100, 100, 100.
//   terminal equality: step = 100/4 = 25 whatever the model → 25, 50, 75, 100.
//   terminal cost, u_x ∈ [−0.5, 2]: along +x step = min(25, 2) = 2; on the
//   reversed guide (along −x) step = min(25, 0.5) = 0.5.
TEST(MakeGuideSamplerTest, SpacingIsTheNominalSpeedCappedByTheRestOfTheGuide) {
  const planning::GuidePath guide = MakeGuide({V(0, 10, 50), V(100, 10, 50)});
  const V start(0, 10, 50);
  {
    SCOPED_TRACE("terminal cost");
    const mpc::GuideSampler dut =
        MakeGuideSampler(guide, MakeIntegratorSpec(mpc::TerminalKind::kCost), MakePillarWorld());
    ExpectPositions(dut(At(start), 0, 4).positions,
                    {start, V(1, 10, 50), V(2, 10, 50), V(3, 10, 50), V(4, 10, 50)});
    const V near_end(98, 10, 50);
    ExpectPositions(dut(At(near_end), 1, 4).positions,
                    {near_end, V(99, 10, 50), V(100, 10, 50), V(100, 10, 50), V(100, 10, 50)});
  }
  {
    SCOPED_TRACE("terminal equality");
    const mpc::GuideSampler dut = MakeGuideSampler(
        guide, MakeIntegratorSpec(mpc::TerminalKind::kEquality), MakePillarWorld());
    ExpectPositions(dut(At(start), 0, 4).positions,
                    {start, V(25, 10, 50), V(50, 10, 50), V(75, 10, 50), V(100, 10, 50)});
  }
  {
    SCOPED_TRACE("asymmetric inputs");
    const mpc::HybridMpcSpec spec =
        MakeIntegratorSpec(mpc::TerminalKind::kCost, V(-0.5, -1, -1), V(2, 1, 1));
    const mpc::GuideSampler forward = MakeGuideSampler(guide, spec, MakePillarWorld());
    ExpectPositions(forward(At(start), 0, 4).positions,
                    {start, V(2, 10, 50), V(4, 10, 50), V(6, 10, 50), V(8, 10, 50)});
    const V end(100, 10, 50);
    const mpc::GuideSampler backward =
        MakeGuideSampler(MakeGuide({end, start}), spec, MakePillarWorld());
    ExpectPositions(backward(At(end), 0, 4).positions,
                    {end, V(99.5, 10, 50), V(99, 10, 50), V(98.5, 10, 50), V(98, 10, 50)});
  }
}

// With a speed limit the samples move at the fastest pace it allows along the
// guide: on the straight guide above, |ṗ_x| ≤ 2.5 m/s at Ts = 1 s gives 2.5 m per
// step whatever the inputs allow. The progress reference is the goal state at
// those samples (k = 0 too, at the guide point nearest the vehicle): with no
// velocity states, positions only.
TEST(MakeGuideSamplerTest, WithASpeedLimitTheSamplesMoveAtItsPace) {
  const planning::GuidePath guide = MakeGuide({V(0, 10, 50), V(100, 10, 50)});
  mpc::HybridMpcSpec spec = MakeIntegratorSpec(mpc::TerminalKind::kCost);
  spec.x_goal = Eigen::VectorXd(V(100, 10, 50));
  GuidePace pace;
  pace.speed_limit_m_s = V(2.5, 2.5, 2.5);
  pace.reference = mpc::CostReference::kGuideProgress;
  const mpc::GuideSampler dut = MakeGuideSampler(guide, spec, MakePillarWorld(), pace);
  const V start(10, 10, 50);
  const mpc::GuideSamples samples = dut(At(start), 0, 4);
  ExpectPositions(samples.positions,
                  {start, V(12.5, 10, 50), V(15, 10, 50), V(17.5, 10, 50), V(20, 10, 50)});
  ASSERT_EQ(samples.stage_references.size(), 5u);
  for (int k = 0; k <= 4; ++k) {
    EXPECT_LT((samples.stage_references[k] - V(10 + 2.5 * k, 10, 50)).norm(), 1e-9) << k;
  }
  // Diagonally, the slowest axis decides: d = (1, 1, 0)/√2 with limits (2.5, 1, ·)
  // gives v = 1·√2 m/s along the guide, 1 m per step on each axis.
  const planning::GuidePath diagonal = MakeGuide({V(0, 0, 50), V(100, 100, 50)});
  pace.speed_limit_m_s = V(2.5, 1.0, 2.5);
  const mpc::GuideSampler slow = MakeGuideSampler(diagonal, spec, MakePillarWorld(), pace);
  ExpectPositions(slow(At(V(0, 0, 50)), 0, 2).positions, {V(0, 0, 50), V(1, 1, 50), V(2, 2, 50)});
}

// --- (3) The reference --------------------------------------------------------

// A guide round the pillar [40, 60]² (full height) at z = 50:
//   w0 (20, 50, 50) → w1 (40, 35, 50) → w2 (60, 35, 50) → w3 (80, 50, 50).
// From w0 the segment to w2 enters the pillar (at x = 41, y = 42.1) and the one
// to w3 runs along y = 50 through it, so the reference is w1. From w1, w3 is
// hidden (the segment is at y > 40 for 53.3 < x < 60), w2 is not: w2. From
// (55, 35, 50) on w1–w2 the segment to w3 is at y = 38 < 40 where it leaves the
// pillar's x range (x = 60), so the goal w3 is in sight and is the reference.
TEST(MakeGuideSamplerTest, ReferenceIsTheFarthestGuideVertexInLineOfSight) {
  const std::vector<V> w = {V(20, 50, 50), V(40, 35, 50), V(60, 35, 50), V(80, 50, 50)};
  const auto world = MakePillarWorld();
  // The hand-made guide itself must be free, or the test proves nothing.
  ASSERT_TRUE(geometry::IsPathCollisionFree(w, {kPillar}));
  ASSERT_FALSE(world->IsSegmentFree(w[0], w[2]));
  ASSERT_FALSE(world->IsSegmentFree(w[1], w[3]));
  const mpc::GuideSampler dut =
      MakeGuideSampler(MakeGuide(w), MakeIntegratorSpec(mpc::TerminalKind::kCost), world);
  EXPECT_EQ(dut(At(w[0]), 0, 4).reference, w[1]);
  EXPECT_EQ(dut(At(w[1]), 1, 4).reference, w[2]);
  EXPECT_EQ(dut(At(V(55, 35, 50)), 2, 4).reference, w[3]);
  EXPECT_EQ(dut(At(w[3]), 3, 4).reference, w[3]);
}

TEST(MakeGuideSamplerTest, RejectsAnEmptyGuideOrNoWorld) {
  const mpc::HybridMpcSpec spec = MakeIntegratorSpec(mpc::TerminalKind::kCost);
  EXPECT_THROW((void)MakeGuideSampler(MakeGuide({}), spec, MakePillarWorld()),
               std::invalid_argument);
  EXPECT_THAT(
      [&] {
        (void)MakeGuideSampler(MakeGuide({V(0, 0, 0)}), spec, nullptr);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("world")));
}

// --- Verification against the obstacles as given -------------------------------

// l_shape with mpc.clearance = 2 m (its file says 1 m), flown as the seed
// would (no state limits, the cost toward the goal, chords only): the MIQP
// keeps the vehicle outside the boxes grown by 2 m (+ 0.1 mm of solver
// margin), and the optimal path rides that grown boundary round the corner.
// So, measured to the boxes as given, every segment clears them by at least
// 2 m and the closest one by at most a little more (with the old meaning,
// distances to the inflated boxes, the closest segment would be at ~0.1 mm).
// min_clearance and min_segment_clearance are recomputed independently of FCL
// in closed form.
// solver.time_limit bounds the whole step: a limit shorter than any set-up
// leaves no step a search (deterministic: a set-up takes far more than 100 ns).
TEST(RunLoopTest, TheTimeLimitCoversTheSetUp) {
  scenarios::Scenario scenario =
      scenarios::LoadScenario(std::string(HMPC_SOURCE_DIR) + "/scenarios/box.yaml");
  scenarios::ApplyOverride(&scenario, "time-limit", "1e-7");
  const Query planned = RunQuery(scenario);
  const mpc::ClosedLoopResult& loop = planned.outcome.loop;
  ASSERT_FALSE(loop.steps.empty());
  for (const mpc::StepReport& step : loop.steps) {
    EXPECT_EQ(step.status, mpc::BnbStatus::kLimitNoSolution);
    EXPECT_EQ(step.info.nodes_explored, 0);
    EXPECT_EQ(step.info.qp_solves, 0);
    EXPECT_GT(step.step_time_s, 1e-7);
    EXPECT_GE(step.step_time_s, step.setup_time_s + step.info.solve_time_s);
  }
  // Step 0 has no previous plan to fall back on.
  EXPECT_EQ(loop.status, mpc::ClosedLoopStatus::kNoSolution);
  EXPECT_EQ(loop.steps.size(), 1u);
}

// Out of memory in a step ends the loop as an outcome that names the step; the
// steps before it stand, each with its next state.
TEST(RunLoopTest, OutOfMemoryInAStepIsAnErrorNamingTheStep) {
  const scenarios::Scenario scenario =
      scenarios::LoadScenario(std::string(HMPC_SOURCE_DIR) + "/scenarios/box.yaml");
  const auto world = MakeWorld(scenario);
  const planning::GuidePath guide = PlanGuide(scenario, world);
  const mpc::HybridMpcSpec spec = MakeSpec(scenario);
  const mpc::GuideSampler sample =
      MakeGuideSampler(UsableGuide(scenario, guide), spec, world, MakeGuidePace(scenario));
  const mpc::GuideSampler failing = [&](const Eigen::VectorXd& x, int k, int horizon) {
    if (k == 2) throw std::bad_alloc();
    return sample(x, k, horizon);
  };
  const mpc::ClosedLoopResult loop = mpc::RunClosedLoop(
      spec, scenario.start.state, MakeLoopSettings(scenario, scenario.solver.warm_start), failing);
  EXPECT_EQ(loop.status, mpc::ClosedLoopStatus::kError);
  EXPECT_EQ(loop.message, "step 2: out of memory");
  EXPECT_EQ(loop.steps.size(), 2u);
  EXPECT_EQ(loop.states.size(), 3u);
}

TEST(RunLoopTest, VerificationMeasuresTheRawBoxes) {
  scenarios::Scenario scenario =
      scenarios::LoadScenario(std::string(HMPC_SOURCE_DIR) + "/scenarios/l_shape.yaml");
  scenarios::ApplyOverrides(
      &scenario,
      {{"limits", "none"}, {"reference", "goal"}, {"path-safe", "false"}, {"clearance", "2.0"}});
  scenarios::ApplyOverride(&scenario, "time-limit", "1e6");  // node limits decide, not the clock
  const double clearance = scenario.mpc.clearance_m;
  ASSERT_EQ(clearance, 2.0);
  const auto world = MakeWorld(scenario);
  const planning::GuidePath guide = PlanGuide(scenario, world);
  const LoopOutcome outcome = RunLoop(scenario, world, guide, scenario.solver.warm_start);
  ASSERT_EQ(outcome.loop.status, mpc::ClosedLoopStatus::kReached) << outcome.loop.message;
  ASSERT_GE(outcome.executed.size(), 2u);

  std::vector<Box> raw;
  for (const scenarios::Obstacle& obstacle : scenario.obstacles) raw.push_back(obstacle.box);
  double sample_clearance = std::numeric_limits<double>::infinity();
  for (const V& p : outcome.executed) {
    for (const Box& box : raw) {
      sample_clearance = std::min(sample_clearance, geometry::SignedDistance(p, box));
    }
  }
  double segment_clearance = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i + 1 < outcome.executed.size(); ++i) {
    for (const Box& box : raw) {
      segment_clearance = std::min(
          segment_clearance,
          geometry::SegmentSignedDistance(outcome.executed[i], outcome.executed[i + 1], box));
    }
  }

  const geometry::TrajectoryCheck& check = outcome.check;
  EXPECT_TRUE(check.IsCollisionFree());
  EXPECT_EQ(check.sample_collisions, 0);
  EXPECT_EQ(check.segment_collisions, 0);
  EXPECT_EQ(check.num_samples, static_cast<int>(outcome.executed.size()));
  EXPECT_NEAR(check.min_clearance, sample_clearance, 1e-9);
  EXPECT_NEAR(check.min_segment_clearance, segment_clearance, 1e-6);
  EXPECT_GE(check.min_clearance, clearance - 1e-6);
  EXPECT_GE(check.min_segment_clearance, clearance - 1e-6);
  EXPECT_LE(check.min_segment_clearance, clearance + 1e-3);
  EXPECT_TRUE(geometry::IsPathCollisionFree(outcome.executed, raw));
}

// A start on no face of the box grown by the solver margin (and, path-safe,
// the first sample's margins) is rejected with the box, the point and the
// distance to move; a little farther out it is accepted. The rejected point
// is a real infeasibility: the step's MIQP from there has no solution.
TEST(MakeSpecTest, RejectsAFixedPointInsideTheSolverMargin) {
  const std::string start_goal = "start: {position: [X, 50, 50]}\ngoal: {position: [10, 10, 10]}\n";
  const auto with_x = [&](double offset, const std::string& more) {
    std::string text = start_goal;
    text.replace(text.find('X'), 1, std::to_string(39.0 - offset));
    return scenarios::LoadScenarioFromString(
        "name: beside\nmodel: r50\nsample_time: 1.0\n"
        "input: {lower: [-1, -1, -1, -1], upper: [1, 1, 1, 1]}\n"
        "workspace: {min: [0, 0, 0], max: [100, 100, 100]}\n"
        "obstacles:\n  - {name: block, min: [40, 40, 40], max: [60, 60, 60]}\n" +
            text + more,
        "beside.yaml", ".");
  };
  const std::string chords = "mpc: {horizon: 4, clearance: 1.0, path_safe: false}\n";
  const std::string flown = "mpc: {horizon: 4, clearance: 1.0}\n";
  // 0.05 mm outside the inflated box: the loader accepts it (touching is allowed).
  for (const std::string& mpc_section : {chords, flown}) {
    const scenarios::Scenario inside = with_x(5e-5, mpc_section);
    EXPECT_THAT(
        [&] {
          (void)MakeSpec(inside);
        },
        ThrowsMessage<scenarios::ScenarioError>(
            AllOf(HasSubstr("start.position"), HasSubstr("obstacles[0] \"block\""),
                  HasSubstr("solver margin of 0.0001 m"), HasSubstr("further out"))));
  }
  // With path_safe the first sample's margins come on top: 1 mm out is not enough.
  EXPECT_THAT(
      [&] {
        (void)MakeSpec(with_x(1e-3, flown));
      },
      ThrowsMessage<scenarios::ScenarioError>(HasSubstr("flown-path margins")));
  EXPECT_NO_THROW((void)MakeSpec(with_x(1e-3, chords)));
  EXPECT_NO_THROW((void)MakeSpec(with_x(0.1, flown)));

  // The accepted chord-only spec, started from the rejected point instead.
  const scenarios::Scenario near = with_x(1e-3, chords);
  const mpc::HybridMpcSpec spec = MakeSpec(near);
  for (const auto& [offset, solvable] : {std::pair{1e-3, true}, std::pair{5e-5, false}}) {
    Eigen::VectorXd x0 = near.start.state;
    x0[0] = 39.0 - offset;
    const mpc::HybridMpcProblem problem = mpc::BuildHybridMpcProblem(spec, x0, false);
    const mpc::DisjunctiveQp& d = problem.disjunctive;
    mpc::FaceBranchAndBound bnb(d.num_continuous(), d.base.num_constraints() + d.num_face_rows(),
                                d.num_binaries());
    mpc::BnbResult result;
    const mpc::BnbStatus status = bnb.Solve(d, std::nullopt, &result);
    EXPECT_EQ(status == mpc::BnbStatus::kOptimal, solvable) << mpc::ToString(status);
    if (!solvable) {
      EXPECT_EQ(status, mpc::BnbStatus::kInfeasible);
    }
  }

  // The goal under a terminal equality, likewise.
  const std::string goal_text =
      "start: {position: [10, 10, 10]}\ngoal: {position: [38.99995, 50, 50]}\n"
      "mpc: {horizon: 4, clearance: 1.0, terminal: equality, path_safe: false}\n";
  const scenarios::Scenario goal = scenarios::LoadScenarioFromString(
      "name: beside\nmodel: r50\nsample_time: 1.0\n"
      "input: {lower: [-30, -30, -30, -30], upper: [30, 30, 30, 30]}\nlimits: none\n"
      "workspace: {min: [0, 0, 0], max: [100, 100, 100]}\n"
      "obstacles:\n  - {name: block, min: [40, 40, 40], max: [60, 60, 60]}\n" +
          goal_text,
      "beside.yaml", ".");
  EXPECT_THAT(
      [&] {
        (void)MakeSpec(goal);
      },
      ThrowsMessage<scenarios::ScenarioError>(
          AllOf(HasSubstr("goal.position"), HasSubstr("terminal equality"))));
}

}  // namespace
}  // namespace hmpc::query
