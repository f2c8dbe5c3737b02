#include "hmpc/mpc/hybrid_mpc_problem.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <random>
#include <sstream>
#include <string>

#include <Eigen/Cholesky>
#include <gmock/gmock.h>
#include <gtest/gtest.h>

#include "tests/mpc/hybrid_mpc_specs.h"

namespace hmpc::mpc {
namespace {

using ::testing::HasSubstr;
using ::testing::ThrowsMessage;

// J sums squares of O(1e2..1e4)-sized numbers; compare relative to its size.
constexpr double kRelativeTolerance = 1e-10;
constexpr double kRowTolerance = 1e-6;  // rows hold big-Ms of O(1e4)

using test::kBox;
using test::MakeSpec;
using test::PaperStart;

struct Point {
  std::vector<Eigen::VectorXd> u, delta, z;  // per step of the variables
};

Eigen::VectorXd Assemble(const HybridMpcProblem& p, const Point& point) {
  const HybridMpcIndex& ix = p.index;
  Eigen::VectorXd w = Eigen::VectorXd::Zero(ix.num_variables);
  for (int k = 0; k < ix.horizon; ++k) {
    for (int i = 0; i < ix.num_inputs; ++i) w[ix.Input(k, i)] = point.u[k][i];
    for (int d = 0; d < ix.num_deltas_per_step; ++d) {
      w[ix.Delta(k + ix.first_delta_step, d)] = point.delta[k][d];
    }
    for (int a = 0; a < ix.num_aux_per_step; ++a) w[ix.Aux(k, a)] = point.z[k][a];
  }
  return w;
}

Point RandomPoint(const HybridMpcProblem& p, double u_scale, std::mt19937* rng) {
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  std::bernoulli_distribution bit(0.5);
  Point point;
  for (int k = 0; k < p.index.horizon; ++k) {
    point.u.push_back(Eigen::VectorXd::NullaryExpr(p.index.num_inputs, [&] {
      return u_scale * unit(*rng);
    }));
    point.delta.push_back(Eigen::VectorXd::NullaryExpr(p.index.num_deltas_per_step, [&] {
      return bit(*rng) ? 1.0 : 0.0;
    }));
    point.z.push_back(Eigen::VectorXd::NullaryExpr(p.index.num_aux_per_step, [&] {
      return 100.0 * unit(*rng);
    }));
  }
  return point;
}

// The trajectory by direct simulation: avoid (and paper without the trap) with
// Ad, Bd; paper with the MLD equation for the given (not necessarily consistent) δ, z.
std::vector<Eigen::VectorXd> Simulate(const HybridMpcSpec& spec, const HybridMpcProblem& p,
                                      const Eigen::VectorXd& x0, const Point& point) {
  std::vector<Eigen::VectorXd> x = {x0};
  for (int k = 0; k < spec.horizon; ++k) {
    if (p.paper && !p.paper->trap_eliminated) {
      x.push_back(NextState(p.paper->model.mld, x.back(), point.u[k], point.delta[k], point.z[k]));
    } else {
      x.push_back(spec.model.Ad * x.back() + spec.model.Bd * point.u[k]);
    }
  }
  return x;
}

// J of DESIGN.md, written out term by term; without the trap z_k is x_{k+1}.
double DirectJ(const HybridMpcSpec& spec, const HybridMpcProblem& p,
               const std::vector<Eigen::VectorXd>& x, const Point& point) {
  const HybridMpcWeights& w = spec.weights;
  double j = 0.0;
  for (int k = 0; k < spec.horizon; ++k) {
    j += w.state * (x[k] - spec.x_goal).squaredNorm() + w.input * point.u[k].squaredNorm();
    if (const PaperEncoding* paper = spec.paper()) {
      const Eigen::VectorXd& z = p.paper->trap_eliminated ? x[k + 1] : point.z[k];
      j += paper->delta_weight * (point.delta[k] - p.paper->delta_goal).squaredNorm() +
           paper->aux_weight * (z - p.paper->aux_goal).squaredNorm();
    }
  }
  if (spec.terminal == TerminalKind::kCost) {
    j += w.terminal * (x[spec.horizon] - spec.x_goal).squaredNorm();
  }
  return j;
}

struct Case {
  Formulation formulation;
  TerminalKind terminal;
  bool segment_safe;
  bool eliminate_trap = true;  // paper with terminal equality: false keeps the MLD's z
};

HybridMpcSpec MakeSpec(const Case& c) {
  HybridMpcSpec spec = MakeSpec(c.formulation, c.terminal, c.segment_safe);
  if (PaperEncoding* paper = spec.paper()) paper->eliminate_trap = c.eliminate_trap;
  return spec;
}

std::string Describe(const Case& c) {
  std::ostringstream out;
  out << "paper " << (c.formulation == Formulation::kPaper) << " equality "
      << (c.terminal == TerminalKind::kEquality) << " segment_safe " << c.segment_safe
      << " eliminate_trap " << c.eliminate_trap;
  return out.str();
}

const std::vector<Case> kCases = {
    {Formulation::kPaper, TerminalKind::kEquality, false},
    {Formulation::kPaper, TerminalKind::kEquality, false, false},
    {Formulation::kPaper, TerminalKind::kCost, false},
    {Formulation::kAvoid, TerminalKind::kEquality, false},
    {Formulation::kAvoid, TerminalKind::kCost, false},
    {Formulation::kAvoid, TerminalKind::kEquality, true},
    {Formulation::kAvoid, TerminalKind::kCost, true},
};

TEST(HybridMpcProblemTest, ObjectiveEqualsSimulatedJAtRandomPoints) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(Describe(c));
    const HybridMpcSpec spec = MakeSpec(c);
    const HybridMpcProblem dut = BuildHybridMpcProblem(spec, PaperStart());
    std::mt19937 rng(17);
    for (int trial = 0; trial < 20; ++trial) {
      const Point point = RandomPoint(dut, 30.0, &rng);
      const Eigen::VectorXd w = Assemble(dut, point);
      const std::vector<Eigen::VectorXd> x = Simulate(spec, dut, PaperStart(), point);
      const double expected = DirectJ(spec, dut, x, point);
      EXPECT_NEAR(dut.miqp.Objective(w), expected, kRelativeTolerance * (1 + std::abs(expected)));
      for (int k = 0; k <= spec.horizon; ++k) {
        EXPECT_TRUE(dut.PredictedState(k, w).isApprox(x[k], 1e-12)) << "k = " << k;
      }
    }
  }
}

