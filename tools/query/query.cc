#include "hmpc/tools/query/query.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <iterator>
#include <limits>
#include <map>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "hmpc/geometry/contract.h"
#include "hmpc/geometry/curve_check.h"
#include "hmpc/mpc/flown_path.h"
#include "hmpc/mpc/mld/obstacle_encoding.h"
#include "hmpc/planning/guide_path_planner.h"
#include "hmpc/planning/resample.h"
#include "hmpc/scenarios/load_scenario.h"

namespace hmpc::query {
namespace {

// A guide sample whose arc length ahead of the vehicle's progress exceeds this
// many times the straight distance to it lies past a bend sharper than about
// 97° (√2 at a right angle); hidden from the vehicle, it is behind a wall.
constexpr double kHairpinRatio = 1.5;

// With the progress reference, a vehicle farther than this from its guide has
// left it, and the guide is planned again: over three times the farthest any
// suite, trap or generated scene strays from its guide (4.4 m, behind_u_wall).
constexpr double kCorridor_m = 15.0;

// The MIQP keeps the vehicle outside boxes grown by this much beyond the
// clearance, so that its constraint tolerance (1e-6) can never show up as a
// penetration of the true boxes in the independent check.
constexpr double kSolverMargin_m = 1e-4;

// How closely the flown path's clearance and maxima are certified.
constexpr double kClearanceTolerance_m = 1e-3;
constexpr double kMaximumTolerance = 1e-7;  // relative to 1 + |x|
// A limit counts as exceeded beyond the QP's row tolerance, 1e-6 (1 + L).
constexpr double kLimitTolerance = 1e-6;

// The scenario's obstacles, each grown by `inflation_m` on every side.
std::vector<geometry::Box> Obstacles(const scenarios::Scenario& scenario, double inflation_m) {
  std::vector<geometry::Box> boxes;
  boxes.reserve(scenario.obstacles.size());
  for (const scenarios::Obstacle& obstacle : scenario.obstacles) {
    boxes.push_back(obstacle.box.Inflated(inflation_m));
  }
  return boxes;
}

// The states of one sample at the times the curve check asks for (the ends and
// midpoints of halved pieces): each from the latest earlier state by the
// transition over the gap, which takes few distinct values, so that few
// matrix exponentials are computed. Times are kept as ticks of Ts / 2^40,
// exact for the check's dyadic pieces.
class SampleStates {
 public:
  SampleStates(const mpc::SampleFlow& flow, const Eigen::VectorXd& x, const Eigen::VectorXd& u)
      : flow_(flow), u_(u) {
    states_.emplace(0, x);
  }

  const Eigen::VectorXd& At(double t) {
    const auto tick = static_cast<long long>(std::llround(t / flow_.Ts() * kTicks));
    const auto found = states_.find(tick);
    if (found != states_.end()) return found->second;
    const auto before = std::prev(states_.upper_bound(tick));
    const long long gap = tick - before->first;
    auto step = steps_.find(gap);
    if (step == steps_.end()) {
      Eigen::MatrixXd Phi, Gamma;
      flow_.Transition(flow_.Ts() * static_cast<double>(gap) / kTicks, &Phi, &Gamma);
      step = steps_.emplace(gap, std::make_pair(std::move(Phi), std::move(Gamma))).first;
    }
    Eigen::VectorXd x = step->second.first * before->second + step->second.second * u_;
    return states_.emplace(tick, std::move(x)).first->second;
  }

