#include "hmpc/mpc/miqp/qps.h"

#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hmpc/mpc/hybrid_mpc_problem.h"
#include "tests/mpc/miqp/expect_same_miqp.h"

namespace hmpc::mpc {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// Every row kind (E, L, G, ranged, free) and every bound kind, binaries fixed
// and free, values that need all 17 digits.
Miqp MakeRandomMiqp(int seed) {
  std::mt19937 rng(static_cast<unsigned>(seed));
  std::uniform_real_distribution<double> value(-3.0, 3.0);
  const int n = 9, m = 7;
  Miqp q;
  const Eigen::MatrixXd L = Eigen::MatrixXd::NullaryExpr(n, n, [&] {
    return value(rng);
  });
  q.H = L * L.transpose();
  q.H = 0.5 * (q.H + q.H.transpose()).eval();  // bitwise symmetric
  q.H(0, 3) = q.H(3, 0) = 0.0;                 // a structural zero
  q.f = Eigen::VectorXd::NullaryExpr(n, [&] {
    return value(rng);
  });
  q.f[2] = 0.0;
  q.constant = value(rng) / 7.0;
  q.A = Eigen::MatrixXd::NullaryExpr(m, n, [&] {
    return value(rng) > 1 ? value(rng) : 0.0;
  });
  q.lower.resize(m);
  q.upper.resize(m);
  q.lower << 1.0 / 3, -kInfinity, -2, -1, -kInfinity, 0, -kInfinity;
  q.upper << 1.0 / 3, 2.5, kInfinity, 1e-7, kInfinity, 0, -4;
  q.x_lower.resize(n);
  q.x_upper.resize(n);
  q.x_lower << -kInfinity, -kInfinity, 0, -1.5, 2, 0, 0, 1, 0;
  q.x_upper << kInfinity, -0.5, kInfinity, 1.5, 2, 1, 0, 1, 1;
  q.binary_indices = {5, 6, 7, 8};  // free, fixed 0, fixed 1, free
  for (int j = 0; j < n; ++j) q.variable_names.push_back("v" + std::to_string(j));
  for (int r = 0; r < m; ++r) q.row_names.push_back("c" + std::to_string(r));
  return q;
}

TEST(QpsTest, RoundTripsRandomProblems) {
  for (int seed = 1; seed <= 10; ++seed) {
    SCOPED_TRACE(seed);
    const Miqp q = MakeRandomMiqp(seed);
    const Miqp back = ReadQps(WriteQps(q, "random"), "random.qps");
    test::ExpectSameMiqp(q, back);
    EXPECT_EQ(back.variable_names, q.variable_names);
    EXPECT_EQ(back.row_names, q.row_names);
  }
}

TEST(QpsTest, WritesTheConventionsSolversExpect) {
  const Miqp q = MakeRandomMiqp(1);
  const std::string text = WriteQps(q, "random");
  EXPECT_THAT(text, HasSubstr("* objective constant = "));
  EXPECT_THAT(text, HasSubstr("MARKER 'MARKER' 'INTORG'"));
  EXPECT_THAT(text, HasSubstr(" BV BND v5\n"));
  EXPECT_THAT(text, HasSubstr(" FX BND v6 0\n"));
  EXPECT_THAT(text, HasSubstr(" FR BND v0\n"));
  EXPECT_THAT(text, HasSubstr(" MI BND v1\n UP BND v1 -0.5\n"));
  EXPECT_THAT(text, HasSubstr("RANGES\n"));
  // The objective row's RHS is the negated constant.
  char rhs[64];
  std::snprintf(rhs, sizeof(rhs), "    RHS obj %.17g\n", -q.constant);
  EXPECT_THAT(text, HasSubstr(rhs));
  // QUADOBJ: lower triangle only, each off-diagonal entry once.
  const std::size_t start = text.find("QUADOBJ\n");
  ASSERT_NE(start, std::string::npos);
  int entries = 0;
  std::istringstream in(text.substr(start + 8));
  std::string a, b, v;
  while (in >> a && a != "ENDATA" && in >> b >> v) {
    EXPECT_GE(std::stoi(a.substr(1)), std::stoi(b.substr(1)));
    ++entries;
  }
  EXPECT_EQ(entries, 9 * 10 / 2 - 1);  // one structural zero
}

TEST(QpsTest, RoundTripsHybridMpcProblems) {
  HybridMpcSpec spec;
  spec.model = Discretize(BuiltinModel("r50"), 1.0);
  spec.x_goal = Eigen::VectorXd::Zero(14);
  spec.x_goal.head<3>() = Eigen::Vector3d(80, 80, 80);
  spec.u_lower = Eigen::VectorXd::Constant(4, -30);
  spec.u_upper = Eigen::VectorXd::Constant(4, 30);
  spec.workspace = geometry::Box{Eigen::Vector3d::Constant(-200), Eigen::Vector3d::Constant(300)};
  spec.obstacles = {geometry::Box{Eigen::Vector3d::Constant(40), Eigen::Vector3d::Constant(60)}};
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(14);
  x0.head<3>() = Eigen::Vector3d(5, 5, 5);
  for (const Formulation formulation : {Formulation::kAvoid, Formulation::kPaper}) {
    spec.terminal = TerminalKind::kEquality;
    if (formulation == Formulation::kPaper) {
      PaperEncoding paper;
      paper.state_bounds = DefaultR50StateBounds(spec.model.state_names, spec.workspace);
      spec.encoding = paper;
    } else {
      spec.encoding = AvoidEncoding{};
    }
    const HybridMpcProblem p = BuildHybridMpcProblem(spec, x0);
    const Miqp back = ReadQps(WriteQps(p.miqp), "mpc.qps");
    test::ExpectSameMiqp(p.miqp, back);
    EXPECT_EQ(back.variable_names, p.miqp.variable_names);
  }
}

// A fixed-format file (fields at columns 2-3, 5-12, 15-22, 25-36, 40-47,
// 50-61), names with a space, RANGES with the sign rules, every bound type:
//   minimize ½(4 x1² + 2 x1 y + 2 y²) + x1 − 2 y + 3·b + 7 (RHS on COST is −7)
//   LIM1: x1 + y ≤ 4 ranged by −2 → [2, 4];  EQ1: x1 − y = 1 ranged by −3 → [−2, 1]
//   EQ2: y = 0 ranged +5 → [0, 5];  GE1: y + b ≥ −1 ranged 2 → [−1, 1]
TEST(QpsTest, ReadsFixedFormat) {
  const std::string text =
      "NAME          FIXED\n"
      "ROWS\n"
      " N  COST\n"
      " L  LIM1\n"
      " E  EQ1\n"
      " E  EQ2\n"
      " G  GE1\n"
      "COLUMNS\n"
      "    X ONE     COST      1.0            LIM1      1.0\n"
      "    X ONE     EQ1       1.0\n"
      "    Y         COST      -2.0           LIM1      1.0\n"
      "    Y         EQ1       -1.0           EQ2       1.0\n"
      "    Y         GE1       1.0\n"
      "    MARKER    'MARKER'                 'INTORG'\n"
      "    B         COST      3.0            GE1       1.0\n"
      "    MARKER    'MARKER'                 'INTEND'\n"
      "    F         COST      0.0\n"
      "RHS\n"
      "    RHS       COST      -7.0           LIM1      4.0\n"
      "    RHS       EQ1       1.0\n"
      "    RHS       GE1       -1.0\n"
      "RANGES\n"
      "    RNG       LIM1      -2.0           EQ1       -3.0\n"
      "    RNG       EQ2       5.0            GE1       2.0\n"
      "BOUNDS\n"
      " UP BND       X ONE     -1.0\n"
      " MI BND       Y\n"
      " PL BND       Y\n"
      " UP BND       B         1.0\n"
      " FR BND       F\n"
      "QUADOBJ\n"
      "    X ONE     X ONE     4.0\n"
      "    Y         X ONE     1.0\n"
      "    Y         Y         2.0\n"
      "ENDATA\n";
  const Miqp q = ReadQps(text, "fixed.mps", MpsFormat::kFixed);
  ASSERT_EQ(q.num_variables(), 4);
  EXPECT_EQ(q.variable_names, (std::vector<std::string>{"X ONE", "Y", "B", "F"}));
  Eigen::MatrixXd H = Eigen::MatrixXd::Zero(4, 4);
  H(0, 0) = 4;
  H(0, 1) = H(1, 0) = 1;
  H(1, 1) = 2;
  EXPECT_EQ(q.H, H);
  EXPECT_EQ(q.f, Eigen::Vector4d(1, -2, 3, 0));
  EXPECT_EQ(q.constant, 7.0);
  EXPECT_EQ(q.lower, Eigen::Vector4d(2, -2, 0, -1));
  EXPECT_EQ(q.upper, Eigen::Vector4d(4, 1, 5, 1));
  // UP −1 without LO: lower −∞ (CPLEX/HiGHS rule); MI then PL: free; B integer with UP 1.
  EXPECT_EQ(q.x_lower, Eigen::Vector4d(-kInfinity, -kInfinity, 0, -kInfinity));
  EXPECT_EQ(q.x_upper, Eigen::Vector4d(-1, kInfinity, 1, kInfinity));
  EXPECT_EQ(q.binary_indices, std::vector<int>{2});
}

// Free format without set names, a QMATRIX (both triangles), BV with a value,
// FX, OBJSENSE MIN, a second N row kept as a free row.
TEST(QpsTest, ReadsFreeFormatVariants) {
  const std::string text =
      "NAME free\n"
      "OBJSENSE\n"
      "    MIN\n"
      "ROWS\n"
      " N obj\n"
      " N spare\n"
      " G r1\n"
      "COLUMNS\n"
      " x obj 1 r1 1\n"
      " x spare 5\n"
      " b r1 1\n"
      "RHS\n"
      " r1 1\n"
      "BOUNDS\n"
      " BV b 1\n"
      " FX x 0.25\n"
      "QMATRIX\n"
      " x x 2\n"
      " x b 0.5\n"
      " b x 0.5\n"
      "ENDATA\n";
  const Miqp q = ReadQps(text, "free.qps");
  EXPECT_EQ(q.num_constraints(), 2);
  EXPECT_EQ(q.lower[0], -kInfinity);
  EXPECT_EQ(q.upper[0], kInfinity);
  EXPECT_EQ(q.A(0, 0), 5.0);
  EXPECT_EQ(q.lower[1], 1.0);
  EXPECT_EQ(q.binary_indices, std::vector<int>{1});
  EXPECT_EQ(q.x_lower[0], 0.25);
  EXPECT_EQ(q.x_upper[0], 0.25);
  EXPECT_EQ(q.H(0, 1), 0.5);
  EXPECT_EQ(q.H(1, 0), 0.5);
}

std::string Wrap(const std::string& middle) {
  return "NAME bad\nROWS\n N obj\n L r\nCOLUMNS\n x obj 1 r 1\n" + middle + "ENDATA\n";
}

TEST(QpsTest, RejectsWhatItDoesNotSupport) {
  const auto throws = [](const std::string& text, const std::string& message) {
    EXPECT_THAT(
        [&] {
          (void)ReadQps(text, "bad.qps");
        },
        ThrowsMessage<QpsError>(AllOf(HasSubstr("bad.qps:"), HasSubstr(message))))
        << text;
  };
  throws(Wrap("QCMATRIX r\n x x 1\n"), "section 'QCMATRIX' is not supported");
  throws(Wrap("SOS\n"), "section 'SOS' is not supported");
  throws(Wrap("BOUNDS\n LI BND x 3\n"), "bound type 'LI' is not supported");
  throws(Wrap("BOUNDS\n SC BND x 3\n"), "bound type 'SC' is not supported");
  throws("NAME bad\nOBJSENSE MAX\nROWS\n N obj\nENDATA\n", "OBJSENSE MAX is not supported");
  throws(
      "NAME bad\nROWS\n N obj\nCOLUMNS\n    M 'MARKER' 'INTORG'\n n obj 1\n"
      "    M 'MARKER' 'INTEND'\nBOUNDS\n UP BND n 5\nENDATA\n",
      "only binaries");
  throws(
      "NAME bad\nROWS\n N obj\nCOLUMNS\n    M 'MARKER' 'INTORG'\n n obj 1\n"
      "    M 'MARKER' 'INTEND'\nENDATA\n",
      "has no bounds");
  throws(Wrap("QUADOBJ\n x x 1\n x x 2\n"), "given twice");
  throws(Wrap("BOUNDS\n UP BND y 1\n"), "unknown column 'y'");
  throws(Wrap("RHS\n RHS q 1\n"), "unknown row 'q'");
  throws(Wrap("RHS\n RHS r one\n"), "'one' is not a finite number");
  throws("NAME bad\nROWS\n N obj\n", "missing ENDATA");
  // The line number points at the offending line (line 7: the QCMATRIX header).
  throws(Wrap("QCMATRIX r\n"), "bad.qps:7:");
}

TEST(QpsTest, WriterRejectsBadData) {
  Miqp q = MakeRandomMiqp(1);
  q.f[0] = std::nan("");
  EXPECT_THAT(
      [&] {
        (void)WriteQps(q);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("non-finite")));
}

}  // namespace
}  // namespace hmpc::mpc
