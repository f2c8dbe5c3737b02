#include "hmpc/planning/guide_settings.h"

#include <limits>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <string>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hmpc/geometry/collision_world.h"
#include "hmpc/planning/guide_path.h"
#include "hmpc/planning/guide_path_planner.h"

namespace hmpc::planning {
namespace {

using ::testing::HasSubstr;
using ::testing::Optional;
using ::testing::ThrowsMessage;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kInfinity = std::numeric_limits<double>::infinity();

std::shared_ptr<const geometry::CollisionWorld> MakeEmptyWorld() {
  return std::make_shared<const geometry::CollisionWorld>(
      std::vector<geometry::Box>{},
      geometry::Box{Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(100, 100, 100)});
}

TEST(GuideSettingsTest, DefaultsAreValid) {
  EXPECT_EQ(GuideSettings{}.Validate(), std::nullopt);
}

TEST(GuideSettingsTest, IterationLimitDefaultsPerAlgorithm) {
  GuideSettings settings;
  EXPECT_EQ(settings.EffectiveMaxIterations(), 100000);  // RRT-Connect stops at a solution
  settings.algorithm = GuideAlgorithm::kRrtStar;
  EXPECT_EQ(settings.EffectiveMaxIterations(), 2000);
  settings.algorithm = GuideAlgorithm::kBitStar;
  EXPECT_EQ(settings.EffectiveMaxIterations(), 10000);
  settings.max_iterations = 7;
  EXPECT_EQ(settings.EffectiveMaxIterations(), 7);
}

// One rejection per field, through Validate(), the constructor and set_settings().
struct Rejection {
  const char* name;
  void (*mutate)(GuideSettings*);
  const char* expected;
};

class GuideSettingsRejectionTest : public testing::TestWithParam<Rejection> {};

TEST_P(GuideSettingsRejectionTest, RejectsOutOfRangeField) {
  GuideSettings settings;
  GetParam().mutate(&settings);
  EXPECT_THAT(settings.Validate(), Optional(HasSubstr(GetParam().expected)));
  EXPECT_THAT(
      [&] {
        GuidePathPlanner dut(MakeEmptyWorld(), settings);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr(GetParam().expected)));
  GuidePathPlanner dut(MakeEmptyWorld(), GuideSettings{});
  EXPECT_THAT(
      [&] {
        dut.set_settings(settings);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr(GetParam().expected)));
  EXPECT_EQ(dut.settings().Validate(), std::nullopt);  // unchanged
}

INSTANTIATE_TEST_SUITE_P(
    EveryField, GuideSettingsRejectionTest,
    testing::Values(Rejection{"UnknownAlgorithm",
                              [](GuideSettings* s) {
                                s->algorithm = static_cast<GuideAlgorithm>(99);
                              },
                              "GuideSettings::algorithm = 99"},
                    Rejection{"ZeroTimeLimit",
                              [](GuideSettings* s) {
                                s->time_limit_s = 0.0;
                              },
                              "GuideSettings::time_limit_s = 0; must be finite and > 0"},
                    Rejection{"NaNTimeLimit",
                              [](GuideSettings* s) {
                                s->time_limit_s = kNaN;
                              },
                              "GuideSettings::time_limit_s = nan"},
                    Rejection{"InfiniteTimeLimit",
                              [](GuideSettings* s) {
                                s->time_limit_s = kInfinity;
                              },
                              "GuideSettings::time_limit_s = inf"},
                    Rejection{"NegativeIterations",
                              [](GuideSettings* s) {
                                s->max_iterations = -1;
                              },
                              "GuideSettings::max_iterations = -1; must be >= 0"},
                    Rejection{"ZeroSeed",
                              [](GuideSettings* s) {
                                s->seed = 0;
                              },
                              "GuideSettings::seed = 0; must be > 0"},
                    Rejection{"NegativeRange",
                              [](GuideSettings* s) {
                                s->range_m = -1.0;
                              },
                              "GuideSettings::range_m = -1; must be finite and >= 0"},
                    Rejection{"NaNRange",
                              [](GuideSettings* s) {
                                s->range_m = kNaN;
                              },
                              "GuideSettings::range_m = nan"},
                    Rejection{"NegativeRadius",
                              [](GuideSettings* s) {
                                s->robot_radius_m = -0.5;
                              },
                              "GuideSettings::robot_radius_m = -0.5; must be finite and >= 0"},
                    Rejection{"InfiniteRadius",
                              [](GuideSettings* s) {
                                s->robot_radius_m = kInfinity;
                              },
                              "GuideSettings::robot_radius_m = inf"},
                    Rejection{"NegativeTautenSweeps",
                              [](GuideSettings* s) {
                                s->tauten_sweeps = -1;
                              },
                              "GuideSettings::tauten_sweeps = -1; must be >= 0"}),
    [](const testing::TestParamInfo<Rejection>& param_info) {
      return std::string(param_info.param.name);
    });

TEST(GuidePathPlannerTest, ConstructorRejectsNullWorld) {
  EXPECT_THAT(
      [] {
        GuidePathPlanner dut(nullptr, GuideSettings{});
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("world must not be null")));
}

TEST(GuideAlgorithmTest, NamesRoundTrip) {
  for (const GuideAlgorithm algorithm :
       {GuideAlgorithm::kRrtConnect, GuideAlgorithm::kRrtStar, GuideAlgorithm::kPrmStar,
        GuideAlgorithm::kBitStar, GuideAlgorithm::kInformedRrtStar}) {
    EXPECT_THAT(ParseGuideAlgorithm(ToString(algorithm)), Optional(algorithm));
  }
  EXPECT_EQ(ToString(GuideAlgorithm::kInformedRrtStar), "informedrrtstar");
  EXPECT_EQ(ParseGuideAlgorithm("RRTConnect"), std::nullopt);  // case-sensitive
  EXPECT_EQ(ParseGuideAlgorithm(""), std::nullopt);
  std::ostringstream out;
  out << GuideAlgorithm::kBitStar;
  EXPECT_EQ(out.str(), "bitstar");
}

TEST(GuideStatusTest, NamesAndHasSolution) {
  EXPECT_EQ(ToString(GuideStatus::kNotSolved), "NotSolved");
  EXPECT_EQ(ToString(GuideStatus::kInvalidGoal), "InvalidGoal");
  std::ostringstream out;
  out << GuideStatus::kApproximate;
  EXPECT_EQ(out.str(), "Approximate");
  EXPECT_TRUE(HasSolution(GuideStatus::kFound));
  for (const GuideStatus status :
       {GuideStatus::kNotSolved, GuideStatus::kApproximate, GuideStatus::kNotFound,
        GuideStatus::kInvalidStart, GuideStatus::kInvalidGoal, GuideStatus::kPlannerError}) {
    EXPECT_FALSE(HasSolution(status)) << status;
  }
  EXPECT_EQ(GuidePath{}.status, GuideStatus::kNotSolved);
}

}  // namespace
}  // namespace hmpc::planning
