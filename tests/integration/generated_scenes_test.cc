// The generated scenes of scenarios/generated/ (tools/generate_scenes.py:
// forests of 10 to 80 pillars, city grids of 3x3 to 8x8 blocks), flown on the
// defaults of the format: each must reach its target with no collision at the
// samples, on the segments or along the flown path, and no state limit
// exceeded, by hmpc's certified checks and by an independent replay of the
// continuous model at 200 points per sample. Node limits only.

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "hmpc/scenarios/load_scenario.h"
#include "hmpc/tools/query/query.h"
#include "tests/test_utilities/flown_replay.h"

namespace hmpc::tools {
namespace {

std::vector<std::string> GeneratedFiles() {
  std::vector<std::string> names;
  for (const auto& entry :
       std::filesystem::directory_iterator(std::string(HMPC_SOURCE_DIR) + "/scenarios/generated")) {
    if (entry.path().extension() == ".yaml") names.push_back(entry.path().stem().string());
  }
  std::sort(names.begin(), names.end());
  return names;
}

class GeneratedScenesTest : public ::testing::TestWithParam<std::string> {};

TEST_P(GeneratedScenesTest, ReachesTheTargetAndTheFlownPathIsSafeAndWithinTheLimits) {
  scenarios::Scenario scenario = scenarios::LoadScenario(
      std::string(HMPC_SOURCE_DIR) + "/scenarios/generated/" + GetParam() + ".yaml");
  scenarios::ApplyOverride(&scenario, "time-limit", "1e6");  // node limits decide, not the clock
  ASSERT_TRUE(scenario.mpc.path_safe);
  const auto world = query::MakeWorld(scenario);
  const planning::GuidePath guide = query::PlanGuide(scenario, world);
  ASSERT_TRUE(planning::HasSolution(guide.status));
  const query::LoopOutcome outcome =
      query::RunLoop(scenario, world, guide, scenario.solver.warm_start);
  EXPECT_EQ(outcome.loop.status, mpc::ClosedLoopStatus::kReached) << outcome.loop.message;
  EXPECT_TRUE(outcome.check.IsCollisionFree());
  EXPECT_EQ(outcome.flown.path_collisions, 0);
  EXPECT_EQ(outcome.flown.path_outside_workspace, 0);
  EXPECT_EQ(outcome.flown.limit_violations, 0);
  EXPECT_GE(outcome.flown.min_path_clearance, scenario.mpc.clearance_m - 1e-3);

  std::vector<geometry::Box> given;
  for (const scenarios::Obstacle& obstacle : scenario.obstacles) given.push_back(obstacle.box);
  std::vector<Eigen::VectorXd> inputs;
  for (std::size_t k = 0; k + 1 < outcome.loop.states.size(); ++k) {
    inputs.push_back(outcome.loop.steps[k].input);
  }
  const test::FlownReplay replay =
      test::ReplayFlownPath(scenario.model.A, scenario.model.B, scenario.model.C,
                            scenario.sample_time_s, outcome.loop.states, inputs, given);
  EXPECT_LT(replay.max_end_error, 1e-6);
  EXPECT_EQ(replay.penetrating_samples, 0);
  EXPECT_GE(replay.min_signed_distance, scenario.mpc.clearance_m - 1e-3);
  for (int i = 0; i < scenario.model.num_states(); ++i) {
    if (!scenario.limits.state.IsLimited(i)) continue;
    EXPECT_LE(replay.max_abs_state[i], scenario.limits.state.bound[i] * (1.0 + 1e-6))
        << scenario.model.state_names[static_cast<std::size_t>(i)];
  }
  RecordProperty("steps", std::to_string(outcome.loop.steps.size()));
  RecordProperty("nodes", std::to_string(outcome.loop.total_nodes));
}

INSTANTIATE_TEST_SUITE_P(Generated, GeneratedScenesTest, ::testing::ValuesIn(GeneratedFiles()),
                         [](const testing::TestParamInfo<std::string>& param) {
                           return param.param;
                         });

}  // namespace
}  // namespace hmpc::tools
