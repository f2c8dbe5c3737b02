#include "hmpc/mpc/model.h"

#include <cmath>
#include <fstream>
#include <sstream>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

namespace hmpc::mpc {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// The seed's printed matrices (Appendix 3 and 4) with the number of decimals of
// every printed entry; generated from ../shared/model by tools/make_r50_data.py.
struct Reference {
  Eigen::MatrixXd Bc_printed, Ad_printed, Bd_printed_corrected;
  Eigen::MatrixXi Ad_decimals, Bd_decimals;
};

Eigen::MatrixXd ToMatrix(const nlohmann::json& rows) {
  Eigen::MatrixXd m(rows.size(), rows[0].size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    for (std::size_t j = 0; j < rows[i].size(); ++j) {
      m(static_cast<Eigen::Index>(i), static_cast<Eigen::Index>(j)) = rows[i][j].get<double>();
    }
  }
  return m;
}

Reference LoadReference() {
  std::ifstream in(std::string(HMPC_SOURCE_DIR) + "/tests/data/r50_reference.json");
  const nlohmann::json j = nlohmann::json::parse(in);
  return {ToMatrix(j["Bc_printed"]), ToMatrix(j["Ad_printed"]), ToMatrix(j["Bd_printed_corrected"]),
          ToMatrix(j["Ad_decimals"]).cast<int>(), ToMatrix(j["Bd_decimals"]).cast<int>()};
}

// Largest |computed - printed| in units of half the last printed digit. An entry
// printed without a decimal point (decimals = -1) is a 4-decimal entry printed
// as an integer (0 or 1), as RECONSTRUCTION.md explains.
double MaxHalfUnitRatio(const Eigen::MatrixXd& computed, const Eigen::MatrixXd& printed,
                        const Eigen::MatrixXi& decimals, Eigen::Index* worst_row = nullptr,
                        Eigen::Index* worst_col = nullptr) {
  double worst = 0.0;
  for (Eigen::Index i = 0; i < printed.rows(); ++i) {
    for (Eigen::Index j = 0; j < printed.cols(); ++j) {
      const int d = decimals(i, j) < 0 ? 4 : decimals(i, j);
      const double half_unit = 0.5 * std::pow(10.0, -d);
      const double ratio = std::abs(computed(i, j) - printed(i, j)) / half_unit;
      if (ratio > worst) {
        worst = ratio;
        if (worst_row != nullptr) *worst_row = i;
        if (worst_col != nullptr) *worst_col = j;
      }
    }
  }
  return worst;
}

// The printed continuous entries are themselves rounded (35.07, 122.048, ...),
// so the discrete entries can miss their own rounding by a little: the worst is
// Bd(phi, lat), printed 34.1052, where ZOH gives 34.105251 (1.011 half-units;
// RECONSTRUCTION.md). 1.02 allows that and nothing more.
constexpr double kPrintedPrecision = 1.02;

TEST(ModelTest, R50AtOneSecondReproducesAppendix4ToPrintedPrecision) {
  const Reference ref = LoadReference();
  const DiscreteModel dut = Discretize(BuiltinModel("r50"), 1.0);
  ASSERT_EQ(dut.num_states(), 14);
  ASSERT_EQ(dut.num_inputs(), 4);
  EXPECT_LE(MaxHalfUnitRatio(dut.Ad, ref.Ad_printed, ref.Ad_decimals), kPrintedPrecision);
  EXPECT_LE(MaxHalfUnitRatio(dut.Bd, ref.Bd_printed_corrected, ref.Bd_decimals), kPrintedPrecision);
  EXPECT_EQ(dut.state_names.front(), "x");
  EXPECT_EQ(dut.state_names.back(), "psi");
  EXPECT_EQ(dut.input_names.front(), "delta_coll");
  EXPECT_TRUE(dut.C.isApprox(Eigen::MatrixXd::Identity(3, 14)));
}

// Erratum 1: Appendix 3 prints Bc(w, delta_coll) = -122.96. Discretized, that
// misses the printed Bd(w, coll) = -77.159 by 0.063, over 100 times the
// printing precision; -122.86 (the shipped value) reproduces it.
TEST(ModelTest, R50WithBcAsPrintedDoesNotReproduceAppendix4) {
  const Reference ref = LoadReference();
  const LinearModel shipped = BuiltinModel("r50");
  EXPECT_DOUBLE_EQ(shipped.B(4, 0), -122.86);
  EXPECT_DOUBLE_EQ(ref.Bc_printed(4, 0), -122.96);
  const auto [Ad, Bd] = DiscretizeZoh(shipped.A, ref.Bc_printed, 1.0);
  Eigen::Index row = -1, col = -1;
  const double ratio = MaxHalfUnitRatio(Bd, ref.Bd_printed_corrected, ref.Bd_decimals, &row, &col);
  EXPECT_GT(ratio, 100.0);
  EXPECT_EQ(row, 4);  // w
  EXPECT_EQ(col, 0);  // delta_coll
  EXPECT_NEAR(Bd(4, 0) - ref.Bd_printed_corrected(4, 0), -0.063, 1e-3);
  // Ad does not depend on Bc.
  EXPECT_LE(MaxHalfUnitRatio(Ad, ref.Ad_printed, ref.Ad_decimals), kPrintedPrecision);
}

// ẋ = -x + u at Ts: Ad = e^{-Ts}, Bd = 1 - e^{-Ts}. A double integrator
// ẍ = u: Ad = [[1, Ts], [0, 1]], Bd = [Ts²/2, Ts].
TEST(ModelTest, ZohKnownAnswers) {
  const double Ts = 0.3;
  auto [Ad, Bd] = DiscretizeZoh(Eigen::MatrixXd::Constant(1, 1, -1.0),
                                Eigen::MatrixXd::Constant(1, 1, 1.0), Ts);
  EXPECT_NEAR(Ad(0, 0), std::exp(-Ts), 1e-14);
  EXPECT_NEAR(Bd(0, 0), 1.0 - std::exp(-Ts), 1e-14);
  Eigen::MatrixXd A(2, 2), B(2, 1);
  A << 0, 1, 0, 0;
  B << 0, 1;
  std::tie(Ad, Bd) = DiscretizeZoh(A, B, Ts);
  Eigen::MatrixXd Ad_expected(2, 2), Bd_expected(2, 1);
  Ad_expected << 1, Ts, 0, 1;
  Bd_expected << Ts * Ts / 2, Ts;
  EXPECT_TRUE(Ad.isApprox(Ad_expected, 1e-14));
  EXPECT_TRUE(Bd.isApprox(Bd_expected, 1e-14));
}

TEST(ModelTest, ZohRejectsBadArguments) {
  const Eigen::MatrixXd A = Eigen::MatrixXd::Identity(2, 2);
  const Eigen::MatrixXd B = Eigen::MatrixXd::Ones(2, 1);
  EXPECT_THAT(
      [&] {
        (void)DiscretizeZoh(A, B, 0.0);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("Ts = ")));
  EXPECT_THAT(
      [&] {
        (void)DiscretizeZoh(A, Eigen::MatrixXd::Ones(3, 1), 1.0);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("Bc is 3x1")));
  EXPECT_THAT(
      [&] {
        (void)DiscretizeZoh(Eigen::MatrixXd::Ones(2, 3), B, 1.0);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("must be square")));
}

constexpr const char* kDiscreteModel = R"({
  "Ad": [[1, 0, 0], [0, 1, 0], [0, 0, 1]],
  "Bd": [[1], [0], [0]],
  "Ts": 0.5,
  "state_names": ["x", "y", "z"],
  "note": "extra keys such as provenance are ignored"
})";