// x_reference moves the cost's target and nothing else: the rows (the terminal
// equality pins x_N = x_goal), H and the bounds are those of the goal's problem,
// and the objective is J with x_ref in place of x_f.
TEST(HybridMpcProblemTest, ReferenceMovesTheCostNotTheTerminalEquality) {
  for (const Case& c : kCases) {
    SCOPED_TRACE(Describe(c));
    const HybridMpcSpec spec = MakeSpec(c);
    HybridMpcSpec moved = spec;
    moved.x_reference = spec.x_goal;
    moved.x_reference.head<3>() = Eigen::Vector3d(20, 70, 30);
    const HybridMpcProblem goal = BuildHybridMpcProblem(spec, PaperStart());
    const HybridMpcProblem dut = BuildHybridMpcProblem(moved, PaperStart());
    EXPECT_TRUE(dut.miqp.A.isApprox(goal.miqp.A));
    EXPECT_EQ(dut.miqp.lower, goal.miqp.lower);
    EXPECT_EQ(dut.miqp.upper, goal.miqp.upper);
    EXPECT_TRUE(dut.miqp.H.isApprox(goal.miqp.H));
    EXPECT_FALSE(dut.miqp.f.isApprox(goal.miqp.f));
    HybridMpcSpec as_goal = spec;  // J toward x_ref, computed directly
    as_goal.x_goal = moved.x_reference;
    std::mt19937 rng(5);
    for (int trial = 0; trial < 10; ++trial) {
      const Point point = RandomPoint(dut, 30.0, &rng);
      const Eigen::VectorXd w = Assemble(dut, point);
      const std::vector<Eigen::VectorXd> x = Simulate(spec, dut, PaperStart(), point);
      const double expected = DirectJ(as_goal, dut, x, point);
      EXPECT_NEAR(dut.miqp.Objective(w), expected, kRelativeTolerance * (1 + std::abs(expected)));
    }
  }
  HybridMpcSpec bad = MakeSpec(Formulation::kAvoid, TerminalKind::kCost, false);
  bad.x_reference = Eigen::VectorXd::Zero(3);
  EXPECT_THROW((void)BuildHybridMpcProblem(bad, PaperStart()), std::invalid_argument);
}

// δ_f, z_f are the logic at (x_f, 0): the goal is outside the box, so the
// in-box indicator is 0 and z_f = Ad x_f.
TEST(HybridMpcProblemTest, PaperTargetValuesFollowTheLogic) {
  const HybridMpcSpec spec = MakeSpec(Formulation::kPaper, TerminalKind::kEquality, false);
  const HybridMpcProblem dut = BuildHybridMpcProblem(spec, PaperStart());
  EXPECT_EQ(dut.paper->delta_goal[dut.paper->model.inside_binaries[0]], 0.0);
  EXPECT_TRUE(dut.paper->aux_goal.isApprox(spec.model.Ad * spec.x_goal, 1e-14));
  // Goal (80, 80, 80) is beyond the max faces: "inner side of x_max" is false.
  EXPECT_EQ(dut.paper->delta_goal[dut.paper->model.face_binaries[0][0]], 1.0);  // x ≥ 40
  EXPECT_EQ(dut.paper->delta_goal[dut.paper->model.face_binaries[0][1]], 0.0);  // x ≤ 60
}

