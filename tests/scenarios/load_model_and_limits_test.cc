// The scenario's model and limits: the state limits and what the flown path
// needs of them, and the model files (scenarios/load_scenario.cc).
#include <algorithm>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hmpc/mpc/model.h"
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
using test::TempDir;
using test::With;
using test::WriteFile;

// ----------------------------------------------------------------------------
// State limits and the flown path.

TEST(LoadScenarioTest, StateLimitsDefaultToTheModels) {
  const Scenario dut = Load(kValid);
  const std::vector<std::string>& names = dut.model.state_names;
  const auto bound = [&](const std::string& state) {
    return dut.limits.state.bound[std::find(names.begin(), names.end(), state) - names.begin()];
  };
  EXPECT_EQ(bound("u"), 5.0);
  EXPECT_EQ(bound("v"), 5.0);
  EXPECT_EQ(bound("w"), 3.0);
  EXPECT_NEAR(bound("theta"), 15.0 * kPi / 180, 1e-15);
  EXPECT_NEAR(bound("r"), 60.0 * kPi / 180, 1e-15);
  EXPECT_FALSE(dut.limits.state.IsLimited(0));  // no limit on positions
  EXPECT_FALSE(dut.limits.state.IsLimited(7));  // nor on flapping (a), by default
  ASSERT_EQ(dut.limits.groups.size(), 4u);
  EXPECT_EQ(dut.limits.groups[0].key, "velocity");
  EXPECT_EQ(dut.limits.groups[0].source, LimitSource::kModel);
  EXPECT_EQ(dut.limits.groups[3].key, "flapping_deg");
  EXPECT_EQ(dut.limits.groups[3].source, LimitSource::kOff);
}

TEST(LoadScenarioTest, ReadsTheLimitsSection) {
  const Scenario none = Load(kValid + "limits: none\n");
  EXPECT_EQ(none.limits.state.num_limited(), 0);
  for (const LimitsConfig::Group& group : none.limits.groups) {
    EXPECT_EQ(group.source, LimitSource::kOff);
  }
  const Scenario some = Load(kValid +
                             "limits:\n  velocity: [4, 4, 2]\n  rate_deg_s: none\n"
                             "  flapping_deg: [5, 6]\n");
  EXPECT_EQ(some.limits.groups[0].source, LimitSource::kFile);
  EXPECT_EQ(some.limits.groups[0].values, (std::vector<double>{4, 4, 2}));
  EXPECT_EQ(some.limits.groups[1].source, LimitSource::kModel);  // attitude from the model
  EXPECT_EQ(some.limits.groups[2].source, LimitSource::kOff);
  EXPECT_EQ(some.limits.groups[3].source, LimitSource::kFile);
  EXPECT_EQ(some.limits.state.num_limited(), 3 + 2 + 2);
  EXPECT_NEAR(some.limits.state.bound[12], 6.0 * kPi / 180, 1e-15);  // b
}

TEST(LoadScenarioTest, RejectsBadLimits) {
  EXPECT_EQ(ErrorOf(kValid + "limits: 5\n"),
            "test.yaml:18: limits: must be none or a map of velocity, attitude_deg, rate_deg_s, "
            "flapping_deg (got 5)");
  EXPECT_EQ(ErrorOf(kValid + "limits: {speed: [5]}\n"),
            "test.yaml:18: limits.speed: unknown key; expected one of velocity, attitude_deg, "
            "rate_deg_s, flapping_deg");
  EXPECT_EQ(ErrorOf(kValid + "limits: {velocity: [5, 5]}\n"),
            "test.yaml:18: limits.velocity: must have 3 numbers [u, v, w] in m/s, or none (got 2)");
  EXPECT_EQ(ErrorOf(kValid + "limits:\n  attitude_deg: [20, 0]\n"),
            "test.yaml:19: limits.attitude_deg[1]: must be > 0 (a bound on |phi| in deg; got 0)");
  EXPECT_EQ(ErrorOf(kValid + "limits: {rate_deg_s: [.inf, 1, 1]}\n"),
            "test.yaml:18: limits.rate_deg_s[0]: must be finite (got .inf)");
}

