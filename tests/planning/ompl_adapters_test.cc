// Tests of the OMPL adapters in planning/internal/ (the only tests that name OMPL types).

#include <memory>
#include <utility>
#include <vector>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

#include "hmpc/geometry/collision_world.h"
#include "hmpc/planning/internal/fcl_state_validity_checker.h"
#include "hmpc/planning/internal/ompl_conversions.h"
#include "hmpc/planning/internal/ompl_session.h"

namespace hmpc::planning::internal {
namespace {

namespace ob = ompl::base;
using geometry::Box;
using ::testing::ElementsAre;
using ::testing::IsEmpty;
using V = Eigen::Vector3d;

constexpr double kTau = geometry::kDefaultContactTolerance;

class OmplAdaptersTest : public testing::Test {
 protected:
  OmplAdaptersTest()
      : world_(std::make_shared<const geometry::CollisionWorld>(
            std::vector<Box>{Box{V(40, 40, 40), V(60, 60, 60)}},
            Box{V(0, 0, 0), V(100, 100, 100)})),
        space_(std::make_shared<ob::RealVectorStateSpace>(3)) {
    space_->setBounds(0.0, 100.0);
    si_ = std::make_shared<ob::SpaceInformation>(space_);
  }

  ob::ScopedState<ob::RealVectorStateSpace> State(const V& p_W) const {
    ob::ScopedState<ob::RealVectorStateSpace> state(space_);
    SetPosition(p_W, state.get());
    return state;
  }

