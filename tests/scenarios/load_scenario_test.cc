#include "hmpc/scenarios/load_scenario.h"

#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hmpc/mpc/model.h"
#include "tests/scenarios/scenario_texts.h"

namespace hmpc::scenarios {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

// The helpers and kValid: tests/scenarios/scenario_texts.h.
using test::ErrorOf;
using test::kPi;
using test::kValid;
using test::Load;
using test::SourcePath;
using test::TempDir;
using test::With;

// ----------------------------------------------------------------------------
// Valid files.

TEST(LoadScenarioTest, ValidTextLoads) {
  EXPECT_EQ(ErrorOf(kValid), "");
}

TEST(LoadScenarioTest, LoadsPaperBox) {
  const Scenario dut = LoadScenario(SourcePath("scenarios/paper_box.yaml"));
  EXPECT_EQ(dut.name, "paper_box");
  EXPECT_THAT(dut.description, HasSubstr("DESIGN.md, seed note 1"));
  EXPECT_EQ(dut.model_id, "r50");
  EXPECT_EQ(dut.model.num_states(), 14);
  EXPECT_EQ(dut.sample_time_s, 1.0);
  Eigen::VectorXd start(14), goal(14);
  start << 5, 5, 5, 4, 0.001, 0, -0.0145, 0.0001, 0, 0, 0, 0, 0, 0;
  goal << 80, 80, 80, 1, 0.001, 0, -0.0145, 0.0001, 0, 0, 0, 0, 0, 0;
  EXPECT_EQ(dut.start.form, PointForm::kState);
  EXPECT_EQ(dut.start.state, start);
  EXPECT_EQ(dut.goal.state, goal);
  EXPECT_EQ(dut.start.p_W, Eigen::Vector3d(5, 5, 5));
  EXPECT_EQ(dut.goal.p_W, Eigen::Vector3d(80, 80, 80));
  EXPECT_EQ(dut.input.given_in, InputUnits::kModel);
  EXPECT_EQ(dut.input.lower, Eigen::Vector4d::Constant(-30));
  EXPECT_EQ(dut.input.upper, Eigen::Vector4d::Constant(30));
  EXPECT_EQ(dut.workspace.min_W, Eigen::Vector3d::Constant(-200));
  EXPECT_EQ(dut.workspace.max_W, Eigen::Vector3d::Constant(300));
  ASSERT_EQ(dut.obstacles.size(), 1u);
  EXPECT_EQ(dut.obstacles[0].box.min_W, Eigen::Vector3d::Constant(40));
  EXPECT_EQ(dut.obstacles[0].box.max_W, Eigen::Vector3d::Constant(60));
  EXPECT_EQ(dut.mpc.formulation, Formulation::kPaper);
  EXPECT_EQ(dut.mpc.horizon, 4);
  EXPECT_EQ(dut.mpc.terminal, TerminalKind::kEquality);
  for (double w : {dut.mpc.weights.state, dut.mpc.weights.input, dut.mpc.weights.delta,
                   dut.mpc.weights.aux, dut.mpc.weights.terminal}) {
    EXPECT_EQ(w, 1.0);
  }
  EXPECT_FALSE(dut.mpc.segment_safe);
  // The file sets no reference: the paper formulation's default is the seed's J.
  EXPECT_FALSE(dut.mpc.reference_given);
  EXPECT_EQ(dut.mpc.reference, CostReference::kGoal);
  // Switched to avoid, the default follows; a given reference stays.
  Scenario avoid = dut;
  ApplyOverride(&avoid, "formulation", "avoid");
  EXPECT_EQ(avoid.mpc.reference, CostReference::kGuideProgress);
  Scenario given = dut;
  ApplyOverride(&given, "reference", "progress");
  ApplyOverride(&given, "formulation", "paper");
  EXPECT_EQ(given.mpc.reference, CostReference::kGuideProgress);
}

TEST(LoadScenarioTest, LoadsPaperBoxDegreesAsRadians) {
  const Scenario dut = LoadScenario(SourcePath("scenarios/paper_box_deg.yaml"));
  const Scenario model_units = LoadScenario(SourcePath("scenarios/paper_box.yaml"));
  EXPECT_EQ(dut.name, "paper_box_deg");
  EXPECT_THAT(dut.description, HasSubstr("infeasible"));
  EXPECT_EQ(dut.input.given_in, InputUnits::kDegrees);
  // 30 degrees = pi / 6 rad.
  for (int i = 0; i < 4; ++i) {
    EXPECT_DOUBLE_EQ(dut.input.lower[i], -kPi / 6);
    EXPECT_DOUBLE_EQ(dut.input.upper[i], kPi / 6);
  }
  // Everything else is paper_box.
  EXPECT_EQ(dut.start.state, model_units.start.state);
  EXPECT_EQ(dut.goal.state, model_units.goal.state);
  EXPECT_EQ(dut.mpc.horizon, model_units.mpc.horizon);
  EXPECT_EQ(dut.mpc.terminal, model_units.mpc.terminal);
}

TEST(LoadScenarioTest, AppliesTheDefaultsOfTheFormat) {
  const Scenario dut = Load(With("  - name: block\n    min", "  - min"));
  EXPECT_EQ(dut.description, "");
  EXPECT_EQ(dut.goal_tolerance_m, 1.0);
  ASSERT_EQ(dut.obstacles.size(), 1u);
  EXPECT_EQ(dut.obstacles[0].name, "obstacle0");
  EXPECT_EQ(dut.mpc.formulation, Formulation::kAvoid);
  EXPECT_EQ(dut.mpc.horizon, 4);
  EXPECT_EQ(dut.mpc.terminal, TerminalKind::kCost);
  EXPECT_EQ(dut.mpc.weights.state, 1.0);
  EXPECT_EQ(dut.mpc.weights.input, 1.0);
  EXPECT_EQ(dut.mpc.weights.delta, 1.0);
  EXPECT_EQ(dut.mpc.weights.aux, 1.0);
  EXPECT_EQ(dut.mpc.weights.terminal, 1.0);
  EXPECT_TRUE(dut.mpc.segment_safe);
  EXPECT_FALSE(dut.mpc.segment_safe_given);
  EXPECT_EQ(dut.mpc.clearance_m, 0.0);
  EXPECT_EQ(dut.mpc.reference, CostReference::kGuideProgress);
  EXPECT_EQ(dut.mpc.max_steps, 50);
  EXPECT_TRUE(dut.mpc.path_safe);
  EXPECT_FALSE(dut.mpc.path_safe_given);
  EXPECT_EQ(dut.mpc.path_points, 6);
  EXPECT_EQ(dut.planner.algorithm, GuideAlgorithm::kRrtConnect);
  EXPECT_EQ(dut.planner.time_limit_s, 1.0);
  EXPECT_EQ(dut.planner.seed, 1u);
  EXPECT_EQ(dut.solver.warm_start, WarmStartStrategy::kGuide);
  EXPECT_EQ(dut.solver.node_limit, 100000);
  EXPECT_EQ(dut.solver.qp_limit, 0);             // none
  EXPECT_EQ(EffectiveAttempts(dut.planner), 8);  // rrtconnect
  PlannerConfig optimizing = dut.planner;
  optimizing.algorithm = GuideAlgorithm::kRrtStar;
  EXPECT_EQ(EffectiveAttempts(optimizing), 1);
  EXPECT_EQ(dut.solver.time_limit_s, 10.0);
  EXPECT_EQ(dut.solver.gap, 0.0);
  EXPECT_TRUE(dut.overrides.empty());
}

TEST(LoadScenarioTest, ReadsEveryOptionalKey) {
  const Scenario dut =
      Load(kValid +
           "description: >\n  two\n  lines\n"
           "mpc:\n"
           "  formulation: avoid\n"
           "  horizon: 7\n"
           "  terminal: equality\n"
           "  weights: {state: 2, input: 0, delta: 3, aux: 4, terminal: 5}\n"
           "  segment_safe: false\n"
           "  clearance: 0.5\n"
           "  reference: guide\n"
           "  max_steps: 9\n"
           "planner: {algorithm: informedrrtstar, time_limit: 0.25, seed: 42, attempts: 3}\n"
           "solver: {warm_start: guide+shift, node_limit: 7, qp_limit: 5, "
           "time_limit: 2.5, gap: 0.01}\n");
  EXPECT_EQ(dut.description, "two lines");
  EXPECT_EQ(dut.mpc.formulation, Formulation::kAvoid);
  EXPECT_EQ(dut.mpc.horizon, 7);
  EXPECT_EQ(dut.mpc.terminal, TerminalKind::kEquality);
  EXPECT_EQ(dut.mpc.weights.state, 2.0);
  EXPECT_EQ(dut.mpc.weights.input, 0.0);
  EXPECT_EQ(dut.mpc.weights.delta, 3.0);
  EXPECT_EQ(dut.mpc.weights.aux, 4.0);
  EXPECT_EQ(dut.mpc.weights.terminal, 5.0);
  EXPECT_FALSE(dut.mpc.segment_safe);
  EXPECT_TRUE(dut.mpc.segment_safe_given);
  EXPECT_EQ(dut.mpc.clearance_m, 0.5);
  EXPECT_EQ(dut.mpc.reference, CostReference::kGuideVertex);
  EXPECT_EQ(dut.mpc.max_steps, 9);
  EXPECT_EQ(dut.planner.algorithm, GuideAlgorithm::kInformedRrtStar);
  EXPECT_EQ(dut.planner.time_limit_s, 0.25);
  EXPECT_EQ(dut.planner.seed, 42u);
  EXPECT_EQ(dut.planner.attempts, 3);
  EXPECT_EQ(dut.solver.warm_start, WarmStartStrategy::kGuideAndShift);
  EXPECT_EQ(dut.solver.node_limit, 7);
  EXPECT_EQ(dut.solver.qp_limit, 5);
  EXPECT_EQ(dut.solver.time_limit_s, 2.5);
  EXPECT_EQ(dut.solver.gap, 0.01);
  EXPECT_EQ(dut.lines.at("mpc.horizon"), 23);  // after 17 lines and 3 of description
}

TEST(LoadScenarioTest, PositionGivesTheHoverState) {
  const Scenario dut = Load(kValid);
  EXPECT_EQ(dut.start.form, PointForm::kPosition);
  Eigen::VectorXd expected = Eigen::VectorXd::Zero(14);
  expected.head<3>() << 5, 5, 5;
  EXPECT_EQ(dut.start.state, expected);
  expected.head<3>() << 80, 80, 80;
  EXPECT_EQ(dut.goal.state, expected);
  EXPECT_EQ(dut.goal.p_W, Eigen::Vector3d(80, 80, 80));
}

TEST(LoadScenarioTest, ConvertsDegreesToRadians) {
  const Scenario dut =
      Load(With("  lower: [-30, -30, -30, -30]\n  upper: [30, 30, 30, 30]\n",
                "  lower_deg: [-90, -45, 0, -30]\n  upper_deg: [180, 45, 0, 30]\n"));
  EXPECT_EQ(dut.input.given_in, InputUnits::kDegrees);
  EXPECT_DOUBLE_EQ(dut.input.lower[0], -kPi / 2);
  EXPECT_DOUBLE_EQ(dut.input.lower[1], -kPi / 4);
  EXPECT_EQ(dut.input.lower[2], 0.0);
  EXPECT_DOUBLE_EQ(dut.input.upper[0], kPi);
  EXPECT_DOUBLE_EQ(dut.input.upper[3], kPi / 6);
}

TEST(LoadScenarioTest, AcceptsEqualInputBounds) {
  const Scenario dut = Load(With("upper: [30, 30, 30, 30]", "upper: [30, 30, 30, -30]"));
  EXPECT_EQ(dut.input.upper[3], -30.0);
}

TEST(LoadScenarioTest, AcceptsEndpointsOnAFaceAndOnTheWorkspaceBoundary) {
  // Touching is allowed: the avoid formulation keeps points on or beyond a face.
  const Scenario dut = Load(With("position: [5, 5, 5]", "position: [40, 50, 50]"));
  EXPECT_EQ(dut.start.p_W, Eigen::Vector3d(40, 50, 50));
  EXPECT_EQ(ErrorOf(With("position: [80, 80, 80]", "position: [100, 0, 100]")), "");
}

TEST(LoadScenarioTest, AcceptsAnObstacleAcrossTheWorkspaceBoundary) {
  const Scenario dut = Load(With("max: [60, 60, 60]", "max: [60, 60, 160]"));
  EXPECT_EQ(dut.obstacles[0].box.max_W.z(), 160.0);  // kept, not clipped
}

TEST(LoadScenarioTest, AcceptsNoObstacles) {
  const std::string text = kValid.substr(0, kValid.find("obstacles:")) + "obstacles: []\n";
  EXPECT_TRUE(Load(text).obstacles.empty());
  EXPECT_TRUE(Load(kValid.substr(0, kValid.find("obstacles:"))).obstacles.empty());
}

TEST(LoadScenarioTest, SegmentSafeIsFalseWithThePaperFormulation) {
  const Scenario dut = Load(kValid + "mpc: {formulation: paper}\n");
  EXPECT_FALSE(dut.mpc.segment_safe);
  EXPECT_EQ(ErrorOf(kValid + "mpc: {formulation: paper, segment_safe: false}\n"), "");
}

TEST(LoadScenarioTest, RecordsTheLineOfEveryKey) {
  const Scenario dut = Load(kValid);
  EXPECT_EQ(dut.lines.at("name"), 1);
  EXPECT_EQ(dut.lines.at("start.position"), 5);
  EXPECT_EQ(dut.lines.at("obstacles[0]"), 15);
  EXPECT_EQ(dut.lines.at("obstacles[0].max"), 17);
}

// ----------------------------------------------------------------------------
// The file as a whole.

TEST(LoadScenarioTest, RejectsAnUnreadableFile) {
  EXPECT_THAT(
      [] {
        static_cast<void>(LoadScenario("/nonexistent/x.yaml"));
      },
      ::testing::ThrowsMessage<ScenarioError>(
          "/nonexistent/x.yaml: cannot read the file: No such file or directory"));
  const std::filesystem::path dir = TempDir("directory");
  EXPECT_THAT(
      [&] {
        static_cast<void>(LoadScenario(dir.string()));
      },
      ::testing::ThrowsMessage<ScenarioError>(HasSubstr("it is a directory")));
}

TEST(LoadScenarioTest, RejectsAnEmptyFile) {
  const std::string message =
      "test.yaml:1: the file is empty; expected a map with the keys name, model, sample_time, "
      "start, goal, input, workspace";
  EXPECT_EQ(ErrorOf(""), message);
  EXPECT_EQ(ErrorOf("# only a comment\n\n"), message);
  EXPECT_EQ(ErrorOf("---\n"), message);
}

TEST(LoadScenarioTest, RejectsAFileThatIsNotAMap) {
  EXPECT_EQ(ErrorOf("- a\n- b\n"),
            "test.yaml:1: must be a map of the scenario's keys (got a list)");
  EXPECT_EQ(ErrorOf("just text\n"),
            "test.yaml:1: must be a map of the scenario's keys (got \"just text\")");
}

TEST(LoadScenarioTest, RejectsAYamlSyntaxErrorWithItsLine) {
  const std::string message = ErrorOf(With("  min: [0, 0, 0]\n", "  min: [0, 0, 0\n"));
  EXPECT_THAT(message, StartsWith("test.yaml:13: YAML syntax error: "));
  EXPECT_THAT(ErrorOf(kValid + "bad: : :\n  - x\n"), StartsWith("test.yaml:"));
}

TEST(LoadScenarioTest, RejectsMoreThanOneDocument) {
  EXPECT_EQ(ErrorOf(kValid + "---\nname: other\n"),
            "test.yaml:18: holds more than one YAML document; expected one");
  EXPECT_EQ(ErrorOf("---\n" + kValid + "---\n"),
            "test.yaml:19: holds more than one YAML document; expected one");
}

// yaml-cpp 0.7's LoadAll() loops forever on these (found by the fuzzer).
TEST(LoadScenarioTest, RejectsAStrayFlowEntryInsteadOfHanging) {
  EXPECT_EQ(ErrorOf(","), "test.yaml:1: YAML syntax error: unexpected \",\" (column 1)");
  EXPECT_EQ(ErrorOf("[a], b\n"), "test.yaml:1: YAML syntax error: unexpected \",\" (column 4)");
  EXPECT_EQ(ErrorOf("#--horizon=4\n,--formulation=avoid\n" + kValid),
            "test.yaml:2: YAML syntax error: unexpected \",\" (column 1)");
}

// ----------------------------------------------------------------------------
// Keys.

TEST(LoadScenarioTest, RejectsUnknownKeysAtEveryLevel) {
  EXPECT_EQ(ErrorOf(kValid + "horizon: 4\n"),
            "test.yaml:18: horizon: unknown key; expected one of name, description, model, "
            "sample_time, start, goal, input, workspace, obstacles, limits, mpc, planner, solver");
  EXPECT_EQ(ErrorOf(kValid + "mpc:\n  horizn: 4\n"),
            "test.yaml:19: mpc.horizn: unknown key; expected one of formulation, horizon, "
            "terminal, weights, segment_safe, clearance, reference, max_steps, path_safe, "
            "path_points");
  EXPECT_EQ(ErrorOf(kValid + "mpc:\n  weights: {state: 1, inputs: 2}\n"),
            "test.yaml:19: mpc.weights.inputs: unknown key; expected one of state, input, delta, "
            "aux, terminal");
  EXPECT_EQ(
      ErrorOf(kValid + "planner: {seeds: 1}\n"),
      "test.yaml:18: planner.seeds: unknown key; expected one of algorithm, time_limit, seed, "
      "attempts");
  EXPECT_EQ(ErrorOf(kValid + "solver: {gaps: 1}\n"),
            "test.yaml:18: solver.gaps: unknown key; expected one of warm_start, node_limit, "
            "qp_limit, time_limit, gap, memory_limit_mb");
  EXPECT_EQ(ErrorOf(With("    max: [60, 60, 60]\n", "    max: [60, 60, 60]\n    colour: red\n")),
            "test.yaml:18: obstacles[0].colour: unknown key; expected one of name, min, max");
  EXPECT_EQ(ErrorOf(With("  position: [5, 5, 5]\n", "  position: [5, 5, 5]\n  tolerance: 1\n")),
            "test.yaml:6: start.tolerance: unknown key; expected one of position, state");
  EXPECT_EQ(ErrorOf(With("  min: [0, 0, 0]\n", "  min: [0, 0, 0]\n  mid: [1, 1, 1]\n")),
            "test.yaml:13: workspace.mid: unknown key; expected one of min, max");
  EXPECT_EQ(ErrorOf(With("  lower: [", "  lowr: [")),
            "test.yaml:9: input.lowr: unknown key; expected one of lower, upper, lower_deg, "
            "upper_deg");
}

TEST(LoadScenarioTest, RejectsDuplicateKeys) {
  EXPECT_EQ(ErrorOf(kValid + "model: r50\n"),
            "test.yaml:18: model: duplicate key (first given at line 2)");
  EXPECT_EQ(ErrorOf(kValid + "mpc: {horizon: 4, horizon: 5}\n"),
            "test.yaml:18: mpc.horizon: duplicate key (first given at line 18)");
}

TEST(LoadScenarioTest, RejectsAKeyThatIsNotAName) {
  EXPECT_EQ(ErrorOf(kValid + "[1, 2]: 3\n"),
            "test.yaml:18: keys must be names (got a list as a key)");
}

TEST(LoadScenarioTest, RejectsEachMissingRequiredKey) {
  const std::vector<std::pair<std::string, std::string>> removals = {
      {"name", "name: test_box\n"},
      {"model", "model: r50\n"},
      {"sample_time", "sample_time: 1.0\n"},
      {"start", "start:\n  position: [5, 5, 5]\n"},
      {"goal", "goal:\n  position: [80, 80, 80]\n"},
      {"input", "input:\n  lower: [-30, -30, -30, -30]\n  upper: [30, 30, 30, 30]\n"},
      {"workspace", "workspace:\n  min: [0, 0, 0]\n  max: [100, 100, 100]\n"},
  };
  for (const auto& [key, lines] : removals) {
    EXPECT_EQ(ErrorOf(With(lines, "")), "test.yaml:1: " + key + ": missing required key");
  }
  EXPECT_EQ(ErrorOf(With("  min: [0, 0, 0]\n", "")),
            "test.yaml:12: workspace.min: missing required key");
  EXPECT_EQ(ErrorOf(With("    max: [60, 60, 60]\n", "")),
            "test.yaml:15: obstacles[0].max: missing required key");
  EXPECT_EQ(ErrorOf(With("    min: [40, 40, 40]\n", "")),
            "test.yaml:15: obstacles[0].min: missing required key");
}

// ----------------------------------------------------------------------------
// Types and lengths.

TEST(LoadScenarioTest, RejectsWrongTypes) {
  EXPECT_EQ(ErrorOf(With("sample_time: 1.0", "sample_time: \"1.0\"")),
            "test.yaml:3: sample_time: must be a number (got \"1.0\")");
  EXPECT_EQ(ErrorOf(With("sample_time: 1.0", "sample_time: fast")),
            "test.yaml:3: sample_time: must be a number (got fast)");
  EXPECT_EQ(ErrorOf(With("sample_time: 1.0", "sample_time:")),
            "test.yaml:3: sample_time: must be a number (got null)");
  EXPECT_EQ(ErrorOf(With("sample_time: 1.0", "sample_time: [1]")),
            "test.yaml:3: sample_time: must be a number (got a list)");
  EXPECT_EQ(ErrorOf(With("start:\n  position: [5, 5, 5]", "start: [5, 5, 5]")),
            "test.yaml:4: start: must be a map (got a list)");
  EXPECT_EQ(ErrorOf(With("  min: [0, 0, 0]", "  min: {x: 0, y: 0, z: 0}")),
            "test.yaml:12: workspace.min: must be a list of 3 numbers [x, y, z] (got a map)");
  EXPECT_EQ(ErrorOf(With("  min: [0, 0, 0]", "  min: 0")),
            "test.yaml:12: workspace.min: must be a list of 3 numbers [x, y, z] (got \"0\")");
  EXPECT_EQ(ErrorOf(With("  min: [0, 0, 0]", "  min: [0, zero, 0]")),
            "test.yaml:12: workspace.min[1]: must be a number (got zero)");
  EXPECT_EQ(ErrorOf(kValid.substr(0, kValid.find("obstacles:")) + "obstacles: {a: 1}\n"),
            "test.yaml:14: obstacles: must be a list of boxes {name, min, max} (got a map)");
  EXPECT_EQ(ErrorOf(kValid.substr(0, kValid.find("obstacles:")) + "obstacles:\n"),
            "test.yaml:14: obstacles: must be a list of boxes {name, min, max} (got null)");
  EXPECT_EQ(ErrorOf(With("  - name: block\n", "  - [1, 2]\n  - name: block\n")),
            "test.yaml:15: obstacles[0]: must be a map (got a list)");
  EXPECT_EQ(ErrorOf(With("name: test_box", "name: [a]")),
            "test.yaml:1: name: must be a string (got a list)");
  EXPECT_EQ(ErrorOf(kValid + "description:\n"),
            "test.yaml:18: description: must be a string (got null)");
  EXPECT_EQ(ErrorOf(kValid + "mpc: [1]\n"), "test.yaml:18: mpc: must be a map (got a list)");
  EXPECT_EQ(ErrorOf(kValid + "mpc:\n"), "test.yaml:18: mpc: must be a map (got null)");
  EXPECT_EQ(ErrorOf(kValid + "mpc: {weights: 1}\n"),
            "test.yaml:18: mpc.weights: must be a map (got \"1\")");
  EXPECT_EQ(ErrorOf(With("model: r50", "model: {id: r50}")),
            "test.yaml:2: model: must be a string (got a map)");
}

TEST(LoadScenarioTest, RejectsWrongLengths) {
  EXPECT_EQ(ErrorOf(With("  position: [5, 5, 5]", "  position: [5, 5]")),
            "test.yaml:5: start.position: must have 3 numbers [x, y, z] (got 2)");
  EXPECT_EQ(ErrorOf(With("  position: [80, 80, 80]", "  state: [80, 80, 80]")),
            "test.yaml:7: goal.state: must have 14 numbers, one per model state (got 3)");
  EXPECT_EQ(ErrorOf(With("  lower: [-30, -30, -30, -30]", "  lower: [-30, -30, -30]")),
            "test.yaml:9: input.lower: must have 4 numbers, one per model input (got 3)");
  EXPECT_EQ(ErrorOf(With("  max: [100, 100, 100]", "  max: [100, 100, 100, 100]")),
            "test.yaml:13: workspace.max: must have 3 numbers [x, y, z] (got 4)");
  EXPECT_EQ(ErrorOf(With("    min: [40, 40, 40]", "    min: []")),
            "test.yaml:16: obstacles[0].min: must have 3 numbers [x, y, z] (got 0)");
}

TEST(LoadScenarioTest, RejectsNonFiniteNumbers) {
  EXPECT_EQ(ErrorOf(With("sample_time: 1.0", "sample_time: .nan")),
            "test.yaml:3: sample_time: must be finite (got .nan)");
  EXPECT_EQ(ErrorOf(With("  max: [100, 100, 100]", "  max: [.inf, 100, 100]")),
            "test.yaml:13: workspace.max[0]: must be finite (got .inf)");
  EXPECT_EQ(ErrorOf(With("  min: [0, 0, 0]", "  min: [0, -.Inf, 0]")),
            "test.yaml:12: workspace.min[1]: must be finite (got -.Inf)");
  EXPECT_EQ(ErrorOf(With("  position: [5, 5, 5]", "  position: [5, 5, 1e999]")),
            "test.yaml:5: start.position[2]: must be a finite number within the range of a "
            "double (got 1e999)");
  // YAML reads these as strings, not numbers.
  EXPECT_EQ(ErrorOf(With("  position: [5, 5, 5]", "  position: [5, nan, 5]")),
            "test.yaml:5: start.position[1]: must be a number (got nan)");
  EXPECT_EQ(ErrorOf(With("  position: [5, 5, 5]", "  position: [inf, 5, 5]")),
            "test.yaml:5: start.position[0]: must be a number (got inf)");
}

TEST(LoadScenarioTest, RequiresIntegersWrittenAsIntegers) {
  EXPECT_EQ(ErrorOf(kValid + "mpc: {horizon: 2.5}\n"),
            "test.yaml:18: mpc.horizon: must be an integer >= 1 (got 2.5)");
  EXPECT_EQ(ErrorOf(kValid + "mpc: {horizon: 4.0}\n"),
            "test.yaml:18: mpc.horizon: must be an integer >= 1 (got 4.0)");
  EXPECT_EQ(ErrorOf(kValid + "mpc: {horizon: \"4\"}\n"),
            "test.yaml:18: mpc.horizon: must be an integer >= 1 (got \"4\")");
  EXPECT_EQ(ErrorOf(kValid + "mpc: {horizon: 99999999999}\n"),
            "test.yaml:18: mpc.horizon: must be an integer in [1, 2147483647] (got 99999999999)");
  EXPECT_EQ(ErrorOf(kValid + "solver: {qp_limit: 0}\n"),
            "test.yaml:18: solver.qp_limit: must be an integer >= 1 (got 0)");
  EXPECT_EQ(ErrorOf(kValid + "solver: {node_limit: 99999999999999999999}\n"),
            "test.yaml:18: solver.node_limit: must be an integer in [1, 9223372036854775807] "
            "(got 99999999999999999999)");
}

// ----------------------------------------------------------------------------
// Ranges, one test per key.

TEST(LoadScenarioTest, RejectsEachValueOutOfRange) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"mpc: {horizon: 0}", "mpc.horizon: must be an integer >= 1 (got 0)"},
      {"mpc: {max_steps: 0}", "mpc.max_steps: must be an integer >= 1 (got 0)"},
      {"mpc: {weights: {state: 0}}", "mpc.weights.state: must be > 0 (got 0)"},
      {"mpc: {weights: {input: -1}}", "mpc.weights.input: must be >= 0 (got -1)"},
      {"mpc: {weights: {delta: -1}}", "mpc.weights.delta: must be >= 0 (got -1)"},
      {"mpc: {weights: {aux: -0.5}}", "mpc.weights.aux: must be >= 0 (got -0.5)"},
      {"mpc: {weights: {terminal: -2}}", "mpc.weights.terminal: must be >= 0 (got -2)"},
      {"mpc: {clearance: -0.1}", "mpc.clearance: must be >= 0 (got -0.1)"},
      {"planner: {time_limit: 0}", "planner.time_limit: must be > 0 (got 0)"},
      {"planner: {seed: 0}", "planner.seed: must be an integer in [1, 4294967295] (got 0)"},
      {"planner: {seed: 4294967296}",
       "planner.seed: must be an integer in [1, 4294967295] (got 4294967296)"},
      {"solver: {node_limit: 0}", "solver.node_limit: must be an integer >= 1 (got 0)"},
      {"solver: {time_limit: -1}", "solver.time_limit: must be > 0 (got -1)"},
      {"solver: {gap: -0.01}", "solver.gap: must be >= 0 (got -0.01)"},
  };
  for (const auto& [line, message] : cases) {
    EXPECT_EQ(ErrorOf(kValid + line + "\n"), "test.yaml:18: " + message);
  }
  EXPECT_EQ(ErrorOf(With("sample_time: 1.0", "sample_time: 0")),
            "test.yaml:3: sample_time: must be > 0 (got 0)");
  EXPECT_EQ(ErrorOf(With("  position: [80, 80, 80]\n",
                         "  position: [80, 80, 80]\n"
                         "  tolerance: 0\n")),
            "test.yaml:8: goal.tolerance: must be > 0 (got 0)");
}