TEST(LoadScenarioTest, RejectsAStartOrGoalOutsideTheLimits) {
  const std::string fast =
      With("  position: [5, 5, 5]\n", "  state: [5, 5, 5, 7, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0]\n");
  EXPECT_EQ(ErrorOf(fast),
            "test.yaml:5: start.state: state[3] ('u') = 7 m/s is outside limits.velocity[0] = 5 "
            "m/s (|value| must be <= the limit; raise it or write limits: none)");
  EXPECT_EQ(ErrorOf(fast + "limits: {velocity: [8, 5, 3]}\n"), "");
  EXPECT_EQ(ErrorOf(fast + "limits: none\n"), "");
  const std::string tilted = With("  position: [80, 80, 80]\n",
                                  "  state: [80, 80, 80, 0, 0, 0, 0.3, 0, 0, 0, 0, 0, 0, 0]\n");
  EXPECT_THAT(ErrorOf(tilted), HasSubstr("goal.state: state[6] ('theta') = 17.1887 deg is outside "
                                         "limits.attitude_deg[0] = 15 deg"));
  // An override can lift or restore the limits; the rule is checked again.
  Scenario lifted = Load(fast + "limits: none\n");
  EXPECT_THAT(OverrideErrorOf(lifted, "limits", "model"),
              HasSubstr("--limits: start.state (test.yaml:5): state[3] ('u') = 7 m/s"));
  EXPECT_THAT(OverrideErrorOf(lifted, "limits", "off"),
              HasSubstr("--limits: must be none or model (got \"off\")"));
  Scenario limited = Load(kValid);
  ApplyOverride(&limited, "limits", "none");
  EXPECT_EQ(limited.limits.state.num_limited(), 0);
}

TEST(LoadScenarioTest, PathSafeIsTheDefaultOfTheAvoidFormulationOnly) {
  const Scenario avoid = Load(kValid);
  EXPECT_TRUE(avoid.mpc.path_safe);
  const Scenario paper = Load(kValid + "mpc: {formulation: paper}\n");
  EXPECT_FALSE(paper.mpc.path_safe);
  EXPECT_EQ(ErrorOf(kValid + "mpc:\n  formulation: paper\n  path_safe: true\n"),
            "test.yaml:20: mpc.path_safe: is true, but path_safe applies to formulation avoid "
            "only (mpc.formulation is paper: the seed constrains the samples only); set it to "
            "false or remove it");
  EXPECT_EQ(ErrorOf(kValid + "mpc: {path_points: 0}\n"),
            "test.yaml:18: mpc.path_points: must be an integer >= 1 (got 0)");
  const Scenario chords = Load(kValid + "mpc: {path_safe: false, path_points: 3}\n");
  EXPECT_FALSE(chords.mpc.path_safe);
  EXPECT_EQ(chords.mpc.path_points, 3);
}

TEST(LoadScenarioTest, WarnsOfDegreesThatLookLikeRadians) {
  const Scenario dut =
      Load(With("  lower: [-30, -30, -30, -30]\n  upper: [30, 30, 30, 30]\n",
                "  lower_deg: [-0.5, -0.5, -0.5, -0.5]\n  upper_deg: [0.5, 0.5, 0.5, 0.5]\n"));
  ASSERT_EQ(dut.warnings.size(), 1u);
  EXPECT_THAT(dut.warnings[0], StartsWith("test.yaml:9: input.lower_deg: every value of lower_deg "
                                          "and upper_deg is below 2 in magnitude"));
  EXPECT_TRUE(Load(kValid).warnings.empty());
}

// ----------------------------------------------------------------------------
// Models.

// A 3-state discrete model (a position integrator with one input per axis) at Ts = 0.5 s.
const char kDiscreteModel[] = R"({
  "Ad": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
  "Bd": [[0.5, 0, 0], [0, 0.5, 0], [0, 0, 0.5]],
  "Ts": 0.5
})";

// kValid for that model: three inputs, sample time 0.5.
std::string ForDiscreteModel(const std::string& model) {
  std::string text = With("model: r50", "model: " + model);
  text.replace(text.find("sample_time: 1.0"), 16, "sample_time: 0.5");
  text.replace(text.find("[-30, -30, -30, -30]"), 20, "[-1, -1, -1]");
  text.replace(text.find("[30, 30, 30, 30]"), 16, "[1, 1, 1]");
  return text;
}

TEST(LoadScenarioTest, LoadsAModelFileRelativeToTheScenario) {
  const std::filesystem::path dir = TempDir("relative_model");
  std::filesystem::create_directories(dir / "models");
  WriteFile(dir / "models" / "integrator.json", kDiscreteModel);
  WriteFile(dir / "s.yaml", ForDiscreteModel("models/integrator.json"));
  const Scenario dut = LoadScenario((dir / "s.yaml").string());
  EXPECT_EQ(dut.model_id, "models/integrator.json");
  EXPECT_EQ(dut.model_path, (dir / "models" / "integrator.json").string());
  EXPECT_EQ(dut.model.num_states(), 3);
  EXPECT_FALSE(dut.model.is_continuous);
  EXPECT_EQ(dut.input.lower, Eigen::Vector3d::Constant(-1));
  EXPECT_EQ(dut.start.state, Eigen::Vector3d(5, 5, 5));
}