  std::shared_ptr<const geometry::CollisionWorld> world_;
  std::shared_ptr<ob::RealVectorStateSpace> space_;
  ob::SpaceInformationPtr si_;
};

TEST_F(OmplAdaptersTest, PositionsRoundTrip) {
  EXPECT_EQ(ToPosition(*State(V(1.5, -2, 3)).get()), V(1.5, -2, 3));
}

TEST_F(OmplAdaptersTest, ValidityCheckerUsesTheWorldsConvention) {
  const FclStateValidityChecker dut(si_, world_, /*robot_radius_m=*/0.0);
  EXPECT_FALSE(dut.isValid(State(V(50, 50, 50)).get()));
  EXPECT_TRUE(dut.isValid(State(V(40, 50, 50)).get()));    // on a face
  EXPECT_TRUE(dut.isValid(State(V(0, 0, 100)).get()));     // on the workspace's corner
  EXPECT_FALSE(dut.isValid(State(V(50, 50, 101)).get()));  // outside the workspace
  EXPECT_DOUBLE_EQ(dut.clearance(State(V(30, 50, 50)).get()), 10.0);
  const FclStateValidityChecker with_radius(si_, world_, /*robot_radius_m=*/2.0);
  EXPECT_FALSE(with_radius.isValid(State(V(39, 50, 50)).get()));
  EXPECT_DOUBLE_EQ(with_radius.clearance(State(V(30, 50, 50)).get()), 8.0);
}

TEST_F(OmplAdaptersTest, MotionValidatorIsExact) {
  const ExactMotionValidator dut(si_, world_, /*robot_radius_m=*/0.0);
  // Both ends free, the middle through the box: a resolution-based check with
  // a step over 20 m would miss it.
  EXPECT_FALSE(dut.checkMotion(State(V(30, 50, 50)).get(), State(V(70, 50, 50)).get()));
  EXPECT_TRUE(dut.checkMotion(State(V(30, 50, 60)).get(), State(V(70, 50, 60)).get()));
  // Ending outside the workspace.
  EXPECT_FALSE(dut.checkMotion(State(V(30, 50, 70)).get(), State(V(30, 50, 101)).get()));
}

TEST_F(OmplAdaptersTest, MotionValidatorFindsTheLastValidState) {
  const ExactMotionValidator dut(si_, world_, /*robot_radius_m=*/0.0);
  // From x = 30 to x = 70 the first contact is at x = 40 + τ: t = (10 + τ) / 40.
  ob::ScopedState<ob::RealVectorStateSpace> last(space_);
  std::pair<ob::State*, double> last_valid(last.get(), -1.0);
  EXPECT_FALSE(dut.checkMotion(State(V(30, 50, 50)).get(), State(V(70, 50, 50)).get(), last_valid));
  EXPECT_NEAR(last_valid.second, (10.0 + kTau) / 40.0, 1e-12);
  EXPECT_NEAR(ToPosition(*last.get()).x(), 40.0 + kTau, 1e-10);
  // Without a state to fill, only the fraction is set.
  std::pair<ob::State*, double> fraction_only(nullptr, -1.0);
  EXPECT_FALSE(
      dut.checkMotion(State(V(50, 50, 30)).get(), State(V(50, 50, 50)).get(), fraction_only));
  EXPECT_NEAR(fraction_only.second, (10.0 + kTau) / 20.0, 1e-12);
  // A free motion leaves lastValid alone.
  std::pair<ob::State*, double> untouched(nullptr, -1.0);
  EXPECT_TRUE(dut.checkMotion(State(V(30, 50, 60)).get(), State(V(70, 50, 60)).get(), untouched));
  EXPECT_EQ(untouched.second, -1.0);
}

TEST(ToGuideStatusTest, MapsEveryOmplStatus) {
  EXPECT_EQ(ToGuideStatus(ob::PlannerStatus::EXACT_SOLUTION), GuideStatus::kFound);
  EXPECT_EQ(ToGuideStatus(ob::PlannerStatus::APPROXIMATE_SOLUTION), GuideStatus::kApproximate);
  EXPECT_EQ(ToGuideStatus(ob::PlannerStatus::TIMEOUT), GuideStatus::kNotFound);
  EXPECT_EQ(ToGuideStatus(ob::PlannerStatus::INVALID_START), GuideStatus::kInvalidStart);
  EXPECT_EQ(ToGuideStatus(ob::PlannerStatus::INVALID_GOAL), GuideStatus::kInvalidGoal);
  // Everything else is a planner error, whatever OMPL's version adds.
  for (const auto status : {ob::PlannerStatus::UNKNOWN, ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE,
                            ob::PlannerStatus::CRASH, ob::PlannerStatus::ABORT}) {
    EXPECT_EQ(ToGuideStatus(status), GuideStatus::kPlannerError) << static_cast<int>(status);
  }
}

// The claim GuidePathPlanner's reproducibility rests on: after re-seeding, RNGs
// created afterwards draw the same numbers, although RNGs already exist.
TEST(ScopedOmplSessionTest, ReseedingRepeatsTheNumbersOfNewRngs) {
  const ompl::RNG existing;  // random number generation has started
  double first = 0.0;
  double second = 0.0;
  {
    const ScopedOmplSession session(/*seed=*/5);
    first = ompl::RNG().uniform01();
    EXPECT_THAT(session.messages(), IsEmpty());  // OMPL's "already started" error is silenced
  }
  {
    const ScopedOmplSession session(/*seed=*/5);
    second = ompl::RNG().uniform01();
  }
  EXPECT_EQ(first, second);
}

TEST(ScopedOmplSessionTest, CapturesWarningsAndRestoresTheLogLevel) {
  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);
  {
    const ScopedOmplSession session(/*seed=*/1);
    OMPL_INFORM("not captured: below the warning level");
    OMPL_WARN("captured %d", 1);
    OMPL_ERROR("captured %d", 2);
    EXPECT_THAT(session.messages(), ElementsAre("warning: captured 1", "error: captured 2"));
  }
  EXPECT_EQ(ompl::msg::getLogLevel(), ompl::msg::LOG_ERROR);
  ompl::msg::setLogLevel(ompl::msg::LOG_WARN);
}

}  // namespace
}  // namespace hmpc::planning::internal