TEST(LoadScenarioTest, RejectsEnumValuesListingTheChoices) {
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"mpc: {formulation: pwa}", "mpc.formulation: must be one of paper, avoid (got \"pwa\")"},
      {"mpc: {terminal: soft}", "mpc.terminal: must be one of equality, cost (got \"soft\")"},
      {"mpc: {reference: path}",
       "mpc.reference: must be one of progress, goal, guide (got \"path\")"},
      {"planner: {algorithm: RRTConnect}",
       "planner.algorithm: must be one of rrtconnect, rrtstar, prmstar, bitstar, "
       "informedrrtstar (got \"RRTConnect\")"},
      {"solver: {warm_start: both}",
       "solver.warm_start: must be one of none, guide, shift, guide+shift (got \"both\")"},
      {"mpc: {segment_safe: yes}", "mpc.segment_safe: must be true or false (got \"yes\")"},
      {"mpc: {formulation: [paper]}", "mpc.formulation: must be one of paper, avoid (got a list)"},
  };
  for (const auto& [line, message] : cases) {
    EXPECT_EQ(ErrorOf(kValid + line + "\n"), "test.yaml:18: " + message);
  }
}

TEST(LoadScenarioTest, RejectsABadName) {
  EXPECT_EQ(ErrorOf(With("name: test_box", "name: test box")),
            "test.yaml:1: name: must match [A-Za-z0-9_-]+ (got \"test box\")");
  EXPECT_EQ(ErrorOf(With("name: test_box", "name: \"\"")),
            "test.yaml:1: name: must match [A-Za-z0-9_-]+ (got \"\")");
  EXPECT_EQ(ErrorOf(With("  - name: block", "  - name: block/1")),
            "test.yaml:15: obstacles[0].name: must match [A-Za-z0-9_-]+ (got \"block/1\")");
}

