// `hmpc export` then `hmpc solve`: the step's MIQP written as QPS, read back and
// solved by the generic big-M branch and bound, must have the optimum that
// `hmpc plan` (the face branch and bound on the in-memory problem) reports.

#include <cmath>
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
const std::string kBox = std::string(HMPC_SOURCE_DIR) + "/scenarios/box.yaml";

// The two solvers prove the same optimum; they may differ by the pruning tolerances.
constexpr double kObjectiveTolerance = 1e-6;

TEST(ExportSolveCommandTest, ExportedStepSolvesToThePlannedOptimum) {
  const fs::path dir = fs::temp_directory_path() / "hmpc_export_solve_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const std::string qps = (dir / "box_step0.qps").string();
  const std::string result = (dir / "result.json").string();
  // Horizon 3 keeps the generic branch and bound within its default node limit.
  test::CommandOutput run =
      test::RunCommand(kHmpc + " export " + kBox + " --horizon 3 --out " + qps);
  ASSERT_EQ(run.exit_status, 0) << run.err;
  EXPECT_THAT(run.out + run.err, HasSubstr("step 0"));

  run = test::RunCommand(kHmpc + " solve " + qps + " --json --repeat 1");
  ASSERT_EQ(run.exit_status, 0) << run.out << run.err;
  const nlohmann::json solved = nlohmann::json::parse(run.out);
  for (const char* key :
       {"status", "objective", "bound", "nodes", "qp_solves", "qp_iterations", "time_ms"}) {
    EXPECT_TRUE(solved.contains(key)) << key;
  }
  EXPECT_EQ(solved["status"], "optimal");

  run = test::RunCommand(kHmpc + " plan " + kBox + " --horizon 3 --max-steps 1 --quiet --out " +
                         result);
  const nlohmann::json planned = [&] {
    std::ifstream in(result);
    return nlohmann::json::parse(in);
  }();
  const double expected = planned["steps"][0]["objective"].get<double>();
  EXPECT_NEAR(solved["objective"].get<double>(), expected,
              kObjectiveTolerance * std::max(1.0, std::abs(expected)));
  fs::remove_all(dir);
}

TEST(ExportSolveCommandTest, BadFilesExitTwo) {
  test::CommandOutput run = test::RunCommand(kHmpc + " solve /nonexistent/problem.qps --json");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_THAT(run.err, HasSubstr("/nonexistent/problem.qps"));
  run = test::RunCommand(kHmpc + " export " + kBox + " --out /nonexistent/dir/p.qps");
  EXPECT_EQ(run.exit_status, 2);
}

}  // namespace
}  // namespace hmpc::tools
