// Every scenario of the suite, end to end: guide path -> closed-loop hybrid MPC
// -> independent verification, cold and warm-started. Node limits only: the
// solver's time limit is lifted so that nothing depends on the machine's speed.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "hmpc/geometry/path_checks.h"
#include "hmpc/scenarios/load_scenario.h"
#include "hmpc/tools/query/query.h"
#include "tests/test_utilities/flown_replay.h"

namespace hmpc::tools {
namespace {

// Step optima of two strategies must agree to this, relative to the size of J's
// terms (StepReport::objective_scale).
constexpr double kObjectiveTolerance = 1e-6;
// Two closed loops are at the same state while they agree to this, relative to
// 1 + ‖x‖∞. Each step's optimum is proven to the QP's tolerances, so two loops
// may part by that much where the cost is flat in some direction of the inputs
// (the velocity limits of flyable plans make such steps common); from there on
// they solve different problems, whose optima need not agree.
constexpr double kSameStateTolerance = 1e-6;

bool SameState(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return (a - b).cwiseAbs().maxCoeff() <=
         kSameStateTolerance * (1.0 + std::max(a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff()));
}

// The executed inputs of a loop, one per executed step.
std::vector<Eigen::VectorXd> Inputs(const query::LoopOutcome& outcome) {
  std::vector<Eigen::VectorXd> inputs;
  for (std::size_t k = 0; k + 1 < outcome.loop.states.size(); ++k) {
    inputs.push_back(outcome.loop.steps[k].input);
  }
  return inputs;
}

// What each scenario must end in when it is not "reached" (the README explains each).
const std::map<std::string, mpc::ClosedLoopStatus> kExpectedStatus = {
    // ±30° read as radians: the horizon-4 terminal equality cannot be met (DESIGN.md, seed note 1).
    {"paper_box_deg", mpc::ClosedLoopStatus::kInfeasible},
};

std::vector<std::string> SuiteFiles() {
  std::vector<std::string> names;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(HMPC_SOURCE_DIR) + "/scenarios")) {
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

class ScenarioSuiteTest : public ::testing::TestWithParam<std::string> {};

// The warm start must not change any step's optimum, and where its full
// assignment is feasible (it gave the first incumbent) it must not add nodes.
// Where it is infeasible it only orders the children, and a wrong order can cost
// nodes: that is measured (README, compare table), not asserted. Depth-first,
// a feasible hint provably adds none (tests/mpc/miqp/); the loop's best-bound
// order has no such proof, so this is a check on the suite's instances.
TEST_P(ScenarioSuiteTest, ReachesTheExpectedEndWithoutCollisionsAndWarmStartsKeepTheOptima) {
  scenarios::Scenario scenario =
      scenarios::LoadScenario(std::string(HMPC_SOURCE_DIR) + "/scenarios/" + GetParam() + ".yaml");
  scenarios::ApplyOverride(&scenario, "time-limit", "1e6");  // node limits decide, not the clock
  const auto world = query::MakeWorld(scenario);
  const planning::GuidePath guide = query::PlanGuide(scenario, world);

  const query::LoopOutcome cold =
      query::RunLoop(scenario, world, guide, mpc::WarmStartStrategy::kNone);
  const query::LoopOutcome warm =
      query::RunLoop(scenario, world, guide, scenario.solver.warm_start);

  const auto expected = kExpectedStatus.count(scenario.name) > 0 ? kExpectedStatus.at(scenario.name)
                                                                 : mpc::ClosedLoopStatus::kReached;
  EXPECT_EQ(cold.loop.status, expected) << cold.loop.message;
  EXPECT_EQ(warm.loop.status, expected) << warm.loop.message;

  // The independent check (a slab test, not FCL) of every sample and segment,
  // against the obstacles inflated by the clearance.
  std::vector<geometry::Box> boxes;
  for (const scenarios::Obstacle& obstacle : scenario.obstacles) {
    boxes.push_back(obstacle.box.Inflated(scenario.mpc.clearance_m));
  }
  std::vector<geometry::Box> given;
  for (const scenarios::Obstacle& obstacle : scenario.obstacles) given.push_back(obstacle.box);
  for (const query::LoopOutcome* outcome : {&cold, &warm}) {
    EXPECT_TRUE(outcome->check.IsCollisionFree())
        << outcome->check.sample_collisions << " sample and " << outcome->check.segment_collisions
        << " segment collisions (FCL)";
    if (scenario.mpc.formulation == scenarios::Formulation::kAvoid) {
      EXPECT_TRUE(geometry::IsPathCollisionFree(outcome->executed, boxes));
    }
    // The flown path between the samples, by hmpc's certified check and by an
    // independent replay of the continuous model at 200 points per sample.
    const query::FlownPathCheck& flown = outcome->flown;
    ASSERT_TRUE(flown.available);
    const test::FlownReplay replay = test::ReplayFlownPath(
        scenario.model.A, scenario.model.B, scenario.model.C, scenario.sample_time_s,
        outcome->loop.states, Inputs(*outcome), given);
    EXPECT_LT(replay.max_end_error, 1e-6);  // the replay meets every next reported state
    if (!given.empty() && !outcome->loop.steps.empty() && outcome->loop.states.size() > 1) {
      // hmpc's least clearance is attained on the curve and proven within 1 mm of
      // the true least; the replay's lies at or above the true least, by at most
      // what the curve moves between two of its points (speed × Ts / 200).
      EXPECT_LE(flown.min_path_clearance, replay.min_signed_distance + 1e-3);
      EXPECT_GE(flown.min_path_clearance,
                replay.min_signed_distance - flown.max_speed * scenario.sample_time_s / 200);
    }
    if (scenario.mpc.path_safe) {
      EXPECT_EQ(flown.path_collisions, 0);
      EXPECT_EQ(flown.path_outside_workspace, 0);
      EXPECT_EQ(replay.penetrating_samples, 0);
    }
    EXPECT_EQ(flown.limit_violations, 0);
    for (int i = 0; i < scenario.model.num_states(); ++i) {
      if (!scenario.limits.state.IsLimited(i)) continue;
      const double limit = scenario.limits.state.bound[i];
      EXPECT_LE(replay.max_abs_state[i], limit * (1.0 + 1e-6))
          << "state " << scenario.model.state_names[static_cast<std::size_t>(i)];
      EXPECT_GE(flown.max_abs_state[i], replay.max_abs_state[i] - 1e-7 * (1.0 + limit));
    }
  }

  // Each step's optimum agrees while the two loops are at the same state.
  int feasible_hints = 0;
  int compared_steps = 0;
  for (std::size_t k = 0; k < std::min(cold.loop.steps.size(), warm.loop.steps.size()); ++k) {
    SCOPED_TRACE(testing::Message() << "step " << k);
    const mpc::StepReport& c = cold.loop.steps[k];
    const mpc::StepReport& w = warm.loop.steps[k];
    if (!SameState(c.state, w.state)) break;
    ++compared_steps;
    EXPECT_EQ(c.status, w.status);
    if (std::isfinite(c.objective)) {
      EXPECT_NEAR(w.objective, c.objective, kObjectiveTolerance * c.objective_scale);
    }
    if (w.info.hint_feasible) {
      EXPECT_LE(w.info.nodes_explored, c.info.nodes_explored);
      ++feasible_hints;
    }
  }

  // The bound the README quotes: each step's own optimum as the hint (the oracle's
  // cold solve is not counted) is feasible or not needed (the root's relaxation
  // settles the step), keeps the optimum and, as any feasible hint here, adds no
  // nodes.
  const query::LoopOutcome oracle =
      query::RunLoop(scenario, world, guide, mpc::WarmStartStrategy::kOptimal);
  for (std::size_t k = 0; k < std::min(cold.loop.steps.size(), oracle.loop.steps.size()); ++k) {
    SCOPED_TRACE(testing::Message() << "optimal hint, step " << k);
    const mpc::StepReport& c = cold.loop.steps[k];
    const mpc::StepReport& o = oracle.loop.steps[k];
    if (!SameState(c.state, o.state)) break;
    EXPECT_EQ(c.status, o.status);
    if (!std::isfinite(c.objective)) continue;
    EXPECT_TRUE(o.info.hint_feasible || o.info.hint_skipped);
    EXPECT_NEAR(o.objective, c.objective, kObjectiveTolerance * c.objective_scale);
    EXPECT_LE(o.info.nodes_explored, c.info.nodes_explored);
  }
  // The loops part where two optima equal to the QPs' accuracy differ in the
  // inputs (flat costs: trap_dead_end parts at step 7 of 19, after two optima
  // 1.9e-6 apart at step 5, whose terms are of size 1.5e3); the comparison
  // covers at least the first third of every loop.
  EXPECT_GE(3 * compared_steps, static_cast<int>(cold.loop.steps.size()));
  RecordProperty("compared_steps", std::to_string(compared_steps));
  RecordProperty("feasible_hint_steps", std::to_string(feasible_hints));
  RecordProperty("cold_nodes", std::to_string(cold.loop.total_nodes));
  RecordProperty("warm_nodes", std::to_string(warm.loop.total_nodes));
}

INSTANTIATE_TEST_SUITE_P(Suite, ScenarioSuiteTest, ::testing::ValuesIn(SuiteFiles()),
                         [](const testing::TestParamInfo<std::string>& param) {
                           return param.param;
                         });

}  // namespace
}  // namespace hmpc::tools
