// HybridMpcBuilder: every problem it returns equals BuildHybridMpcProblem()'s
// for the same spec and x0, whether it kept the structure of the call before
// or built whole, and it keeps the structure exactly when the fields that
// shape it are the same.

#include <cmath>
#include <functional>
#include <limits>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <gtest/gtest.h>

#include "hmpc/geometry/box.h"
#include "hmpc/mpc/flown_path.h"
#include "hmpc/mpc/hybrid_mpc_problem.h"
#include "hmpc/mpc/model.h"
#include "hmpc/mpc/state_limits.h"
#include "tests/mpc/hybrid_mpc_specs.h"
#include "tests/mpc/miqp/expect_same_miqp.h"

namespace hmpc::mpc {
namespace {

using test::MakeSpec;
using test::PaperStart;

// Every entry of a the builder writes, against b built whole.
void ExpectSameProblem(const HybridMpcProblem& a, const HybridMpcProblem& b,
                       const std::string& where) {
  SCOPED_TRACE(where);
  const DisjunctiveQp& da = a.disjunctive;
  const DisjunctiveQp& db = b.disjunctive;
  EXPECT_EQ(a.x0, b.x0);
  EXPECT_EQ(a.safety, b.safety);
  ASSERT_EQ(a.state_maps.size(), b.state_maps.size());
  for (std::size_t k = 0; k < a.state_maps.size(); ++k) {
    EXPECT_EQ(a.state_maps[k], b.state_maps[k]);
    EXPECT_EQ(a.state_offsets[k], b.state_offsets[k]);
  }
  EXPECT_EQ(da.base.H, db.base.H);
  EXPECT_EQ(da.base.f, db.base.f);
  EXPECT_EQ(da.constant, db.constant);
  EXPECT_EQ(da.base.A, db.base.A);
  EXPECT_EQ(da.base.lower, db.base.lower);
  EXPECT_EQ(da.base.upper, db.base.upper);
  EXPECT_EQ(da.base.x_lower, db.base.x_lower);
  EXPECT_EQ(da.base.x_upper, db.base.x_upper);
  EXPECT_EQ(da.face_row, db.face_row);
  EXPECT_EQ(da.face_sign, db.face_sign);
  EXPECT_EQ(da.face_upper, db.face_upper);
  EXPECT_EQ(da.face_big_m, db.face_big_m);
  EXPECT_EQ(da.continuous, db.continuous);
  EXPECT_EQ(da.binary_indices, db.binary_indices);
  EXPECT_EQ(da.num_variables, db.num_variables);
  ASSERT_EQ(da.groups.size(), db.groups.size());
  ASSERT_EQ(a.groups.size(), b.groups.size());
  for (std::size_t g = 0; g < da.groups.size(); ++g) {
    EXPECT_EQ(da.groups[g].box, db.groups[g].box);
    EXPECT_EQ(da.groups[g].step, db.groups[g].step);
    EXPECT_EQ(a.groups[g].box, b.groups[g].box);
    EXPECT_EQ(a.groups[g].step, b.groups[g].step);
    for (int f = 0; f < 6; ++f) {
      const DisjunctiveFace& fa = da.groups[g].faces[static_cast<std::size_t>(f)];
      const DisjunctiveFace& fb = db.groups[g].faces[static_cast<std::size_t>(f)];
      EXPECT_EQ(fa.binary, fb.binary);
      EXPECT_EQ(fa.first_row, fb.first_row);
      EXPECT_EQ(fa.num_rows, fb.num_rows);
      EXPECT_EQ(fa.possible, fb.possible);
      EXPECT_EQ(a.groups[g].faces[static_cast<std::size_t>(f)].impossible,
                b.groups[g].faces[static_cast<std::size_t>(f)].impossible);
    }
  }
  EXPECT_EQ(a.binary_indices, b.binary_indices);
  EXPECT_EQ(a.binary_lower, b.binary_lower);
  EXPECT_EQ(a.binary_upper, b.binary_upper);
  EXPECT_EQ(a.unreachable_groups, b.unreachable_groups);
  ASSERT_EQ(a.obstacles.size(), b.obstacles.size());
  for (std::size_t j = 0; j < a.obstacles.size(); ++j) {
    EXPECT_EQ(a.obstacles[j].min_W, b.obstacles[j].min_W);
    EXPECT_EQ(a.obstacles[j].max_W, b.obstacles[j].max_W);
  }
  EXPECT_EQ(a.miqp.num_variables(), b.miqp.num_variables());
  EXPECT_EQ(a.miqp.num_constraints(), b.miqp.num_constraints());
}

// Three boxes, the R-50's limits, path-safe with margins, a speed bound that
// leaves some boxes out of reach, and stage references: every part that a
// step writes again is in use.
HybridMpcSpec PathSafeSpec() {
  HybridMpcSpec spec = MakeSpec(Formulation::kAvoid, TerminalKind::kCost, true);
  const LinearModel model = BuiltinModel("r50");
  spec.workspace = geometry::Box{Eigen::Vector3d::Constant(-60), Eigen::Vector3d::Constant(160)};
  spec.limits = MakeStateLimits(model.state_names, model.default_limits);
  spec.obstacles = {test::kBox,
                    geometry::Box{Eigen::Vector3d(10, -20, 0), Eigen::Vector3d(20, 30, 40)},
                    geometry::Box{Eigen::Vector3d(120, 120, 0), Eigen::Vector3d(140, 150, 40)}};
  AvoidEncoding& avoid = *spec.avoid();
  avoid.safety = AvoidSafety::kFlownPath;
  avoid.path = SampleFlow(model.A, model.B, 1.0).PointMaps(3);
  avoid.path_margins.state = 0.1 * spec.limits.bound.unaryExpr([](double L) {
    return std::isfinite(L) ? L : 0.0;
  });
  avoid.path_margins.state.head(3) = Eigen::Vector3d(0.25, 0.5, 0.75);
  avoid.first_path_margins.state = 0.5 * avoid.path_margins.state;
  avoid.path_speed_bound = Eigen::Vector3d(12, 12, 6);
  return spec;
}

// x0 near PaperStart(), moved at random (positions by metres, the rest a little).
Eigen::VectorXd RandomStart(std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  Eigen::VectorXd x = PaperStart();
  for (int i = 0; i < x.size(); ++i) x[i] += (i < 3 ? 8.0 : 0.05) * unit(*rng);
  return x;
}

TEST(HybridMpcBuilderTest, EveryStepEqualsTheProblemBuiltWhole) {
  std::mt19937 rng(11);
  for (const AvoidSafety safety :
       {AvoidSafety::kSamples, AvoidSafety::kSegments, AvoidSafety::kFlownPath}) {
    for (const TerminalKind terminal : {TerminalKind::kCost, TerminalKind::kEquality}) {
      HybridMpcSpec spec = PathSafeSpec();
      spec.terminal = terminal;
      spec.avoid()->safety = safety;
      HybridMpcBuilder dut;
      for (int step = 0; step < 6; ++step) {
        const Eigen::VectorXd x0 = RandomStart(&rng);
        // What a loop moves from step to step: the references and, after
        // step 0, sample 0's margins.
        spec.x_reference = spec.x_goal;
        spec.x_reference.head(3) += Eigen::Vector3d::Constant(step);
        spec.stage_references.clear();
        if (step % 2 == 1) {
          for (int k = 0; k <= spec.horizon; ++k) {
            spec.stage_references.push_back(spec.x_goal + 0.1 * k * Eigen::VectorXd::Ones(14));
          }
        }
        if (step > 0) spec.avoid()->first_path_margins = PathMargins{Eigen::VectorXd(), true};
        const HybridMpcProblem& built = dut.Build(spec, x0);
        EXPECT_EQ(dut.reused(), step > 0);
        EXPECT_FALSE(built.disjunctive.groups.empty());
        // Path-safe, the speed bound leaves some boxes out of reach at some steps.
        if (safety == AvoidSafety::kFlownPath) {
          EXPECT_GT(built.unreachable_groups, 0);
        }
        ExpectSameProblem(built, BuildHybridMpcProblem(spec, x0, /*with_miqp=*/false),
                          std::string(safety == AvoidSafety::kFlownPath ? "path" : "chord") +
                              " step " + std::to_string(step));
      }
    }
  }
}

TEST(HybridMpcBuilderTest, KeepsTheStructureExactlyWhenItsFieldsAreTheSame) {
  struct Change {
    std::string name;
    bool structural;
    std::function<void(HybridMpcSpec*)> apply;
  };
  const std::vector<Change> changes = {
      {"horizon", true,
       [](HybridMpcSpec* s) {
         s->horizon = 5;
       }},
      {"terminal", true,
       [](HybridMpcSpec* s) {
         s->terminal = TerminalKind::kEquality;
       }},
      {"state weight", true,
       [](HybridMpcSpec* s) {
         s->weights.state = 0.9;
       }},
      {"input weight", true,
       [](HybridMpcSpec* s) {
         s->weights.input = 2.0;
       }},
      {"terminal weight", true,
       [](HybridMpcSpec* s) {
         s->weights.terminal = 1.0;
       }},
      {"input bound", true,
       [](HybridMpcSpec* s) {
         s->u_upper[2] = 20.0;
       }},
      {"a limit removed", true,
       [](HybridMpcSpec* s) {
         s->limits.bound[3] = std::numeric_limits<double>::infinity();
       }},
      {"a box more", true,
       [](HybridMpcSpec* s) {
         s->obstacles.push_back(test::kBox.Inflated(-5));
       }},
      {"safety", true,
       [](HybridMpcSpec* s) {
         s->avoid()->safety = AvoidSafety::kSegments;
       }},
      {"path points", true,
       [](HybridMpcSpec* s) {
         const LinearModel model = BuiltinModel("r50");
         s->avoid()->path = SampleFlow(model.A, model.B, 1.0).PointMaps(4);
       }},
      {"Ad", true,
       [](HybridMpcSpec* s) {
         s->model.Ad(0, 3) *= 1.01;
       }},
      {"Bd", true,
       [](HybridMpcSpec* s) {
         s->model.Bd(5, 1) *= 1.01;
       }},
      {"workspace", false,
       [](HybridMpcSpec* s) {
         s->workspace.max_W[2] = 150.0;
       }},
      {"a box moved", false,
       [](HybridMpcSpec* s) {
         s->obstacles[1].min_W += Eigen::Vector3d::Constant(2.0);
       }},
      {"a limit's value", false,
       [](HybridMpcSpec* s) {
         s->limits.bound[3] *= 0.8;
       }},
      {"goal", false,
       [](HybridMpcSpec* s) {
         s->x_goal[0] = 70.0;
       }},
      {"margins", false,
       [](HybridMpcSpec* s) {
         s->avoid()->path_margins.state *= 1.5;
       }},
      {"speed bound", false,
       [](HybridMpcSpec* s) {
         s->avoid()->path_speed_bound = Eigen::Vector3d(5, 5, 5);
       }},
  };
  for (const Change& change : changes) {
    const HybridMpcSpec before = PathSafeSpec();
    HybridMpcSpec after = before;
    change.apply(&after);
    HybridMpcBuilder dut;
    (void)dut.Build(before, PaperStart());
    const HybridMpcProblem& built = dut.Build(after, PaperStart());
    EXPECT_EQ(dut.reused(), !change.structural) << change.name;
    ExpectSameProblem(built, BuildHybridMpcProblem(after, PaperStart(), false), change.name);
  }
}

TEST(HybridMpcBuilderTest, BuildsThePaperFormulationWholeWithItsMiqp) {
  const HybridMpcSpec spec = MakeSpec(Formulation::kPaper, TerminalKind::kEquality, false);
  HybridMpcBuilder dut;
  for (int step = 0; step < 2; ++step) {
    const HybridMpcProblem& built = dut.Build(spec, PaperStart());
    EXPECT_FALSE(dut.reused());
    const HybridMpcProblem whole = BuildHybridMpcProblem(spec, PaperStart());
    EXPECT_TRUE(built.paper.has_value());
    test::ExpectSameMiqp(built.miqp, whole.miqp);
  }
}

TEST(HybridMpcBuilderTest, BuildsWholeAfterACallThatThrew) {
  const HybridMpcSpec spec = PathSafeSpec();
  HybridMpcBuilder dut;
  (void)dut.Build(spec, PaperStart());
  EXPECT_THROW((void)dut.Build(spec, Eigen::VectorXd::Zero(3)), std::invalid_argument);
  EXPECT_FALSE(dut.reused());
  HybridMpcSpec bad = spec;
  bad.horizon = 0;
  EXPECT_THROW((void)dut.Build(bad, PaperStart()), std::invalid_argument);
  const Eigen::VectorXd x0 = PaperStart() + 0.01 * Eigen::VectorXd::Ones(14);
  const HybridMpcProblem& built = dut.Build(spec, x0);
  EXPECT_FALSE(dut.reused());
  ExpectSameProblem(built, BuildHybridMpcProblem(spec, x0, false), "after the throws");
  (void)dut.Build(spec, PaperStart());
  EXPECT_TRUE(dut.reused());
}

}  // namespace
}  // namespace hmpc::mpc
