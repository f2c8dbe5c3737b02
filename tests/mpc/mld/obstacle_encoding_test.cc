#include "hmpc/mpc/mld/obstacle_encoding.h"

#include <cmath>
#include <random>

#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "hmpc/mpc/miqp/miqp.h"

namespace hmpc::mpc {
namespace {

using ::testing::AllOf;
using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// Rows mix big-Ms of O(1e4) with states of O(1e2): rounding stays far below this.
constexpr double kRowTolerance = 1e-7;

DiscreteModel R50() {
  return Discretize(BuiltinModel("r50"), 1.0);
}

const geometry::Box kWorkspace{Eigen::Vector3d::Constant(-200), Eigen::Vector3d::Constant(300)};
const geometry::Box kBox{Eigen::Vector3d::Constant(40), Eigen::Vector3d::Constant(60)};
const Eigen::VectorXd kULower = Eigen::VectorXd::Constant(4, -30.0);
const Eigen::VectorXd kUUpper = Eigen::VectorXd::Constant(4, 30.0);

// A point within the bounds; with `in_box`, its position inside `box`.
Eigen::VectorXd RandomState(const StateBounds& b, const geometry::Box* in_box, std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  Eigen::VectorXd x(b.lower.size());
  for (Eigen::Index i = 0; i < x.size(); ++i)
    x[i] = b.lower[i] + (b.upper[i] - b.lower[i]) * unit(*rng);
  if (in_box != nullptr) {
    for (int r = 0; r < 3; ++r) {
      x[r] = in_box->min_W[r] + (in_box->max_W[r] - in_box->min_W[r]) * unit(*rng);
    }
  }
  return x;
}

Eigen::VectorXd RandomInput(std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  return Eigen::VectorXd::NullaryExpr(4, [&] {
    return -30.0 + 60.0 * unit(*rng);
  });
}

// Solves the rows for z given δ: every row of the paper model involves at most
// one auxiliary, so each z_i gets an interval. Returns false if a z-free row
// fails or an interval is empty; else the intervals in *lo, *hi.
bool SolveForZ(const MldSystem& mld, const Eigen::VectorXd& x, const Eigen::VectorXd& u,
               const Eigen::VectorXd& delta, Eigen::VectorXd* lo, Eigen::VectorXd* hi) {
  const int nz = mld.num_auxiliaries();
  *lo = Eigen::VectorXd::Constant(nz, -kInfinity);
  *hi = Eigen::VectorXd::Constant(nz, kInfinity);
  const Eigen::VectorXd rhs = mld.E1 * u + mld.E4 * x + mld.E5 - mld.E2 * delta;
  for (int r = 0; r < mld.num_rows(); ++r) {
    int which = -1;
    for (int j = 0; j < nz; ++j) {
      if (mld.E3(r, j) == 0.0) continue;
      EXPECT_EQ(which, -1) << "row " << r << " has two auxiliaries";
      which = j;
    }
    if (which < 0) {
      if (rhs[r] < -kRowTolerance) return false;
      continue;
    }
    const double bound = rhs[r] / mld.E3(r, which);
    if (mld.E3(r, which) > 0) {
      (*hi)[which] = std::min((*hi)[which], bound);
    } else {
      (*lo)[which] = std::max((*lo)[which], bound);
    }
  }
  return ((*lo).array() <= (*hi).array() + kRowTolerance).all();
}

// One box: 6 face propositions (2 rows each), one AND of 6 (7 rows), and 14
// IF-THEN-ELSE (4 rows each): nδ = 7, nz = 14, 12 + 7 + 56 = 75 rows.
// Table 1 of the seed: 26, 14, 178 (see the report for why).
TEST(PaperObstacleModelTest, DimensionsForOneAndTwoBoxes) {
  const DiscreteModel model = R50();
  const StateBounds bounds = DefaultR50StateBounds(model.state_names, kWorkspace);
  const PaperObstacleModel one = BuildPaperObstacleModel(model, {kBox}, bounds, kULower, kUUpper);
  EXPECT_EQ(one.mld.num_states(), 14);
  EXPECT_EQ(one.mld.num_inputs(), 4);
  EXPECT_EQ(one.mld.num_binaries(), 7);
  EXPECT_EQ(one.mld.num_auxiliaries(), 14);
  EXPECT_EQ(one.mld.num_rows(), 75);
  EXPECT_EQ(one.mld.num_outputs(), 3);
  // x+ = z exactly: A = 0, B1 = 0, B2 = 0, B3 = I.
  EXPECT_TRUE(one.mld.A.isZero());
  EXPECT_TRUE(one.mld.B1.isZero());
  EXPECT_TRUE(one.mld.B3.isIdentity());
  // Two boxes: 12 propositions, 2 ANDs, one OR of 2 (3 rows): 15 binaries,
  // 24 + 14 + 3 + 56 = 97 rows.
  const geometry::Box second{Eigen::Vector3d(100, 0, 0), Eigen::Vector3d(120, 30, 50)};
  const PaperObstacleModel two =
      BuildPaperObstacleModel(model, {kBox, second}, bounds, kULower, kUUpper);
  EXPECT_EQ(two.mld.num_binaries(), 15);
  EXPECT_EQ(two.mld.num_auxiliaries(), 14);
  EXPECT_EQ(two.mld.num_rows(), 97);
}

// The seed's Table 1 (26 binaries, 14 auxiliaries, 178 rows) is matched
// exactly by one structure only, among "p propositions (2 rows each), one
// n-way AND per auxiliary (n + 1 rows each), 14 IF-THEN-ELSE (4 rows each)":
//   p + 14 = 26 and 2p + 14(n + 1) + 56 = 178  ⇒  p = 12, n = 6,
// i.e. every face written twice (e.g. once per coordinate frame, N E A and
// x y z, which T1 = I makes equal) and the 6-way "inside" condition repeated in
// each of the 14 IF-THEN-ELSE items, as a translator does that gives every
// item's compound condition its own binary. Built with MldBuilder, that model
// has the seed's dimensions and the same next state as ours.
TEST(PaperObstacleModelTest, SeedTableOneDimensionsFromPerItemConditions) {
  const DiscreteModel model = R50();
  const StateBounds bounds = DefaultR50StateBounds(model.state_names, kWorkspace);
  MldBuilder b(model.state_names, model.input_names, bounds.lower, bounds.upper, kULower, kUUpper);
  std::array<std::vector<int>, 2> frames;
  for (int frame = 0; frame < 2; ++frame) {
    for (const FaceHalfSpace& face : BoxFaces(kBox)) {
      Eigen::VectorXd a = Eigen::VectorXd::Zero(14);
      a.head<3>() = -face.g;
      frames[frame].push_back(b.AddProposition(
          "face" + std::to_string(frames[frame].size()) + "_" + std::to_string(frame),
          MldExpression::Affine(a, {}, face.h)));
    }
  }
  for (int i = 0; i < 14; ++i) {
    const int inside = b.AddAnd("inside_for_" + model.state_names[i], frames[i % 2]);
    const int z = b.AddIfThenElse(
        "next_" + model.state_names[i], inside, MldExpression::State(14, i),
        MldExpression::Affine(model.Ad.row(i).transpose(), model.Bd.row(i).transpose(), 0.0));
    MldExpression e;
    e.z = {{z, 1.0}};
    b.SetStateUpdate(i, e);
  }
  const MldSystem seed = b.Build();
  EXPECT_EQ(seed.num_binaries(), 26);
  EXPECT_EQ(seed.num_auxiliaries(), 14);
  EXPECT_EQ(seed.num_rows(), 178);
  const PaperObstacleModel ours = BuildPaperObstacleModel(model, {kBox}, bounds, kULower, kUUpper);
  std::mt19937 rng(41);
  for (int trial = 0; trial < 100; ++trial) {
    const Eigen::VectorXd x = RandomState(bounds, trial % 2 == 0 ? &kBox : nullptr, &rng);
    const Eigen::VectorXd u = RandomInput(&rng);
    const MldEvaluation es = b.Evaluate(x, u);
    const MldEvaluation eo = ours.builder.Evaluate(x, u);
    EXPECT_TRUE(SatisfiesRows(seed, x, u, es.delta, es.z, kRowTolerance));
    EXPECT_TRUE(NextState(seed, x, u, es.delta, es.z)
                    .isApprox(NextState(ours.mld, x, u, eo.delta, eo.z), 1e-12));
  }
}

// For random (x, u) within the bounds (a third with the position in a box):
// the MLD's next state with the logic's δ, z equals the PWA's; solving the rows
// for z leaves exactly one point for the consistent δ and nothing for any other.
TEST(PaperObstacleModelTest, MldAgreesWithPwaAndRowsDetermineDeltaAndZ) {
  const DiscreteModel model = R50();
  const StateBounds bounds = DefaultR50StateBounds(model.state_names, kWorkspace);
  const geometry::Box second{Eigen::Vector3d(100, 0, 0), Eigen::Vector3d(120, 30, 50)};
  const std::vector<geometry::Box> boxes = {kBox, second};
  const PaperObstacleModel dut = BuildPaperObstacleModel(model, boxes, bounds, kULower, kUUpper);
  const int nd = dut.mld.num_binaries();
  std::mt19937 rng(5);
  int trapped = 0;
  for (int trial = 0; trial < 300; ++trial) {
    const geometry::Box* in =
        trial % 3 == 0 ? &boxes[static_cast<std::size_t>(trial / 3 % 2)] : nullptr;
    const Eigen::VectorXd x = RandomState(bounds, in, &rng);
    const Eigen::VectorXd u = RandomInput(&rng);
    const MldEvaluation e = dut.builder.Evaluate(x, u);
    const Eigen::VectorXd pwa_next = *NextState(dut.pwa, x, u);
    const Eigen::VectorXd mld_next = NextState(dut.mld, x, u, e.delta, e.z);
    EXPECT_LE((mld_next - pwa_next).cwiseAbs().maxCoeff(), 1e-9 * (1 + pwa_next.norm()));
    trapped += e.delta[dut.trapped_binary] == 1.0;
    EXPECT_EQ(e.delta[dut.trapped_binary] == 1.0, FindRegion(dut.pwa, x, u) >= 0);
    Eigen::VectorXd lo, hi;
    ASSERT_TRUE(SolveForZ(dut.mld, x, u, e.delta, &lo, &hi));
    EXPECT_LE((hi - lo).maxCoeff(), 1e-6);
    EXPECT_LE((e.z - lo).cwiseAbs().maxCoeff(), 1e-6);
    // 2^15 assignments: sample 200 other ones, plus every single flip.
    std::uniform_int_distribution<int> bit(0, 1);
    for (int other = 0; other < 200 + nd; ++other) {
      Eigen::VectorXd d = e.delta;
      if (other < nd) {
        d[other] = 1 - d[other];
      } else {
        for (int i = 0; i < nd; ++i) d[i] = bit(rng);
      }
      if (d == e.delta) continue;
      EXPECT_FALSE(SolveForZ(dut.mld, x, u, d, &lo, &hi));
    }
  }
  EXPECT_GE(trapped, 90);
}

// Every big-M equals the extreme of its function over the corners of the
// bounds (tight), and the consistent (δ, z) satisfies every row at random
// corners and random points (valid: nothing within the bounds is cut off).
TEST(PaperObstacleModelTest, BigMsAreTightAndValid) {
  const DiscreteModel model = R50();
  const StateBounds bounds = DefaultR50StateBounds(model.state_names, kWorkspace);
  const PaperObstacleModel dut = BuildPaperObstacleModel(model, {kBox}, bounds, kULower, kUUpper);
  for (const BigMRecord& record : dut.builder.big_ms()) {
    SCOPED_TRACE(record.item);
    // Enumerate the corners over the variables the function involves.
    std::vector<std::pair<double, std::pair<double, double>>> terms;  // coef, [lo, hi]
    for (int i = 0; i < record.function.x.size(); ++i) {
      if (record.function.x[i] != 0)
        terms.push_back({record.function.x[i], {bounds.lower[i], bounds.upper[i]}});
    }
    for (int i = 0; i < record.function.u.size(); ++i) {
      if (record.function.u[i] != 0) terms.push_back({record.function.u[i], {-30.0, 30.0}});
    }
    ASSERT_LE(terms.size(), 18u);
    double extreme = record.is_max ? -kInfinity : kInfinity;
    for (long mask = 0; mask < (1L << terms.size()); ++mask) {
      double v = record.function.constant;
      for (std::size_t t = 0; t < terms.size(); ++t) {
        v += terms[t].first * (((mask >> t) & 1) ? terms[t].second.second : terms[t].second.first);
      }
      extreme = record.is_max ? std::max(extreme, v) : std::min(extreme, v);
    }
    EXPECT_NEAR(record.value, extreme, 1e-9 * (1 + std::abs(extreme)));
  }
  std::mt19937 rng(9);
  std::uniform_int_distribution<int> bit(0, 1);
  for (int trial = 0; trial < 3000; ++trial) {
    Eigen::VectorXd x = RandomState(bounds, trial % 4 == 0 ? &kBox : nullptr, &rng);
    Eigen::VectorXd u = RandomInput(&rng);
    if (trial % 2 == 0) {  // a corner (of the bounds, or of the box for the positions)
      for (int i = 0; i < 14; ++i) {
        if (i < 3 && trial % 4 == 0) {
          x[i] = bit(rng) ? kBox.max_W[i] : kBox.min_W[i];
        } else {
          x[i] = bit(rng) ? bounds.upper[i] : bounds.lower[i];
        }
      }
      for (int i = 0; i < 4; ++i) u[i] = bit(rng) ? 30.0 : -30.0;
    }
    const MldEvaluation e = dut.builder.Evaluate(x, u);
    EXPECT_TRUE(SatisfiesRows(dut.mld, x, u, e.delta, e.z, kRowTolerance)) << "trial " << trial;
  }
}

TEST(PaperObstacleModelTest, RejectsBadBoxesAndMissingBounds) {
  const DiscreteModel model = R50();
  const StateBounds bounds = DefaultR50StateBounds(model.state_names, kWorkspace);
  const geometry::Box far{Eigen::Vector3d::Constant(400), Eigen::Vector3d::Constant(500)};
  EXPECT_THAT(
      [&] {
        (void)BuildPaperObstacleModel(model, {far}, bounds, kULower, kUUpper);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("lies outside the workspace")));
  const geometry::Box flat{Eigen::Vector3d(40, 40, 40), Eigen::Vector3d(60, 40, 60)};
  EXPECT_THAT(
      [&] {
        (void)BuildPaperObstacleModel(model, {flat}, bounds, kULower, kUUpper);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("has no interior")));
  StateBounds open = bounds;
  open.upper[3] = kInfinity;  // state 'u' (forward speed) unbounded above
  EXPECT_THAT(
      [&] {
        (void)BuildPaperObstacleModel(model, {kBox}, open, kULower, kUUpper);
      },
      ThrowsMessage<std::invalid_argument>(
          AllOf(HasSubstr("IF-THEN-ELSE 'next_"), HasSubstr("state 'u'"))));
  StateBounds no_position = bounds;
  no_position.lower[1] = -kInfinity;
  EXPECT_THAT(
      [&] {
        (void)BuildPaperObstacleModel(model, {kBox}, no_position, kULower, kUUpper);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("state 'y' (a position)")));
}

// Random input sequences from x0 stay within the reachable hull.
TEST(ReachableStateBoundsTest, ContainsSimulatedTrajectories) {
  const DiscreteModel model = R50();
  Eigen::VectorXd x0 = Eigen::VectorXd::Zero(14);
  x0.head<3>() = Eigen::Vector3d(5, 5, 5);
  x0[3] = 4;
  const StateBounds dut = ReachableStateBounds(model, x0, kULower, kUUpper, 4, kWorkspace);
  std::mt19937 rng(13);
  for (int trial = 0; trial < 500; ++trial) {
    Eigen::VectorXd x = x0;
    for (int k = 0; k < 4; ++k) {
      for (int i = 3; i < 14; ++i) {  // positions are clipped to the workspace by design
        EXPECT_GE(x[i], dut.lower[i] - 1e-9);
        EXPECT_LE(x[i], dut.upper[i] + 1e-9);
      }
      x = model.Ad * x + model.Bd * RandomInput(&rng);
    }
  }
}

}  // namespace
}  // namespace hmpc::mpc
