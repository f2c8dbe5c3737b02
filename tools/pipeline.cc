#include "tools/pipeline.h"

#include <algorithm>
#include <limits>

#include "mpc/mld/obstacle_encoding.h"
#include "planning/guide_path_planner.h"
#include "planning/resample.h"

namespace hmpc::tools {
namespace {

// The MIQP keeps the vehicle outside boxes grown by this much beyond the
// clearance, so that its constraint tolerance (1e-6) can never show up as a
// penetration of the true boxes in the independent check.
constexpr double kSolverMargin_m = 1e-4;

std::vector<geometry::Box> InflatedObstacles(const scenarios::Scenario& scenario, double extra_m) {
  std::vector<geometry::Box> boxes;
  for (const scenarios::Obstacle& obstacle : scenario.obstacles) {
    boxes.push_back(obstacle.box.Inflated(scenario.mpc.clearance_m + extra_m));
  }
  return boxes;
}

}  // namespace

std::shared_ptr<const geometry::CollisionWorld> MakeWorld(const scenarios::Scenario& scenario) {
  return std::make_shared<const geometry::CollisionWorld>(InflatedObstacles(scenario, 0.0),
                                                          scenario.workspace);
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
  spec.obstacles = InflatedObstacles(scenario, kSolverMargin_m);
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

// Each step divides what is left of the guide, from the point nearest the
// vehicle, into N equal pieces: a plan that must end at the target in N steps
// (the seed's terminal equality) covers it exactly so, and the face each sample
// selects is what matters for the warm start. Progress along the guide never
// goes back. The reference (reference: guide) is the farthest guide vertex in
// line of sight of the vehicle: the cost pulls around the obstacles the guide
// goes around, and the next corner comes into sight before the vehicle stops at
// the current one. The goal itself is the reference as soon as it is in sight.
mpc::GuideSampler MakeGuideSampler(const planning::GuidePath& guide, const Eigen::MatrixXd& C,
                                   std::shared_ptr<const geometry::CollisionWorld> world) {
  auto path = std::make_shared<const planning::ArcLengthPath>(guide.waypoints);
  auto progress_m = std::make_shared<double>(0.0);
  return [path, progress_m, C, world](const Eigen::VectorXd& x, int /*k*/, int horizon) {
    const Eigen::Vector3d p = C * x;
    const planning::PathProjection here = path->Project(p, *progress_m);
    *progress_m = here.s_m;
    mpc::GuideSamples samples;
    const double step_m = (path->length_m() - here.s_m) / horizon;
    samples.positions = path->Sample(here.s_m, step_m, horizon);
    samples.positions.front() = p;
    const std::vector<Eigen::Vector3d>& w = path->waypoints();
    const std::size_t next = std::min<std::size_t>(here.segment + 1, w.size() - 1);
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
                                    MakeGuideSampler(used, spec.model.C, world), on_step);
  for (const Eigen::VectorXd& x : outcome.loop.states) {
    outcome.executed.push_back(spec.model.C * x);
  }
  outcome.check = world->CheckTrajectory(outcome.executed);
  return outcome;
}

}  // namespace hmpc::tools