TEST(LoadScenarioTest, RejectsDuplicateObstacleNames) {
  EXPECT_EQ(ErrorOf(kValid + "  - {name: block, min: [0, 0, 0], max: [1, 1, 1]}\n"),
            "test.yaml:18: obstacles[1].name: name \"block\" is already used by obstacles[0]; "
            "names must be unique");
}

// ----------------------------------------------------------------------------
// Consistency.

TEST(LoadScenarioTest, RejectsMinNotBelowMax) {
  EXPECT_EQ(ErrorOf(With("    max: [60, 60, 60]", "    max: [60, 60, 40]")),
            "test.yaml:17: obstacles[0].max[2]: must be greater than min[2] (40 <= 40)");
  EXPECT_EQ(ErrorOf(With("    max: [60, 60, 60]", "    max: [30, 60, 60]")),
            "test.yaml:17: obstacles[0].max[0]: must be greater than min[0] (30 <= 40)");
  EXPECT_EQ(ErrorOf(With("  max: [100, 100, 100]", "  max: [100, 0, 100]")),
            "test.yaml:13: workspace.max[1]: must be greater than min[1] (0 <= 0)");
}

TEST(LoadScenarioTest, RejectsLowerAboveUpper) {
  EXPECT_EQ(ErrorOf(With("lower: [-30, -30, -30, -30]", "lower: [-30, 31, -30, -30]")),
            "test.yaml:9: input.lower[1]: must be <= upper[1] (31 > 30)");
  EXPECT_EQ(ErrorOf(With("  lower: [-30, -30, -30, -30]\n  upper: [30, 30, 30, 30]\n",
                         "  lower_deg: [-30, -30, -30, 40]\n  upper_deg: [30, 30, 30, 30]\n")),
            "test.yaml:9: input.lower_deg[3]: must be <= upper_deg[3] (40 > 30)");
}