// The true (PWA) trajectory with its consistent δ, z satisfies every row of the
// paper MIQP, from outside the box and from inside it (trapped: x_k = x0).
// The big-Ms come from ReachableStateBounds() (no state-bound rows needed).
TEST(HybridMpcProblemTest, PaperPwaTrajectorySatisfiesTheRows) {
  HybridMpcSpec spec = MakeSpec(Formulation::kPaper, TerminalKind::kCost, false);
  spec.paper()->enforce_state_bounds = false;
  std::mt19937 rng(23);
  for (const bool trapped : {false, true}) {
    Eigen::VectorXd x0 = PaperStart();
    if (trapped) x0.head<3>() = Eigen::Vector3d(50, 45, 58);
    spec.paper()->state_bounds = ReachableStateBounds(spec.model, x0, spec.u_lower, spec.u_upper,
                                                      spec.horizon, spec.workspace);
    const HybridMpcProblem dut = BuildHybridMpcProblem(spec, x0);
    EXPECT_EQ(dut.miqp.num_constraints(), 12 + 4 * 75);  // workspace and MLD rows only
    for (int trial = 0; trial < 20; ++trial) {
      Point point = RandomPoint(dut, 0.05, &rng);  // small: p stays in the workspace
      Eigen::VectorXd x = x0;
      for (int k = 0; k < spec.horizon; ++k) {
        const MldEvaluation e = dut.paper->model.builder.Evaluate(x, point.u[k]);
        point.delta[k] = e.delta;
        point.z[k] = e.z;
        x = *NextState(dut.paper->model.pwa, x, point.u[k]);
      }
      const Eigen::VectorXd w = Assemble(dut, point);
      const Eigen::VectorXd ax = dut.miqp.A * w;
      for (int r = 0; r < dut.miqp.num_constraints(); ++r) {
        EXPECT_GE(ax[r], dut.miqp.lower[r] - kRowTolerance) << dut.miqp.row_names[r];
        EXPECT_LE(ax[r], dut.miqp.upper[r] + kRowTolerance) << dut.miqp.row_names[r];
      }
      if (trapped) {
        EXPECT_TRUE(dut.PredictedState(spec.horizon, w).isApprox(x0, 1e-12));
      }
      EXPECT_TRUE(dut.PredictedState(spec.horizon, w).isApprox(x, 1e-9));
    }
  }
}

// An oracle for the solvers: the seed's step-0 problem (paper_box.yaml) is
// feasible. The minimum-norm input sequence that reaches x_f in 4 steps with the
// free dynamics has max |u| ≈ 1.64 (DESIGN.md, seed note 1: 1.358 is the smallest
// max-norm), its positions stay in the workspace and never enter the box, so
// with the consistent δ, z it satisfies every row.
TEST(HybridMpcProblemTest, PaperBoxStepZeroHasAFeasiblePoint) {
  HybridMpcSpec spec = MakeSpec(Formulation::kPaper, TerminalKind::kEquality, false);
  spec.weights = HybridMpcWeights{};
  spec.encoding = PaperEncoding{};
  spec.paper()->state_bounds = ReachableStateBounds(spec.model, PaperStart(), spec.u_lower,
                                                    spec.u_upper, spec.horizon, spec.workspace);
  spec.paper()->enforce_state_bounds = false;
  const HybridMpcProblem dut = BuildHybridMpcProblem(spec, PaperStart());
  const int N = spec.horizon;
  Eigen::MatrixXd G(14, 4 * N);
  Eigen::MatrixXd power = Eigen::MatrixXd::Identity(14, 14);
  for (int k = N - 1; k >= 0; --k) {
    G.middleCols(4 * k, 4) = power * spec.model.Bd;
    power = spec.model.Ad * power;
  }
  const Eigen::VectorXd U =
      G.transpose() * (G * G.transpose()).ldlt().solve(spec.x_goal - power * PaperStart());
  EXPECT_LT(U.cwiseAbs().maxCoeff(), 30.0);
  Point point;
  Eigen::VectorXd x = PaperStart();
  for (int k = 0; k < N; ++k) {
    point.u.push_back(U.segment(4 * k, 4));
    const MldEvaluation e = dut.paper->model.builder.Evaluate(x, point.u[k]);
    EXPECT_EQ(e.delta[dut.paper->model.trapped_binary], 0.0);
    point.delta.push_back(e.delta);
    point.z.push_back(e.z);
    x = *NextState(dut.paper->model.pwa, x, point.u[k]);
  }
  EXPECT_TRUE(x.isApprox(spec.x_goal, 1e-9));
  const Eigen::VectorXd w = Assemble(dut, point);
  EXPECT_TRUE((w.array() >= dut.miqp.x_lower.array()).all());
  EXPECT_TRUE((w.array() <= dut.miqp.x_upper.array()).all());
  const Eigen::VectorXd ax = dut.miqp.A * w;
  for (int r = 0; r < dut.miqp.num_constraints(); ++r) {
    EXPECT_GE(ax[r], dut.miqp.lower[r] - kRowTolerance) << dut.miqp.row_names[r];
    EXPECT_LE(ax[r], dut.miqp.upper[r] + kRowTolerance) << dut.miqp.row_names[r];
  }
  // Its cost, an upper bound on the optimum (x_N = x_f: no terminal term).
  const double J = dut.miqp.Objective(w);
  EXPECT_NEAR(J, DirectJ(spec, dut, Simulate(spec, dut, PaperStart(), point), point),
              kRelativeTolerance * J);
}

