#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "hmpc/mpc/model.h"
#include "tests/test_utilities/run_command.h"

namespace hmpc::tools {
namespace {

using ::testing::HasSubstr;

const std::string kHmpc = HMPC_EXECUTABLE;

TEST(ModelCommandTest, PrintsTheDiscretizedR50AsJson) {
  const test::CommandOutput run = test::RunCommand(kHmpc + " model --model r50 --ts 1.0 --json");
  ASSERT_EQ(run.exit_status, 0) << run.err;
  const nlohmann::json j = nlohmann::json::parse(run.out);
  for (const char* key : {"state_names", "input_names", "Ts", "Ad", "Bd", "C"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["state_names"].size(), 14u);
  EXPECT_EQ(j["input_names"][2], "delta_ped");
  EXPECT_EQ(j["Ts"], 1.0);
  const mpc::DiscreteModel expected = mpc::Discretize(mpc::BuiltinModel("r50"), 1.0);
  ASSERT_EQ(j["Bd"].size(), 14u);
  for (int i = 0; i < 14; ++i) {
    for (int k = 0; k < 4; ++k) EXPECT_DOUBLE_EQ(j["Bd"][i][k].get<double>(), expected.Bd(i, k));
    for (int k = 0; k < 14; ++k) EXPECT_DOUBLE_EQ(j["Ad"][i][k].get<double>(), expected.Ad(i, k));
  }
  EXPECT_EQ(j["C"].size(), 3u);
  // Units, and what one model unit of an input drives: delta_coll, −122.86 m/s² of heave.
  EXPECT_EQ(j["state_units"][6], "rad");
  EXPECT_EQ(j["input_units"][0], "model unit");
  EXPECT_EQ(j["input_effects"]["delta_coll"][0]["state"], "w");
  EXPECT_DOUBLE_EQ(j["input_effects"]["delta_coll"][0]["rate_per_unit"].get<double>(), -122.86);
  EXPECT_EQ(j["input_effects"]["delta_coll"][0]["unit"], "m/s/s");
  EXPECT_EQ(j["limits"]["attitude_deg"], nlohmann::json::parse("[15, 15]"));
}

TEST(ModelCommandTest, RejectsBadModelAndSampleTime) {
  test::CommandOutput run = test::RunCommand(kHmpc + " model --model /nonexistent.json --json");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_THAT(run.err, HasSubstr("/nonexistent.json: cannot be read"));
  run = test::RunCommand(kHmpc + " model --ts -1 --json");
  EXPECT_EQ(run.exit_status, 2);
  EXPECT_THAT(run.err, HasSubstr("must be finite and > 0"));
}

}  // namespace
}  // namespace hmpc::tools
