// What the `hmpc` commands write and say, as a user runs them: outputs to standard output, through
// links and into FIFOs without destroying them; the stamped JSON fields; progress lines; version,
// help and "did you mean"; start and goal overrides; the plot's elements.

#include <cctype>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/test_utilities/run_command.h"

#include <sys/stat.h>

namespace hmpc::tools {
namespace {

using ::testing::HasSubstr;
using ::testing::Not;
namespace fs = std::filesystem;

const std::string kHmpc = HMPC_EXECUTABLE;
const std::string kScenarios = std::string(HMPC_SOURCE_DIR) + "/scenarios/";
// A short plan: two_boxes_gap reaches its goal in a few dozen milliseconds.
const std::string kPlan = kHmpc + " plan " + kScenarios + "two_boxes_gap.yaml";

// "YYYY-MM-DDTHH:MM:SSZ" (std::regex draws a false GCC 12 warning).
bool IsIsoUtc(const std::string& text) {
  const std::string pattern = "dddd-dd-ddTdd:dd:ddZ";
  if (text.size() != pattern.size()) return false;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const bool ok = pattern[i] == 'd' ? std::isdigit(static_cast<unsigned char>(text[i])) != 0
                                      : text[i] == pattern[i];
    if (!ok) return false;
  }
  return true;
}

std::string ReadFile(const fs::path& path) {
  std::ifstream in(path);
  std::ostringstream text;
  text << in.rdbuf();
  return text.str();
}

class CliOutputsTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("hmpc_cli_outputs_test_" + std::to_string(getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  fs::path dir_;
};

TEST_F(CliOutputsTest, OutDashWritesTheResultToStdoutAndTheSummaryToStderr) {
  const test::CommandOutput run = test::RunCommand(kPlan + " --quiet --out -");
  ASSERT_EQ(run.exit_status, 0) << run.err;
  const nlohmann::json result = nlohmann::json::parse(run.out);  // nothing else on stdout
  EXPECT_EQ(result["status"], "reached");
  EXPECT_THAT(run.err, HasSubstr("two_boxes_gap: reached"));
  EXPECT_FALSE(fs::exists("-"));

  const test::CommandOutput csv = test::RunCommand(kPlan + " --quiet --csv -");
  ASSERT_EQ(csv.exit_status, 0) << csv.err;
  EXPECT_EQ(csv.out.rfind("t [s],x [m],y [m],z [m]", 0), 0u);

  const test::CommandOutput both = test::RunCommand(kPlan + " --quiet --out - --svg -");
  EXPECT_EQ(both.exit_status, 2);
  EXPECT_THAT(both.err, HasSubstr("only one of them can be -"));
  EXPECT_TRUE(both.out.empty());

  const test::CommandOutput compare = test::RunCommand(
      kHmpc + " compare " + kScenarios + "two_boxes_gap.yaml --strategies none --out -");
  ASSERT_EQ(compare.exit_status, 0) << compare.err;
  EXPECT_EQ(nlohmann::json::parse(compare.out)["strategies"].size(), 1u);
  EXPECT_THAT(compare.err, HasSubstr("objectives:"));
}

TEST_F(CliOutputsTest, ASymlinkIsWrittenThroughAndStaysALink) {
  const fs::path target = dir_ / "target.json";
  const fs::path link = dir_ / "link.json";
  std::ofstream(target) << "old\n";
  fs::create_symlink(target, link);
  const test::CommandOutput run = test::RunCommand(kPlan + " --quiet --out " + link.string());
  ASSERT_EQ(run.exit_status, 0) << run.err;
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(link)));
  EXPECT_EQ(nlohmann::json::parse(ReadFile(target))["status"], "reached");

  // A link to a file that does not exist yet: the file is created, the link stays.
  const fs::path dangling = dir_ / "dangling.json";
  const fs::path created = dir_ / "created.json";
  fs::create_symlink(created, dangling);
  ASSERT_EQ(test::RunCommand(kPlan + " --quiet --out " + dangling.string()).exit_status, 0);
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dangling)));
  EXPECT_EQ(nlohmann::json::parse(ReadFile(created))["status"], "reached");
}

