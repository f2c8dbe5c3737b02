// The search's status names and its settings' checks (mpc/miqp/bnb_types.h), as
// both branch and bounds take them.
#include "hmpc/mpc/miqp/bnb_types.h"

#include <limits>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hmpc/mpc/miqp/branch_and_bound.h"
#include "hmpc/mpc/miqp/face_branch_and_bound.h"

namespace hmpc::mpc {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

TEST(BnbStatusTest, NamesAndSolutions) {
  EXPECT_EQ(ToString(BnbStatus::kNotSolved), "not solved");
  EXPECT_EQ(ToString(BnbStatus::kOptimal), "optimal");
  EXPECT_EQ(ToString(BnbStatus::kFeasible), "feasible");
  EXPECT_EQ(ToString(BnbStatus::kInfeasible), "infeasible");
  EXPECT_EQ(ToString(BnbStatus::kLimitNoSolution), "limit without solution");
  EXPECT_EQ(ToString(BnbStatus::kRelaxationFailed), "relaxation failed");
  EXPECT_EQ(ToString(BnbStatus::kInvalidInput), "invalid input");
  EXPECT_TRUE(HasSolution(BnbStatus::kOptimal));
  EXPECT_TRUE(HasSolution(BnbStatus::kFeasible));
  EXPECT_FALSE(HasSolution(BnbStatus::kLimitNoSolution));
  EXPECT_FALSE(HasSolution(BnbStatus::kNotSolved));
  EXPECT_EQ(BnbResult{}.status, BnbStatus::kNotSolved);
}

// One rejection test per settings field, through the constructors and set_settings() of
// both searches.
struct SettingsCase {
  const char* message;
  void (*corrupt)(BnbSettings*);
};

TEST(BnbSettingsTest, RejectsEachFieldOutOfRange) {
  const SettingsCase cases[] = {
      {"BnbSettings::max_nodes = 0",
       [](BnbSettings* s) {
         s->max_nodes = 0;
       }},
      {"BnbSettings::time_limit_s = -1",
       [](BnbSettings* s) {
         s->time_limit_s = -1;
       }},
      {"BnbSettings::absolute_gap = nan",
       [](BnbSettings* s) {
         s->absolute_gap = std::numeric_limits<double>::quiet_NaN();
       }},
      {"BnbSettings::relative_gap = 1",
       [](BnbSettings* s) {
         s->relative_gap = 1.0;
       }},
      {"BnbSettings::integrality_tolerance = 0.5",
       [](BnbSettings* s) {
         s->integrality_tolerance = 0.5;
       }},
      {"BnbSettings::binary_regularization = -1",
       [](BnbSettings* s) {
         s->binary_regularization = -1;
       }},
      {"BnbSettings::node_selection = 7",
       [](BnbSettings* s) {
         s->node_selection = static_cast<BnbNodeSelection>(7);
       }},
      {"BnbSettings::progress_interval_s = 0",
       [](BnbSettings* s) {
         s->progress_interval_s = 0.0;
       }},
      {"BnbSettings::qp: QpSettings::max_iterations = 0",
       [](BnbSettings* s) {
         s->qp.max_iterations = 0;
       }},
  };
  for (const SettingsCase& c : cases) {
    SCOPED_TRACE(c.message);
    BnbSettings settings;
    c.corrupt(&settings);
    ASSERT_TRUE(settings.Validate().has_value());
    EXPECT_THAT(*settings.Validate(), HasSubstr(c.message));
    // `make` builds a search with the given settings: it rejects the bad ones when
    // built, and from set_settings(), keeping its own.
    const auto expect_rejected = [&](auto make) {
      EXPECT_THAT(
          [&] {
            (void)make(settings);
          },
          ThrowsMessage<std::invalid_argument>(HasSubstr(c.message)));
      auto dut = make(BnbSettings{});
      EXPECT_THAT(
          [&] {
            dut.set_settings(settings);
          },
          ThrowsMessage<std::invalid_argument>(HasSubstr(c.message)));
      EXPECT_EQ(dut.settings().max_nodes, BnbSettings{}.max_nodes);  // unchanged
    };
    expect_rejected([](const BnbSettings& s) {
      return BranchAndBound(2, 1, 1, s);
    });
    expect_rejected([](const BnbSettings& s) {
      return FaceBranchAndBound(2, 1, 6, s);
    });
  }
  EXPECT_FALSE(BnbSettings{}.Validate().has_value());
}

}  // namespace
}  // namespace hmpc::mpc
