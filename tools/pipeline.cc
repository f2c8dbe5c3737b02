#include "tools/pipeline.h"

#include <algorithm>
#include <limits>
#include <string>
#include <utility>
#include <vector>

#include "geometry/contract.h"
#include "mpc/mld/obstacle_encoding.h"
#include "planning/guide_path_planner.h"
#include "planning/resample.h"

namespace hmpc::tools {
namespace {

// The MIQP keeps the vehicle outside boxes grown by this much beyond the
// clearance, so that its constraint tolerance (1e-6) can never show up as a
// penetration of the true boxes in the independent check.
constexpr double kSolverMargin_m = 1e-4;

// The scenario's obstacles, each grown by `inflation_m` on every side.
std::vector<geometry::Box> Obstacles(const scenarios::Scenario& scenario, double inflation_m) {
  std::vector<geometry::Box> boxes;
  boxes.reserve(scenario.obstacles.size());
  for (const scenarios::Obstacle& obstacle : scenario.obstacles) {
    boxes.push_back(obstacle.box.Inflated(inflation_m));
  }
  return boxes;
}

}  // namespace

std::shared_ptr<const geometry::CollisionWorld> MakeWorld(const scenarios::Scenario& scenario) {
  return std::make_shared<const geometry::CollisionWorld>(
      Obstacles(scenario, scenario.mpc.clearance_m), scenario.workspace);
}

mpc::WarmStartStrategy ToStrategy(scenarios::WarmStart warm_start) {
  switch (warm_start) {
    case scenarios::WarmStart::kNone:
      return mpc::WarmStartStrategy::kNone;
    case scenarios::WarmStart::kGuide:
      return mpc::WarmStartStrategy::kGuide;
    case scenarios::WarmStart::kShift:
      return mpc::WarmStartStrategy::kShift;
    case scenarios::WarmStart::kGuideAndShift:
      return mpc::WarmStartStrategy::kGuideAndShift;
  }
  return mpc::WarmStartStrategy::kNone;
}

mpc::HybridMpcSpec MakeSpec(const scenarios::Scenario& scenario) {
  mpc::HybridMpcSpec spec;
  spec.model = mpc::Discretize(scenario.model, scenario.sample_time_s);
  spec.x_goal = scenario.goal.state;
  spec.u_lower = scenario.input.lower;
  spec.u_upper = scenario.input.upper;
  spec.workspace = scenario.workspace;
  spec.obstacles = Obstacles(scenario, scenario.mpc.clearance_m + kSolverMargin_m);
  spec.horizon = scenario.mpc.horizon;
  spec.terminal = scenario.mpc.terminal == scenarios::Terminal::kEquality
                      ? mpc::TerminalKind::kEquality
                      : mpc::TerminalKind::kCost;
  spec.weights.state = scenario.mpc.weights.state;
  spec.weights.input = scenario.mpc.weights.input;
  spec.weights.delta = scenario.mpc.weights.delta;
  spec.weights.aux = scenario.mpc.weights.aux;
  spec.weights.terminal = scenario.mpc.weights.terminal;
  if (scenario.mpc.formulation == scenarios::Formulation::kPaper) {
    spec.formulation = mpc::Formulation::kPaper;
    spec.segment_safe = false;
    // The closed loop recomputes these from every step's state; these are the first step's.
    spec.state_bounds = mpc::ReachableStateBounds(spec.model, scenario.start.state, spec.u_lower,
                                                  spec.u_upper, spec.horizon, spec.workspace);
    spec.enforce_state_bounds = false;
  } else {
    spec.formulation = mpc::Formulation::kAvoid;
    spec.segment_safe = scenario.mpc.segment_safe;
  }
  return spec;
}

mpc::ClosedLoopSettings MakeLoopSettings(const scenarios::Scenario& scenario,
                                         mpc::WarmStartStrategy warm_start) {
  mpc::ClosedLoopSettings settings;
  settings.max_steps = scenario.mpc.max_steps;
  settings.goal_tolerance_m = scenario.goal_tolerance_m;
  settings.warm_start = warm_start;
  settings.reference_from_guide = scenario.mpc.reference == scenarios::Reference::kGuide;
  settings.bnb.max_nodes = static_cast<int>(
      std::min<std::int64_t>(scenario.solver.node_limit, std::numeric_limits<int>::max()));
  settings.bnb.time_limit_s = scenario.solver.time_limit_s;
  settings.bnb.relative_gap = std::max(settings.bnb.relative_gap, scenario.solver.gap);
  return settings;
}

planning::GuidePath PlanGuide(const scenarios::Scenario& scenario,
                              std::shared_ptr<const geometry::CollisionWorld> world) {
  planning::GuideSettings settings;
  switch (scenario.planner.algorithm) {
    case scenarios::PlannerAlgorithm::kRrtConnect:
      settings.algorithm = planning::GuideAlgorithm::kRrtConnect;
      break;
    case scenarios::PlannerAlgorithm::kRrtStar:
      settings.algorithm = planning::GuideAlgorithm::kRrtStar;
      break;
    case scenarios::PlannerAlgorithm::kPrmStar:
      settings.algorithm = planning::GuideAlgorithm::kPrmStar;
      break;
    case scenarios::PlannerAlgorithm::kBitStar:
      settings.algorithm = planning::GuideAlgorithm::kBitStar;
      break;
    case scenarios::PlannerAlgorithm::kInformedRrtStar:
      settings.algorithm = planning::GuideAlgorithm::kInformedRrtStar;
      break;
  }
  settings.time_limit_s = scenario.planner.time_limit_s;
  settings.seed = scenario.planner.seed;
  const planning::GuidePathPlanner planner(std::move(world), settings);
  return planner.Plan(scenario.start.p_W, scenario.goal.p_W);
}

double NominalStepLength(const mpc::DiscreteModel& model, const Eigen::VectorXd& u_lower,
                         const Eigen::VectorXd& u_upper, const Eigen::Vector3d& direction,
                         int horizon) {
  const Eigen::Index nx = model.Ad.rows();
  const Eigen::Index nu = model.Bd.cols();
  HMPC_THROW_UNLESS(
      model.Ad.cols() == nx && model.Bd.rows() == nx && model.C.rows() == 3 && model.C.cols() == nx,
      "Ad " + std::to_string(model.Ad.rows()) + "x" + std::to_string(model.Ad.cols()) + ", Bd " +
          std::to_string(model.Bd.rows()) + "x" + std::to_string(nu) + ", C " +
          std::to_string(model.C.rows()) + "x" + std::to_string(model.C.cols()) +
          "; must be nx x nx, nx x nu, 3 x nx");
  HMPC_THROW_UNLESS(
      u_lower.size() == nu && u_upper.size() == nu && u_lower.allFinite() && u_upper.allFinite() &&
          (u_lower.array() <= u_upper.array()).all(),
      "input bounds must be finite intervals with nu = " + std::to_string(nu) + " entries");
  HMPC_THROW_UNLESS(direction.allFinite() && direction.norm() > 0.0,
                    "direction must be finite and non-zero");
  HMPC_THROW_UNLESS(horizon >= 1, "horizon = " + std::to_string(horizon) + "; must be >= 1");
  const Eigen::RowVector3d d = direction.normalized().transpose();
  const Eigen::VectorXd mid = 0.5 * (u_lower + u_upper);
  const Eigen::VectorXd half = 0.5 * (u_upper - u_lower);
  Eigen::MatrixXd power_B = model.Bd;  // Ad^j Bd
  double reach_m = 0.0;
  for (int j = 0; j < horizon; ++j) {
    // The input applied j steps before the end moves p_N by G_j u; each one
    // takes the bound that pushes along d.
    const Eigen::RowVectorXd g = d * model.C * power_B;
    reach_m += g.cwiseAbs().dot(half.transpose()) + g.dot(mid.transpose());
    power_B = model.Ad * power_B;
  }
  return std::max(0.0, reach_m) / horizon;
}

mpc::GuideSampler MakeGuideSampler(const planning::GuidePath& guide, const mpc::HybridMpcSpec& spec,
                                   std::shared_ptr<const geometry::CollisionWorld> world) {
  HMPC_THROW_UNLESS(world != nullptr, "world must not be null");
  auto path = std::make_shared<const planning::ArcLengthPath>(guide.waypoints);
  auto progress_m = std::make_shared<double>(0.0);
  const bool terminal_cost = spec.terminal == mpc::TerminalKind::kCost;
  return [path, progress_m, model = spec.model, u_lower = spec.u_lower, u_upper = spec.u_upper,
          terminal_cost, world](const Eigen::VectorXd& x, int /*k*/, int horizon) {
    const Eigen::Vector3d p = model.C * x;
    // Progress comes from where the vehicle is, not from k: a vehicle held up
    // by an obstacle keeps its samples, and one that overtakes the clock's
    // schedule is not sent back.
    const planning::PathProjection here = path->Project(p, *progress_m);
    *progress_m = here.s_m;
    const std::vector<Eigen::Vector3d>& w = path->waypoints();
    const std::size_t segment = static_cast<std::size_t>(here.segment);
    const std::size_t next = std::min<std::size_t>(segment + 1, w.size() - 1);

    double step_m = (path->length_m() - here.s_m) / horizon;
    if (terminal_cost && next != segment && w[next] != w[segment]) {
      step_m = std::min(step_m,
                        NominalStepLength(model, u_lower, u_upper, w[next] - w[segment], horizon));
    }
    mpc::GuideSamples samples;
    samples.positions = path->Sample(here.s_m, step_m, horizon);
    samples.positions.front() = p;
    // The farthest vertex in sight: the cost pulls around the obstacles the
    // guide goes around, and the next corner comes into sight before the
    // vehicle stops at the current one.
    samples.reference = w[next];
    for (std::size_t j = w.size() - 1; j > next; --j) {
      if (world->IsSegmentFree(p, w[j])) {
        samples.reference = w[j];
        break;
      }
    }
    return samples;
  };
}

LoopOutcome RunLoop(const scenarios::Scenario& scenario,
                    const std::shared_ptr<const geometry::CollisionWorld>& world,
                    const planning::GuidePath& guide, mpc::WarmStartStrategy warm_start,
                    const std::function<void(const mpc::StepReport&)>& on_step) {
  const mpc::HybridMpcSpec spec = MakeSpec(scenario);
  const mpc::ClosedLoopSettings settings = MakeLoopSettings(scenario, warm_start);
  // Without a guide path to the goal, the straight segment stands in for it:
  // samples inside a box then have no opinion, so the warm start is partial.
  planning::GuidePath used = guide;
  if (!planning::HasSolution(guide.status)) {
    used.waypoints = {scenario.start.p_W, scenario.goal.p_W};
  }
  LoopOutcome outcome;
  outcome.loop = mpc::RunClosedLoop(spec, scenario.start.state, settings,
                                    MakeGuideSampler(used, spec, world), on_step);
  for (const Eigen::VectorXd& x : outcome.loop.states) {
    outcome.executed.push_back(spec.model.C * x);
  }
  // Verified against the obstacles as given: the clearance is the MIQP's
  // margin, so min_clearance then says how much of it the trajectory kept.
  const geometry::CollisionWorld raw_world(Obstacles(scenario, 0.0), scenario.workspace);
  outcome.check = raw_world.CheckTrajectory(outcome.executed);
  return outcome;
}

}  // namespace hmpc::tools
