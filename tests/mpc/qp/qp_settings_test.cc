#include "hmpc/mpc/qp/qp_settings.h"

#include <limits>
#include <stdexcept>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hmpc/mpc/qp/dense_qp_solver.h"

namespace hmpc::mpc {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

TEST(QpSettingsTest, DefaultsAreValid) {
  EXPECT_EQ(QpSettings{}.Validate(), std::nullopt);
}

// One rejection per field, through the constructor; NaN fails every rule.
void ExpectRejected(const QpSettings& settings, const std::string& message) {
  EXPECT_THAT(
      [&] {
        DenseQpSolver dut(2, 2, settings);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr(message)));
}

TEST(QpSettingsTest, RejectsNonPositiveMaxIterations) {
  QpSettings settings;
  settings.max_iterations = 0;
  ExpectRejected(settings, "QpSettings::max_iterations = 0; must be > 0");
}

TEST(QpSettingsTest, RejectsNegativeOrNaNTimeLimit) {
  QpSettings settings;
  settings.time_limit_s = -1.0;
  ExpectRejected(settings, "QpSettings::time_limit_s = -1; must be >= 0");
  settings.time_limit_s = kNaN;
  ExpectRejected(settings, "QpSettings::time_limit_s = nan");
}

TEST(QpSettingsTest, RejectsNonPositivePrimalTolerance) {
  QpSettings settings;
  settings.primal_tolerance = 0.0;
  ExpectRejected(settings, "QpSettings::primal_tolerance = 0; must be > 0");
}

TEST(QpSettingsTest, RejectsNonPositiveDualTolerance) {
  QpSettings settings;
  settings.dual_tolerance = kNaN;
  ExpectRejected(settings, "QpSettings::dual_tolerance = nan; must be > 0");
}

TEST(QpSettingsTest, RejectsDependenceToleranceOutsideUnitInterval) {
  QpSettings settings;
  settings.dependence_tolerance = 1.0;
  ExpectRejected(settings, "QpSettings::dependence_tolerance = 1; must be in (0, 1)");
  settings.dependence_tolerance = 0.0;
  ExpectRejected(settings, "QpSettings::dependence_tolerance = 0");
}

TEST(QpSettingsTest, RejectsHessianPivotToleranceOutsideRange) {
  QpSettings settings;
  settings.hessian_pivot_tolerance = -1e-3;
  ExpectRejected(settings, "QpSettings::hessian_pivot_tolerance = -0.001; must be in [0, 1)");
}

TEST(QpSettingsTest, RejectsKktToleranceOutsideUnitInterval) {
  QpSettings settings;
  settings.kkt_tolerance = 0.0;
  ExpectRejected(settings, "QpSettings::kkt_tolerance = 0; must be in (0, 1)");
  settings.kkt_tolerance = std::numeric_limits<double>::quiet_NaN();
  ExpectRejected(settings, "QpSettings::kkt_tolerance = nan");
}

TEST(QpSettingsTest, RejectsCertificateToleranceOutsideUnitInterval) {
  QpSettings settings;
  settings.certificate_tolerance = 1.0;
  ExpectRejected(settings, "QpSettings::certificate_tolerance = 1; must be in (0, 1)");
  settings.certificate_tolerance = -1e-9;
  ExpectRejected(settings, "QpSettings::certificate_tolerance = -1e-09");
}

TEST(QpSettingsTest, SetSettingsValidatesAndKeepsTheOldOnes) {
  DenseQpSolver dut(2, 2);
  QpSettings bad;
  bad.max_iterations = -5;
  EXPECT_THAT(
      [&] {
        dut.set_settings(bad);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("QpSettings::max_iterations = -5")));
  EXPECT_EQ(dut.settings().max_iterations, QpSettings{}.max_iterations);
  QpSettings good;
  good.max_iterations = 7;
  dut.set_settings(good);
  EXPECT_EQ(dut.settings().max_iterations, 7);
}

}  // namespace
}  // namespace hmpc::mpc