TEST(ModelTest, ParsesDiscreteModelAndKeepsItAtItsSampleTime) {
  const LinearModel model = ParseModelJson(kDiscreteModel, "d.json");
  EXPECT_FALSE(model.is_continuous);
  EXPECT_EQ(model.num_states(), 3);
  EXPECT_EQ(model.input_names, std::vector<std::string>{"u0"});
  const DiscreteModel dut = Discretize(model, 0.5);
  EXPECT_TRUE(dut.Ad.isIdentity());
  EXPECT_THAT(
      [&] {
        (void)Discretize(model, 1.0);
      },
      ThrowsMessage<ModelError>(HasSubstr("discrete at Ts = 0.5 s")));
}

struct BadModelCase {
  const char* text;
  const char* message;
};

TEST(ModelTest, RejectsMalformedModelsNamingTheKeyAndRule) {
  const BadModelCase cases[] = {
      {"{", "m.json: not valid JSON"},
      {"[1, 2]", "m.json: (top level): must be a JSON object"},
      {R"({"description": "no matrices"})", "m.json: Ac/Bc, Ad/Bd: exactly one pair"},
      {R"({"Ac": [[0]]})", "m.json: Bc: is missing (its pair is given)"},
      {R"({"Ac": [[0]], "Bc": [[1]], "Ad": [[1]], "Bd": [[1]]})", "exactly one pair"},
      {R"({"Ac": [[0,0,0],[0,0,0],[0,0,0]]})", "m.json: Bc: is missing"},
      {R"({"Ac": [[0,0,0],[0,0],[0,0,0]], "Bc": [[1],[1],[1]]})",
       "m.json: Ac[1]: must be an array of 3 numbers, as row 0"},
      {R"({"Ac": [[0,0,0],[0,"a",0],[0,0,0]], "Bc": [[1],[1],[1]]})",
       "m.json: Ac[1][1]: must be a number"},
      {R"({"Ac": [[0,0],[0,0]], "Bc": [[1],[1]]})", "at least 3 states"},
      {R"({"Ac": [[0,0,0],[0,0,0]], "Bc": [[1],[1]]})", "m.json: Ac: must be square (is 2x3)"},
      {R"({"Ac": [[0,0,0],[0,0,0],[0,0,0]], "Bc": [[1],[1]]})",
       "m.json: Bc: has 2 rows; expected 3 (rows of Ac)"},
      {R"({"Ac": [[0,0,0],[0,0,0],[0,0,0]], "Bc": [[1],[1],[1]], "C": [[1,0,0]]})",
       "m.json: C: is 1x3; expected 3x3"},
      {R"({"Ad": [[1,0,0],[0,1,0],[0,0,1]], "Bd": [[1],[1],[1]]})", "m.json: Ts: is required"},
      {R"({"Ad": [[1,0,0],[0,1,0],[0,0,1]], "Bd": [[1],[1],[1]], "Ts": -1})",
       "m.json: Ts: must be finite and > 0"},
      {R"({"Ac": [[0,0,0],[0,0,0],[0,0,0]], "Bc": [[1],[1],[1]], "state_names": ["x"]})",
       "m.json: state_names: must be an array of 3 strings"},
      {R"({"Ac": [[0,0,0],[0,0,0],[0,0,0]], "Bc": [[1],[1],[1]], "input_names": [""]})",
       "m.json: input_names[0]: must be a non-empty string"},
      {R"({"Ac": [[1e999,0,0],[0,0,0],[0,0,0]], "Bc": [[1],[1],[1]]})", "m.json: not valid JSON"},
  };
  for (const BadModelCase& c : cases) {
    SCOPED_TRACE(c.text);
    EXPECT_THAT(
        [&] {
          (void)ParseModelJson(c.text, "m.json");
        },
        ThrowsMessage<ModelError>(HasSubstr(c.message)));
  }
}

TEST(ModelTest, LoadModelResolvesBuiltinIdsAndFiles) {
  EXPECT_EQ(LoadModel("r50").num_states(), 14);
  EXPECT_THAT(
      [] {
        (void)LoadModel("/nonexistent/model.json");
      },
      ThrowsMessage<ModelError>(HasSubstr("/nonexistent/model.json: cannot be read")));
  EXPECT_THAT(
      [] {
        (void)BuiltinModel("r60");
      },
      ThrowsMessage<ModelError>(HasSubstr("unknown built-in model \"r60\"")));
  EXPECT_THAT(
      [] {
        (void)Discretize(BuiltinModel("r50"), std::nan(""));
      },
      ThrowsMessage<ModelError>(HasSubstr("must be finite and > 0")));
}

}  // namespace
}  // namespace hmpc::mpc