TEST(LoadScenarioTest, ADiscreteModelHasNoFlownPathToConstrain) {
  const std::filesystem::path dir = TempDir("discrete_path");
  WriteFile(dir / "integrator.json", kDiscreteModel);
  WriteFile(dir / "s.yaml", ForDiscreteModel("integrator.json"));
  WriteFile(dir / "p.yaml", ForDiscreteModel("integrator.json") + "mpc: {path_safe: true}\n");
  EXPECT_FALSE(LoadScenario((dir / "s.yaml").string()).mpc.path_safe);
  const std::string path = (dir / "p.yaml").string();
  EXPECT_THAT(
      [&] {
        static_cast<void>(LoadScenario(path));
      },
      ::testing::ThrowsMessage<ScenarioError>(
          HasSubstr(path + ":18: mpc.path_safe: is true, but the model is discrete (Ad, Bd)")));
}

TEST(LoadScenarioTest, RejectsADiscreteModelAtAnotherSampleTime) {
  const std::filesystem::path dir = TempDir("discrete_ts");
  WriteFile(dir / "integrator.json", kDiscreteModel);
  std::string text = ForDiscreteModel("integrator.json");
  text.replace(text.find("sample_time: 0.5"), 16, "sample_time: 1.0");
  WriteFile(dir / "s.yaml", text);
  const std::string path = (dir / "s.yaml").string();
  EXPECT_THAT(
      [&] {
        static_cast<void>(LoadScenario(path));
      },
      ::testing::ThrowsMessage<ScenarioError>(
          path + ":3: sample_time: the model is discrete at Ts = 0.5 s and cannot be used "
                 "at sample time 1 s"));
}

TEST(LoadScenarioTest, ReportsAModelErrorAtTheModelKey) {
  const std::filesystem::path dir = TempDir("bad_model");
  WriteFile(dir / "ragged.json", R"({"Ac": [[0, 1], [0]], "Bc": [[0], [1]]})");
  WriteFile(dir / "s.yaml", With("model: r50", "model: ragged.json"));
  const std::string path = (dir / "s.yaml").string();
  const std::string model = (dir / "ragged.json").string();
  EXPECT_THAT(
      [&] {
        static_cast<void>(LoadScenario(path));
      },
      ::testing::ThrowsMessage<ScenarioError>(
          StartsWith(path + ":2: model: " + model + ": Ac[1]: ")));
  WriteFile(dir / "s.yaml", With("model: r50", "model: missing.json"));
  EXPECT_THAT(
      [&] {
        static_cast<void>(LoadScenario(path));
      },
      ::testing::ThrowsMessage<ScenarioError>(
          path + ":2: model: " + (dir / "missing.json").string() + ": cannot be read"));
}

TEST(LoadScenarioTest, RejectsAStateLengthOtherThanTheModels) {
  const std::filesystem::path dir = TempDir("state_length");
  WriteFile(dir / "integrator.json", kDiscreteModel);
  std::string text = ForDiscreteModel("integrator.json");
  text.replace(text.find("position: [5, 5, 5]"), 19, "state: [5, 5, 5, 0]");
  WriteFile(dir / "s.yaml", text);
  const std::string path = (dir / "s.yaml").string();
  EXPECT_THAT(
      [&] {
        static_cast<void>(LoadScenario(path));
      },
      ::testing::ThrowsMessage<ScenarioError>(
          path + ":5: start.state: must have 3 numbers, one per model state (got 4)"));
}

TEST(LoadScenarioTest, UsesTheGivenModelLoader) {
  LoadOptions options;
  std::string asked;
  options.load_model = [&asked](const std::string& id_or_path) {
    asked = id_or_path;
    return mpc::BuiltinModel("r50");
  };
  const Scenario dut =
      LoadScenarioFromString(With("model: r50", "model: m.json"), "x.yaml", "dir", options);
  EXPECT_EQ(asked, "dir/m.json");
  EXPECT_EQ(dut.model_id, "m.json");
}

TEST(LoadScenarioTest, ReportsAnyExceptionOfTheModelLoaderAsAScenarioError) {
  LoadOptions options;
  options.load_model = [](const std::string&) -> mpc::LinearModel {
    throw std::runtime_error("no files here");
  };
  EXPECT_THAT(
      [&] {
        static_cast<void>(LoadScenarioFromString(kValid, "x.yaml", "", options));
      },
      ::testing::ThrowsMessage<ScenarioError>(
          "x.yaml:2: model: cannot load the model: no files here"));
}

}  // namespace
}  // namespace hmpc::scenarios
