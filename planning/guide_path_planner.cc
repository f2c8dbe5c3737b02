#include "hmpc/planning/guide_path_planner.h"

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstddef>
#include <exception>
#include <sstream>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/SpaceInformation.h>
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/prm/PRMstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>

#include "hmpc/geometry/contract.h"
#include "hmpc/planning/internal/fcl_state_validity_checker.h"
#include "hmpc/planning/internal/ompl_conversions.h"
#include "hmpc/planning/internal/ompl_session.h"

namespace hmpc::planning {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

using Clock = std::chrono::steady_clock;

// Rounds of OMPL shortcutting; each round stops early when it changes nothing.
constexpr int kMaxSimplifyRounds = 5;

std::string Format(const Eigen::Vector3d& v) {
  std::ostringstream out;
  out.precision(17);
  out << "(" << v.x() << ", " << v.y() << ", " << v.z() << ")";
  return out.str();
}

// Why p_W cannot be an endpoint of the guide, or an empty string if it can.
std::string EndpointProblem(const geometry::CollisionWorld& world, const Eigen::Vector3d& p_W,
                            double robot_radius_m, const char* which) {
  if (!p_W.allFinite()) return std::string(which) + " " + Format(p_W) + " is not finite";
  if (!world.IsInWorkspace(p_W)) {
    return std::string(which) + " " + Format(p_W) + " is outside the workspace";
  }
  if (!world.IsSphereFree(p_W, robot_radius_m)) {
    return std::string(which) + " " + Format(p_W) + " is in collision (signed distance " +
           std::to_string(world.SphereDistance(p_W, robot_radius_m)) + " m)";
  }
  return {};
}

ob::PlannerPtr MakePlanner(const GuideSettings& settings, const ob::SpaceInformationPtr& si) {
  switch (settings.algorithm) {
    case GuideAlgorithm::kRrtConnect: {
      auto planner = std::make_shared<og::RRTConnect>(si);
      if (settings.range_m > 0.0) planner->setRange(settings.range_m);
      return planner;
    }
    case GuideAlgorithm::kRrtStar: {
      auto planner = std::make_shared<og::RRTstar>(si);
      if (settings.range_m > 0.0) planner->setRange(settings.range_m);
      return planner;
    }
    case GuideAlgorithm::kPrmStar:
      return std::make_shared<og::PRMstar>(si);
    case GuideAlgorithm::kBitStar:
      // OMPL reserves the name "BITstar" for the r-disc variant and warns when
      // the (default) k-nearest one carries it.
      return std::make_shared<og::BITstar>(si, "kBITstar");
    case GuideAlgorithm::kInformedRrtStar: {
      auto planner = std::make_shared<og::InformedRRTstar>(si);
      if (settings.range_m > 0.0) planner->setRange(settings.range_m);
      return planner;
    }
  }
  throw std::invalid_argument("GuidePathPlanner: unknown GuideAlgorithm " +
                              std::to_string(static_cast<int>(settings.algorithm)));
}

std::vector<Eigen::Vector3d> ToWaypoints(const og::PathGeometric& path) {
  std::vector<Eigen::Vector3d> waypoints;
  waypoints.reserve(path.getStateCount());
  for (std::size_t i = 0; i < path.getStateCount(); ++i) {
    const Eigen::Vector3d p_W = internal::ToPosition(*path.getState(i));
    // Shortcutting can leave coincident vertices; they carry no information.
    if (!waypoints.empty() && p_W == waypoints.back()) continue;
    waypoints.push_back(p_W);
  }
  return waypoints;
}

// Greedy vertex pruning: from each kept vertex jump to the farthest later
// vertex it sees. Deterministic (no random numbers) and exact (every kept
// segment is checked by the world), so it never makes the path invalid.
std::vector<Eigen::Vector3d> PruneVertices(const geometry::CollisionWorld& world,
                                           const std::vector<Eigen::Vector3d>& waypoints,
                                           double robot_radius_m) {
  if (waypoints.size() <= 2) return waypoints;
  std::vector<Eigen::Vector3d> pruned = {waypoints.front()};
  std::size_t i = 0;
  while (i + 1 < waypoints.size()) {
    std::size_t j = waypoints.size() - 1;
    while (j > i + 1 && !world.IsSegmentFree(waypoints[i], waypoints[j], robot_radius_m)) --j;
    pruned.push_back(waypoints[j]);
    i = j;
  }
  return pruned;
}

double Length(const std::vector<Eigen::Vector3d>& waypoints) {
  double length = 0.0;
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
    length += (waypoints[i + 1] - waypoints[i]).norm();
  }
  return length;
}