// With DefaultR50StateBounds() the state-bound rows hold exactly when the
// simulated states are within the bounds.
TEST(HybridMpcProblemTest, StateBoundRowsAgreeWithTheSimulation) {
  const HybridMpcSpec spec = MakeSpec(Formulation::kPaper, TerminalKind::kCost, false);
  const HybridMpcProblem dut = BuildHybridMpcProblem(spec, PaperStart());
  std::mt19937 rng(31);
  int held = 0, broken = 0;
  for (int trial = 0; trial < 50; ++trial) {
    const Point point = RandomPoint(dut, 0.05, &rng);
    const Eigen::VectorXd w = Assemble(dut, point);
    const std::vector<Eigen::VectorXd> x = Simulate(spec, dut, PaperStart(), point);
    const Eigen::VectorXd ax = dut.miqp.A * w;
    for (int r = 0; r < dut.miqp.num_constraints(); ++r) {
      const std::string& name = dut.miqp.row_names[r];
      if (name.rfind("xb", 0) != 0) continue;
      const int k = name[2] - '0';
      int i = 0;
      while (spec.model.state_names[i] != name.substr(4)) ++i;
      const StateBounds& bounds = spec.paper()->state_bounds;
      const bool in = bounds.lower[i] <= x[k][i] && x[k][i] <= bounds.upper[i];
      (in ? held : broken)++;
      EXPECT_EQ(ax[r] >= dut.miqp.lower[r] - 1e-9 && ax[r] <= dut.miqp.upper[r] + 1e-9, in) << name;
    }
  }
  EXPECT_GT(held, 100);
  EXPECT_GT(broken, 10);
}

// Rows of the avoid MIQP against direct checks on the simulated trajectory.
TEST(HybridMpcProblemTest, AvoidRowsAgreeWithDirectChecks) {
  for (const bool segment_safe : {false, true}) {
    SCOPED_TRACE(segment_safe ? "segment safe" : "point");
    HybridMpcSpec spec = MakeSpec(Formulation::kAvoid, TerminalKind::kEquality, segment_safe);
    spec.workspace = geometry::Box{Eigen::Vector3d::Constant(-60), Eigen::Vector3d::Constant(160)};
    const HybridMpcProblem dut = BuildHybridMpcProblem(spec, PaperStart());
    std::mt19937 rng(29);
    int inside = 0, outside = 0;
    for (int trial = 0; trial < 200; ++trial) {
      const Point point = RandomPoint(dut, 1.0, &rng);
      const Eigen::VectorXd w = Assemble(dut, point);
      const std::vector<Eigen::VectorXd> x = Simulate(spec, dut, PaperStart(), point);
      const Eigen::VectorXd ax = dut.miqp.A * w;
      const auto holds = [&](int r) {
        return ax[r] >= dut.miqp.lower[r] - kRowTolerance &&
               ax[r] <= dut.miqp.upper[r] + kRowTolerance;
      };
      // Workspace rows come first: 3 per step k = 1..N.
      for (int k = 1; k <= spec.horizon; ++k) {
        for (int a = 0; a < 3; ++a) {
          const double p = x[k][a];
          const bool in = spec.workspace.min_W[a] <= p && p <= spec.workspace.max_W[a];
          (in ? inside : outside)++;
          EXPECT_EQ(holds(3 * (k - 1) + a), in) << "k " << k << " axis " << a;
        }
      }
      // Terminal rows: A w − rhs = x_N − x_goal.
      for (int i = 0; i < 14; ++i) {
        const int r = 3 * spec.horizon + i;
        EXPECT_NEAR(ax[r] - dut.miqp.upper[r], x[spec.horizon][i] - spec.x_goal[i], 1e-8);
      }
      for (const DisjunctionGroup& g : dut.groups) {
        const std::array<FaceHalfSpace, 6> faces = BoxFaces(spec.obstacles[g.box]);
        double sum = 0.0;
        for (int f = 0; f < 6; ++f) {
          const DisjunctionFace& face = g.faces[f];
          const double delta = w[face.binary];
          sum += delta;
          std::vector<int> ends = {g.step};
          if (segment_safe) ends.push_back(g.step + 1);
          ASSERT_EQ(face.half_spaces.size(), ends.size());
          std::size_t row = 0;
          for (std::size_t e = 0; e < ends.size(); ++e) {
            const Eigen::Vector3d p = x[ends[e]].head<3>();
            const double violation = faces[f].g.dot(p) - faces[f].h;
            // The half-space over w is the face at that point.
            EXPECT_NEAR(face.half_spaces[e].Value(w) - face.half_spaces[e].h, violation, 1e-8);
            if (ends[e] == 0) {
              EXPECT_EQ(face.impossible, violation > 0);
              continue;
            }
            if (face.impossible) continue;  // fixed at 0, no rows
            const int r = face.big_m_rows[row++];
            const bool in_workspace = spec.workspace.Contains(p);
            if (delta == 1.0) {
              EXPECT_EQ(holds(r), violation <= kRowTolerance) << dut.miqp.row_names[r];
            } else if (in_workspace) {
              EXPECT_TRUE(holds(r)) << "valid big-M: " << dut.miqp.row_names[r];
            }
          }
          EXPECT_EQ(row, face.big_m_rows.size());
        }
        EXPECT_EQ(holds(g.at_least_one_row), sum >= 1.0);
      }
    }
    EXPECT_GT(inside, 100);
    EXPECT_GT(outside, 100);
  }
}