TEST_F(CliOutputsTest, AFifoIsWrittenInPlace) {
  const fs::path fifo = dir_ / "result.fifo";
  ASSERT_EQ(mkfifo(fifo.c_str(), 0600), 0);
  std::string received;
  std::thread reader([&] {
    received = ReadFile(fifo);
  });
  const test::CommandOutput run = test::RunCommand(kPlan + " --quiet --out " + fifo.string());
  reader.join();
  ASSERT_EQ(run.exit_status, 0) << run.err;
  EXPECT_EQ(nlohmann::json::parse(received)["status"], "reached");
  struct stat info {};
  ASSERT_EQ(lstat(fifo.c_str(), &info), 0);
  EXPECT_TRUE(S_ISFIFO(info.st_mode));  // still a FIFO, not replaced by a file
}

TEST_F(CliOutputsTest, UnwritableOutputsAreBadInputAndNothingRuns) {
  for (const std::string& out : {dir_.string(), (dir_ / "missing" / "r.json").string()}) {
    const test::CommandOutput run = test::RunCommand(kPlan + " --quiet --out " + out);
    EXPECT_EQ(run.exit_status, 2) << out;
    EXPECT_THAT(run.err, HasSubstr(out));
    EXPECT_THAT(run.out, Not(HasSubstr("reached")));
  }
}

TEST_F(CliOutputsTest, EveryJsonCarriesTheVersionAndTheTime) {
  const test::CommandOutput version = test::RunCommand(kHmpc + " --version");
  ASSERT_EQ(version.exit_status, 0);
  const std::string number = version.out.substr(5, version.out.find('\n') - 5);
  EXPECT_EQ(version.out.rfind("hmpc ", 0), 0u);

  const fs::path qps = dir_ / "step.qps";
  ASSERT_EQ(
      test::RunCommand(kHmpc + " export " + kScenarios + "two_boxes_gap.yaml --out " + qps.string())
          .exit_status,
      0);
  for (const std::string& command :
       {kPlan + " --quiet --out -",
        kHmpc + " compare " + kScenarios + "two_boxes_gap.yaml --strategies none --out -",
        kHmpc + " check " + kScenarios + "two_boxes_gap.yaml", kHmpc + " model --json",
        kHmpc + " solve " + qps.string() + " --json"}) {
    const test::CommandOutput run = test::RunCommand(command);
    ASSERT_EQ(run.exit_status, 0) << command << "\n" << run.err;
    const nlohmann::json json = nlohmann::json::parse(run.out);
    EXPECT_EQ(json["hmpc_version"], number) << command;
    EXPECT_TRUE(IsIsoUtc(json["created"].get<std::string>())) << command;
  }
}

TEST_F(CliOutputsTest, TheResultHasTimesPredictedInputsTheDistanceAndANormalizedGuideStatus) {
  const test::CommandOutput run = test::RunCommand(kPlan + " --quiet --out -");
  ASSERT_EQ(run.exit_status, 0) << run.err;
  const nlohmann::json result = nlohmann::json::parse(run.out);
  const double ts = result["config"]["sample_time"];
  const int horizon = result["config"]["mpc"]["horizon"];
  for (const nlohmann::json& step : result["steps"]) {
    EXPECT_DOUBLE_EQ(step["t"].get<double>(), step["k"].get<int>() * ts);
    EXPECT_GE(step["step_ms"].get<double>(),
              step["setup_ms"].get<double>() + step["solve_time_ms"].get<double>());
    const nlohmann::json& inputs = step["predicted_inputs"];
    ASSERT_EQ(inputs.size(), static_cast<std::size_t>(horizon));  // a terminal cost: N each step
    for (const nlohmann::json& row : inputs) EXPECT_EQ(row.size(), 4u);
    EXPECT_EQ(inputs[0], step["input"]);  // u_0 of the plan is the input applied
  }
  const nlohmann::json& last = result["trajectory"].back();
  const nlohmann::json& goal = result["config"]["goal"]["position"];
  double squared = 0.0;
  for (int i = 0; i < 3; ++i) {
    const double d = last[i + 1].get<double>() - goal[i].get<double>();
    squared += d * d;
  }
  EXPECT_NEAR(result["distance_to_goal"].get<double>(), std::sqrt(squared), 1e-9);
  EXPECT_LE(result["distance_to_goal"].get<double>(),
            result["config"]["goal"]["tolerance"].get<double>());
  EXPECT_EQ(result["guide"]["status"], "solved");
  EXPECT_EQ(result["guide"]["detail"], "Found");
}