// Bisection steps on the fraction of one tautening move: the accepted point is
// within 2^-20 of the move's length of the farthest free point found.
constexpr int kTautenBisections = 20;
// A sweep that shortens the path by less than this fraction of its length ends
// the tautening pass.
constexpr double kTautenRelativeTolerance = 1e-9;
// Times the tautening pass splits every segment at its midpoint: once at the
// start, and again whenever a sweep stalls.
constexpr int kTautenMaxSplits = 6;
// No split makes a path of more vertices than this.
constexpr std::size_t kTautenMaxVertices = 64;
// Extra clearance of every segment the tautening pass makes [m]. Tautening
// pulls segments onto box edges, where an exact check with a contact tolerance
// (FCL's here, the slab test of geometry::IsPathCollisionFree in tests) decides
// by rounding; 0.1 mm keeps them out of that band.
constexpr double kTautenMargin_m = 1e-4;

// Length of the corner a-q-b.
double CornerLength(const Eigen::Vector3d& a, const Eigen::Vector3d& q, const Eigen::Vector3d& b) {
  return (q - a).norm() + (b - q).norm();
}

// Tautening (see guide_path_planner.h): moves the interior vertices of a free
// polyline so that the path gets shorter and every segment stays free.
class Tautener {
 public:
  Tautener(const geometry::CollisionWorld& world, double robot_radius_m)
      : world_(world), radius_(robot_radius_m + kTautenMargin_m) {}

  // Runs at most max_sweeps sweeps over *waypoints (endpoints untouched).
  void Run(int max_sweeps, std::vector<Eigen::Vector3d>* waypoints) const {
    std::vector<Eigen::Vector3d>& w = *waypoints;
    if (max_sweeps <= 0 || w.size() < 3) return;  // a single segment is already straight
    int splits = 0;
    for (int sweep = 0; sweep < max_sweeps; ++sweep) {
      const double before = Length(w);
      if (sweep == 0 && 2 * w.size() - 1 <= kTautenMaxVertices) {
        SplitAtMidpoints(&w);
        ++splits;
      }
      for (std::size_t i = 1; i + 1 < w.size(); ++i) MoveVertex(w[i - 1], w[i + 1], &w[i]);
      DropVertices(&w);
      if (!(before - Length(w) > kTautenRelativeTolerance * before)) {
        // Stalled: a vertex held by a segment that grazes an edge cannot move
        // toward its chord. Fresh midpoints on that segment can.
        // A split is followed by at least one sweep, which drops the new
        // vertices again if they do not help.
        if (splits >= kTautenMaxSplits || sweep + 1 >= max_sweeps ||
            2 * w.size() - 1 > kTautenMaxVertices) {
          break;
        }
        SplitAtMidpoints(&w);
        ++splits;
      }
    }
  }

 private:
  // A sub-segment of a free segment is free, so the midpoints need no check.
  // They give a path whose one far vertex must become two bends (around two
  // edges of a box) the vertices to do it.
  static void SplitAtMidpoints(std::vector<Eigen::Vector3d>* waypoints) {
    std::vector<Eigen::Vector3d> split;
    split.reserve(2 * waypoints->size());
    for (std::size_t i = 0; i + 1 < waypoints->size(); ++i) {
      split.push_back((*waypoints)[i]);
      split.push_back(0.5 * ((*waypoints)[i] + (*waypoints)[i + 1]));
    }
    split.push_back(waypoints->back());
    *waypoints = std::move(split);
  }

  bool IsCornerFree(const Eigen::Vector3d& a, const Eigen::Vector3d& q,
                    const Eigen::Vector3d& b) const {
    return world_.IsInWorkspace(q) && world_.IsSegmentFree(a, q, radius_) &&
           world_.IsSegmentFree(q, b, radius_);
  }