// The row of `name` in the MIQP, or -1.
int RowNamed(const HybridMpcProblem& p, const std::string& name) {
  const auto it = std::find(p.miqp.row_names.begin(), p.miqp.row_names.end(), name);
  return it == p.miqp.row_names.end() ? -1 : static_cast<int>(it - p.miqp.row_names.begin());
}

StateLimits R50Limits() {
  const LinearModel model = BuiltinModel("r50");
  return MakeStateLimits(model.state_names, model.default_limits);
}

// |x_k,s| ≤ L_s on x_1..x_N in both formulations: the row of (k, s) holds
// exactly when the simulated state does.
TEST(HybridMpcProblemTest, LimitRowsAgreeWithTheSimulation) {
  for (const Formulation formulation : {Formulation::kAvoid, Formulation::kPaper}) {
    SCOPED_TRACE(formulation == Formulation::kAvoid ? "avoid" : "paper");
    HybridMpcSpec spec = MakeSpec(formulation, TerminalKind::kCost, false);
    spec.limits = R50Limits();
    const HybridMpcProblem dut = BuildHybridMpcProblem(spec, PaperStart());
    ASSERT_TRUE(formulation == Formulation::kAvoid || !dut.paper->trap_eliminated);
    std::mt19937 rng(31);
    int held = 0, broken = 0;
    for (int trial = 0; trial < 100; ++trial) {
      Point point = RandomPoint(dut, 0.02, &rng);
      if (formulation == Formulation::kPaper) {  // consistent δ, z: the MLD's own logic
        Eigen::VectorXd x = PaperStart();
        for (int k = 0; k < spec.horizon; ++k) {
          const MldEvaluation e = dut.paper->model.builder.Evaluate(x, point.u[k]);
          point.delta[k] = e.delta;
          point.z[k] = e.z;
          x = e.z;
        }
      }
      const Eigen::VectorXd w = Assemble(dut, point);
      const std::vector<Eigen::VectorXd> x = Simulate(spec, dut, PaperStart(), point);
      const Eigen::VectorXd ax = dut.miqp.A * w;
      for (int k = 1; k <= spec.horizon; ++k) {
        for (int i = 0; i < 14; ++i) {
          const int r = RowNamed(dut, "lim" + std::to_string(k) + "_" + spec.model.state_names[i]);
          ASSERT_EQ(r >= 0, spec.limits.IsLimited(i)) << "k " << k << " state " << i;
          if (r < 0) continue;
          EXPECT_NEAR(dut.miqp.upper[r], spec.limits.bound[i] - (x[k][i] - ax[r]), 1e-7);
          const bool in = std::abs(x[k][i]) <= spec.limits.bound[i];
          (in ? held : broken)++;
          EXPECT_EQ(ax[r] >= dut.miqp.lower[r] - 1e-9 && ax[r] <= dut.miqp.upper[r] + 1e-9, in);
        }
      }
    }
    EXPECT_GT(held, 100);
    EXPECT_GT(broken, 100);
  }
}

