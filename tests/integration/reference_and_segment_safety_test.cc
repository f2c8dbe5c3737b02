// Properties of the closed loop that the scenario suite alone does not show,
// each on a suite file with an override:
//  * mpc.reference: on behind_u_wall the cost toward the goal alone stalls in
//    front of the U (a local minimum of the horizon-8 problem), the loop says
//    so (`stalled`) before max_steps, and the default (points moving along the
//    guide) flies round it;
//  * replanning: a guide that leads into trap_cup (the straight segment, as when
//    the planner finds nothing) stalls the loop, which plans the guide again
//    from where it is and then reaches the target; without a replanner the
//    same loop ends `stalled`;
//  * fallback: a step without a solution flies the previous plan one sample on;
//  * mpc.segment_safe: on box, constraints on the samples alone keep every
//    sample out of the block while a segment between two samples cuts through
//    it, and the verification reports it; segment-safe constraints do not;
//  * mpc.path_safe: on slalom, flown as fast as the seed flies, the chords
//    between the samples stay outside every box while the flown curve between
//    two of them cuts a pole; the verification reports it, an independent
//    replay confirms it, and the path-safe plan within the limits flies clear.
// Node limits only: the solver's time limit is lifted, so nothing depends on
// the machine's speed.

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <Eigen/Core>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hmpc/geometry/path_checks.h"
#include "hmpc/mpc/hybrid_mpc_problem.h"
#include "hmpc/mpc/miqp/face_branch_and_bound.h"
#include "hmpc/scenarios/load_scenario.h"
#include "hmpc/tools/query/query.h"
#include "tests/test_utilities/flown_replay.h"