  // Moves *q toward target as far as the corner a-q-b stays free: the whole way
  // if that is free, else the largest free fraction found by bisection (free
  // fractions need not form an interval; bisection keeps a free one). The
  // length |q - a| + |b - q| is convex along the move, and target minimizes it
  // on the move's line, so no fraction lengthens the corner; the comparison
  // guards against rounding.
  void MoveToward(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& target,
                  Eigen::Vector3d* q) const {
    const Eigen::Vector3d step = target - *q;
    if (!(step.norm() > 1e-12 * (1.0 + q->norm()))) return;
    const double old_length = CornerLength(a, *q, b);
    Eigen::Vector3d best = *q;
    if (IsCornerFree(a, target, b)) {
      best = target;
    } else {
      double lo = 0.0;
      double hi = 1.0;
      for (int k = 0; k < kTautenBisections; ++k) {
        const double mid = 0.5 * (lo + hi);
        const Eigen::Vector3d candidate = *q + mid * step;
        if (IsCornerFree(a, candidate, b)) {
          lo = mid;
          best = candidate;
        } else {
          hi = mid;
        }
      }
    }
    if (CornerLength(a, best, b) <= old_length) *q = best;
  }

  // One vertex: toward the closest point of the chord a-b (the corner's
  // shortest replacement), then along each axis to the minimizer of the corner
  // length on that line. The axis moves let a vertex held by a box slide along
  // the box's (axis-aligned) edge, where the shortest path bends.
  void MoveVertex(const Eigen::Vector3d& a, const Eigen::Vector3d& b, Eigen::Vector3d* q) const {
    const Eigen::Vector3d chord = b - a;
    const double chord_squared = chord.squaredNorm();
    const double s =
        chord_squared > 0.0 ? std::clamp((*q - a).dot(chord) / chord_squared, 0.0, 1.0) : 0.0;
    MoveToward(a, b, a + s * chord, q);
    for (int axis = 0; axis < 3; ++axis) {
      // On the line q + t e_axis the corner length is
      // sqrt((t - a_axis)² + r_a²) + sqrt((t - b_axis)² + r_b²), smallest where
      // the unfolded straight line from a to b crosses it.
      Eigen::Vector3d off_a = *q - a;
      Eigen::Vector3d off_b = *q - b;
      off_a(axis) = 0.0;
      off_b(axis) = 0.0;
      const double r_a = off_a.norm();
      const double r_b = off_b.norm();
      if (!(r_a + r_b > 0.0)) continue;
      Eigen::Vector3d target = *q;
      target(axis) = a(axis) + (b(axis) - a(axis)) * r_a / (r_a + r_b);
      MoveToward(a, b, target, q);
    }
  }

  // Drops every interior vertex whose neighbours see each other (front to back).
  void DropVertices(std::vector<Eigen::Vector3d>* waypoints) const {
    std::vector<Eigen::Vector3d>& w = *waypoints;
    std::size_t i = 1;
    while (i + 1 < w.size()) {
      if (world_.IsSegmentFree(w[i - 1], w[i + 1], radius_)) {
        w.erase(w.begin() + static_cast<std::ptrdiff_t>(i));
      } else {
        ++i;
      }
    }
  }

  const geometry::CollisionWorld& world_;
  double radius_;
};

// The index of the first segment that collides or leaves the workspace, or -1.
int FirstBadSegment(const geometry::CollisionWorld& world,
                    const std::vector<Eigen::Vector3d>& waypoints, double robot_radius_m) {
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
    if (!world.IsInWorkspace(waypoints[i + 1]) ||
        !world.IsSegmentFree(waypoints[i], waypoints[i + 1], robot_radius_m)) {
      return static_cast<int>(i);
    }
  }
  return -1;
}

}  // namespace

GuidePathPlanner::GuidePathPlanner(std::shared_ptr<const geometry::CollisionWorld> world,
                                   GuideSettings settings)
    : world_(std::move(world)), settings_(std::move(settings)) {
  HMPC_THROW_UNLESS(world_ != nullptr, "world must not be null");
  if (const auto violation = settings_.Validate()) throw std::invalid_argument(*violation);
}

void GuidePathPlanner::set_settings(const GuideSettings& settings) {
  if (const auto violation = settings.Validate()) throw std::invalid_argument(*violation);
  settings_ = settings;
}