 private:
  static constexpr double kTicks = 1099511627776.0;  // 2^40
  const mpc::SampleFlow& flow_;
  const Eigen::VectorXd& u_;
  std::map<long long, Eigen::VectorXd> states_;
  std::map<long long, std::pair<Eigen::MatrixXd, Eigen::MatrixXd>> steps_;
};

// A ScenarioError about `key` of the scenario's file (its line if the file gave it).
scenarios::ScenarioError KeyError(const scenarios::Scenario& scenario, const std::string& key,
                                  const std::string& rule) {
  const auto line = scenario.lines.find(key);
  return scenarios::ScenarioError(scenario.file, line == scenario.lines.end() ? 0 : line->second,
                                  key, rule);
}

// The rule of an invalid_argument, without the function's prefix.
std::string Rule(const std::invalid_argument& e) {
  const std::string what = e.what();
  const std::size_t at = what.find("failed: ");
  return at == std::string::npos ? what : what.substr(at + 8);
}

// path_safe: the maps of the points of a sample and their margins (flown_path.h).
void AddPathConstraints(const scenarios::Scenario& scenario, const mpc::HybridMpcSpec& spec,
                        mpc::AvoidEncoding* avoid) {
  const mpc::SampleFlow flow(scenario.model.A, scenario.model.B, scenario.sample_time_s);
  const int q = scenario.mpc.path_points;
  avoid->safety = mpc::AvoidSafety::kFlownPath;
  avoid->path = flow.PointMaps(q);
  // The velocity limits hold along the flown path (the margins make sure), and
  // when the velocity states are ṗ they bound how far each sample can reach.
  avoid->path_speed_bound = MakeGuidePace(scenario).speed_limit_m_s;
  const std::array<int, 3> positions = mpc::PositionStates(spec.model.C);
  try {
    avoid->path_margins = mpc::ComputePathMargins(flow, q, spec.u_lower, spec.u_upper, spec.limits,
                                                  positions, scenario.model.state_names);
    avoid->first_path_margins =
        mpc::ComputePathMargins(flow, q, spec.u_lower, spec.u_upper, spec.limits, positions,
                                scenario.model.state_names, &scenario.start.state);
  } catch (const std::invalid_argument& e) {
    throw KeyError(scenario, "mpc.path_safe",
                   Rule(e) +
                       "; or set mpc.path_safe: false (the flown path is then only "
                       "verified, not constrained)");
  }
  // A margin that reaches its limit leaves nothing to plan with.
  for (const mpc::PathMargins* margins : {&avoid->path_margins, &avoid->first_path_margins}) {
    for (int i = 0; i < spec.limits.bound.size(); ++i) {
      if (!spec.limits.IsLimited(i) || margins->state[i] < spec.limits.bound[i]) continue;
      const std::string& name = scenario.model.state_names[static_cast<std::size_t>(i)];
      for (const mpc::LimitGroup& group : mpc::LimitGroups()) {
        const auto it = std::find(group.states.begin(), group.states.end(), name);
        if (it == group.states.end()) continue;
        std::ostringstream rule;
        rule << "between two of the " << q << " path points of a sample, '" << name
             << "' may swing by up to " << margins->state[i] / group.to_model_units << " "
             << group.unit << ", as much as its limit of "
             << spec.limits.bound[i] / group.to_model_units << " " << group.unit
             << ": raise mpc.path_points (or the limit)";
        throw KeyError(scenario, "limits." + std::string(group.key), rule.str());
      }
    }
  }
}

// The MIQP fixes two points: x_0, on the first sample's face rows whenever
// the avoid formulation constrains segments or the flown path, and x_N = x_goal
// under a terminal equality. A fixed point on no face of a box grown by the
// solver margin (and, with path_safe, by the margins of the sample's points)
// makes every plan infeasible: reject it as a scenario error, naming the point,
// the box and how far out it must move.
void CheckFixedPoints(const scenarios::Scenario& scenario, const mpc::HybridMpcSpec& spec) {
  const std::array<int, 3> positions = mpc::PositionStates(spec.model.C);
  const mpc::AvoidEncoding* avoid = spec.avoid();
  const bool on_path = avoid != nullptr && avoid->safety == mpc::AvoidSafety::kFlownPath;
  const auto position_margin = [&](const mpc::PathMargins* margins) {
    Eigen::Vector3d m = Eigen::Vector3d::Zero();
    if (!on_path || margins->state.size() == 0) return m;
    for (int a = 0; a < 3; ++a) m[a] = margins->state[positions[static_cast<std::size_t>(a)]];
    return m;
  };
  // The paper formulation's "outside" needs a face passed by its epsilon.
  const double strict = avoid != nullptr ? 0.0 : spec.paper()->epsilon;
  struct Fixed {
    const char* which;
    const scenarios::Endpoint* endpoint;
    Eigen::Vector3d margin;
  };
  std::vector<Fixed> fixed;
  if (avoid != nullptr && avoid->safety != mpc::AvoidSafety::kSamples) {
    fixed.push_back(
        {"start", &scenario.start,
         position_margin(avoid->first_path_margins.state.size() > 0 ? &avoid->first_path_margins
                                                                    : &avoid->path_margins)});
  }
  if (spec.terminal == mpc::TerminalKind::kEquality) {
    fixed.push_back({"goal", &scenario.goal,
                     position_margin(avoid != nullptr ? &avoid->path_margins : nullptr)});
  }
  for (const Fixed& point : fixed) {
    const Eigen::Vector3d& p = point.endpoint->p_W;
    for (std::size_t j = 0; j < spec.obstacles.size(); ++j) {
      const geometry::Box& box = spec.obstacles[j];
      // How far p must move out along each face's normal for that face to hold.
      double least = std::numeric_limits<double>::infinity();
      for (int a = 0; a < 3; ++a) {
        least = std::min(least, p[a] - (box.min_W[a] - point.margin[a] - strict));
        least = std::min(least, (box.max_W[a] + point.margin[a] + strict) - p[a]);
      }
      if (least <= 0.0) continue;  // some face holds
      std::ostringstream rule;
      rule << "position [" << p.x() << ", " << p.y() << ", " << p.z() << "] lies within the "
           << "solver margin of " << kSolverMargin_m << " m";
      if (point.margin.maxCoeff() > 0.0) {
        rule << " and the flown-path margins [" << point.margin.x() << ", " << point.margin.y()
             << ", " << point.margin.z() << "] m (mpc.path_safe)";
      }
      rule << " of obstacles[" << j << "] \"" << scenario.obstacles[j].name
           << "\" inflated by mpc.clearance = " << scenario.mpc.clearance_m
           << ", where no plan can "
           << (std::string(point.which) == "start" ? "start (its first sample's faces)"
                                                   : "end (the terminal equality)")
           << ": move it " << least << " m further out, or lower mpc.clearance";
      throw KeyError(
          scenario,
          std::string(point.which) + "." + std::string(scenarios::ToString(point.endpoint->form)),
          rule.str());
    }
  }
}

}  // namespace

std::shared_ptr<const geometry::CollisionWorld> MakeWorld(const scenarios::Scenario& scenario) {
  return std::make_shared<const geometry::CollisionWorld>(
      Obstacles(scenario, scenario.mpc.clearance_m), scenario.workspace);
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
  spec.terminal = scenario.mpc.terminal;
  spec.weights.state = scenario.mpc.weights.state;
  spec.weights.input = scenario.mpc.weights.input;
  spec.weights.terminal = scenario.mpc.weights.terminal;
  spec.limits = scenario.limits.state;
  if (scenario.mpc.formulation == mpc::Formulation::kPaper) {
    mpc::PaperEncoding paper;
    // The closed loop recomputes these from every step's state; these are the first step's.
    paper.state_bounds = mpc::ReachableStateBounds(spec.model, scenario.start.state, spec.u_lower,
                                                   spec.u_upper, spec.horizon, spec.workspace);
    paper.enforce_state_bounds = false;
    paper.delta_weight = scenario.mpc.weights.delta;
    paper.aux_weight = scenario.mpc.weights.aux;
    spec.encoding = paper;
  } else {
    mpc::AvoidEncoding avoid;
    avoid.safety =
        scenario.mpc.segment_safe ? mpc::AvoidSafety::kSegments : mpc::AvoidSafety::kSamples;
    if (scenario.mpc.path_safe) AddPathConstraints(scenario, spec, &avoid);
    spec.encoding = std::move(avoid);
  }
  CheckFixedPoints(scenario, spec);
  return spec;
}

mpc::ClosedLoopSettings MakeLoopSettings(const scenarios::Scenario& scenario,
                                         mpc::WarmStartStrategy warm_start) {
  mpc::ClosedLoopSettings settings;
  settings.max_steps = scenario.mpc.max_steps;
  settings.goal_tolerance_m = scenario.goal_tolerance_m;
  settings.warm_start = warm_start;
  settings.reference = MakeGuidePace(scenario).reference;
  settings.corridor_m = kCorridor_m;
  settings.bnb.max_nodes = static_cast<int>(
      std::min<std::int64_t>(scenario.solver.node_limit, std::numeric_limits<int>::max()));
  settings.bnb.time_limit_s = scenario.solver.time_limit_s;
  settings.bnb.max_qp_solves = scenario.solver.qp_limit;
  settings.bnb.max_search_bytes = static_cast<std::size_t>(
      scenarios::EffectiveMemoryLimitMb(scenario.solver) * 1024.0 * 1024.0);
  settings.bnb.relative_gap = std::max(settings.bnb.relative_gap, scenario.solver.gap);
  return settings;
}

planning::GuidePath PlanGuide(const scenarios::Scenario& scenario,
                              std::shared_ptr<const geometry::CollisionWorld> world) {
  planning::GuideSettings settings;
  settings.algorithm = scenario.planner.algorithm;
  settings.time_limit_s = scenario.planner.time_limit_s;
  settings.seed = scenario.planner.seed;
  settings.attempts = scenarios::EffectiveAttempts(scenario.planner);
  // The guide kept is the fastest to fly at the velocity limits, the pace of
  // the progress reference (MakeGuidePace); the shortest without limits.
  const Eigen::Vector3d speed = MakeGuidePace(scenario).speed_limit_m_s;
  for (int a = 0; a < 3; ++a) settings.axis_speed_m_s[static_cast<std::size_t>(a)] = speed[a];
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

GuidePace MakeGuidePace(const scenarios::Scenario& scenario) {
  GuidePace pace;
  pace.reference = scenario.mpc.reference;
  if (!scenario.model.is_continuous) return pace;
  // ṗ = C Ac x: the velocity states are those that C Ac selects (u, v, w for the R-50).
  const Eigen::MatrixXd rates = scenario.model.C * scenario.model.A;
  for (int axis = 0; axis < 3; ++axis) {
    int selected = -1;
    for (Eigen::Index j = 0; j < rates.cols(); ++j) {
      if (rates(axis, j) == 0.0) continue;
      if (rates(axis, j) != 1.0 || selected >= 0) {
        selected = -2;
        break;
      }
      selected = static_cast<int>(j);
    }
    if (selected < 0) return GuidePace{{-1, -1, -1}, GuidePace().speed_limit_m_s, pace.reference};
    pace.velocity_states[static_cast<std::size_t>(axis)] = selected;
    if (scenario.limits.state.IsLimited(selected)) {
      pace.speed_limit_m_s[axis] = scenario.limits.state.bound[selected];
    }
  }
  return pace;
}

GuideFollower MakeGuideFollower(const planning::GuidePath& guide, const mpc::HybridMpcSpec& spec,
                                std::shared_ptr<const geometry::CollisionWorld> world,
                                const GuidePace& pace) {
  HMPC_THROW_UNLESS(world != nullptr, "world must not be null");
  // The guide followed and the progress along it, shared by the sampler and
  // replace (which swaps the guide and restarts the progress at its start).
  struct Followed {
    std::shared_ptr<const planning::ArcLengthPath> path;
    double progress_m = 0.0;
  };
  auto followed = std::make_shared<Followed>();
  followed->path = std::make_shared<const planning::ArcLengthPath>(guide.waypoints);
  const bool terminal_cost = spec.terminal == mpc::TerminalKind::kCost;
  GuideFollower follower;
  follower.replace = [followed](const planning::GuidePath& fresh) {
    followed->path = std::make_shared<const planning::ArcLengthPath>(fresh.waypoints);
    followed->progress_m = 0.0;
  };
  follower.sample = [followed, model = spec.model, x_goal = spec.x_goal, u_lower = spec.u_lower,
                     u_upper = spec.u_upper, terminal_cost, world,
                     pace](const Eigen::VectorXd& x, int /*k*/, int horizon) {
    const std::shared_ptr<const planning::ArcLengthPath> path = followed->path;
    const Eigen::Vector3d p = model.C * x;
    // Progress comes from where the vehicle is, not from k: a vehicle held up
    // by an obstacle keeps its samples, and one that overtakes the clock's
    // schedule is not sent back.
    // The nearest point ahead, unless a box stands between it and the vehicle
    // (a guide that comes back on the far side of a wall): then the nearest
    // point reached by walking on from the last progress.
    planning::PathProjection here = path->Project(p, followed->progress_m);
    if (!world->IsSegmentFree(p, here.p_W)) here = path->ProjectAhead(p, followed->progress_m);
    followed->progress_m = here.s_m;
    const std::vector<Eigen::Vector3d>& w = path->waypoints();
    const std::size_t segment = static_cast<std::size_t>(here.segment);
    const std::size_t next = std::min<std::size_t>(segment + 1, w.size() - 1);
    const double length = path->length_m();
    // The guide's direction at arc length s (zero at its end).
    const auto direction = [&](double s) -> Eigen::Vector3d {
      const double ahead = std::min(length, s + 1e-6 * std::max(1.0, length));
      const Eigen::Vector3d d = path->PointAt(ahead) - path->PointAt(s);
      return d.norm() > 0.0 ? Eigen::Vector3d(d.normalized()) : Eigen::Vector3d::Zero();
    };
    // The fastest the limits allow along d [m/s], +inf without speed limits.
    const auto top_speed = [&](const Eigen::Vector3d& d) {
      double v = std::numeric_limits<double>::infinity();
      for (int a = 0; a < 3; ++a) {
        if (std::abs(d[a]) > 1e-12) v = std::min(v, pace.speed_limit_m_s[a] / std::abs(d[a]));
      }
      return v;
    };

    // The arc lengths s_0..s_{N+1} of the samples (s_{N+1} gives the last velocity).
    std::vector<double> s(static_cast<std::size_t>(horizon + 2), here.s_m);
    // Without a speed limit: the rest of the guide over N (terminal equality),
    // or the whole guide over N, no faster than the nominal step (terminal
    // cost): a spacing that does not shrink with the rest, so the samples and
    // the progress reference keep running ahead of the vehicle to the end.
    double uniform = (terminal_cost ? length : length - here.s_m) / horizon;
    if (terminal_cost && next != segment && w[next] != w[segment]) {
      uniform = std::min(uniform,
                         NominalStepLength(model, u_lower, u_upper, w[next] - w[segment], horizon));
    }
    for (int k = 0; k <= horizon; ++k) {
      double step = uniform;
      const Eigen::Vector3d d = direction(s[static_cast<std::size_t>(k)]);
      if (terminal_cost && d.norm() > 0.0 && std::isfinite(top_speed(d))) {
        step = top_speed(d) * model.Ts;  // the pace the limits allow, not the rest over N
      }
      s[static_cast<std::size_t>(k + 1)] = std::min(length, s[static_cast<std::size_t>(k)] + step);
    }
    // A sample on the far side of a wall is not one to fly toward: the
    // straight way to it is blocked, and either the arc length to it is much
    // longer than that way (past a hairpin round the end of a long wall) or it
    // lies against the guide's heading at the vehicle (round the end of a thin
    // wall, where the arc is barely longer: the cost would slide the vehicle
    // along the wall, away from its end). From the first such sample on, the
    // samples stay at the one before it, so that the cost pulls round the
    // bend, not into the wall.
    const Eigen::Vector3d heading = direction(here.s_m);
    for (std::size_t k = 1; k < s.size(); ++k) {
      const Eigen::Vector3d at = path->PointAt(s[k]);
      const double straight = (at - p).norm() + here.distance_m;
      const bool against = (at - p).dot(heading) < 0.0;
      if ((s[k] - here.s_m <= kHairpinRatio * straight && !against) ||
          world->IsSegmentFree(p, at)) {
        continue;
      }
      for (std::size_t j = k; j < s.size(); ++j) s[j] = s[k - 1];
      break;
    }
    mpc::GuideSamples samples;
    samples.progress_m = here.s_m;
    samples.off_guide_m = here.distance_m;
    for (int k = 0; k <= horizon; ++k) {
      samples.positions.push_back(path->PointAt(s[static_cast<std::size_t>(k)]));
    }
    samples.positions.front() = p;
    // The guide over the same stretch, with its vertices, for the timed hint.
    const double last = s[static_cast<std::size_t>(horizon)];
    samples.path_ahead.push_back(path->PointAt(here.s_m));
    for (std::size_t i = 0; i < w.size(); ++i) {
      const double at = path->arc_lengths()[i];
      if (at > here.s_m && at < last) samples.path_ahead.push_back(w[i]);
    }
    samples.path_ahead.push_back(path->PointAt(last));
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
    if (pace.reference == mpc::CostReference::kGuideProgress) {
      // The goal state, moved to the guide's sample and given the guide's
      // velocity between this sample and the next.
      const std::array<int, 3> position = mpc::PositionStates(model.C);
      for (int k = 0; k <= horizon; ++k) {
        Eigen::VectorXd r = x_goal;
        const Eigen::Vector3d at = path->PointAt(s[static_cast<std::size_t>(k)]);
        const Eigen::Vector3d velocity =
            (path->PointAt(s[static_cast<std::size_t>(k + 1)]) - at) / model.Ts;
        for (int a = 0; a < 3; ++a) {
          r[position[static_cast<std::size_t>(a)]] = at[a];
          if (pace.velocity_states[0] >= 0) {
            r[pace.velocity_states[static_cast<std::size_t>(a)]] = velocity[a];
          }
        }
        samples.stage_references.push_back(std::move(r));
      }
    }
    return samples;
  };
  return follower;
}

mpc::GuideSampler MakeGuideSampler(const planning::GuidePath& guide, const mpc::HybridMpcSpec& spec,
                                   std::shared_ptr<const geometry::CollisionWorld> world,
                                   const GuidePace& pace) {
  return MakeGuideFollower(guide, spec, std::move(world), pace).sample;
}

planning::GuidePath UsableGuide(const scenarios::Scenario& scenario,
                                const planning::GuidePath& guide) {
  // Without a guide path to the goal, the straight segment stands in for it:
  // samples inside a box then have no opinion, so the warm start is partial.
  planning::GuidePath used = guide;
  if (!planning::HasSolution(guide.status)) {
    used.waypoints = {scenario.start.p_W, scenario.goal.p_W};
  }
  return used;
}

LoopOutcome RunLoop(const scenarios::Scenario& scenario,
                    const std::shared_ptr<const geometry::CollisionWorld>& world,
                    const planning::GuidePath& guide, mpc::WarmStartStrategy warm_start,
                    const std::function<void(const mpc::StepReport&)>& on_step,
                    const std::function<void(const mpc::BnbProgress&)>& on_search) {
  const mpc::HybridMpcSpec spec = MakeSpec(scenario);
  mpc::ClosedLoopSettings settings = MakeLoopSettings(scenario, warm_start);
  settings.bnb.progress = on_search;
  LoopOutcome outcome;
  const GuideFollower follower =
      MakeGuideFollower(UsableGuide(scenario, guide), spec, world, MakeGuidePace(scenario));
  // Replanning: the same planner and seed, from where the vehicle is.
  const mpc::GuideReplanner replan = [&](const Eigen::VectorXd& x, int k) {
    scenarios::Scenario from_here = scenario;
    from_here.start.state = x;
    from_here.start.p_W = spec.model.C * x;
    planning::GuidePath fresh = PlanGuide(from_here, world);
    if (!planning::HasSolution(fresh.status)) return false;
    follower.replace(fresh);
    outcome.replanned_guides.push_back({k, std::move(fresh)});
    return true;
  };
  outcome.loop =
      mpc::RunClosedLoop(spec, scenario.start.state, settings, follower.sample, on_step, replan);
  for (const Eigen::VectorXd& x : outcome.loop.states) {
    outcome.executed.push_back(spec.model.C * x);
  }
  // Verified against the obstacles as given: the clearance is the MIQP's
  // margin, so min_clearance then says how much of it the trajectory kept.
  const geometry::CollisionWorld raw_world(Obstacles(scenario, 0.0), scenario.workspace);
  outcome.check = raw_world.CheckTrajectory(outcome.executed);
  outcome.flown = CheckFlownPath(scenario, outcome.loop);
  return outcome;
}

double ClosedLoopCost(const scenarios::Scenario& scenario, const mpc::ClosedLoopResult& loop) {
  double cost = 0.0;
  for (const mpc::StepReport& step : loop.steps) {
    if (step.input.size() == 0) continue;
    cost += scenario.mpc.weights.state * (step.state - scenario.goal.state).squaredNorm() +
            scenario.mpc.weights.input * step.input.squaredNorm();
  }
  return cost;
}

FlownPathCheck CheckFlownPath(const scenarios::Scenario& scenario,
                              const mpc::ClosedLoopResult& loop) {
  FlownPathCheck out;
  const int nx = scenario.model.num_states();
  out.max_abs_state = Eigen::VectorXd::Zero(nx);
  // The states the report covers: those of the limit groups that the model has.
  std::vector<int> reported;
  const std::vector<std::string>& names = scenario.model.state_names;
  for (const mpc::LimitGroup& group : mpc::LimitGroups()) {
    for (const char* state : group.states) {
      const auto it = std::find(names.begin(), names.end(), state);
      if (it != names.end()) reported.push_back(static_cast<int>(it - names.begin()));
    }
  }
  std::array<int, 3> velocity{-1, -1, -1};
  for (int axis = 0; axis < 3; ++axis) {
    const auto it = std::find(names.begin(), names.end(), std::string(1, "uvw"[axis]));
    if (it != names.end())
      velocity[static_cast<std::size_t>(axis)] = static_cast<int>(it - names.begin());
  }
  const bool has_velocity = velocity[0] >= 0 && velocity[1] >= 0 && velocity[2] >= 0;
  const auto speed = [&](const Eigen::VectorXd& x) {
    if (!has_velocity) return 0.0;
    return std::sqrt(x[velocity[0]] * x[velocity[0]] + x[velocity[1]] * x[velocity[1]] +
                     x[velocity[2]] * x[velocity[2]]);
  };
  for (const Eigen::VectorXd& x : loop.states) {
    for (const int s : reported)
      out.max_abs_state[s] = std::max(out.max_abs_state[s], std::abs(x[s]));
    out.max_speed = std::max(out.max_speed, speed(x));
  }
  if (!scenario.model.is_continuous) return out;
  out.available = true;
  const mpc::SampleFlow flow(scenario.model.A, scenario.model.B, scenario.sample_time_s);
  const std::array<int, 3> positions = mpc::PositionStates(scenario.model.C);
  const std::vector<geometry::Box> boxes = Obstacles(scenario, 0.0);
  const mpc::StateLimits& limits = scenario.limits.state;
  for (std::size_t k = 0; k + 1 < loop.states.size() && k < loop.steps.size(); ++k) {
    const Eigen::VectorXd& x = loop.states[k];
    const Eigen::VectorXd& u = loop.steps[k].input;
    SampleStates states(flow, x, u);
    geometry::Curve curve;
    curve.duration_s = scenario.sample_time_s;
    curve.position = [&](double t) -> Eigen::Vector3d {
      return scenario.model.C * states.At(t);
    };
    curve.acceleration_bound = [&](double t, double width) -> Eigen::Vector3d {
      const Eigen::VectorXd bound = flow.SecondDerivativeBound(states.At(t), u, width);
      return Eigen::Vector3d(bound[positions[0]], bound[positions[1]], bound[positions[2]]);
    };
    const geometry::CurveCheck check =
        geometry::CheckCurve(curve, boxes, scenario.workspace, geometry::kDefaultContactTolerance,
                             kClearanceTolerance_m);
    out.min_path_clearance = std::min(out.min_path_clearance, check.min_signed_distance);
    out.path_collisions += check.collides ? 1 : 0;
    out.path_outside_workspace += check.leaves_workspace ? 1 : 0;
    out.step_depth.push_back(std::max(0.0, -check.min_signed_distance));
    std::vector<std::string> violated;
    std::vector<double> tolerances;
    for (const int s : reported) {
      const double scale = limits.IsLimited(s) ? limits.bound[s] : std::abs(x[s]);
      tolerances.push_back(kMaximumTolerance * (1.0 + scale));
    }
    const std::vector<mpc::SampleMaximum> maxima =
        mpc::MaximaOverSample(flow, x, u, reported, tolerances);
    for (std::size_t r = 0; r < reported.size(); ++r) {
      const int s = reported[r];
      out.max_abs_state[s] = std::max(out.max_abs_state[s], maxima[r].value);
      if (limits.IsLimited(s) &&
          maxima[r].value > limits.bound[s] + kLimitTolerance * (1.0 + limits.bound[s])) {
        violated.push_back(names[static_cast<std::size_t>(s)]);
      }
    }
    out.limit_violations += violated.empty() ? 0 : 1;
    out.step_violations.push_back(std::move(violated));
    const Eigen::Vector3d a = scenario.model.C * x;
    const Eigen::Vector3d b = scenario.model.C * loop.states[k + 1];
    for (int i = 1; i < 64; ++i) {
      const Eigen::VectorXd& at = states.At(scenario.sample_time_s * i / 64);
      if (has_velocity) out.max_speed = std::max(out.max_speed, speed(at));
      const Eigen::Vector3d chord = a + (b - a) * (i / 64.0);
      out.max_chord_deviation =
          std::max(out.max_chord_deviation, (scenario.model.C * at - chord).norm());
    }
  }
  return out;
}

Query RunQuery(const scenarios::Scenario& scenario,
               const std::function<void(const mpc::StepReport&)>& on_step,
               const std::function<void(const mpc::BnbProgress&)>& on_search) {
  Query query;
  query.strategy = scenario.solver.warm_start;
  const auto world = MakeWorld(scenario);
  query.guide = PlanGuide(scenario, world);
  query.outcome = RunLoop(scenario, world, query.guide, query.strategy, on_step, on_search);
  return query;
}

mpc::HybridMpcProblem StepProblem(const scenarios::Scenario& scenario, int step) {
  const std::string name = "step " + std::to_string(step);
  if (step < 0) throw std::invalid_argument(name + ": must be >= 0");
  const mpc::HybridMpcSpec spec = MakeSpec(scenario);  // first: it rejects what the margins cannot
  const mpc::ClosedLoopSettings settings = MakeLoopSettings(scenario, scenario.solver.warm_start);
  if (mpc::StepHorizon(spec, settings, step) < 1) {
    throw std::invalid_argument(name + ": the terminal equality's arrival step " +
                                std::to_string(spec.horizon) + " has passed, so step " +
                                std::to_string(step) + " has no MIQP");
  }
  const std::shared_ptr<const geometry::CollisionWorld> world = MakeWorld(scenario);
  const planning::GuidePath guide = PlanGuide(scenario, world);
  // The states x_0..x_step of the closed loop, and the guides it planned again
  // up to and with step `step` (the step itself, with its replanning, runs too).
  scenarios::Scenario upto = scenario;
  upto.mpc.max_steps = step + 1;
  const LoopOutcome outcome = RunLoop(upto, world, guide, upto.solver.warm_start);
  const std::vector<Eigen::VectorXd>& states = outcome.loop.states;
  if (static_cast<int>(states.size()) <= step) {
    throw StepNotReached(name + ": the closed loop stopped after " +
                         std::to_string(states.size() - 1) + " steps (" + outcome.loop.message +
                         "), so step " + std::to_string(step) + " has no state");
  }
  // The guide's samples as the closed loop takes them at every step up to this
  // one, for the cost's reference.
  const GuideFollower follower =
      MakeGuideFollower(UsableGuide(scenario, guide), spec, world, MakeGuidePace(scenario));
  mpc::GuideSamples samples;
  for (int k = 0; k <= step; ++k) {
    const Eigen::VectorXd& x = states[static_cast<std::size_t>(k)];
    const int horizon = mpc::StepHorizon(spec, settings, k);
    samples = follower.sample(x, k, horizon);
    for (const auto& [at, fresh] : outcome.replanned_guides) {
      if (at != k) continue;
      follower.replace(fresh);
      samples = follower.sample(x, k, horizon);
    }
  }
  const Eigen::VectorXd& x = states[static_cast<std::size_t>(step)];
  return mpc::BuildHybridMpcProblem(mpc::StepSpec(spec, settings, samples, x, step), x);
}

}  // namespace hmpc::query