TEST(LoadScenarioTest, RequiresExactlyOneOfPositionAndState) {
  EXPECT_EQ(ErrorOf(With("  position: [5, 5, 5]\n",
                         "  position: [5, 5, 5]\n  state: [5, 5, 5, 0, 0, 0, 0, 0, 0, 0, 0, 0, "
                         "0, 0]\n")),
            "test.yaml:6: start: must have exactly one of position, state (got both)");
  EXPECT_EQ(ErrorOf(With("  position: [80, 80, 80]\n", "  tolerance: 2\n")),
            "test.yaml:7: goal: must have exactly one of position, state (got neither)");
  EXPECT_EQ(ErrorOf(With("start:\n  position: [5, 5, 5]\n", "start: {}\n")),
            "test.yaml:4: start: must have exactly one of position, state (got neither)");
}

TEST(LoadScenarioTest, RequiresExactlyOneInputPair) {
  const std::string bounds = "  lower: [-30, -30, -30, -30]\n  upper: [30, 30, 30, 30]\n";
  const std::string rule = "must have exactly one pair, lower/upper or lower_deg/upper_deg";
  EXPECT_EQ(ErrorOf(With(bounds, "  lower: [-30, -30, -30, -30]\n  upper_deg: [3, 3, 3, 3]\n")),
            "test.yaml:9: input: " + rule + " (got lower, upper_deg)");
  EXPECT_EQ(ErrorOf(With(bounds, "  lower: [-30, -30, -30, -30]\n")),
            "test.yaml:9: input: " + rule + " (got lower)");
  EXPECT_EQ(
      ErrorOf(With(bounds, bounds + "  lower_deg: [1, 1, 1, 1]\n  upper_deg: [2, 2, 2, 2]\n")),
      "test.yaml:9: input: " + rule + " (got lower, upper, lower_deg, upper_deg)");
  EXPECT_EQ(ErrorOf(With("input:\n" + bounds, "input: {}\n")),
            "test.yaml:8: input: " + rule + " (got none)");
}

