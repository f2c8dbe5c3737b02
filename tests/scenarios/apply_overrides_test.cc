// The overrides, the scenario's JSON and the enums' spellings (scenarios/apply_overrides.cc,
// scenarios/scenario_json.cc, scenarios/scenario.cc).
#include <set>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hmpc/planning/guide_settings.h"
#include "hmpc/scenarios/load_scenario.h"
#include "tests/scenarios/scenario_texts.h"

namespace hmpc::scenarios {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

using test::ErrorOf;
using test::kPi;
using test::kValid;
using test::Load;
using test::OverrideErrorOf;
using test::With;

TEST(ScenarioErrorTest, KeepsTheParts) {
  try {
    static_cast<void>(Load(With("  max: [100, 100, 100]", "  max: [100, 0, 100]")));
    FAIL() << "no error";
  } catch (const ScenarioError& e) {
    EXPECT_EQ(e.source(), "test.yaml");
    EXPECT_EQ(e.line(), 13);
    EXPECT_EQ(e.key(), "workspace.max[1]");
    EXPECT_EQ(e.rule(), "must be greater than min[1] (0 <= 0)");
  }
}

// ----------------------------------------------------------------------------
// Overrides.

TEST(ApplyOverridesTest, AppliesValidOverrides) {
  Scenario dut = Load(kValid);
  ApplyOverrides(&dut, {{"horizon", "10"},
                        {"--warm-start", "none"},
                        {"planner-time-limit", "2"},
                        {"time-limit", "5"},
                        {"weight-state", "3"},
                        {"segment-safe", "false"},
                        {"planner", "bitstar"},
                        {"seed", "7"},
                        {"solver.gap", "0.5"}});
  EXPECT_EQ(dut.mpc.horizon, 10);
  EXPECT_EQ(dut.solver.warm_start, WarmStartStrategy::kNone);
  EXPECT_EQ(dut.planner.time_limit_s, 2.0);
  EXPECT_EQ(dut.solver.time_limit_s, 5.0);
  EXPECT_EQ(dut.mpc.weights.state, 3.0);
  EXPECT_FALSE(dut.mpc.segment_safe);
  EXPECT_EQ(dut.planner.algorithm, GuideAlgorithm::kBitStar);
  EXPECT_EQ(dut.planner.seed, 7u);
  EXPECT_EQ(dut.solver.gap, 0.5);
  ASSERT_EQ(dut.overrides.size(), 9u);
  EXPECT_EQ(dut.overrides[1], (std::pair<std::string, std::string>("warm-start", "none")));
  EXPECT_EQ(dut.overrides[8], (std::pair<std::string, std::string>("gap", "0.5")));
}

TEST(ApplyOverridesTest, RejectsInvalidValuesNamingTheOption) {
  const Scenario scenario = Load(kValid);
  EXPECT_EQ(OverrideErrorOf(scenario, "horizon", "0"),
            "--horizon: must be an integer >= 1 (got 0)");
  EXPECT_EQ(OverrideErrorOf(scenario, "--horizon", "2.5"),
            "--horizon: must be an integer >= 1 (got 2.5)");
  EXPECT_EQ(OverrideErrorOf(scenario, "warm-start", "all"),
            "--warm-start: must be one of none, guide, shift, guide+shift (got \"all\")");
  EXPECT_EQ(OverrideErrorOf(scenario, "time-limit", ".nan"),
            "--time-limit: must be finite (got .nan)");
  EXPECT_EQ(OverrideErrorOf(scenario, "gap", ""), "--gap: must be a number (got \"\")");
  EXPECT_EQ(OverrideErrorOf(scenario, "segment-safe", "1"),
            "--segment-safe: must be true or false (got \"1\")");
  EXPECT_THAT(OverrideErrorOf(scenario, "horizn", "4"),
              StartsWith("--horizn: is not an overridable key; expected one of --formulation, "
                         "--horizon, --terminal, --weight-state,"));
}

TEST(ApplyOverridesTest, RechecksTheObstaclesWithANewClearance) {
  const Scenario scenario = Load(With("position: [5, 5, 5]", "position: [38, 50, 50]"));
  EXPECT_EQ(OverrideErrorOf(scenario, "clearance", "2.5"),
            "--clearance: start.position (test.yaml:5): position [38, 50, 50] is inside "
            "obstacles[0] \"block\" (min [40, 40, 40], max [60, 60, 60]) inflated by "
            "mpc.clearance = 2.5");
  EXPECT_EQ(OverrideErrorOf(scenario, "clearance", "1.5"), "");
}

TEST(ApplyOverridesTest, RechecksSegmentSafeWithANewFormulation) {
  const Scenario explicit_true = Load(kValid + "mpc: {segment_safe: true}\n");
  EXPECT_EQ(OverrideErrorOf(explicit_true, "formulation", "paper"),
            "--formulation: mpc.segment_safe (test.yaml:18): is true, but segment_safe applies "
            "to formulation avoid only (mpc.formulation is paper); set it to false or remove it");
  Scenario dut = explicit_true;
  ApplyOverrides(&dut, {{"formulation", "paper"}, {"segment-safe", "false"}});
  EXPECT_FALSE(dut.mpc.segment_safe);

  // Not given: the default follows the formulation.
  dut = Load(kValid);
  ApplyOverride(&dut, "formulation", "paper");
  EXPECT_FALSE(dut.mpc.segment_safe);
  ApplyOverride(&dut, "formulation", "avoid");
  EXPECT_TRUE(dut.mpc.segment_safe);
  dut = Load(kValid + "mpc: {formulation: paper}\n");
  EXPECT_THAT(OverrideErrorOf(dut, "segment-safe", "true"),
              StartsWith("--segment-safe: mpc.segment_safe: is true, but"));
}

TEST(ApplyOverridesTest, LeavesTheScenarioUnchangedOnError) {
  Scenario dut = Load(kValid);
  EXPECT_THROW(ApplyOverrides(&dut, {{"horizon", "9"}, {"gap", "-1"}}), ScenarioError);
  EXPECT_EQ(dut.mpc.horizon, 4);
  EXPECT_TRUE(dut.overrides.empty());
  EXPECT_THROW(ApplyOverride(nullptr, "horizon", "9"), std::invalid_argument);
}

TEST(ApplyOverridesTest, EveryOverridableKeyIsAKeyOfTheFile) {
  std::set<std::string> options;
  for (const OverridableKey& key : OverridableKeys()) {
    EXPECT_TRUE(options.insert(key.option).second) << key.option;
    EXPECT_FALSE(key.help.empty()) << key.option;
    EXPECT_FALSE(key.value.empty()) << key.option;
    if (key.key == "start.position" || key.key == "goal.position") {
      // The file's start and goal are maps read whole (ReadEndpoint); the option takes x,y,z.
      Scenario scenario = Load(kValid);
      try {
        ApplyOverride(&scenario, key.option, "1,2");
        ADD_FAILURE() << key.option << " took two numbers";
      } catch (const ScenarioError& e) {
        EXPECT_EQ(e.key(), "--" + key.option);
        EXPECT_THAT(e.rule(), HasSubstr("must be three numbers x,y,z"));
      }
      continue;
    }
    // The key path, written into the file, is read by the same rule: a bad value is
    // rejected at that path.
    const std::size_t dot = key.key.rfind('.');
    std::string yaml;
    std::string indent;
    std::size_t begin = 0;
    for (std::size_t end = key.key.find('.'); end != std::string::npos;
         begin = end + 1, end = key.key.find('.', begin)) {
      yaml += indent + key.key.substr(begin, end - begin) + ":\n";
      indent += "  ";
    }
    yaml += indent + key.key.substr(dot + 1) + ": [bad]\n";
    EXPECT_THAT(ErrorOf(kValid + yaml), HasSubstr(": " + key.key + ": must be")) << yaml;
  }
  EXPECT_EQ(options.size(), 27u);
}

// ----------------------------------------------------------------------------
// JSON.

TEST(ToJsonTest, PrintsTheEffectiveSettings) {
  Scenario scenario =
      Load(With("  lower: [-30, -30, -30, -30]\n  upper: [30, 30, 30, 30]\n",
                "  lower_deg: [-30, -30, -30, -30]\n  upper_deg: [30, 30, 30, 30]\n"));
  ApplyOverride(&scenario, "horizon", "6");
  const nlohmann::json dut = nlohmann::json::parse(ToJson(scenario));
  EXPECT_EQ(dut["name"], "test_box");
  EXPECT_EQ(dut["file"], "test.yaml");
  EXPECT_EQ(dut["model"], "r50");
  EXPECT_EQ(dut["sample_time"], 1.0);
  EXPECT_EQ(dut["start"]["given"], "position");
  EXPECT_EQ(dut["start"]["state"].size(), 14u);
  EXPECT_EQ(dut["goal"]["position"][0], 80.0);
  EXPECT_EQ(dut["goal"]["tolerance"], 1.0);
  EXPECT_EQ(dut["input"]["given_in"], "degrees");
  EXPECT_DOUBLE_EQ(dut["input"]["upper"][0].get<double>(), kPi / 6);
  EXPECT_DOUBLE_EQ(dut["input"]["upper_deg"][0].get<double>(), 30.0);
  EXPECT_EQ(dut["workspace"]["max"][2], 100.0);
  EXPECT_EQ(dut["obstacles"][0]["name"], "block");
  EXPECT_EQ(dut["mpc"]["formulation"], "avoid");
  EXPECT_EQ(dut["mpc"]["horizon"], 6);
  EXPECT_EQ(dut["mpc"]["terminal"], "cost");
  EXPECT_EQ(dut["mpc"]["weights"]["terminal"], 1.0);
  EXPECT_EQ(dut["mpc"]["segment_safe"], true);
  EXPECT_EQ(dut["mpc"]["reference"], "progress");
  EXPECT_EQ(dut["mpc"]["max_steps"], 50);
  EXPECT_EQ(dut["mpc"]["path_safe"], true);
  EXPECT_EQ(dut["mpc"]["path_points"], 6);
  EXPECT_EQ(dut["limits"]["velocity"], nlohmann::json::parse("[5.0, 5.0, 3.0]"));
  EXPECT_EQ(dut["limits"]["flapping_deg"], nullptr);
  EXPECT_EQ(dut["limits"]["source"]["attitude_deg"], "model");
  EXPECT_EQ(dut["limits"]["source"]["flapping_deg"], "none");
  EXPECT_EQ(dut["planner"]["algorithm"], "rrtconnect");
  EXPECT_EQ(dut["planner"]["seed"], 1);
  EXPECT_EQ(dut["solver"]["warm_start"], "guide");
  EXPECT_EQ(dut["solver"]["node_limit"], 100000);
  EXPECT_EQ(dut["solver"]["gap"], 0.0);
  EXPECT_EQ(dut["overrides"]["--horizon"], "6");
  EXPECT_EQ(ToJson(scenario, -1).find('\n'), std::string::npos);
}

TEST(ToJsonTest, ReplacesInvalidUtf8InFreeText) {
  Scenario scenario = Load(kValid);
  scenario.description = "bad \xff byte";
  EXPECT_THAT(ToJson(scenario), HasSubstr("bad \xef\xbf\xbd byte"));
}

TEST(ScenarioEnumsTest, SpellingsRoundTrip) {
  for (const Formulation v : {Formulation::kPaper, Formulation::kAvoid}) {
    EXPECT_EQ(ParseFormulation(ToString(v)), v);
  }
  for (const TerminalKind v : {TerminalKind::kEquality, TerminalKind::kCost}) {
    EXPECT_EQ(ParseTerminal(ToString(v)), v);
  }
  for (const CostReference v :
       {CostReference::kGoal, CostReference::kGuideVertex, CostReference::kGuideProgress}) {
    EXPECT_EQ(ParseReference(ToString(v)), v);
  }
  for (const GuideAlgorithm v :
       {GuideAlgorithm::kRrtConnect, GuideAlgorithm::kRrtStar, GuideAlgorithm::kPrmStar,
        GuideAlgorithm::kBitStar, GuideAlgorithm::kInformedRrtStar}) {
    EXPECT_EQ(planning::ParseGuideAlgorithm(ToString(v)), v);
  }
  for (const WarmStartStrategy v : {WarmStartStrategy::kNone, WarmStartStrategy::kGuide,
                                    WarmStartStrategy::kShift, WarmStartStrategy::kGuideAndShift}) {
    EXPECT_EQ(ParseWarmStart(ToString(v)), v);
  }
  EXPECT_EQ(ParseWarmStart("Guide"), std::nullopt);
  std::ostringstream out;
  out << PointForm::kPosition << " " << InputUnits::kDegrees << " "
      << WarmStartStrategy::kGuideAndShift;
  EXPECT_EQ(out.str(), "position degrees guide+shift");
}

}  // namespace
}  // namespace hmpc::scenarios