TEST_F(CliOutputsTest, AnEnclosedGoalHasAGuideThatIsNotSolved) {
  // The goal inside a closed room of six walls: no path exists.
  const fs::path file = dir_ / "enclosed.yaml";
  std::ofstream(file) << "name: enclosed\nmodel: r50\nsample_time: 1.0\n"
                         "input: {lower: [-1, -1, -1, -1], upper: [1, 1, 1, 1]}\n"
                         "start: {position: [10, 10, 20]}\ngoal: {position: [50, 50, 20]}\n"
                         "workspace: {min: [0, 0, 0], max: [100, 100, 50]}\n"
                         "obstacles:\n"
                         "  - {min: [40, 40, 8], max: [60, 60, 10]}\n"
                         "  - {min: [40, 40, 30], max: [60, 60, 32]}\n"
                         "  - {min: [38, 40, 8], max: [40, 60, 32]}\n"
                         "  - {min: [60, 40, 8], max: [62, 60, 32]}\n"
                         "  - {min: [38, 38, 8], max: [62, 40, 32]}\n"
                         "  - {min: [38, 60, 8], max: [62, 62, 32]}\n"
                         "mpc: {horizon: 4, max_steps: 3}\nplanner: {time_limit: 0.2}\n";
  const test::CommandOutput run =
      test::RunCommand(kHmpc + " plan " + file.string() + " --quiet --out -");
  EXPECT_EQ(run.exit_status, 1) << run.err;
  const nlohmann::json result = nlohmann::json::parse(run.out);
  EXPECT_THAT(std::string(result["guide"]["status"]), testing::AnyOf("unsolved", "approximate"));
  EXPECT_FALSE(result["guide"]["solved"]);
  EXPECT_NE(result["guide"]["detail"], "Found");
}

TEST_F(CliOutputsTest, ProgressLinesFollowTheFlagsNotTheTerminal) {
  // stderr is a file here, not a terminal: no lines by default.
  EXPECT_THAT(test::RunCommand(kPlan).err, Not(HasSubstr("step   0:")));
  const test::CommandOutput forced = test::RunCommand(kPlan + " --progress");
  EXPECT_THAT(forced.err, HasSubstr("step   0:"));
  EXPECT_THAT(forced.err, HasSubstr("m to go"));
  EXPECT_THAT(test::RunCommand(kPlan + " --progress --quiet").err, Not(HasSubstr("step   0:")));
}

TEST_F(CliOutputsTest, HelpVersionAndSuggestions) {
  const test::CommandOutput bare = test::RunCommand(kHmpc);
  EXPECT_EQ(bare.exit_status, 2);
  const test::CommandOutput help = test::RunCommand(kHmpc + " --help");
  EXPECT_EQ(help.exit_status, 0);
  EXPECT_THAT(help.out, HasSubstr("Exit status of every command: 0 success"));
  const test::CommandOutput plan_help = test::RunCommand(kHmpc + " plan --help");
  EXPECT_THAT(plan_help.out, HasSubstr("scenarios/FORMAT.md"));
  EXPECT_THAT(plan_help.out, HasSubstr("--horizon INT"));
  EXPECT_THAT(plan_help.out, HasSubstr("--clearance FLOAT"));
  EXPECT_THAT(plan_help.out, HasSubstr("--warm-start none|guide|shift|guide+shift"));
  EXPECT_THAT(plan_help.out, HasSubstr("--start X,Y,Z"));

  const test::CommandOutput typo = test::RunCommand(kPlan + " --horizn 6");
  EXPECT_EQ(typo.exit_status, 2);
  EXPECT_THAT(typo.err, HasSubstr("did you mean --horizon"));
  const test::CommandOutput far = test::RunCommand(kPlan + " --zzzzzzzzzz 6");
  EXPECT_EQ(far.exit_status, 2);
  EXPECT_THAT(far.err, Not(HasSubstr("did you mean")));
}

TEST_F(CliOutputsTest, OneExitRuleAndVerdictsThatSayEverything) {
  // Not reached: exit 1 from plan and from compare, however many strategies.
  const test::CommandOutput plan = test::RunCommand(kPlan + " --quiet --max-steps 2");
  EXPECT_EQ(plan.exit_status, 1);
  EXPECT_THAT(plan.out, HasSubstr("not_reached"));
  const test::CommandOutput compare =
      test::RunCommand(kHmpc + " compare " + kScenarios +
                       "two_boxes_gap.yaml --strategies none,guide --max-steps 2");
  EXPECT_EQ(compare.exit_status, 1);
  EXPECT_THAT(compare.err, HasSubstr("not every strategy reached the goal safely"));
  // Steps stopped at a QP budget: the summary says how many and the worst gap, and names the
  // least clearance at the samples, on the segments and along the flown path.
  const test::CommandOutput limited = test::RunCommand(kPlan + " --quiet --qp-limit 1");
  EXPECT_THAT(limited.out, HasSubstr("steps ended at a limit with a feasible plan"));
  EXPECT_THAT(limited.out, HasSubstr("largest gap"));
  EXPECT_THAT(limited.out, HasSubstr("at the samples"));
  EXPECT_THAT(limited.out, HasSubstr("on the segments"));
  EXPECT_THAT(limited.out, HasSubstr("along the flown path"));
}

