#include "hmpc/mpc/miqp/miqp.h"

#include <gmock/gmock.h>
#include <gtest/gtest.h>

namespace hmpc::mpc {
namespace {

using ::testing::HasSubstr;
using ::testing::Optional;
using ::testing::ThrowsMessage;

// minimize ½(x0² + x1²) + x0 + 2 subject to -1 ≤ x0 + x1 ≤ 1, x1 ∈ {0, 1}.
Miqp MakeSmallMiqp() {
  Miqp p;
  p.H = Eigen::MatrixXd::Identity(2, 2);
  p.f = Eigen::Vector2d(1, 0);
  p.constant = 2;
  p.A = Eigen::RowVector2d(1, 1);
  p.lower = Eigen::VectorXd::Constant(1, -1);
  p.upper = Eigen::VectorXd::Constant(1, 1);
  p.x_lower = Eigen::Vector2d(-kInfinity, 0);
  p.x_upper = Eigen::Vector2d(kInfinity, 1);
  p.binary_indices = {1};
  return p;
}

TEST(MiqpTest, ObjectiveIncludesTheConstant) {
  // ½(4 + 1) + 2 + 2 = 6.5 at x = (2, 1).
  EXPECT_DOUBLE_EQ(MakeSmallMiqp().Objective(Eigen::Vector2d(2, 1)), 6.5);
}

TEST(MiqpTest, CheckShapesNamesTheField) {
  Miqp p = MakeSmallMiqp();
  EXPECT_NO_THROW(CheckShapes(p));
  p.H = Eigen::MatrixXd::Identity(3, 3);
  EXPECT_THAT(
      [&] {
        CheckShapes(p);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("Miqp::H is 3x3; expected 2x2")));
  p = MakeSmallMiqp();
  p.upper.resize(2);
  EXPECT_THAT(
      [&] {
        CheckShapes(p);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("Miqp::lower/upper")));
  p = MakeSmallMiqp();
  p.binary_indices = {1, 1};
  EXPECT_THAT(
      [&] {
        CheckShapes(p);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("binary_indices must be increasing")));
  p = MakeSmallMiqp();
  p.variable_names = {"a"};
  EXPECT_THAT(
      [&] {
        CheckShapes(p);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("variable_names has 1 names")));
}

TEST(MiqpTest, FindDataErrorReportsBadValues) {
  EXPECT_EQ(FindDataError(MakeSmallMiqp()), std::nullopt);
  Miqp p = MakeSmallMiqp();
  p.f[0] = std::nan("");
  EXPECT_THAT(FindDataError(p), Optional(HasSubstr("Miqp::f has a non-finite entry")));
  p = MakeSmallMiqp();
  p.lower[0] = 2;
  EXPECT_THAT(FindDataError(p), Optional(HasSubstr("Miqp row 0: bounds [2, 1]")));
  p = MakeSmallMiqp();
  p.x_upper[1] = 2;
  EXPECT_THAT(FindDataError(p), Optional(HasSubstr("binary variable 1")));
  p = MakeSmallMiqp();
  p.x_lower[0] = kInfinity;
  p.x_upper[0] = kInfinity;
  EXPECT_THAT(FindDataError(p), Optional(HasSubstr("Miqp variable 0")));
}

}  // namespace
}  // namespace hmpc::mpc