double GuideCost(const GuideSettings& settings, const std::vector<Eigen::Vector3d>& waypoints) {
  const std::array<double, 3>& v = settings.axis_speed_m_s;
  const bool timed = std::isfinite(v[0]) || std::isfinite(v[1]) || std::isfinite(v[2]);
  double cost = 0.0;
  for (std::size_t i = 0; i + 1 < waypoints.size(); ++i) {
    const Eigen::Vector3d d = waypoints[i + 1] - waypoints[i];
    if (!timed) {
      cost += d.norm();
      continue;
    }
    double time = 0.0;
    for (int a = 0; a < 3; ++a) time = std::max(time, std::abs(d[a]) / v[static_cast<size_t>(a)]);
    cost += time;
  }
  return cost;
}

GuidePath GuidePathPlanner::Plan(const Eigen::Vector3d& p_W_start,
                                 const Eigen::Vector3d& p_W_goal) const {
  const Clock::time_point started = Clock::now();
  const std::chrono::duration<double> budget(settings_.time_limit_s);
  GuidePath best;
  std::int64_t iterations = 0;
  int run = 0;
  for (int attempt = 0; attempt < settings_.attempts; ++attempt) {
    if (attempt > 0 && Clock::now() - started >= budget) break;
    // seed, seed + 1, ... in [1, 2^32 - 1]: OMPL rejects 0.
    const auto seed = static_cast<std::uint32_t>(
        (static_cast<std::uint64_t>(settings_.seed) - 1 + static_cast<std::uint64_t>(attempt)) %
            0xFFFFFFFFull +
        1);
    GuidePath one = PlanWithSeed(p_W_start, p_W_goal, seed, started);
    ++run;
    iterations += one.iterations;
    // A direct path, a bad endpoint or a failed planner: no attempt can do better.
    if (one.direct || one.status == GuideStatus::kInvalidStart ||
        one.status == GuideStatus::kInvalidGoal || one.status == GuideStatus::kPlannerError) {
      return one;
    }
    one.seed = seed;
    one.cost = GuideCost(settings_, one.waypoints);
    const bool better =
        attempt == 0 || (one.status == GuideStatus::kFound &&
                         (best.status != GuideStatus::kFound || one.cost < best.cost));
    if (better) best = std::move(one);
  }
  best.attempts = run;
  best.iterations = iterations;
  best.time_s = std::chrono::duration<double>(Clock::now() - started).count();
  return best;
}