// path_safe: the rows at the q + 1 points of every sample are the flown path's
// states there (by the continuous model, independently of the MIQP's maps),
// on the safe side by the margin; a point shared by two samples takes the
// larger margin, and sample 0 takes first_path_margins.
TEST(HybridMpcProblemTest, PathSafeRowsAreTheFlownPathAtThePoints) {
  const LinearModel model = BuiltinModel("r50");
  const SampleFlow flow(model.A, model.B, 1.0);
  const int q = 3;
  HybridMpcSpec spec = MakeSpec(Formulation::kAvoid, TerminalKind::kCost, true);
  spec.workspace = geometry::Box{Eigen::Vector3d::Constant(-60), Eigen::Vector3d::Constant(160)};
  spec.limits = R50Limits();
  AvoidEncoding& avoid = *spec.avoid();
  avoid.safety = AvoidSafety::kFlownPath;
  avoid.path = flow.PointMaps(q);
  avoid.path_margins.state = 0.1 * spec.limits.bound.unaryExpr([](double L) {
    return std::isfinite(L) ? L : 0.0;
  });
  avoid.path_margins.state.head(3) = Eigen::Vector3d(0.25, 0.5, 0.75);
  avoid.first_path_margins.state = 0.5 * avoid.path_margins.state;
  const HybridMpcProblem dut = BuildHybridMpcProblem(spec, PaperStart());
  EXPECT_TRUE(dut.on_flown_path());
  EXPECT_TRUE(dut.on_segments());
  std::mt19937 rng(37);
  for (int trial = 0; trial < 20; ++trial) {
    const Point point = RandomPoint(dut, 0.02, &rng);
    const Eigen::VectorXd w = Assemble(dut, point);
    const Eigen::VectorXd ax = dut.miqp.A * w;
    // The flown path's points, sample by sample.
    std::vector<std::vector<Eigen::VectorXd>> at(spec.horizon);
    Eigen::VectorXd x = PaperStart();
    for (int k = 0; k < spec.horizon; ++k) {
      for (int i = 0; i <= q; ++i) at[k].push_back(flow.State(x, point.u[k], i / double(q)));
      x = at[k].back();
    }
    const auto margin = [&](int k) -> const Eigen::VectorXd& {
      return k == 0 ? avoid.first_path_margins.state : avoid.path_margins.state;
    };
    for (int k = 0; k < spec.horizon; ++k) {
      for (int i = 1; i <= q; ++i) {
        const std::string tag =
            i < q ? std::to_string(k) + "." + std::to_string(i) : std::to_string(k + 1);
        const Eigen::VectorXd m =
            i < q || k + 1 == spec.horizon ? margin(k) : margin(k).cwiseMax(margin(k + 1));
        for (int s = 0; s < 14; ++s) {
          if (!spec.limits.IsLimited(s)) continue;
          const int r = RowNamed(dut, "lim" + tag + "_" + spec.model.state_names[s]);
          ASSERT_GE(r, 0) << tag;
          EXPECT_NEAR(dut.miqp.upper[r] - ax[r], spec.limits.bound[s] - m[s] - at[k][i][s],
                      1e-7 * (1.0 + std::abs(at[k][i][s])));
          EXPECT_NEAR(ax[r] - dut.miqp.lower[r], at[k][i][s] + spec.limits.bound[s] - m[s],
                      1e-7 * (1.0 + std::abs(at[k][i][s])));
        }
        for (int a = 0; a < 3; ++a) {
          const int r = RowNamed(dut, std::string("ws") + tag + "_" + "xyz"[a]);
          ASSERT_GE(r, 0) << tag;
          EXPECT_NEAR(dut.miqp.upper[r] - ax[r], spec.workspace.max_W[a] - m[a] - at[k][i][a],
                      1e-7 * (1.0 + std::abs(at[k][i][a])));
        }
      }
    }
    for (const DisjunctionGroup& g : dut.groups) {
      const std::array<FaceHalfSpace, 6> faces = BoxFaces(spec.obstacles[g.box]);
      for (int f = 0; f < 6; ++f) {
        const DisjunctionFace& face = g.faces[f];
        ASSERT_EQ(face.half_spaces.size(), static_cast<std::size_t>(q + 1));
        const int axis = f / 2;
        for (int e = 0; e <= q; ++e) {
          const Eigen::Vector3d p = at[g.step][e].head<3>();
          // g·p − (h − m): the face's side at the point, the margin kept.
          EXPECT_NEAR(face.half_spaces[e].Value(w) - face.half_spaces[e].h,
                      faces[f].g.dot(p) - faces[f].h + margin(g.step)[axis], 1e-7);
        }
      }
    }
  }
}

