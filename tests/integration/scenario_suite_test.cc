// Every scenario of the suite, end to end: guide path -> closed-loop hybrid MPC
// -> independent verification, cold and warm-started. Node limits only: the
// solver's time limit is lifted so that nothing depends on the machine's speed.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <map>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "geometry/path_checks.h"
#include "scenarios/load_scenario.h"
#include "tools/pipeline.h"

namespace hmpc::tools {
namespace {

// Step optima of two strategies must agree to this, relative to max(1, |J|).
constexpr double kObjectiveTolerance = 1e-6;

// What each scenario must end in when it is not "reached" (the README explains each).
const std::map<std::string, mpc::ClosedLoopStatus> kExpectedStatus = {
    // ±30° read as radians: the horizon-4 terminal equality cannot be met (PAPER_NOTES.md, 1).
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
  const auto world = MakeWorld(scenario);
  const planning::GuidePath guide = PlanGuide(scenario, world);

  const LoopOutcome cold = RunLoop(scenario, world, guide, mpc::WarmStartStrategy::kNone);
  const LoopOutcome warm = RunLoop(scenario, world, guide, ToStrategy(scenario.solver.warm_start));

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
  for (const LoopOutcome* outcome : {&cold, &warm}) {
    EXPECT_TRUE(outcome->check.IsCollisionFree())
        << outcome->check.sample_collisions << " sample and " << outcome->check.segment_collisions
        << " segment collisions (FCL)";
    if (scenario.mpc.formulation == scenarios::Formulation::kAvoid) {
      EXPECT_TRUE(geometry::IsPathCollisionFree(outcome->executed, boxes));
    }
  }

  ASSERT_EQ(warm.loop.steps.size(), cold.loop.steps.size());
  int feasible_hints = 0;
  for (std::size_t k = 0; k < cold.loop.steps.size(); ++k) {
    SCOPED_TRACE(testing::Message() << "step " << k);
    const mpc::StepReport& c = cold.loop.steps[k];
    const mpc::StepReport& w = warm.loop.steps[k];
    EXPECT_EQ(c.status, w.status);
    if (std::isfinite(c.objective)) {
      EXPECT_NEAR(w.objective, c.objective,
                  kObjectiveTolerance * std::max(1.0, std::abs(c.objective)));
    }
    if (w.info.hint_feasible) {
      EXPECT_LE(w.info.nodes_explored, c.info.nodes_explored);
      ++feasible_hints;
    }
  }

  // The bound the README quotes: each step's own optimum as the hint (the oracle's
  // cold solve is not counted) is always feasible, keeps the optimum and, as any
  // feasible hint here, adds no nodes.
  const LoopOutcome oracle = RunLoop(scenario, world, guide, mpc::WarmStartStrategy::kOptimal);
  ASSERT_EQ(oracle.loop.steps.size(), cold.loop.steps.size());
  for (std::size_t k = 0; k < cold.loop.steps.size(); ++k) {
    SCOPED_TRACE(testing::Message() << "optimal hint, step " << k);
    const mpc::StepReport& c = cold.loop.steps[k];
    const mpc::StepReport& o = oracle.loop.steps[k];
    EXPECT_EQ(c.status, o.status);
    if (!std::isfinite(c.objective)) continue;
    EXPECT_TRUE(o.info.hint_feasible);
    EXPECT_NEAR(o.objective, c.objective,
                kObjectiveTolerance * std::max(1.0, std::abs(c.objective)));
    EXPECT_LE(o.info.nodes_explored, c.info.nodes_explored);
  }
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