TEST(LoadScenarioTest, RejectsStartOrGoalOutsideTheWorkspace) {
  EXPECT_EQ(ErrorOf(With("position: [5, 5, 5]", "position: [5, -1, 5]")),
            "test.yaml:5: start.position[1]: must be inside the workspace: y in [0, 100] (got -1)");
  EXPECT_EQ(ErrorOf(With("position: [80, 80, 80]", "position: [80, 80, 100.5]")),
            "test.yaml:7: goal.position[2]: must be inside the workspace: z in [0, 100] (got "
            "100.5)");
  EXPECT_EQ(ErrorOf(With("  position: [80, 80, 80]",
                         "  state: [120, 80, 80, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]")),
            "test.yaml:7: goal.state[0]: must be inside the workspace: x in [0, 100] (got 120)");
}

TEST(LoadScenarioTest, RejectsStartOrGoalInsideAnObstacle) {
  EXPECT_EQ(ErrorOf(With("position: [5, 5, 5]", "position: [50, 50, 50]")),
            "test.yaml:5: start.position: position [50, 50, 50] is inside obstacles[0] \"block\" "
            "(min [40, 40, 40], max [60, 60, 60]) inflated by mpc.clearance = 0");
  EXPECT_EQ(ErrorOf(With("  position: [80, 80, 80]",
                         "  state: [41, 59, 50, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]")),
            "test.yaml:7: goal.state: position [41, 59, 50] is inside obstacles[0] \"block\" "
            "(min [40, 40, 40], max [60, 60, 60]) inflated by mpc.clearance = 0");
}