GuidePath GuidePathPlanner::PlanWithSeed(const Eigen::Vector3d& p_W_start,
                                         const Eigen::Vector3d& p_W_goal, std::uint32_t seed,
                                         Clock::time_point started) const {
  const double radius = settings_.robot_radius_m;
  GuidePath result;
  const auto finish = [&](GuideStatus status, std::string message) {
    result.status = status;
    result.message = std::move(message);
    if (!HasSolution(status) && status != GuideStatus::kApproximate) result.waypoints.clear();
    result.length_m = Length(result.waypoints);
    result.time_s = std::chrono::duration<double>(Clock::now() - started).count();
    return result;
  };

  try {
    if (std::string problem = EndpointProblem(*world_, p_W_start, radius, "start");
        !problem.empty()) {
      return finish(GuideStatus::kInvalidStart, std::move(problem));
    }
    if (std::string problem = EndpointProblem(*world_, p_W_goal, radius, "goal");
        !problem.empty()) {
      return finish(GuideStatus::kInvalidGoal, std::move(problem));
    }
    if (world_->IsSegmentFree(p_W_start, p_W_goal, radius)) {
      result.direct = true;
      result.waypoints = {p_W_start, p_W_goal};
      return finish(GuideStatus::kFound, "");
    }

    const internal::ScopedOmplSession session(seed);
    const geometry::Box& workspace = world_->workspace();
    auto space = std::make_shared<ob::RealVectorStateSpace>(3);
    ob::RealVectorBounds bounds(3);
    for (int i = 0; i < 3; ++i) {
      bounds.setLow(static_cast<unsigned int>(i), workspace.min_W(i));
      bounds.setHigh(static_cast<unsigned int>(i), workspace.max_W(i));
    }
    space->setBounds(bounds);
    auto si = std::make_shared<ob::SpaceInformation>(space);
    si->setStateValidityChecker(
        std::make_shared<internal::FclStateValidityChecker>(si, world_, radius));
    si->setMotionValidator(std::make_shared<internal::ExactMotionValidator>(si, world_, radius));
    si->setup();

    ob::ScopedState<ob::RealVectorStateSpace> start(space);
    ob::ScopedState<ob::RealVectorStateSpace> goal(space);
    internal::SetPosition(p_W_start, start.get());
    internal::SetPosition(p_W_goal, goal.get());
    auto problem = std::make_shared<ob::ProblemDefinition>(si);
    problem->setStartAndGoalStates(start, goal);
    // Cost threshold 0 can never be met, so the optimizing planners refine
    // until the iteration or time limit.
    auto objective = std::make_shared<ob::PathLengthOptimizationObjective>(si);
    objective->setCostThreshold(ob::Cost(0.0));
    problem->setOptimizationObjective(objective);

    const ob::PlannerPtr planner = MakePlanner(settings_, si);
    planner->setProblemDefinition(problem);
    planner->setup();

    // Iterations, with time only as a safety net. Atomic: PRM* evaluates the
    // condition from a second thread.
    auto iterations = std::make_shared<std::atomic<std::int64_t>>(0);
    auto timed_out = std::make_shared<std::atomic<bool>>(false);
    const Clock::time_point deadline =
        started + std::chrono::duration_cast<Clock::duration>(
                      std::chrono::duration<double>(settings_.time_limit_s));
    const std::int64_t max_iterations = settings_.EffectiveMaxIterations();
    const ob::PlannerTerminationCondition stop([iterations, timed_out, deadline, max_iterations] {
      if (iterations->fetch_add(1) + 1 > max_iterations) return true;
      if (Clock::now() >= deadline) {
        timed_out->store(true);
        return true;
      }
      return false;
    });
    GuideStatus status = internal::ToGuideStatus(planner->solve(stop));
    result.iterations = iterations->load();
    result.time_limit_reached = timed_out->load();

    if (status == GuideStatus::kFound || status == GuideStatus::kApproximate) {
      auto* path = problem->getSolutionPath()->as<og::PathGeometric>();
      if (settings_.simplify) {
        og::PathSimplifier simplifier(si);
        for (int round = 0; round < kMaxSimplifyRounds; ++round) {
          bool changed = simplifier.reduceVertices(*path);
          changed = simplifier.shortcutPath(*path) || changed;
          if (!changed) break;
        }
      }
      result.waypoints = ToWaypoints(*path);
      if (settings_.simplify) {
        result.waypoints = PruneVertices(*world_, result.waypoints, radius);
        Tautener(*world_, radius).Run(settings_.tauten_sweeps, &result.waypoints);
      }
    }
    result.planner_log = session.messages();

    switch (status) {
      case GuideStatus::kFound:
      case GuideStatus::kApproximate: {
        if (result.waypoints.empty() || result.waypoints.front() != p_W_start ||
            (status == GuideStatus::kFound && result.waypoints.back() != p_W_goal)) {
          return finish(GuideStatus::kPlannerError,
                        "OMPL's path does not start at the start or end at the goal");
        }
        // Belt and braces: every motion was checked exactly while planning and
        // simplifying; a failure here is a bug, reported rather than returned.
        if (const int bad = FirstBadSegment(*world_, result.waypoints, radius); bad >= 0) {
          return finish(GuideStatus::kPlannerError,
                        "internal error: segment " + std::to_string(bad) +
                            " of OMPL's path collides or leaves the workspace");
        }
        return finish(status, status == GuideStatus::kFound
                                  ? ""
                                  : "approximate path: the goal was not reached within the "
                                    "iteration or time limit");
      }
      case GuideStatus::kNotFound:
        return finish(status, result.time_limit_reached ? "no path within the time limit"
                                                        : "no path within the iteration limit");
      case GuideStatus::kInvalidStart:
        return finish(status, "OMPL rejected the start");
      case GuideStatus::kInvalidGoal:
        return finish(status, "OMPL rejected the goal");
      case GuideStatus::kNotSolved:
      case GuideStatus::kPlannerError:
        break;
    }
    return finish(GuideStatus::kPlannerError, "OMPL failed (status other than a solution)");
  } catch (const std::exception& e) {
    return finish(GuideStatus::kPlannerError, std::string("exception while planning: ") + e.what());
  }
}

}  // namespace hmpc::planning
