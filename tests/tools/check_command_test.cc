#include <filesystem>
#include <fstream>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/test_utilities/run_command.h"

namespace hmpc::tools {
namespace {

using ::testing::HasSubstr;

const std::string kHmpc = HMPC_EXECUTABLE;
const std::string kPaperBox = std::string(HMPC_SOURCE_DIR) + "/scenarios/paper_box.yaml";

TEST(CheckCommandTest, PrintsTheEffectiveSettingsOfAValidFile) {
  const test::CommandOutput run = test::RunCommand(kHmpc + " check " + kPaperBox);
  ASSERT_EQ(run.exit_status, 0) << run.err;
  const nlohmann::json config = nlohmann::json::parse(run.out);
  EXPECT_EQ(config["name"], "paper_box");
  EXPECT_EQ(config["mpc"]["formulation"], "paper");
  EXPECT_EQ(config["mpc"]["horizon"], 4);
  EXPECT_EQ(config["solver"]["node_limit"], 100000);  // a default
  EXPECT_TRUE(config["overrides"].empty());
}

TEST(CheckCommandTest, AppliesOverrides) {
  const test::CommandOutput run = test::RunCommand(
      kHmpc + " check " + kPaperBox + " --horizon 10 --warm-start none --planner-time-limit 2");
  ASSERT_EQ(run.exit_status, 0) << run.err;
  const nlohmann::json config = nlohmann::json::parse(run.out);
  EXPECT_EQ(config["mpc"]["horizon"], 10);
  EXPECT_EQ(config["solver"]["warm_start"], "none");
  EXPECT_EQ(config["planner"]["time_limit"], 2.0);
  EXPECT_EQ(config["overrides"]["--horizon"], "10");
}

TEST(CheckCommandTest, RejectsABadFileWithTheLocatedMessage) {
  const std::filesystem::path path =
      std::filesystem::path(testing::TempDir()) / "hmpc_check_command_test_bad.yaml";
  std::ifstream in(kPaperBox);
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  text.replace(text.find("horizon: 4"), 10, "horizon: 2.5");
  std::ofstream(path) << text;
  const test::CommandOutput run = test::RunCommand(kHmpc + " check " + path.string());
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_EQ(run.out, "");
  EXPECT_THAT(run.err,
              HasSubstr(path.string() + ":33: mpc.horizon: must be an integer >= 1 (got 2.5)"));
  std::filesystem::remove(path);
}

// What only the MIQP's set-up finds is found by check too: a start on no face
// of a box grown by the solver margin and the flown-path margins.
TEST(CheckCommandTest, RejectsAStartInsideTheMarginsOfABox) {
  const std::filesystem::path path =
      std::filesystem::path(testing::TempDir()) / "hmpc_check_command_test_margin.yaml";
  std::ofstream(path) << "name: beside\nmodel: r50\nsample_time: 1.0\n"
                         "input: {lower: [-1, -1, -1, -1], upper: [1, 1, 1, 1]}\n"
                         "workspace: {min: [0, 0, 0], max: [100, 100, 100]}\n"
                         "obstacles:\n  - {name: block, min: [40, 40, 40], max: [60, 60, 60]}\n"
                         "start: {position: [38.999, 50, 50]}\n"
                         "goal: {position: [10, 10, 10]}\n"
                         "mpc: {horizon: 4, clearance: 1.0}\n";
  const test::CommandOutput run = test::RunCommand(kHmpc + " check " + path.string());
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_EQ(run.out, "");
  EXPECT_THAT(run.err, HasSubstr(path.string() + ":8: start.position: position [38.999, 50, 50]"));
  EXPECT_THAT(run.err, HasSubstr("obstacles[0] \"block\""));
  std::filesystem::remove(path);
}

TEST(CheckCommandTest, RejectsABadOverrideAndAMissingFile) {
  test::CommandOutput run = test::RunCommand(kHmpc + " check " + kPaperBox + " --horizon 0");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_THAT(run.err, HasSubstr("--horizon: must be an integer >= 1 (got 0)"));
  run = test::RunCommand(kHmpc + " check /nonexistent/s.yaml");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_THAT(run.err, HasSubstr("/nonexistent/s.yaml: cannot read the file"));
}

}  // namespace
}  // namespace hmpc::tools