TEST(LoadScenarioTest, RejectsStartOrGoalInsideAnInflatedObstacle) {
  const std::string near = With("position: [5, 5, 5]", "position: [38, 50, 50]");
  EXPECT_EQ(ErrorOf(near + "mpc: {clearance: 1.5}\n"), "");
  EXPECT_EQ(ErrorOf(near + "mpc: {clearance: 2.5}\n"),
            "test.yaml:5: start.position: position [38, 50, 50] is inside obstacles[0] \"block\" "
            "(min [40, 40, 40], max [60, 60, 60]) inflated by mpc.clearance = 2.5");
}

TEST(LoadScenarioTest, RejectsAnObstacleOutsideTheWorkspace) {
  EXPECT_EQ(ErrorOf(With("    min: [40, 40, 40]\n    max: [60, 60, 60]",
                         "    min: [40, 40, 100]\n    max: [60, 60, 120]")),
            "test.yaml:15: obstacles[0]: lies outside the workspace (min [40, 40, 100], max [60, "
            "60, 120]; workspace min [0, 0, 0], max [100, 100, 100])");
}

TEST(LoadScenarioTest, RejectsSegmentSafeWithThePaperFormulation) {
  EXPECT_EQ(ErrorOf(kValid + "mpc:\n  formulation: paper\n  segment_safe: true\n"),
            "test.yaml:20: mpc.segment_safe: is true, but segment_safe applies to formulation "
            "avoid only (mpc.formulation is paper); set it to false or remove it");
}

}  // namespace
}  // namespace hmpc::scenarios