// Stage references replace the target stage by stage: Objective(w) is J with
// x_f,k at stage k and x_f,N in the terminal term.
TEST(HybridMpcProblemTest, StageReferencesReplaceTheTargetStageByStage) {
  HybridMpcSpec spec = MakeSpec(Formulation::kAvoid, TerminalKind::kCost, true);
  std::mt19937 rng(41);
  std::uniform_real_distribution<double> unit(-1.0, 1.0);
  for (int k = 0; k <= spec.horizon; ++k) {
    spec.stage_references.push_back(Eigen::VectorXd::NullaryExpr(14, [&] {
      return 50.0 * unit(rng);
    }));
  }
  const HybridMpcProblem dut = BuildHybridMpcProblem(spec, PaperStart());
  for (int trial = 0; trial < 20; ++trial) {
    const Point point = RandomPoint(dut, 1.0, &rng);
    const std::vector<Eigen::VectorXd> x = Simulate(spec, dut, PaperStart(), point);
    double j = 0.0;
    for (int k = 0; k < spec.horizon; ++k) {
      j += spec.weights.state * (x[k] - spec.stage_references[k]).squaredNorm() +
           spec.weights.input * point.u[k].squaredNorm();
    }
    j += spec.weights.terminal * (x[spec.horizon] - spec.stage_references.back()).squaredNorm();
    EXPECT_NEAR(dut.miqp.Objective(Assemble(dut, point)), j, kRelativeTolerance * j);
  }
  spec.stage_references.pop_back();
  EXPECT_THAT(
      [&] {
        (void)BuildHybridMpcProblem(spec, PaperStart());
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("stage_references")));
}

// Sizes for the seed's setup (N = 4, one box, nu = 4).
TEST(HybridMpcProblemTest, Dimensions) {
  const HybridMpcProblem point = BuildHybridMpcProblem(
      MakeSpec(Formulation::kAvoid, TerminalKind::kCost, false), PaperStart());
  EXPECT_EQ(point.miqp.num_variables(), 16 + 24);
  EXPECT_EQ(point.miqp.num_binaries(), 24);
  EXPECT_EQ(point.miqp.num_constraints(), 12 + 4 * 7);
  EXPECT_EQ(point.groups.size(), 4u);
  EXPECT_EQ(point.groups[0].step, 1);
  // Segment-safe: at k = 0 the faces p0 = (5, 5, 5) violates (the max faces)
  // are impossible; the others need only their row on p_1.
  const HybridMpcProblem segment =
      BuildHybridMpcProblem(MakeSpec(Formulation::kAvoid, TerminalKind::kCost, true), PaperStart());
  EXPECT_EQ(segment.groups[0].step, 0);
  for (int f = 0; f < 6; ++f) {
    const DisjunctionFace& face = segment.groups[0].faces[f];
    EXPECT_EQ(face.impossible, f % 2 == 1);
    EXPECT_EQ(segment.miqp.x_upper[face.binary], f % 2 == 1 ? 0.0 : 1.0);
    EXPECT_EQ(face.big_m_rows.size(), f % 2 == 1 ? 0u : 1u);
    EXPECT_EQ(face.half_spaces.size(), 2u);
  }
  EXPECT_EQ(segment.miqp.num_constraints(), 12 + (3 + 1) + 3 * (12 + 1));
  // Paper, terminal equality, the seed's MLD as it is: U 16, Δ 4·7, Z 4·14; rows:
  // 12 workspace, 14 goal, 4·75 MLD, and the 11 non-position state bounds at k = 1..3.
  HybridMpcSpec seed_mld = MakeSpec(Formulation::kPaper, TerminalKind::kEquality, false);
  seed_mld.paper()->eliminate_trap = false;
  const HybridMpcProblem paper = BuildHybridMpcProblem(seed_mld, PaperStart());
  EXPECT_FALSE(paper.paper->trap_eliminated);
  EXPECT_EQ(paper.miqp.num_variables(), 16 + 28 + 56);
  EXPECT_EQ(paper.miqp.num_binaries(), 28);
  EXPECT_EQ(paper.miqp.num_constraints(), 12 + 14 + 300 + 33);
  EXPECT_NO_THROW(CheckShapes(paper.miqp));
  EXPECT_EQ(FindDataError(paper.miqp), std::nullopt);
  // The trap eliminated (the default): no Z; of the MLD rows only those of
  // k = 1..3 that the bounds do not imply: 12 face propositions and Σ_f δ_f ≤ 5
  // (in = 0) each; in_j ≤ δ_{j,f} and all of step 0 go.
  const HybridMpcProblem reduced = BuildHybridMpcProblem(
      MakeSpec(Formulation::kPaper, TerminalKind::kEquality, false), PaperStart());
  EXPECT_TRUE(reduced.paper->trap_eliminated);
  EXPECT_EQ(reduced.index.num_aux_per_step, 0);
  EXPECT_EQ(reduced.miqp.num_variables(), 16 + 28);
  EXPECT_EQ(reduced.miqp.num_binaries(), 28);
  EXPECT_EQ(reduced.miqp.num_constraints(), 12 + 14 + 3 * 13 + 33);
  for (int k = 0; k < 4; ++k) {
    const int in = reduced.index.Delta(k, reduced.paper->model.trapped_binary);
    EXPECT_EQ(reduced.miqp.x_upper[in], 0.0) << "k = " << k;
  }
  EXPECT_EQ(FindDataError(reduced.miqp), std::nullopt);
}

