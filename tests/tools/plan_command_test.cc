// `hmpc plan` and `hmpc compare` as a user runs them: exit statuses, the
// result file's fields (scenarios/FORMAT.md), and nothing written on bad input.

#include <filesystem>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/test_utilities/run_command.h"

namespace hmpc::tools {
namespace {

using ::testing::HasSubstr;
namespace fs = std::filesystem;

const std::string kHmpc = HMPC_EXECUTABLE;
const std::string kScenarios = std::string(HMPC_SOURCE_DIR) + "/scenarios/";

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class PlanCommandTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("hmpc_plan_test_" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
            "_" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(PlanCommandTest, WritesTheResultCsvAndSvgAndExitsZeroWhenReached) {
  const fs::path out = dir_ / "result.json";
  const fs::path csv = dir_ / "trajectory.csv";
  const fs::path svg = dir_ / "plot.svg";
  const test::CommandOutput run =
      test::RunCommand(kHmpc + " plan " + kScenarios + "box.yaml --quiet --out " + out.string() +
                       " --csv " + csv.string() + " --svg " + svg.string());
  ASSERT_EQ(run.exit_status, 0) << run.out << run.err;
  EXPECT_THAT(run.out, HasSubstr("box: reached"));
  EXPECT_THAT(run.out, HasSubstr("0 sample, 0 segment and 0 flown-path collisions"));
  EXPECT_THAT(run.out, HasSubstr("0 samples exceed the limits"));

  const nlohmann::json result = nlohmann::json::parse(ReadFile(out));
  for (const char* key : {"scenario", "status", "message", "config", "guide", "steps", "trajectory",
                          "verification", "totals"}) {
    EXPECT_TRUE(result.contains(key)) << key;
  }
  EXPECT_EQ(result["scenario"], "box");
  EXPECT_EQ(result["status"], "reached");
  EXPECT_EQ(result["guide"]["planner"], "rrtconnect");
  EXPECT_TRUE(result["guide"]["solved"]);
  ASSERT_FALSE(result["steps"].empty());
  const nlohmann::json& step = result["steps"][0];
  for (const char* key :
       {"k", "state", "input", "objective", "bound", "gap", "status", "nodes", "qp_solves",
        "qp_iterations", "solve_time_ms", "setup_ms", "warm_start", "incumbent_from_warm_start",
        "predicted_positions", "path_depth", "limit_violations"}) {
    EXPECT_TRUE(step.contains(key)) << key;
  }
  EXPECT_EQ(step["path_depth"], 0.0);
  EXPECT_TRUE(step["limit_violations"].empty());
  EXPECT_EQ(step["status"], "optimal");
  EXPECT_EQ(step["state"].size(), 14u);
  EXPECT_EQ(step["input"].size(), 4u);
  EXPECT_LE(step["bound"].get<double>(), step["objective"].get<double>() + 1e-9);
  EXPECT_EQ(result["verification"]["sample_collisions"], 0);
  EXPECT_EQ(result["verification"]["segment_collisions"], 0);
  const nlohmann::json& verification = result["verification"];
  EXPECT_TRUE(verification["flown_path_checked"]);
  EXPECT_EQ(verification["path_collisions"], 0);
  EXPECT_EQ(verification["path_outside_workspace"], 0);
  EXPECT_EQ(verification["limit_violations"], 0);
  // The flown path keeps the file's 1 m clearance, and its least clearance is
  // at most the samples' (the samples are points of it).
  EXPECT_GE(verification["min_path_clearance"].get<double>(), 1.0 - 1e-3);
  EXPECT_LE(verification["min_path_clearance"].get<double>(),
            verification["min_clearance"].get<double>() + 1e-9);
  const nlohmann::json& flown = verification["max_flown"];
  for (const char* group : {"velocity", "attitude_deg", "rate_deg_s", "flapping_deg"}) {
    EXPECT_TRUE(flown.contains(group)) << group;
  }
  EXPECT_LE(flown["attitude_deg"][0].get<double>(), 15.0 + 1e-6);
  EXPECT_LE(flown["velocity"][2].get<double>(), 3.0 + 1e-6);
  EXPECT_GT(flown["speed"].get<double>(), 1.0);
  EXPECT_EQ(result["config"]["limits"]["velocity"], nlohmann::json::parse("[5.0, 5.0, 3.0]"));
  EXPECT_EQ(result["totals"]["steps"], result["steps"].size());
  // The loop's own set-up (the structure of its avoid steps) is reported apart.
  EXPECT_GT(result["totals"]["prepare_ms"].get<double>(), 0.0);
  EXPECT_EQ(result["trajectory"].size(), result["steps"].size() + 1);
  EXPECT_EQ(result["config"]["name"], "box");

  const std::string csv_text = ReadFile(csv);
  EXPECT_EQ(csv_text.rfind("t [s],x [m],y [m],z [m],state_x [m]", 0), 0u);
  EXPECT_NE(csv_text.find("state_theta [rad]"), std::string::npos);
  EXPECT_NE(csv_text.find("input_delta_coll [model unit]"), std::string::npos);
  EXPECT_THAT(ReadFile(svg), HasSubstr("<svg"));
  EXPECT_THAT(ReadFile(svg), HasSubstr("Side view (x-z)"));
}

// Chord-only constraints (path_safe false) keep the limits at the samples only:
// between them the flown path exceeds them, and the plan is not a success.
TEST_F(PlanCommandTest, AFlownPathBeyondTheLimitsExitsOne) {
  const fs::path out = dir_ / "result.json";
  const test::CommandOutput run = test::RunCommand(
      kHmpc + " plan " + kScenarios + "box.yaml --quiet --path-safe false --out " + out.string());
  EXPECT_EQ(run.exit_status, 1) << run.out << run.err;
  EXPECT_THAT(run.out, HasSubstr("box: reached"));
  EXPECT_THAT(run.err, HasSubstr("the flown path exceeds the state limits"));
  const nlohmann::json result = nlohmann::json::parse(ReadFile(out));
  EXPECT_GT(result["verification"]["limit_violations"].get<int>(), 0);
  bool named = false;
  for (const nlohmann::json& step : result["steps"])
    named = named || !step["limit_violations"].empty();
  EXPECT_TRUE(named);
}

// Path-safe constraints need bounded states to bound the flown path between the
// points: without limits the loader's check cannot say it, the set-up does, as bad input.
TEST_F(PlanCommandTest, PathSafeWithoutLimitsIsBadInput) {
  const fs::path out = dir_ / "result.json";
  const test::CommandOutput run = test::RunCommand(
      kHmpc + " plan " + kScenarios + "box.yaml --quiet --limits none --out " + out.string());
  EXPECT_EQ(run.exit_status, 2) << run.out << run.err;
  EXPECT_THAT(run.err, HasSubstr("mpc.path_safe: the flown path between the points is unbounded"));
  EXPECT_FALSE(fs::exists(out));
  const test::CommandOutput chords = test::RunCommand(
      kHmpc + " plan " + kScenarios + "box.yaml --quiet --limits none --path-safe false");
  EXPECT_EQ(chords.exit_status, 0) << chords.out << chords.err;
  EXPECT_THAT(chords.out, HasSubstr("no state limits"));
}

TEST_F(PlanCommandTest, InfeasibleScenarioExitsOneAndSaysSo) {
  const fs::path out = dir_ / "result.json";
  const test::CommandOutput run = test::RunCommand(
      kHmpc + " plan " + kScenarios + "paper_box_deg.yaml --quiet --out " + out.string());
  EXPECT_EQ(run.exit_status, 1) << run.out << run.err;
  EXPECT_THAT(run.out, HasSubstr("infeasible"));
  const nlohmann::json result = nlohmann::json::parse(ReadFile(out));
  EXPECT_EQ(result["status"], "infeasible");
  EXPECT_EQ(result["steps"][0]["status"], "infeasible");
  EXPECT_TRUE(result["steps"][0]["objective"].is_null());
}

// A goal inside a closed shell of six slabs (not inside a box, so the file is
// valid): the planner finds no exact path and says so, the MPC cannot get in,
// and the query ends not reached (exit 1) with the guide reported as unsolved.
TEST_F(PlanCommandTest, EnclosedGoalIsNotReachedAndTheGuideSaysWhy) {
  const fs::path file = dir_ / "enclosed.yaml";
  std::ofstream(file) << R"(name: enclosed
model: r50
sample_time: 1.0
start: {position: [10, 10, 10]}
goal: {position: [50, 50, 25]}
input: {lower: [-1, -1, -1, -1], upper: [1, 1, 1, 1]}
workspace: {min: [0, 0, 0], max: [100, 100, 50]}
obstacles:
  - {name: floor, min: [40, 40, 15], max: [60, 60, 17]}
  - {name: roof, min: [40, 40, 33], max: [60, 60, 35]}
  - {name: west, min: [40, 40, 15], max: [42, 60, 35]}
  - {name: east, min: [58, 40, 15], max: [60, 60, 35]}
  - {name: south, min: [40, 40, 15], max: [60, 42, 35]}
  - {name: north, min: [40, 58, 15], max: [60, 60, 35]}
mpc: {horizon: 4, max_steps: 3}
planner: {time_limit: 0.2}
)";
  const fs::path out = dir_ / "result.json";
  const test::CommandOutput run =
      test::RunCommand(kHmpc + " plan " + file.string() + " --quiet --out " + out.string());
  EXPECT_EQ(run.exit_status, 1) << run.out << run.err;
  EXPECT_THAT(run.out, HasSubstr("no collision-free path to the goal"));
  const nlohmann::json result = nlohmann::json::parse(ReadFile(out));
  EXPECT_EQ(result["status"], "not_reached");
  EXPECT_EQ(result["guide"]["solved"], false);
  EXPECT_EQ(result["verification"]["sample_collisions"], 0);
  EXPECT_EQ(result["verification"]["segment_collisions"], 0);
}

TEST_F(PlanCommandTest, BadInputExitsTwoAndWritesNothing) {
  const fs::path out = dir_ / "result.json";
  test::CommandOutput run = test::RunCommand(kHmpc + " plan " + kScenarios +
                                             "box.yaml --horizon 0 --out " + out.string());
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_THAT(run.err, HasSubstr("--horizon"));
  EXPECT_FALSE(fs::exists(out));

  run = test::RunCommand(kHmpc + " plan " + kScenarios + "box.yaml --out " +
                         (dir_ / "missing_dir" / "result.json").string());
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_THAT(run.err, HasSubstr("does not exist"));

  run = test::RunCommand(kHmpc + " plan " + (dir_ / "nonexistent.yaml").string());
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_THAT(run.err, HasSubstr("nonexistent.yaml"));
  EXPECT_TRUE(fs::is_empty(dir_));
}

TEST_F(PlanCommandTest, CompareAgreesAcrossStrategiesAndWritesItsJson) {
  const fs::path out = dir_ / "compare.json";
  const test::CommandOutput run =
      test::RunCommand(kHmpc + " compare " + kScenarios +
                       "box.yaml --strategies none,guide+shift --out " + out.string());
  ASSERT_EQ(run.exit_status, 0) << run.out << run.err;
  EXPECT_THAT(run.out, HasSubstr("every step agrees"));
  const nlohmann::json result = nlohmann::json::parse(ReadFile(out));
  EXPECT_EQ(result["scenario"], "box");
  EXPECT_TRUE(result["objectives_agree"]);
  ASSERT_EQ(result["strategies"].size(), 2u);
  EXPECT_EQ(result["strategies"][0]["name"], "none");
  EXPECT_EQ(result["strategies"][1]["name"], "guide+shift");
  for (const nlohmann::json& strategy : result["strategies"]) {
    for (const char* key :
         {"name", "status", "steps", "guide_time_ms", "totals", "verification", "compared_steps"}) {
      EXPECT_TRUE(strategy.contains(key)) << key;
    }
    EXPECT_EQ(strategy["verification"]["path_collisions"], 0);
    EXPECT_EQ(strategy["verification"]["limit_violations"], 0);
    EXPECT_TRUE(strategy["verification"]["max_flown"].contains("attitude_deg"));
    EXPECT_TRUE(strategy["steps"][0].contains("objective"));
    EXPECT_TRUE(strategy["totals"].contains("qp_solves"));
  }
  const test::CommandOutput bad =
      test::RunCommand(kHmpc + " compare " + kScenarios + "box.yaml --strategies none,warm");
  EXPECT_EQ(bad.exit_status, 2);
  EXPECT_THAT(bad.err, HasSubstr("unknown strategy \"warm\""));
  // "optimal", the bound on any warm start, is accepted by compare only.
  const test::CommandOutput oracle =
      test::RunCommand(kHmpc + " compare " + kScenarios + "box.yaml --strategies none,optimal");
  ASSERT_EQ(oracle.exit_status, 0) << oracle.out << oracle.err;
  EXPECT_THAT(oracle.out, HasSubstr("optimal "));
  const test::CommandOutput not_a_warm_start =
      test::RunCommand(kHmpc + " plan " + kScenarios + "box.yaml --warm-start optimal --quiet");
  EXPECT_EQ(not_a_warm_start.exit_status, 2);
}

// The anytime record and the QP budgets: every step of compare's JSON has the
// anytime fields and a monotone trace, --budgets flies each strategy under
// each budget (never colliding, never above the budget), --svg draws the
// search; a bad budget is bad input and nothing is written.
TEST_F(PlanCommandTest, CompareReportsTheAnytimeSearchAndTheBudgets) {
  const fs::path out = dir_ / "compare.json";
  const fs::path svg = dir_ / "anytime.svg";
  const test::CommandOutput run =
      test::RunCommand(kHmpc + " compare " + kScenarios +
                       "u_shape.yaml --strategies none,guide+shift --budgets 2,5 " + "--out " +
                       out.string() + " --svg " + svg.string());
  ASSERT_EQ(run.exit_status, 0) << run.out << run.err;
  EXPECT_THAT(run.out, HasSubstr("cost/unlim."));
  const nlohmann::json result = nlohmann::json::parse(ReadFile(out));
  for (const nlohmann::json& strategy : result["strategies"]) {
    for (const nlohmann::json& step : strategy["steps"]) {
      for (const char* key :
           {"first_incumbent_qp_solves", "first_incumbent_ms", "first_incumbent_objective",
            "qp_solves_to_gap_1pct", "trace", "incumbent_from_warm_start", "fallback"}) {
        EXPECT_TRUE(step.contains(key)) << key;
      }
      const nlohmann::json& trace = step["trace"];
      ASSERT_FALSE(trace.empty());
      for (std::size_t e = 1; e < trace.size(); ++e) {
        EXPECT_GE(trace[e][0].get<int>(), trace[e - 1][0].get<int>());
        if (!trace[e - 1][2].is_null()) {
          EXPECT_LE(trace[e][2].get<double>(), trace[e - 1][2].get<double>());
        }
        if (!trace[e - 1][3].is_null() && !trace[e][3].is_null()) {
          EXPECT_GE(trace[e][3].get<double>(), trace[e - 1][3].get<double>());
        }
      }
      EXPECT_EQ(trace.back()[0], step["qp_solves"]);
    }
    EXPECT_TRUE(strategy["totals"].contains("steps_at_limit"));
  }
  ASSERT_EQ(result["budgets"].size(), 4u);  // 2 budgets x 2 strategies
  for (const nlohmann::json& budget : result["budgets"]) {
    EXPECT_EQ(budget["collisions"], 0);
    EXPECT_EQ(budget["limit_violations"], 0);
    EXPECT_LE(budget["qp_solves"].get<int>(),
              budget["qp_limit"].get<int>() * budget["steps"].get<int>());
  }
  EXPECT_EQ(result["budgets"][2]["qp_limit"], 5);
  EXPECT_EQ(result["budgets"][2]["status"], "reached");
  const std::string picture = ReadFile(svg);
  EXPECT_THAT(picture, HasSubstr("<svg"));
  EXPECT_THAT(picture, HasSubstr("guide+shift"));

  const fs::path never = dir_ / "never.json";
  const test::CommandOutput bad = test::RunCommand(
      kHmpc + " compare " + kScenarios + "box.yaml --budgets 5,0 --out " + never.string());
  EXPECT_EQ(bad.exit_status, 2);
  EXPECT_THAT(bad.err, HasSubstr("--budgets: \"0\" is not a QP budget"));
  EXPECT_FALSE(fs::exists(never));
}

// The result file carries a step's anytime record and the QP budget's counts.
TEST_F(PlanCommandTest, QpLimitIsCountedInTheResult) {
  const fs::path out = dir_ / "result.json";
  const test::CommandOutput run = test::RunCommand(
      kHmpc + " plan " + kScenarios + "u_shape.yaml --qp-limit 5 --quiet --out " + out.string());
  ASSERT_EQ(run.exit_status, 0) << run.out << run.err;
  const nlohmann::json result = nlohmann::json::parse(ReadFile(out));
  EXPECT_EQ(result["config"]["solver"]["qp_limit"], 5);
  int at_limit = 0;
  for (const nlohmann::json& step : result["steps"]) {
    EXPECT_LE(step["qp_solves"].get<int>(), 5);
    at_limit += step["status"] == "feasible" ? 1 : 0;
    EXPECT_FALSE(step.contains("trace"));
  }
  EXPECT_GT(at_limit, 0);
  EXPECT_EQ(result["totals"]["steps_at_limit"], at_limit);
  const test::CommandOutput bad =
      test::RunCommand(kHmpc + " plan " + kScenarios + "u_shape.yaml --qp-limit 0 --quiet");
  EXPECT_EQ(bad.exit_status, 2);
  EXPECT_THAT(bad.err, HasSubstr("qp-limit"));
}

}  // namespace
}  // namespace hmpc::tools