namespace hmpc::tools {
namespace {

using ::testing::HasSubstr;

// J sums squares of numbers up to ~1e2 over 9 stages; compare relative to max(1, |J|).
constexpr double kObjectiveTolerance = 1e-6;

scenarios::Scenario LoadSuiteFile(const std::string& name) {
  scenarios::Scenario scenario =
      scenarios::LoadScenario(std::string(HMPC_SOURCE_DIR) + "/scenarios/" + name + ".yaml");
  scenarios::ApplyOverride(&scenario, "time-limit", "1e6");  // node limits decide, not the clock
  return scenario;
}

double DistanceToGoal(const scenarios::Scenario& scenario, const query::LoopOutcome& outcome) {
  return (outcome.executed.back() - scenario.goal.p_W).norm();
}

// The boxes the MIQP keeps the trajectory out of: inflated by the clearance.
std::vector<geometry::Box> InflatedBoxes(const scenarios::Scenario& scenario) {
  std::vector<geometry::Box> boxes;
  for (const scenarios::Obstacle& obstacle : scenario.obstacles) {
    boxes.push_back(obstacle.box.Inflated(scenario.mpc.clearance_m));
  }
  return boxes;
}

// J of DESIGN.md (terminal: cost, avoid formulation), written out term by term
// from x_0 and the inputs by direct simulation, toward x_f.
double DirectJ(const mpc::HybridMpcSpec& spec, const Eigen::VectorXd& x0,
               const std::vector<Eigen::VectorXd>& u, const Eigen::VectorXd& x_f) {
  Eigen::VectorXd x = x0;
  double j = 0.0;
  for (const Eigen::VectorXd& u_k : u) {
    j += spec.weights.state * (x - x_f).squaredNorm() + spec.weights.input * u_k.squaredNorm();
    x = spec.model.Ad * x + spec.model.Bd * u_k;
  }
  return j + spec.weights.terminal * (x - x_f).squaredNorm();
}

// behind_u_wall: start (10, 50, 20), target (60, 50, 20) inside a U whose back
// wall (x in [40, 46], grown by the 1 m clearance to [39, 47]) faces the start
// and whose opening faces away from it. Toward the goal, every stage cost pulls
// through the back wall; going round means first moving away from the goal
// (some 25 m sideways, then past x = 81), which a horizon of 8 does not see pay
// off, so the loop settles against the wall at x = 39, 21 m from the target.
// The loop sees the stall (no gain along the guide nor toward the goal over 5
// steps), plans the guide again, which cannot help a cost that ignores it, and
// ends `stalled` long before max_steps = 60. The default reference, points
// moving along the guide, leads round the U and reaches the target, safely and
// without replanning.
TEST(ReferenceTest, GoalReferenceStallsBehindTheUWallAndTheProgressReferenceReachesTheTarget) {
  scenarios::Scenario goal_scenario = LoadSuiteFile("behind_u_wall");
  scenarios::ApplyOverride(&goal_scenario, "reference", "goal");
  const scenarios::Scenario progress_scenario = LoadSuiteFile("behind_u_wall");
  ASSERT_EQ(progress_scenario.mpc.reference, scenarios::CostReference::kGuideProgress);
  const auto world = query::MakeWorld(goal_scenario);
  const planning::GuidePath guide = query::PlanGuide(goal_scenario, world);
  ASSERT_TRUE(planning::HasSolution(guide.status)) << guide.message;
  const mpc::WarmStartStrategy strategy = goal_scenario.solver.warm_start;

  const query::LoopOutcome to_goal = query::RunLoop(goal_scenario, world, guide, strategy);
  EXPECT_EQ(to_goal.loop.status, mpc::ClosedLoopStatus::kStalled) << to_goal.loop.message;
  EXPECT_THAT(to_goal.loop.message, HasSubstr("planning the guide again did not help"));
  EXPECT_LT(static_cast<int>(to_goal.loop.steps.size()), goal_scenario.mpc.max_steps / 2);
  EXPECT_EQ(to_goal.loop.replans, 1);
  EXPECT_EQ(to_goal.replanned_guides.size(), 1u);
  EXPECT_GT(DistanceToGoal(goal_scenario, to_goal), 10.0);
  EXPECT_TRUE(to_goal.IsSafe());

  const query::LoopOutcome to_progress = query::RunLoop(progress_scenario, world, guide, strategy);
  EXPECT_EQ(to_progress.loop.status, mpc::ClosedLoopStatus::kReached) << to_progress.loop.message;
  EXPECT_LE(DistanceToGoal(progress_scenario, to_progress), progress_scenario.goal_tolerance_m);
  EXPECT_TRUE(to_progress.IsSafe());
  EXPECT_EQ(to_progress.loop.replans, 0);
  EXPECT_TRUE(
      geometry::IsPathCollisionFree(to_progress.executed, InflatedBoxes(progress_scenario)));

  RecordProperty("goal_final_distance_m", std::to_string(DistanceToGoal(goal_scenario, to_goal)));
  RecordProperty("goal_steps", std::to_string(to_goal.loop.steps.size()));
  RecordProperty("progress_steps", std::to_string(to_progress.loop.steps.size()));
}

// The straight start-goal segment as the guide (what UsableGuide() falls back
// to when the planner finds no path) leads the progress reference into the
// cup's bottom wall. The loop stalls there, plans the guide again from the
// vehicle's position (the same planner and seed), and the new guide leads
// round the cup to the target. The step after the replanning says so, and
// the flight stays safe throughout.
TEST(ReplanningTest, AStallOnAGuideIntoTheCupIsCuredByPlanningTheGuideAgain) {
  const scenarios::Scenario scenario = LoadSuiteFile("trap_cup");
  const auto world = query::MakeWorld(scenario);
  planning::GuidePath straight;
  straight.status = planning::GuideStatus::kFound;
  straight.waypoints = {scenario.start.p_W, scenario.goal.p_W};
  const mpc::WarmStartStrategy strategy = scenario.solver.warm_start;

  const query::LoopOutcome outcome = query::RunLoop(scenario, world, straight, strategy);
  EXPECT_EQ(outcome.loop.status, mpc::ClosedLoopStatus::kReached) << outcome.loop.message;
  EXPECT_TRUE(outcome.IsSafe());
  ASSERT_GE(outcome.loop.replans, 1);
  ASSERT_EQ(static_cast<int>(outcome.replanned_guides.size()), outcome.loop.replans);
  const int first = outcome.replanned_guides.front().first;
  EXPECT_GT(first, scenario.mpc.max_steps / 10);  // after a stall, not at once
  for (const mpc::StepReport& step : outcome.loop.steps) {
    const bool listed = std::any_of(outcome.replanned_guides.begin(),
                                    outcome.replanned_guides.end(), [&](const auto& replanned) {
                                      return replanned.first == step.k;
                                    });
    EXPECT_EQ(step.replanned, listed) << "step " << step.k;
  }
  // The new guide starts where the vehicle was and is collision-free.
  const planning::GuidePath& fresh = outcome.replanned_guides.front().second;
  EXPECT_LT((fresh.waypoints.front() - outcome.executed[static_cast<std::size_t>(first)]).norm(),
            1e-9);
  for (std::size_t i = 0; i + 1 < fresh.waypoints.size(); ++i) {
    EXPECT_TRUE(world->IsSegmentFree(fresh.waypoints[i], fresh.waypoints[i + 1])) << i;
  }

  // The same loop without a replanner ends stalled, long before max_steps.
  const mpc::HybridMpcSpec spec = query::MakeSpec(scenario);
  const mpc::ClosedLoopResult alone = mpc::RunClosedLoop(
      spec, scenario.start.state, query::MakeLoopSettings(scenario, strategy),
      query::MakeGuideSampler(straight, spec, world, query::MakeGuidePace(scenario)));
  EXPECT_EQ(alone.status, mpc::ClosedLoopStatus::kStalled) << alone.message;
  EXPECT_THAT(alone.message, HasSubstr("no replanning available"));
  EXPECT_LT(static_cast<int>(alone.steps.size()), scenario.mpc.max_steps / 2);
  RecordProperty("first_replan_step", std::to_string(first));
  RecordProperty("steps", std::to_string(outcome.loop.steps.size()));
}

// A guide 30 m to the side of the vehicle (as a stale guide would be) is out
// of the progress reference's corridor from the first step: the loop plans
// the guide again at once, from the start, and flies the new one.
TEST(ReplanningTest, AVehicleOutsideTheGuidesCorridorPlansTheGuideAgain) {
  const scenarios::Scenario scenario = LoadSuiteFile("box");
  const auto world = query::MakeWorld(scenario);
  planning::GuidePath aside;
  aside.status = planning::GuideStatus::kFound;
  const Eigen::Vector3d offset(0, 0, 25);
  aside.waypoints = {scenario.start.p_W + offset, scenario.goal.p_W + offset};
  const query::LoopOutcome outcome =
      query::RunLoop(scenario, world, aside, scenario.solver.warm_start);
  EXPECT_EQ(outcome.loop.status, mpc::ClosedLoopStatus::kReached) << outcome.loop.message;
  EXPECT_TRUE(outcome.IsSafe());
  ASSERT_EQ(outcome.loop.replans, 1);
  EXPECT_EQ(outcome.replanned_guides.front().first, 0);
  EXPECT_TRUE(outcome.loop.steps.front().replanned);
  EXPECT_LT(outcome.loop.steps.front().off_guide_m, 1e-9);  // on the new guide
}

// A node limit of 1 and no warm start: a step whose root relaxation needs
// branching has no solution. Each such step flies the previous plan one sample
// on (the previous MIQP constrained it as this one would), which is exactly
// the state that plan predicted, and the flight stays safe; when no plan is
// left the loop ends. With the fallback off, the first such step ends it.
TEST(FallbackTest, AStepWithoutASolutionFliesThePreviousPlanOneSampleOn) {
  scenarios::Scenario scenario = LoadSuiteFile("box");
  scenarios::ApplyOverrides(&scenario, {{"node-limit", "1"}, {"warm-start", "none"}});
  const auto world = query::MakeWorld(scenario);
  const planning::GuidePath guide = query::PlanGuide(scenario, world);
  const query::LoopOutcome outcome =
      query::RunLoop(scenario, world, guide, mpc::WarmStartStrategy::kNone);
  ASSERT_GE(outcome.loop.fallbacks, 1) << outcome.loop.message;
  EXPECT_TRUE(outcome.IsSafe());
  EXPECT_NE(outcome.loop.status, mpc::ClosedLoopStatus::kReached);  // the plans run out
  const int nu = 4;
  int fallbacks = 0;
  for (std::size_t k = 1; k < outcome.loop.steps.size(); ++k) {
    const mpc::StepReport& step = outcome.loop.steps[k];
    if (!step.fallback) continue;
    ++fallbacks;
    SCOPED_TRACE(testing::Message() << "step " << k);
    const mpc::StepReport& before = outcome.loop.steps[k - 1];
    EXPECT_FALSE(mpc::HasSolution(step.status));
    ASSERT_GE(before.plan_inputs.size(), 2 * nu);
    EXPECT_EQ(step.input, before.plan_inputs.segment(nu, nu));
    // The state reached is the one the previous plan predicted.
    if (k + 1 < outcome.executed.size()) {
      EXPECT_LT((outcome.executed[k + 1] - before.predicted_positions[2]).norm(), 1e-6);
    }
  }
  EXPECT_EQ(fallbacks, outcome.loop.fallbacks);

  const mpc::HybridMpcSpec spec = query::MakeSpec(scenario);
  mpc::ClosedLoopSettings settings =
      query::MakeLoopSettings(scenario, mpc::WarmStartStrategy::kNone);
  settings.fallback = false;
  const mpc::ClosedLoopResult strict =
      mpc::RunClosedLoop(spec, scenario.start.state, settings,
                         query::MakeGuideSampler(query::UsableGuide(scenario, guide), spec, world,
                                                 query::MakeGuidePace(scenario)));
  EXPECT_EQ(strict.status, mpc::ClosedLoopStatus::kLimit) << strict.message;
  EXPECT_EQ(strict.fallbacks, 0);
  EXPECT_FALSE(mpc::HasSolution(strict.steps.back().status));
  RecordProperty("fallbacks", std::to_string(outcome.loop.fallbacks));
}

// The inputs the loop applied, one per executed step.
std::vector<Eigen::VectorXd> Inputs(const query::LoopOutcome& outcome) {
  std::vector<Eigen::VectorXd> inputs;
  for (std::size_t k = 0; k + 1 < outcome.loop.states.size(); ++k) {
    inputs.push_back(outcome.loop.steps[k].input);
  }
  return inputs;
}

// The real-time mode: under a QP budget per step every step solves at most
// that many QPs (the warm start's included), a step that stops with a plan is
// counted at the limit and applies it, one without a plan flies the previous
// one; whatever the budget, the flown path never collides nor exceeds a limit.
// The guide timed by the root relaxation gives the first incumbent of most
// steps that branch, and under a budget the guide timed at 0.7 of its pace
// gives the first step's plan at its first QP.
TEST(QpBudgetTest, EveryBudgetFliesSafelyAndCountsItsSteps) {
  scenarios::Scenario scenario = LoadSuiteFile("u_shape");
  const auto world = query::MakeWorld(scenario);
  const planning::GuidePath guide = query::PlanGuide(scenario, world);
  const query::LoopOutcome unlimited =
      query::RunLoop(scenario, world, guide, mpc::WarmStartStrategy::kGuideAndShift);
  ASSERT_EQ(unlimited.loop.status, mpc::ClosedLoopStatus::kReached) << unlimited.loop.message;
  int branched = 0, from_warm_start = 0;
  for (const mpc::StepReport& step : unlimited.loop.steps) {
    EXPECT_EQ(step.status, mpc::BnbStatus::kOptimal);
    if (step.info.qp_solves == 1) continue;
    ++branched;
    from_warm_start += step.incumbent_from_warm_start ? 1 : 0;
  }
  ASSERT_GT(branched, 0);
  EXPECT_GE(2 * from_warm_start, branched);
  for (const int budget : {1, 2, 5}) {
    SCOPED_TRACE("budget " + std::to_string(budget));
    scenarios::Scenario limited = scenario;
    scenarios::ApplyOverrides(&limited, {{"qp-limit", std::to_string(budget)}});
    ASSERT_EQ(limited.solver.qp_limit, budget);
    const query::LoopOutcome outcome =
        query::RunLoop(limited, world, guide, mpc::WarmStartStrategy::kGuideAndShift);
    EXPECT_TRUE(outcome.IsSafe());
    // The flown path by an independent replay of the continuous model: clear
    // of every box as given and within every state limit.
    std::vector<geometry::Box> given;
    for (const scenarios::Obstacle& obstacle : limited.obstacles) given.push_back(obstacle.box);
    const test::FlownReplay replay =
        test::ReplayFlownPath(limited.model.A, limited.model.B, limited.model.C,
                              limited.sample_time_s, outcome.loop.states, Inputs(outcome), given);
    EXPECT_LT(replay.max_end_error, 1e-6);
    EXPECT_EQ(replay.penetrating_samples, 0);
    for (int i = 0; i < limited.model.num_states(); ++i) {
      if (!limited.limits.state.IsLimited(i)) continue;
      EXPECT_LE(replay.max_abs_state[i], limited.limits.state.bound[i] * (1.0 + 1e-6))
          << "state " << limited.model.state_names[static_cast<std::size_t>(i)];
    }
    int at_limit = 0, fallbacks = 0;
    for (const mpc::StepReport& step : outcome.loop.steps) {
      EXPECT_LE(step.info.qp_solves, budget) << "step " << step.k;
      at_limit += step.status == mpc::BnbStatus::kFeasible ? 1 : 0;
      fallbacks += step.fallback ? 1 : 0;
      if (step.status == mpc::BnbStatus::kFeasible) {
        EXPECT_EQ(step.info.message, "QP limit reached");
        EXPECT_GT(step.info.gap, 0.0);
      }
    }
    EXPECT_EQ(at_limit, outcome.loop.steps_at_limit);
    EXPECT_EQ(fallbacks, outcome.loop.fallbacks);
    if (outcome.loop.status != mpc::ClosedLoopStatus::kReached) {
      EXPECT_EQ(outcome.loop.status, mpc::ClosedLoopStatus::kNoSolution) << outcome.loop.message;
      EXPECT_FALSE(mpc::HasSolution(outcome.loop.steps.back().status));
      EXPECT_FALSE(outcome.loop.steps.back().fallback);
    }
    // Even one QP per step reaches: the first step's hint is the guide timed
    // at 0.7 of its pace, and every later one the shifted previous plan's.
    EXPECT_EQ(outcome.loop.status, mpc::ClosedLoopStatus::kReached) << outcome.loop.message;
    EXPECT_GT(outcome.loop.steps_at_limit, 0);
    if (budget == 1) {
      const mpc::StepReport& first = outcome.loop.steps.front();
      EXPECT_EQ(first.info.qp_solves, 1);
      EXPECT_TRUE(first.incumbent_from_warm_start);
      EXPECT_TRUE(mpc::HasSolution(first.status));
    }
  }
}

// With reference goal, x_f of every step is the goal state, and the objective a
// step reports is J of DESIGN.md toward it: the step's MIQP is rebuilt from the
// reported state and solved again (cold), and J is recomputed by simulating its
// optimal inputs. The unit tests check the pieces (Miqp::Objective() equals J
// at random points; the branch and bound's upper bound equals Objective(x));
// this checks what the closed loop reports.
TEST(ReferenceTest, GoalReferenceStepObjectiveIsDesignJTowardTheGoal) {
  scenarios::Scenario scenario = LoadSuiteFile("behind_u_wall");
  scenarios::ApplyOverride(&scenario, "reference", "goal");
  ASSERT_EQ(scenario.mpc.terminal, scenarios::TerminalKind::kCost);
  const auto world = query::MakeWorld(scenario);
  const planning::GuidePath guide = query::PlanGuide(scenario, world);
  const query::LoopOutcome outcome =
      query::RunLoop(scenario, world, guide, scenario.solver.warm_start);
  ASSERT_FALSE(outcome.loop.steps.empty());

  const mpc::HybridMpcSpec spec = query::MakeSpec(scenario);
  const mpc::ClosedLoopSettings settings =
      query::MakeLoopSettings(scenario, mpc::WarmStartStrategy::kNone);
  for (const mpc::StepReport& step : outcome.loop.steps) {
    SCOPED_TRACE(testing::Message() << "step " << step.k);
    ASSERT_TRUE(std::isfinite(step.objective));
    const mpc::HybridMpcProblem problem = mpc::BuildHybridMpcProblem(
        mpc::StepSpec(spec, settings, mpc::GuideSamples{}, step.state, step.k), step.state);
    mpc::FaceBranchAndBound solver(problem.miqp.num_variables(), problem.miqp.num_constraints(),
                                   problem.miqp.num_binaries(), settings.bnb);
    mpc::BnbResult result;
    ASSERT_EQ(solver.Solve(problem.disjunctive, std::nullopt, &result), mpc::BnbStatus::kOptimal);
    std::vector<Eigen::VectorXd> u(spec.horizon, Eigen::VectorXd(spec.model.num_inputs()));
    for (int k = 0; k < spec.horizon; ++k) {
      for (int i = 0; i < spec.model.num_inputs(); ++i) {
        u[k][i] = result.x[problem.index.Input(k, i)];
      }
    }
    const double j = DirectJ(spec, step.state, u, scenario.goal.state);
    EXPECT_NEAR(step.objective, j, kObjectiveTolerance * std::max(1.0, std::abs(j)));
    // The plan the step reports starts with the input it applied.
    ASSERT_GE(step.predicted_positions.size(), 2U);
    const Eigen::Vector3d p_1 =
        spec.model.C * (spec.model.Ad * step.state + spec.model.Bd * step.input);
    EXPECT_LT((step.predicted_positions[1] - p_1).norm(), 1e-9);
  }
}

// box: one block [40, 60]² × [−5, 40] (grown by the 1 m clearance) squarely on
// the straight line from (10, 10, 20) to (90, 90, 20). With the constraints on
// the samples only (segment_safe false) the optimal plan puts one sample before
// the block and the next beyond it, 1 s and some 60 m later (measured: (21, 29,
// 22) then (69, 74, 20)): no sample is inside, the segment between them goes
// straight through. With segment_safe true both ends of every segment share one
// face, so the executed polyline is outside the box.
TEST(SegmentSafetyTest, SamplesOnlyConstraintsLetASegmentCutTheBoxAndVerificationReportsIt) {
  // As the seed flies: no state limits (so that a sample can be 60 m from the
  // next), the cost toward the goal, no flown-path constraints.
  const std::vector<std::pair<std::string, std::string>> seed_like = {
      {"limits", "none"}, {"reference", "goal"}, {"path-safe", "false"}};
  scenarios::Scenario samples_only = LoadSuiteFile("box");
  scenarios::ApplyOverrides(&samples_only, seed_like);
  scenarios::ApplyOverride(&samples_only, "segment-safe", "false");
  scenarios::Scenario segment_safe = LoadSuiteFile("box");
  scenarios::ApplyOverrides(&segment_safe, seed_like);
  scenarios::ApplyOverride(&segment_safe, "segment-safe", "true");
  const auto world = query::MakeWorld(samples_only);
  const planning::GuidePath guide = query::PlanGuide(samples_only, world);
  const mpc::WarmStartStrategy strategy = samples_only.solver.warm_start;

  const query::LoopOutcome cut = query::RunLoop(samples_only, world, guide, strategy);
  const query::LoopOutcome safe = query::RunLoop(segment_safe, world, guide, strategy);

  EXPECT_EQ(cut.loop.status, mpc::ClosedLoopStatus::kReached) << cut.loop.message;
  EXPECT_EQ(cut.check.sample_collisions, 0);
  EXPECT_GE(cut.check.segment_collisions, 1);
  EXPECT_FALSE(cut.check.IsCollisionFree());

  // The independent oracle (slab test, no FCL) on the first segment FCL flags:
  // both ends outside every box grown by the clearance (what the MIQP kept them
  // out of), and the segment through the open interior of a box as given (so it
  // collides whichever of the two the verification uses).
  const int i = cut.check.first_segment_collision;
  ASSERT_GE(i, 0);
  ASSERT_LT(i + 1, static_cast<int>(cut.executed.size()));
  const Eigen::Vector3d& a = cut.executed[i];
  const Eigen::Vector3d& b = cut.executed[i + 1];
  std::vector<geometry::Box> given;
  for (const geometry::Box& box : InflatedBoxes(samples_only)) {
    EXPECT_FALSE(box.ContainsStrictly(a)) << "sample " << i << " is inside a box";
    EXPECT_FALSE(box.ContainsStrictly(b)) << "sample " << i + 1 << " is inside a box";
  }
  bool segment_meets_a_box = false;
  for (const scenarios::Obstacle& obstacle : samples_only.obstacles) {
    given.push_back(obstacle.box);
    segment_meets_a_box =
        segment_meets_a_box || geometry::SegmentIntersectsOpenBox(a, b, obstacle.box);
  }
  EXPECT_TRUE(segment_meets_a_box) << "segment " << i << " misses every box";
  EXPECT_GE(geometry::CountSegmentCollisions(cut.executed, given), 1);

  EXPECT_EQ(safe.loop.status, mpc::ClosedLoopStatus::kReached) << safe.loop.message;
  EXPECT_EQ(safe.check.sample_collisions, 0);
  EXPECT_EQ(safe.check.segment_collisions, 0);
  EXPECT_TRUE(geometry::IsPathCollisionFree(safe.executed, InflatedBoxes(segment_safe)));

  RecordProperty("samples_only_segment_collisions", std::to_string(cut.check.segment_collisions));
}

// slalom: five poles across the way. Without state limits and with the cost
// toward the goal (as the seed flies), samples 1 s apart are tens of metres
// apart and the held-input curve between two of them bends away from its chord
// by metres: segment-safe constraints keep every chord out of the grown poles,
// but the curve of one sample enters a pole as given (measured: 0.31 m deep).
// With the defaults (limits, path-safe, progress reference) the curve is
// constrained and stays clear by at least the clearance.
TEST(FlownPathTest, ChordOnlyConstraintsLetTheCurveCutAPoleAndPathSafeOnesDoNot) {
  scenarios::Scenario chords = LoadSuiteFile("slalom");
  scenarios::ApplyOverrides(&chords,
                            {{"limits", "none"}, {"reference", "goal"}, {"path-safe", "false"}});
  ASSERT_TRUE(chords.mpc.segment_safe);
  const scenarios::Scenario flown = LoadSuiteFile("slalom");
  const auto world = query::MakeWorld(chords);
  const planning::GuidePath guide = query::PlanGuide(chords, world);
  const mpc::WarmStartStrategy strategy = chords.solver.warm_start;
  std::vector<geometry::Box> given;
  for (const scenarios::Obstacle& obstacle : chords.obstacles) given.push_back(obstacle.box);

  const query::LoopOutcome cut = query::RunLoop(chords, world, guide, strategy);
  EXPECT_EQ(cut.loop.status, mpc::ClosedLoopStatus::kReached) << cut.loop.message;
  EXPECT_TRUE(cut.check.IsCollisionFree());  // every sample and chord is outside
  EXPECT_TRUE(geometry::IsPathCollisionFree(cut.executed, InflatedBoxes(chords)));
  EXPECT_GE(cut.flown.path_collisions, 1);
  EXPECT_LT(cut.flown.min_path_clearance, -0.1);
  EXPECT_FALSE(cut.IsSafe());
  const test::FlownReplay cut_replay =
      test::ReplayFlownPath(chords.model.A, chords.model.B, chords.model.C, chords.sample_time_s,
                            cut.loop.states, Inputs(cut), given);
  EXPECT_GE(cut_replay.penetrating_samples, 1);
  EXPECT_NEAR(cut_replay.min_signed_distance, cut.flown.min_path_clearance, 0.05);
  // The deepest step is the one the replay finds inside.
  const auto deepest = std::max_element(cut.flown.step_depth.begin(), cut.flown.step_depth.end());
  EXPECT_NEAR(*deepest, -cut.flown.min_path_clearance, 1e-12);

  const query::LoopOutcome safe = query::RunLoop(flown, world, guide, strategy);
  EXPECT_EQ(safe.loop.status, mpc::ClosedLoopStatus::kReached) << safe.loop.message;
  EXPECT_TRUE(safe.IsSafe());
  EXPECT_EQ(safe.flown.path_collisions, 0);
  EXPECT_GE(safe.flown.min_path_clearance, flown.mpc.clearance_m - 1e-3);
  const test::FlownReplay safe_replay =
      test::ReplayFlownPath(flown.model.A, flown.model.B, flown.model.C, flown.sample_time_s,
                            safe.loop.states, Inputs(safe), given);
  EXPECT_EQ(safe_replay.penetrating_samples, 0);
  EXPECT_GE(safe_replay.min_signed_distance, flown.mpc.clearance_m - 1e-3);
  RecordProperty("chord_only_depth_m", std::to_string(*deepest));
}

}  // namespace
}  // namespace hmpc::tools
