#pragma once

/// @file
/// Seeded R-50 hybrid MPC instances for the branch-and-bound tests and the
/// benchmark: the seed's start, target, inputs (±30 in model units, as
/// scenarios/paper_box.yaml) and workspace [-200, 300]³, with boxes placed on
/// the obstacle-free predicted path, so that the root relaxation violates them
/// and the search has to branch.

#include <algorithm>
#include <cstdint>
#include <random>
#include <vector>

#include <Eigen/Core>

#include "hmpc/geometry/box.h"
#include "hmpc/mpc/hybrid_mpc_problem.h"
#include "hmpc/mpc/miqp/branch_and_bound.h"
#include "hmpc/mpc/model.h"

namespace hmpc::mpc::r50 {

struct InstanceOptions {
  int horizon = 4;
  int num_boxes = 1;
  Formulation formulation = Formulation::kAvoid;
  bool segment_safe = false;
  TerminalKind terminal = TerminalKind::kCost;
  std::uint32_t seed = 1;
  double input_limit = 30.0;   ///< |u| bound in model units.
  bool seed_box = false;       ///< The seed's box [40, 60]³ instead of boxes on the path.
  bool eliminate_trap = true;  ///< Paper: PaperEncoding::eliminate_trap.
};

inline const DiscreteModel& Model() {
  static const DiscreteModel model = Discretize(BuiltinModel("r50"), 1.0);
  return model;
}

/// The seed's start and target states (scenarios/paper_box.yaml).
inline Eigen::VectorXd Start() {
  Eigen::VectorXd x(14);
  x << 5, 5, 5, 4, 0.001, 0, -0.0145, 0.0001, 0, 0, 0, 0, 0, 0;
  return x;
}
inline Eigen::VectorXd Goal() {
  Eigen::VectorXd x(14);
  x << 80, 80, 80, 1, 0.001, 0, -0.0145, 0.0001, 0, 0, 0, 0, 0, 0;
  return x;
}

inline HybridMpcSpec BaseSpec(const InstanceOptions& options) {
  HybridMpcSpec spec;
  spec.model = Model();
  spec.x_goal = Goal();
  spec.u_lower = Eigen::VectorXd::Constant(4, -options.input_limit);
  spec.u_upper = Eigen::VectorXd::Constant(4, options.input_limit);
  spec.workspace = geometry::Box{Eigen::Vector3d::Constant(-200), Eigen::Vector3d::Constant(300)};
  spec.horizon = options.horizon;
  spec.terminal = options.terminal;
  if (options.formulation == Formulation::kPaper) {
    PaperEncoding paper;
    paper.eliminate_trap = options.eliminate_trap;
    // The big-Ms need x_0..x_{N-1} (as the closed loop computes them, mpc/closed_loop.cc).
    paper.state_bounds = ReachableStateBounds(spec.model, Start(), spec.u_lower, spec.u_upper,
                                              std::max(spec.horizon, 2), spec.workspace);
    paper.enforce_state_bounds = false;  // they hold for every admissible input (as there)
    spec.encoding = paper;
  } else {
    AvoidEncoding avoid;
    avoid.safety = options.segment_safe ? AvoidSafety::kSegments : AvoidSafety::kSamples;
    spec.encoding = avoid;
  }
  return spec;
}

/// p_0..p_N of the optimal obstacle-free plan.
inline std::vector<Eigen::Vector3d> FreePath(HybridMpcSpec spec) {
  spec.obstacles.clear();
  spec.encoding = AvoidEncoding{};
  const HybridMpcProblem problem = BuildHybridMpcProblem(spec, Start());
  BranchAndBound solver(problem.miqp.num_variables(), problem.miqp.num_constraints(), 0);
  BnbResult result;
  solver.Solve(problem.miqp, std::nullopt, &result);
  std::vector<Eigen::Vector3d> path;
  if (!HasSolution(result.status)) return path;
  for (int k = 0; k <= spec.horizon; ++k) {
    path.push_back(problem.PredictedState(k, result.x).head<3>());
  }
  return path;
}

/// Boxes centered near random points of the free path (never containing p_0),
/// with half extents of 0.3 to 1 times the path's mean step.
inline std::vector<geometry::Box> BoxesOnPath(const std::vector<Eigen::Vector3d>& path,
                                              int num_boxes, std::uint32_t seed) {
  std::mt19937 engine(seed);
  const auto uniform = [&](double lo, double hi) {
    return lo + (hi - lo) * (static_cast<double>(engine()) / 4294967296.0);
  };
  const int horizon = static_cast<int>(path.size()) - 1;
  if (horizon < 1) return {};
  double step = 0.0;
  for (int k = 0; k < horizon; ++k)
    step += (path[static_cast<size_t>(k + 1)] - path[static_cast<size_t>(k)]).norm();
  step = std::max(1.0, step / std::max(1, horizon));
  std::vector<geometry::Box> boxes;
  for (int j = 0; j < num_boxes; ++j) {
    const int k = 1 + static_cast<int>(engine() % static_cast<std::uint32_t>(horizon));
    Eigen::Vector3d center = path[static_cast<size_t>(k)];
    Eigen::Vector3d half;
    for (int a = 0; a < 3; ++a) {
      center[a] += uniform(-0.3, 0.3) * step;
      half[a] = uniform(0.3, 1.0) * step;
    }
    geometry::Box box{center - half, center + half};
    // Keep the start outside (with a margin): shrink toward the center.
    for (int tries = 0; tries < 20 && box.Inflated(1.0).ContainsStrictly(path[0]); ++tries) {
      half *= 0.7;
      box = geometry::Box{center - half, center + half};
    }
    if (box.Inflated(1.0).ContainsStrictly(path[0])) continue;
    boxes.push_back(box);
  }
  return boxes;
}

inline HybridMpcProblem MakeProblem(const InstanceOptions& options) {
  HybridMpcSpec spec = BaseSpec(options);
  if (options.seed_box) {
    spec.obstacles = {geometry::Box{Eigen::Vector3d::Constant(40), Eigen::Vector3d::Constant(60)}};
  } else {
    spec.obstacles = BoxesOnPath(FreePath(spec), options.num_boxes, options.seed);
  }
  return BuildHybridMpcProblem(spec, Start());
}

}  // namespace hmpc::mpc::r50