TEST(HybridMpcProblemTest, RejectsBadSpecs) {
  HybridMpcSpec no_bounds = MakeSpec(Formulation::kPaper, TerminalKind::kEquality, false);
  no_bounds.paper()->state_bounds = StateBounds{};
  EXPECT_THAT(
      [&] {
        (void)BuildHybridMpcProblem(no_bounds, PaperStart());
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("state_bounds")));
  HybridMpcSpec short_horizon = MakeSpec(Formulation::kAvoid, TerminalKind::kCost, true);
  short_horizon.horizon = 0;
  EXPECT_THAT(
      [&] {
        (void)BuildHybridMpcProblem(short_horizon, PaperStart());
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("horizon = 0")));
  HybridMpcSpec far = MakeSpec(Formulation::kAvoid, TerminalKind::kCost, true);
  far.obstacles.push_back(
      geometry::Box{Eigen::Vector3d::Constant(400), Eigen::Vector3d::Constant(401)});
  EXPECT_THAT(
      [&] {
        (void)BuildHybridMpcProblem(far, PaperStart());
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("obstacle 1")));
  HybridMpcSpec negative = MakeSpec(Formulation::kAvoid, TerminalKind::kCost, true);
  negative.weights.input = -1;
  EXPECT_THAT(
      [&] {
        (void)BuildHybridMpcProblem(negative, PaperStart());
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("weights.input = -1")));
  const HybridMpcSpec paper = MakeSpec(Formulation::kPaper, TerminalKind::kEquality, false);
  Eigen::VectorXd fast = PaperStart();
  fast[3] = 500;  // beyond the ±100 m/s default bound on u
  EXPECT_THAT(
      [&] {
        (void)BuildHybridMpcProblem(paper, fast);
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("outside the state bounds")));
}

// Each encoding checks its own options, and only its own: the paper formulation
// has no flown-path maps to get wrong, the avoid formulation no δ weight.
TEST(HybridMpcProblemTest, EachEncodingChecksItsOwnOptions) {
  HybridMpcSpec paper = MakeSpec(Formulation::kPaper, TerminalKind::kEquality, false);
  EXPECT_EQ(paper.formulation(), Formulation::kPaper);
  EXPECT_EQ(paper.avoid(), nullptr);
  paper.paper()->delta_weight = -0.5;
  EXPECT_THAT(
      [&] {
        (void)BuildHybridMpcProblem(paper, PaperStart());
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("delta_weight = -0.5")));
  paper.paper()->delta_weight = 1.0;
  paper.paper()->epsilon = 0.0;
  EXPECT_THAT(
      [&] {
        (void)BuildHybridMpcProblem(paper, PaperStart());
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("epsilon = 0")));

  HybridMpcSpec path = MakeSpec(Formulation::kAvoid, TerminalKind::kCost, true);
  EXPECT_EQ(path.formulation(), Formulation::kAvoid);
  EXPECT_EQ(path.paper(), nullptr);
  path.avoid()->safety = AvoidSafety::kFlownPath;  // without its point maps
  EXPECT_THAT(
      [&] {
        (void)BuildHybridMpcProblem(path, PaperStart());
      },
      ThrowsMessage<std::invalid_argument>(HasSubstr("AvoidEncoding::path must hold")));
  // The same maps are not looked at where the faces hold at the samples or chords.
  for (const AvoidSafety safety : {AvoidSafety::kSamples, AvoidSafety::kSegments}) {
    path.avoid()->safety = safety;
    const HybridMpcProblem built = BuildHybridMpcProblem(path, PaperStart());
    EXPECT_EQ(built.safety, safety);
    EXPECT_EQ(built.formulation(), Formulation::kAvoid);
    EXPECT_EQ(built.on_segments(), safety == AvoidSafety::kSegments);
    EXPECT_FALSE(built.on_flown_path());
  }
  // The paper formulation's problem says so, and constrains the samples.
  const HybridMpcProblem seed = BuildHybridMpcProblem(
      MakeSpec(Formulation::kPaper, TerminalKind::kEquality, false), PaperStart());
  EXPECT_EQ(seed.formulation(), Formulation::kPaper);
  EXPECT_EQ(seed.safety, AvoidSafety::kSamples);
  EXPECT_TRUE(seed.groups.empty());
}

}  // namespace
}  // namespace hmpc::mpc
