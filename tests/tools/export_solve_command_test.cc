// `hmpc export` then `hmpc solve`: the step's MIQP written as QPS, read back and
// solved by the generic big-M branch and bound, must have the optimum that
// `hmpc plan` (the face branch and bound on the in-memory problem) reports.

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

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
       {"status", "objective", "bound", "gap", "nodes", "qp_solves", "qp_iterations", "time_ms",
        "first_incumbent_qp_solves", "first_incumbent_ms", "first_incumbent_objective",
        "qp_solves_to_gap_1pct", "binary_groups", "cold_restarts", "hmpc_version", "created"}) {
    EXPECT_TRUE(solved.contains(key)) << key;
  }
  EXPECT_EQ(solved["status"], "optimal");
  // --verbose: the problem's size and the first incumbent on stderr, stdout unchanged.
  test::CommandOutput verbose = test::RunCommand(kHmpc + " solve " + qps + " --json --verbose");
  ASSERT_EQ(verbose.exit_status, 0) << verbose.err;
  EXPECT_THAT(verbose.err, HasSubstr("binary), "));
  EXPECT_THAT(verbose.err, HasSubstr("first incumbent"));
  EXPECT_EQ(nlohmann::json::parse(verbose.out)["nodes"], solved["nodes"]);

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

// Step 0 of every scenario of the suite, exported and solved by the generic
// branch and bound, has the optimum `hmpc plan` proves with the face branch and
// bound (or the seed's MLD), in a tree no larger than the plan's plus one node
// (the plan's hint), with a QP per node; the avoid files' face groups are found
// in the rows. (The face search solves fewer QPs than it has nodes: a node
// whose faces bound one row from both sides with no room between is
// infeasible without one.) With
// the paper formulation on trap_overhang (the seed's MLD with its trap, cost
// terminal) warm-started node QPs stop at the iteration limit; solved again
// cold, the search ends optimal. (`hmpc plan` on that case still fails: one of
// its nodes' QPs stops at the limit from cold too. Not compared.)
TEST(ExportSolveCommandTest, EverySuiteStepZeroSolvesToThePlannedOptimum) {
  const fs::path dir = fs::temp_directory_path() / "hmpc_export_solve_suite_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  struct Case {
    std::string file;
    std::string flags;
  };
  std::vector<Case> cases;
  for (const fs::directory_entry& entry :
       fs::directory_iterator(std::string(HMPC_SOURCE_DIR) + "/scenarios")) {
    if (entry.path().extension() == ".yaml") cases.push_back({entry.path().string(), ""});
  }
  std::sort(cases.begin(), cases.end(), [](const Case& a, const Case& b) {
    return a.file < b.file;
  });
  cases.push_back(
      {std::string(HMPC_SOURCE_DIR) + "/scenarios/trap_overhang.yaml", " --formulation paper"});
  int compared = 0, grouped = 0;
  for (const Case& c : cases) {
    SCOPED_TRACE(c.file + c.flags);
    const std::string qps = (dir / "step0.qps").string();
    const std::string result = (dir / "result.json").string();
    test::CommandOutput run =
        test::RunCommand(kHmpc + " export " + c.file + c.flags + " --out " + qps);
    ASSERT_EQ(run.exit_status, 0) << run.err;
    run = test::RunCommand(kHmpc + " solve " + qps + " --json");
    const nlohmann::json solved = nlohmann::json::parse(run.out);
    if (!c.flags.empty()) {
      EXPECT_EQ(solved["status"], "optimal");
      EXPECT_GE(solved["cold_restarts"].get<int>(), 1);
      continue;
    }
    run = test::RunCommand(kHmpc + " plan " + c.file + c.flags + " --max-steps 1 --quiet --out " +
                           result);
    const nlohmann::json step = [&] {
      std::ifstream in(result);
      return nlohmann::json::parse(in)["steps"][0];
    }();
    ASSERT_EQ(solved["status"], step["status"]);
    if (step["status"] != "optimal") continue;  // paper_box_deg: infeasible, both say so
    const double expected = step["objective"].get<double>();
    EXPECT_NEAR(solved["objective"].get<double>(), expected,
                kObjectiveTolerance * std::max(1.0, std::abs(expected)));
    EXPECT_LE(solved["nodes"].get<int>(), step["nodes"].get<int>() + 1);
    EXPECT_LE(solved["qp_solves"].get<int>(), solved["nodes"].get<int>() + 1);
    grouped += solved["binary_groups"].get<int>() > 0 ? 1 : 0;
    ++compared;
  }
  EXPECT_GE(compared, 17);
  EXPECT_GE(grouped, 14);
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
