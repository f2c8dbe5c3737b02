// The binary hints of the hybrid MPC problem (mpc/hybrid_mpc_problem.h): from the
// guide's samples (HintFromGuide), the guide timed by a plan (TimeGuideByPlan)
// and the previous step's plan shifted (ShiftBinaryAssignment).
#include <stdexcept>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "hmpc/geometry/box.h"
#include "hmpc/mpc/closed_loop.h"
#include "hmpc/mpc/hybrid_mpc_problem.h"
#include "tests/mpc/hybrid_mpc_specs.h"

namespace hmpc::mpc {
namespace {

using test::kBox;
using test::MakeSpec;
using test::PaperStart;

// A guide around the box: (5,5,5) → (30,5,70) → (70,30,75) → (80,60,80) → (80,80,80).
std::vector<Eigen::Vector3d> Guide() {
  return {{5, 5, 5}, {30, 5, 70}, {70, 30, 75}, {80, 60, 80}, {80, 80, 80}};
}

TEST(BinaryHintsTest, HintPicksTheFaceWithTheLargestMargin) {
  const HybridMpcProblem point = BuildHybridMpcProblem(
      MakeSpec(Formulation::kAvoid, TerminalKind::kCost, false), PaperStart());
  const Eigen::VectorXi hint = HintFromGuide(point, Guide());
  ASSERT_EQ(hint.size(), point.miqp.num_binaries());
  // p_1 = (30, 5, 70): margins 10, −30, 35, −55, −30, 10: face 2 (y ≤ 40).
  // p_2 = (70, 30, 75): margins −30, 10, 10, −30, −35, 15: face 5 (z ≥ 60).
  // p_3 = (80, 60, 80): margins −40, 20, −20, 0, −40, 20: faces 1 and 5 tie → 1.
  // p_4 = (80, 80, 80): faces 1, 3, 5 tie at 20 → 1.
  const std::vector<int> expected_face = {2, 5, 1, 1};
  for (std::size_t g = 0; g < point.groups.size(); ++g) {
    int ones = 0, best = -1;
    for (int f = 0; f < 6; ++f) {
      const int v = hint[point.groups[g].faces[f].binary - point.index.delta_offset];
      EXPECT_TRUE(v == 0 || v == 1);
      if (v == 1) {
        ++ones;
        best = f;
      }
    }
    EXPECT_EQ(ones, 1);
    EXPECT_EQ(best, expected_face[g]) << "group " << g;
  }
  // A guide point inside the box has no opinion.
  std::vector<Eigen::Vector3d> through = Guide();
  through[2] = Eigen::Vector3d(50, 50, 50);
  const Eigen::VectorXi blind = HintFromGuide(point, through);
  for (int f = 0; f < 6; ++f) {
    EXPECT_EQ(blind[point.groups[1].faces[f].binary - point.index.delta_offset], -1);
  }
  // Segment-safe: k = 0 uses min(margin at p0, at p1): 10, 35, −30 on the min faces.
  const HybridMpcProblem segment =
      BuildHybridMpcProblem(MakeSpec(Formulation::kAvoid, TerminalKind::kCost, true), PaperStart());
  const Eigen::VectorXi seg = HintFromGuide(segment, Guide());
  EXPECT_EQ(seg[segment.groups[0].faces[2].binary - segment.index.delta_offset], 1);
  EXPECT_EQ(seg[segment.groups[0].faces[1].binary - segment.index.delta_offset], 0);
  EXPECT_THROW((void)HintFromGuide(point, {{0, 0, 0}}), std::invalid_argument);
}

// every_group: the point inside the box gets its best face however negative
// (box [40, 60]³, p = (50, 50, 50): every margin −10, the tie to face 0).
TEST(BinaryHintsTest, EveryGroupHintNamesAFaceInsideTheBox) {
  const HybridMpcProblem point = BuildHybridMpcProblem(
      MakeSpec(Formulation::kAvoid, TerminalKind::kCost, false), PaperStart());
  std::vector<Eigen::Vector3d> through = Guide();
  through[2] = Eigen::Vector3d(50, 50, 50);
  const Eigen::VectorXi full = HintFromGuide(point, through, /*every_group=*/true);
  EXPECT_TRUE((full.array() >= 0).all());
  EXPECT_EQ(full[point.groups[1].faces[0].binary - point.index.delta_offset], 1);
  // Elsewhere the same faces as without every_group.
  const Eigen::VectorXi partial = HintFromGuide(point, through);
  for (Eigen::Index b = 0; b < full.size(); ++b) {
    if (partial[b] >= 0) {
      EXPECT_EQ(full[b], partial[b]) << "binary " << b;
    }
  }
}

// The guide timed by a plan: each position goes to the nearest point of the
// polyline at or after the last one taken, no farther along than the plan has
// flown; a plan that lags stays near the start, none goes back, and one that
// cuts across a bend is held to its own length.
TEST(BinaryHintsTest, TimeGuideByPlanProjectsForwardNoFartherThanFlown) {
  const std::vector<Eigen::Vector3d> path = {{0, 0, 0}, {10, 0, 0}, {10, 10, 0}};
  const std::vector<Eigen::Vector3d> plan = {
      {0, 1, 0},   // beside the start
      {2, -1, 0},  // lagging: 2 m along (flown 2.83)
      {8, 1, 0},   // 8 m along the first leg
      {1, 0, 0},   // behind the last point taken: held there
      {12, 6, 0},  // on the second leg at y = 6 (16 m along; flown 28.8)
  };
  const std::vector<Eigen::Vector3d> timed = TimeGuideByPlan(path, plan);
  ASSERT_EQ(timed.size(), plan.size());
  const std::vector<Eigen::Vector3d> expected = {
      {0, 0, 0}, {2, 0, 0}, {8, 0, 0}, {8, 0, 0}, {10, 6, 0}};
  for (std::size_t k = 0; k < timed.size(); ++k) {
    EXPECT_LT((timed[k] - expected[k]).norm(), 1e-12) << "k = " << k;
  }
  // Across the bend: (3, 9) is nearest the second leg at 13 m along, but the
  // plan has flown only sqrt(90) m: the sample stays on the first leg there.
  const std::vector<Eigen::Vector3d> bend = {{0, 0, 0}, {0, 10, 0}, {10, 10, 0}};
  const std::vector<Eigen::Vector3d> cut = TimeGuideByPlan(bend, {{0, 0, 0}, {3, 9, 0}});
  EXPECT_LT((cut[1] - Eigen::Vector3d(0, std::sqrt(90.0), 0)).norm(), 1e-12);
  EXPECT_EQ(TimeGuideByPlan({{1, 2, 3}}, plan).back(), Eigen::Vector3d(1, 2, 3));
  EXPECT_THROW((void)TimeGuideByPlan({}, plan), std::invalid_argument);
}

// The paper hint, by hand for kBox = [40, 60]³: δ_f = [p on the inner side of
// face f] (0: p_x ≥ 40, 1: p_x ≤ 60, 2: p_y ≥ 40, 3: p_y ≤ 60, 4: p_z ≥ 40,
// 5: p_z ≤ 60, closed), in = all six. Step 0 is x0 = (5, 5, 5); a sample on the
// face x = 60 is on its inner side; a sample inside the box gives in = 1.
TEST(BinaryHintsTest, PaperHintFollowsTheSamples) {
  const HybridMpcProblem dut = BuildHybridMpcProblem(
      MakeSpec(Formulation::kPaper, TerminalKind::kEquality, false), PaperStart());
  ASSERT_EQ(dut.paper->model.face_binaries.size(), 1u);
  const std::array<int, 6>& face = dut.paper->model.face_binaries[0];
  const int inside = dut.paper->model.inside_binaries[0];
  const auto value = [&](const Eigen::VectorXi& hint, int k, int d) {
    return hint[dut.index.Delta(k, d) - dut.index.delta_offset];
  };
  struct HintCase {
    std::vector<Eigen::Vector3d> guide;
    std::vector<std::array<int, 7>> expected;  // per step: δ_0..δ_5, in
  };
  const std::vector<HintCase> cases = {
      {Guide(),
       {{0, 1, 0, 1, 0, 1, 0},
        {0, 1, 0, 1, 1, 0, 0},
        {1, 0, 0, 1, 1, 0, 0},
        {1, 0, 1, 1, 1, 0, 0}}},
      {{{5, 5, 5}, {60, 50, 20}, {50, 50, 50}, {80, 60, 80}, {80, 80, 80}},
       {{0, 1, 0, 1, 0, 1, 0},
        {1, 1, 1, 1, 0, 1, 0},
        {1, 1, 1, 1, 1, 1, 1},
        {1, 0, 1, 1, 1, 0, 0}}},
  };
  for (const HintCase& c : cases) {
    const Eigen::VectorXi hint = HintFromGuide(dut, c.guide);
    for (int k = 0; k < 4; ++k) {
      SCOPED_TRACE(testing::Message() << "step " << k);
      const std::array<int, 7>& e = c.expected[static_cast<std::size_t>(k)];
      for (int f = 0; f < 6; ++f) {
        EXPECT_EQ(value(hint, k, face[static_cast<std::size_t>(f)]), e[static_cast<std::size_t>(f)])
            << "face " << f;
      }
      EXPECT_EQ(value(hint, k, inside), e[6]);
    }
  }
}

TEST(BinaryHintsTest, ShiftMovesEveryBinaryOneStep) {
  const HybridMpcProblem dut = BuildHybridMpcProblem(
      MakeSpec(Formulation::kAvoid, TerminalKind::kCost, false), PaperStart());
  const int nb = dut.miqp.num_binaries();
  Eigen::VectorXi previous(nb), guide(nb);
  for (int b = 0; b < nb; ++b) {
    previous[b] = (b * 7 + 3) % 2;
    guide[b] = (b * 5 + 1) % 3 - 1;  // −1, 0, 1 patterns
  }
  const Eigen::VectorXi shifted = ShiftBinaryAssignment(dut, previous, guide);
  const int per_step = dut.index.num_deltas_per_step;
  for (int b = 0; b < nb; ++b) {
    const bool last = dut.binaries[b].step == dut.index.first_delta_step + dut.index.horizon - 1;
    EXPECT_EQ(shifted[b], last ? guide[b] : previous[b + per_step]) << "binary " << b;
  }
  // An impossible face stays 0 (segment-safe, k = 0, face 1).
  const HybridMpcProblem segment =
      BuildHybridMpcProblem(MakeSpec(Formulation::kAvoid, TerminalKind::kCost, true), PaperStart());
  const Eigen::VectorXi ones = Eigen::VectorXi::Ones(segment.miqp.num_binaries());
  const Eigen::VectorXi s = ShiftBinaryAssignment(segment, ones, ones);
  EXPECT_EQ(s[segment.groups[0].faces[1].binary - segment.index.delta_offset], 0);
  EXPECT_THROW((void)ShiftBinaryAssignment(dut, Eigen::VectorXi(3), guide), std::invalid_argument);
}

// guide+shift after the first step: the previous plan's faces one step on, and
// for the last step the guide timed by that plan, not the guide's own samples.
// A wall x in [40, 60]: the previous plan creeps along x from 5 to 25 m; the
// guide runs straight through to x = 100 and its samples are far ahead, past
// the wall. Timed by the plan, the guide at N is where the plan can be, short of
// the wall (x ≤ 40); the samples say "beyond it" (x ≥ 60).
TEST(BinaryHintsTest, GuideAndShiftTimesTheLastStepByThePreviousPlan) {
  HybridMpcSpec spec = MakeSpec(Formulation::kAvoid, TerminalKind::kCost, true);
  spec.obstacles = {geometry::Box{Eigen::Vector3d(40, -150, -150), Eigen::Vector3d(60, 150, 150)}};
  const HybridMpcProblem problem = BuildHybridMpcProblem(spec, PaperStart());
  const int N = problem.index.horizon;
  StepReport previous;
  for (int k = 0; k <= N; ++k) previous.predicted_positions.emplace_back(5.0 + 5.0 * k, 5, 5);
  previous.delta = Eigen::VectorXi::Zero(problem.num_binaries());
  for (const DisjunctionGroup& group : problem.groups) {  // x_min (face 0) at every step
    previous.delta[group.faces[0].binary - problem.index.delta_offset] = 1;
  }
  GuideSamples samples;
  samples.path_ahead = {{5, 5, 5}, {100, 5, 5}};
  for (int k = 0; k <= N; ++k) samples.positions.emplace_back(5.0 + 25.0 * k, 5, 5);

  const auto chosen = [&](const Eigen::VectorXi& hint, int step) {
    for (const DisjunctionGroup& group : problem.groups) {
      if (group.step != step) continue;
      for (int f = 0; f < 6; ++f) {
        if (hint[group.faces[f].binary - problem.index.delta_offset] == 1) return f;
      }
    }
    return -1;
  };
  const Eigen::VectorXi hint = GuideAndShiftHint(problem, samples, previous);
  for (int k = 0; k < N; ++k) EXPECT_EQ(chosen(hint, k), 0) << "step " << k;
  // The samples alone would put the last step beyond the wall.
  EXPECT_EQ(chosen(HintFromGuide(problem, samples.positions), N - 1), 1);
  // Without the path ahead (or for the paper formulation) the samples decide.
  GuideSamples untimed = samples;
  untimed.path_ahead.clear();
  EXPECT_EQ(chosen(GuideAndShiftHint(problem, untimed, previous), N - 1), 1);
}

}  // namespace
}  // namespace hmpc::mpc