TEST_F(CliOutputsTest, StartAndGoalCanBeOverridden) {
  const test::CommandOutput run =
      test::RunCommand(kPlan + " --quiet --out - --start 12,48,20 --goal 88,52,21");
  ASSERT_EQ(run.exit_status, 0) << run.err;
  const nlohmann::json result = nlohmann::json::parse(run.out);
  EXPECT_EQ(result["config"]["start"]["position"], nlohmann::json({12.0, 48.0, 20.0}));
  EXPECT_EQ(result["config"]["goal"]["position"], nlohmann::json({88.0, 52.0, 21.0}));
  EXPECT_EQ(result["config"]["start"]["given"], "position");
  EXPECT_EQ(result["trajectory"][0], nlohmann::json({0.0, 12.0, 48.0, 20.0}));

  const test::CommandOutput two = test::RunCommand(kPlan + " --quiet --start 1,2");
  EXPECT_EQ(two.exit_status, 2);
  EXPECT_THAT(two.err, HasSubstr("--start"));
  EXPECT_THAT(two.err, HasSubstr("three numbers"));
  const test::CommandOutput outside = test::RunCommand(kPlan + " --quiet --goal 500,50,20");
  EXPECT_EQ(outside.exit_status, 2);
  EXPECT_THAT(outside.err, HasSubstr("--goal"));
  EXPECT_THAT(outside.err, HasSubstr("inside the workspace"));
  // Inside a box (two_boxes_gap's first box spans x 45-55, y 15-44): the override is named.
  const test::CommandOutput inside = test::RunCommand(kPlan + " --quiet --start 50,30,20");
  EXPECT_EQ(inside.exit_status, 2);
  EXPECT_THAT(inside.err, HasSubstr("--start"));
  EXPECT_THAT(inside.err, HasSubstr("inside obstacles[0]"));
}

TEST_F(CliOutputsTest, ThePlotDrawsTheWorkspaceHeightsPlansOnTopAndTheFlownPath) {
  const fs::path svg = dir_ / "plot.svg";
  ASSERT_EQ(
      test::RunCommand(kHmpc + " plan " + kScenarios + "u_shape.yaml --quiet --svg " + svg.string())
          .exit_status,
      0);
  const std::string text = ReadFile(svg);
  // The workspace frame, in both views and the legend.
  EXPECT_THAT(text, HasSubstr("stroke='#212529' stroke-width='1.5' stroke-dasharray='8 4'"));
  EXPECT_THAT(text, HasSubstr(">workspace</text>"));
  // Each of u_shape's three boxes is labeled with its height range in the top view.
  std::size_t labels = 0;
  for (std::size_t at = text.find(">z -5&#8211;40 m<"); at != std::string::npos;
       at = text.find(">z -5&#8211;40 m<", at + 1)) {
    ++labels;
  }
  EXPECT_EQ(labels, 3u);
  // Per view: the executed path's polyline comes before the predicted plans' (drawn on top),
  // and it is the flown curve, with many more points than samples.
  const std::string executed = "<polyline fill='none' stroke='#1864ab'";
  const std::string predicted = "<polyline fill='none' stroke='#f08c00'";
  const std::size_t first_executed = text.find(executed);
  ASSERT_NE(first_executed, std::string::npos);
  EXPECT_LT(first_executed, text.find(predicted));
  const std::size_t end = text.find("'/>", first_executed);
  const std::string points = text.substr(first_executed, end - first_executed);
  const std::size_t count = static_cast<std::size_t>(std::count(points.begin(), points.end(), ','));
  EXPECT_GE(count, 21u * 16u);  // 21 samples, 16 points each
  EXPECT_THAT(text, HasSubstr("executed (samples, flown)"));
}

}  // namespace
}  // namespace hmpc::tools
