#include "hmpc/mpc/closed_loop.h"

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <new>
#include <sstream>
#include <utility>

#include "hmpc/geometry/contract.h"
#include "hmpc/mpc/miqp/branch_and_bound.h"
#include "hmpc/mpc/miqp/face_branch_and_bound.h"

namespace hmpc::mpc {
namespace {

// The timed guide's repair (FaceBranchAndBound's second root hint) times the
// guide by the root's plan scaled about p_0 to this pace. Measured with trial
// builds that varied it, over the suite's steps that branch, with one guide
// attempt: the first incumbent came from the warm start in 127 of 186 with the
// root's pace alone, 180 with a repair at 0.7, 179 at 0.5. Under a QP budget
// the guide's own samples at this pace are the first QP's hint; over the suite
// at a budget of 1 QP per step, `guide` reached 5 of 17 scenes at pace 1, 15
// at 0.5, 16 at 0.7, 14 at 0.85.
constexpr double kRepairPace = 0.7;

// The branch and bound of the step, kept across steps so its workspaces are
// reused; rebuilt only when a step's MIQP is larger than any before. The avoid
// formulation goes to the branch and bound over face choices, whose relaxations
// keep only the decided faces (orders of magnitude fewer nodes than big-M, see
// face_branch_and_bound.h); the paper formulation to the generic one.
class StepSolver {
 public:
  explicit StepSolver(const BnbSettings& settings) : settings_(settings) {}

  /// The solves from now on stop after `seconds` (0: no limit).
  void set_time_limit(double seconds) {
    settings_.time_limit_s = seconds;
    if (face_) face_->set_settings(settings_);
    if (generic_) generic_->set_settings(settings_);
  }

  /// Sizes the search's workspaces for `problem` (part of a step's set-up).
  void Fit(const HybridMpcProblem& problem) {
    if (!problem.paper) {
      const DisjunctiveQp& d = problem.disjunctive;
      const int rows = d.base.num_constraints();  // face rows bound base rows
      if (!face_ || face_->max_continuous() < d.num_continuous() ||
          face_->max_constraints() < rows || face_->max_binaries() < d.num_binaries()) {
        // The rows and groups change from step to step as boxes come within
        // reach: grow by half again, so that a loop sizes its workspaces a few
        // times, not once per new box.
        const auto grown = [](int have, int need) {
          return need <= have ? have : std::max(need, have + have / 2);
        };
        const bool had = face_ != nullptr;
        face_ = std::make_unique<FaceBranchAndBound>(
            had ? grown(face_->max_continuous(), d.num_continuous()) : d.num_continuous(),
            had ? grown(face_->max_constraints(), rows) : rows,
            had ? grown(face_->max_binaries(), d.num_binaries()) : d.num_binaries(), settings_);
      }
      return;
    }
    const Miqp& miqp = problem.miqp;
    if (!generic_ || !Fits(generic_->max_variables(), generic_->max_constraints(),
                           generic_->max_binaries(), miqp)) {
      generic_ = std::make_unique<BranchAndBound>(miqp.num_variables(), miqp.num_constraints(),
                                                  miqp.num_binaries(), settings_);
    }
  }

  /// @param initial_point the previous plan's inputs shifted by one sample, or null.
  /// @param root_hint avoid only: asked at the root (FaceBranchAndBound), or null.
  BnbStatus Solve(const HybridMpcProblem& problem, const BinaryHint& hint, BnbResult* result,
                  const Eigen::VectorXd* initial_point = nullptr,
                  const RootHint* root_hint = nullptr) {
    Fit(problem);
    if (!problem.paper) {
      return face_->Solve(problem.disjunctive, hint, result, nullptr, initial_point, root_hint);
    }
    return generic_->Solve(problem.miqp, hint, result);
  }

 private:
  static bool Fits(int max_variables, int max_constraints, int max_binaries, const Miqp& miqp) {
    return max_variables >= miqp.num_variables() && max_constraints >= miqp.num_constraints() &&
           max_binaries >= miqp.num_binaries();
  }

  BnbSettings settings_;
  std::unique_ptr<BranchAndBound> generic_;
  std::unique_ptr<FaceBranchAndBound> face_;
};

// The faces of the guide timed by `plan` (p_0..p_N) flown at `pace` of its
// own pace, scaled about p_0 (TimeGuideByPlan), for every group.
Eigen::VectorXi TimedGuideHint(const HybridMpcProblem& problem,
                               const std::vector<Eigen::Vector3d>& path_ahead,
                               std::vector<Eigen::Vector3d> plan, double pace) {
  for (std::size_t j = 1; j < plan.size(); ++j) plan[j] = plan[0] + pace * (plan[j] - plan[0]);
  return HintFromGuide(problem, TimeGuideByPlan(path_ahead, plan), /*every_group=*/true);
}

BinaryHint MakeHint(WarmStartStrategy strategy, const HybridMpcProblem& problem,
                    const GuideSamples& guide_samples, const StepReport* previous) {
  const int nb = problem.num_binaries();
  if (nb == 0) return std::nullopt;
  const bool has_previous = previous != nullptr && previous->delta.size() == nb;
  switch (strategy) {
    case WarmStartStrategy::kNone:
      return std::nullopt;
    case WarmStartStrategy::kGuide:
      return HintFromGuide(problem, guide_samples.positions);
    case WarmStartStrategy::kShift:
      if (!has_previous) return std::nullopt;
      return ShiftBinaryAssignment(problem, previous->delta, Eigen::VectorXi::Constant(nb, -1));
    case WarmStartStrategy::kGuideAndShift: {
      if (!has_previous) return HintFromGuide(problem, guide_samples.positions);
      return GuideAndShiftHint(problem, guide_samples, *previous);
    }
    case WarmStartStrategy::kOptimal:
      return std::nullopt;  // the caller's cold solve gives it
  }
  return std::nullopt;
}

}  // namespace

Eigen::VectorXi GuideAndShiftHint(const HybridMpcProblem& problem,
                                  const GuideSamples& guide_samples, const StepReport& previous) {
  const std::vector<Eigen::Vector3d>& before = previous.predicted_positions;
  Eigen::VectorXi last_step;
  if (problem.paper || guide_samples.path_ahead.empty() ||
      static_cast<int>(before.size()) != problem.index.horizon + 1) {
    last_step = HintFromGuide(problem, guide_samples.positions);
  } else {
    // The previous plan one sample on, p_1..p_N, and p_N + (p_N − p_{N−1}).
    std::vector<Eigen::Vector3d> plan(before.begin() + 1, before.end());
    plan.push_back(before.back() + (before.back() - before[before.size() - 2]));
    last_step = HintFromGuide(problem, TimeGuideByPlan(guide_samples.path_ahead, plan),
                              /*every_group=*/true);
  }
  return ShiftBinaryAssignment(problem, previous.delta, last_step);
}

std::string_view ToString(WarmStartStrategy strategy) {
  switch (strategy) {
    case WarmStartStrategy::kNone:
      return "none";
    case WarmStartStrategy::kGuide:
      return "guide";
    case WarmStartStrategy::kShift:
      return "shift";
    case WarmStartStrategy::kGuideAndShift:
      return "guide+shift";
    case WarmStartStrategy::kOptimal:
      return "optimal";
  }
  return "unknown WarmStartStrategy";
}

std::ostream& operator<<(std::ostream& out, WarmStartStrategy strategy) {
  return out << ToString(strategy);
}

std::string_view ToString(CostReference reference) {
  switch (reference) {
    case CostReference::kGoal:
      return "goal";
    case CostReference::kGuideVertex:
      return "guide";
    case CostReference::kGuideProgress:
      return "progress";
  }
  return "unknown CostReference";
}

std::string_view ToString(ClosedLoopStatus status) {
  switch (status) {
    case ClosedLoopStatus::kNotRun:
      return "not_run";
    case ClosedLoopStatus::kReached:
      return "reached";
    case ClosedLoopStatus::kNotReached:
      return "not_reached";
    case ClosedLoopStatus::kInfeasible:
      return "infeasible";
    case ClosedLoopStatus::kLimit:
      return "limit";
    case ClosedLoopStatus::kError:
      return "error";
    case ClosedLoopStatus::kStalled:
      return "stalled";
    case ClosedLoopStatus::kNoSolution:
      return "no_solution";
  }
  return "unknown ClosedLoopStatus";
}

std::ostream& operator<<(std::ostream& out, ClosedLoopStatus status) {
  return out << ToString(status);
}

std::optional<std::string> ClosedLoopSettings::Validate() const {
  std::ostringstream out;
  if (!(max_steps >= 1)) {
    out << "ClosedLoopSettings::max_steps = " << max_steps << "; must be >= 1";
    return out.str();
  }
  if (!(goal_tolerance_m > 0.0 && std::isfinite(goal_tolerance_m))) {
    out << "ClosedLoopSettings::goal_tolerance_m = " << goal_tolerance_m
        << "; must be finite and > 0";
    return out.str();
  }
  if (!(stall_steps >= 0)) {
    out << "ClosedLoopSettings::stall_steps = " << stall_steps << "; must be >= 0";
    return out.str();
  }
  if (!(stall_gain_m > 0.0 && std::isfinite(stall_gain_m))) {
    out << "ClosedLoopSettings::stall_gain_m = " << stall_gain_m << "; must be finite and > 0";
    return out.str();
  }
  if (!(corridor_m > 0.0)) {
    out << "ClosedLoopSettings::corridor_m = " << corridor_m << "; must be > 0 (+inf: never)";
    return out.str();
  }
  if (std::optional<std::string> error = bnb.Validate()) return error;
  return std::nullopt;
}

int StepHorizon(const HybridMpcSpec& spec, const ClosedLoopSettings& settings, int k) {
  const bool shrinking = settings.shrink_horizon && spec.terminal == TerminalKind::kEquality;
  return shrinking ? spec.horizon - k : spec.horizon;
}

HybridMpcSpec StepSpec(const HybridMpcSpec& spec, const ClosedLoopSettings& settings,
                       const GuideSamples& samples, const Eigen::VectorXd& x, int k) {
  HybridMpcSpec step_spec = spec;
  const int horizon = StepHorizon(spec, settings, k);
  HMPC_THROW_UNLESS(horizon >= 1, "step " + std::to_string(k) + " is past the arrival step " +
                                      std::to_string(spec.horizon) + " of the terminal equality");
  step_spec.horizon = horizon;
  const bool needs_guide =
      settings.warm_start != WarmStartStrategy::kNone || settings.reference != CostReference::kGoal;
  if (needs_guide) {
    HMPC_THROW_UNLESS(static_cast<int>(samples.positions.size()) == horizon + 1,
                      "the guide sampler returned " + std::to_string(samples.positions.size()) +
                          " positions; expected horizon + 1 = " + std::to_string(horizon + 1));
  }
  const std::array<int, 3> position_states = PositionStates(spec.model.C);
  switch (settings.reference) {
    case CostReference::kGoal:
      break;
    case CostReference::kGuideVertex:
      step_spec.x_reference = spec.x_goal;
      for (int axis = 0; axis < 3; ++axis) {
        step_spec.x_reference(position_states[static_cast<std::size_t>(axis)]) =
            samples.reference[axis];
      }
      break;
    case CostReference::kGuideProgress:
      HMPC_THROW_UNLESS(
          static_cast<int>(samples.stage_references.size()) == horizon + 1,
          "the guide sampler returned " + std::to_string(samples.stage_references.size()) +
              " stage references; expected horizon + 1 = " + std::to_string(horizon + 1));
      step_spec.stage_references = samples.stage_references;
      break;
  }
  PaperEncoding* paper = step_spec.paper();
  if (paper != nullptr && settings.reachable_state_bounds) {
    // The hull of x_0..x_{N-1}; at N = 1 that is the single point x_0, whose
    // position "box" is empty, so take one step more: a larger hull is as sound.
    paper->state_bounds = ReachableStateBounds(spec.model, x, spec.u_lower, spec.u_upper,
                                               std::max(horizon, 2), spec.workspace);
    paper->enforce_state_bounds = false;  // they hold for every admissible input
  }
  // The loop's first sample starts from x_start, which no row constrained; every
  // later step starts where the previous step's first sample, constrained by the
  // same rows, ended (flown_path.h): the spec's path_margins then hold for sample 0.
  AvoidEncoding* avoid = step_spec.avoid();
  if (avoid != nullptr && k > 0) avoid->first_path_margins = PathMargins{Eigen::VectorXd(), true};
  return step_spec;
}

namespace {

// Ends the loop before step k if the goal is reached, max_steps is spent or the
// terminal equality's arrival step has passed: true, with the result's status
// and message. *horizon is step k's horizon.
bool LoopEnds(const HybridMpcSpec& spec, const ClosedLoopSettings& settings, int k, double distance,
              int* horizon, ClosedLoopResult* result) {
  std::ostringstream message;
  if (distance <= settings.goal_tolerance_m) {
    result->status = ClosedLoopStatus::kReached;
    message << "reached the goal in " << k << " steps (" << distance << " m from it)";
  } else if (k == settings.max_steps) {
    result->status = ClosedLoopStatus::kNotReached;
    message << "not reached after max_steps = " << k << " steps (" << distance
            << " m from the goal)";
  } else if (*horizon = StepHorizon(spec, settings, k); *horizon < 1) {
    result->status = ClosedLoopStatus::kNotReached;
    message << "the terminal equality's arrival step " << spec.horizon << " has passed, "
            << distance << " m from the goal";
  } else {
    return false;
  }
  result->message = message.str();
  return true;
}

// Progress along the guide and distance to the goal at every step since the
// last replanning (or the start), to tell a stall.
class StallWatch {
 public:
  // Records a step; true if it ends stall_steps steps without gain along the
  // guide nor toward the goal.
  bool Record(double progress_m, double distance, const ClosedLoopSettings& settings) {
    progress_.push_back(progress_m);
    distances_.push_back(distance);
    if (replanned_since_gain_ && Gained(0, settings)) replanned_since_gain_ = false;
    return settings.stall_steps > 0 && static_cast<int>(progress_.size()) > settings.stall_steps &&
           !Gained(progress_.size() - 1 - static_cast<std::size_t>(settings.stall_steps), settings);
  }
  // The guide was planned again at this step: the record starts over.
  void Replanned(double progress_m, double distance) {
    replanned_since_gain_ = true;
    progress_.assign(1, progress_m);
    distances_.assign(1, distance);
  }
  // A replanning that no gain has followed yet.
  [[nodiscard]] bool replanned_since_gain() const { return replanned_since_gain_; }

 private:
  [[nodiscard]] bool Gained(std::size_t from, const ClosedLoopSettings& settings) const {
    const bool along = !std::isnan(progress_[from]) && !std::isnan(progress_.back()) &&
                       progress_.back() - progress_[from] >= settings.stall_gain_m;
    return along || distances_[from] - distances_.back() >= settings.stall_gain_m;
  }

  std::vector<double> progress_, distances_;
  bool replanned_since_gain_ = false;
};

// A stall, or a vehicle out of the guide's corridor: plans the guide again and
// draws the step's samples anew (*replanned). False, with the result's status
// and message, if the loop ends stalled.
bool ReplanIfStuck(const ClosedLoopSettings& settings, const GuideSampler& guide,
                   const GuideReplanner& replan, const Eigen::VectorXd& x, int k, int horizon,
                   double distance, StallWatch* watch, GuideSamples* samples, bool* replanned,
                   ClosedLoopResult* result) {
  *replanned = false;
  const bool stalled = watch->Record(samples->progress_m, distance, settings);
  const bool off_corridor = settings.reference == CostReference::kGuideProgress &&
                            samples->off_guide_m > settings.corridor_m;
  if (!stalled && !off_corridor) return true;
  std::ostringstream message;
  message << "stalled at step " << k << ", " << distance << " m from the goal: less than "
          << settings.stall_gain_m << " m gained in " << settings.stall_steps << " steps";
  if (stalled && (watch->replanned_since_gain() || !replan)) {
    result->status = ClosedLoopStatus::kStalled;
    message << (replan ? ", and planning the guide again did not help"
                       : " (no replanning available)");
    result->message = message.str();
    return false;
  }
  if (replan && replan(x, k)) {
    *replanned = true;
    ++result->replans;
    *samples = guide(x, k, horizon);
    watch->Replanned(samples->progress_m, distance);
    return true;
  }
  if (!stalled) return true;
  result->status = ClosedLoopStatus::kStalled;
  message << ", and no new guide was found from there";
  result->message = message.str();
  return false;
}

// The previous plan's inputs one sample on (its last input repeated), horizon
// samples; empty without a previous plan.
Eigen::VectorXd ShiftedInputs(const StepReport* last, int horizon, int nu) {
  Eigen::VectorXd shifted;
  if (last == nullptr || last->plan_inputs.size() < nu) return shifted;
  const int carried = static_cast<int>(last->plan_inputs.size()) / nu - 1;
  shifted.resize(horizon * nu);
  for (int j = 0; j < horizon; ++j) {
    shifted.segment(j * nu, nu) = last->plan_inputs.segment(std::min(j + 1, carried) * nu, nu);
  }
  return shifted;
}

// The step's plan from a search that found one: objective, binaries, first
// input, predicted positions and inputs.
void RecordPlan(const DiscreteModel& model, const HybridMpcProblem& problem, int horizon,
                const BnbResult& bnb_result, StepReport* step) {
  step->objective = bnb_result.info.upper_bound;
  const double constant = problem.paper ? problem.miqp.constant : problem.disjunctive.constant;
  step->objective_scale = std::max({1.0, std::abs(step->objective), std::abs(constant)});
  step->delta = bnb_result.delta;
  step->input.resize(model.num_inputs());
  for (int i = 0; i < model.num_inputs(); ++i) {
    step->input[i] = bnb_result.x[problem.index.Input(0, i)];
  }
  for (int j = 0; j <= horizon; ++j) {
    step->predicted_positions.push_back(model.C * problem.PredictedState(j, bnb_result.x));
  }
  step->plan_inputs = bnb_result.x.head(horizon * model.num_inputs());
}

// No solution: flies the previous plan one sample on, if one is left and it
// starts where the vehicle is (it does: the loop applies the plans exactly).
bool FlyPreviousPlan(const DiscreteModel& model, const Eigen::VectorXd& x, const StepReport* last,
                     StepReport* step) {
  const int nu = model.num_inputs();
  if (last == nullptr || last->plan_inputs.size() < 2 * nu ||
      last->predicted_positions.size() !=
          static_cast<std::size_t>(last->plan_inputs.size() / nu + 1) ||
      !((model.C * x - last->predicted_positions[1]).norm() <=
        1e-6 * (1.0 + last->predicted_positions[1].norm()))) {
    return false;
  }
  step->fallback = true;
  step->input = last->plan_inputs.segment(nu, nu);
  step->plan_inputs = last->plan_inputs.tail(last->plan_inputs.size() - nu);
  step->predicted_positions.assign(last->predicted_positions.begin() + 1,
                                   last->predicted_positions.end());
  return true;
}

// How the loop ends when step k's search found no plan and nothing could fly.
void EndWithoutPlan(const ClosedLoopSettings& settings, int k, const BnbResult& bnb_result,
                    ClosedLoopResult* result) {
  std::ostringstream message;
  message << "step " << k << ": branch and bound ended " << ToString(bnb_result.status);
  if (!bnb_result.info.message.empty()) message << " (" << bnb_result.info.message << ")";
  result->message = message.str();
  switch (bnb_result.status) {
    case BnbStatus::kInfeasible:
      result->status = ClosedLoopStatus::kInfeasible;
      break;
    case BnbStatus::kLimitNoSolution:
      result->status = settings.fallback ? ClosedLoopStatus::kNoSolution : ClosedLoopStatus::kLimit;
      break;
    case BnbStatus::kNotSolved:
    case BnbStatus::kOptimal:
    case BnbStatus::kFeasible:
    case BnbStatus::kRelaxationFailed:
    case BnbStatus::kInvalidInput:
      result->status = ClosedLoopStatus::kError;
      break;
  }
}

}  // namespace

ClosedLoopResult RunClosedLoop(const HybridMpcSpec& spec, const Eigen::VectorXd& x_start,
                               const ClosedLoopSettings& settings, const GuideSampler& guide,
                               const std::function<void(const StepReport&)>& on_step,
                               const GuideReplanner& replan) {
  if (std::optional<std::string> error = settings.Validate()) {
    throw std::invalid_argument(*error);
  }
  Validate(spec);
  const DiscreteModel& model = spec.model;
  HMPC_THROW_UNLESS(x_start.size() == model.num_states() && x_start.allFinite(),
                    "x_start must hold " + std::to_string(model.num_states()) + " finite values");
  const bool needs_guide =
      settings.warm_start != WarmStartStrategy::kNone || settings.reference != CostReference::kGoal;
  HMPC_THROW_UNLESS(!needs_guide || static_cast<bool>(guide),
                    "a guide sampler is required by the warm start or the reference");

  const Eigen::Vector3d p_goal = model.C * spec.x_goal;
  const int nu = model.num_inputs();
  ClosedLoopResult result;
  result.states.push_back(x_start);
  StepSolver solver(settings.bnb);
  BnbResult bnb_result;
  StallWatch watch;
  HybridMpcBuilder builder;

  // A resource failure ends the loop as an outcome, naming the step, never as bad input.
  int k = 0;
  try {
    for (;; ++k) {
      const Eigen::VectorXd& x = result.states.back();
      const double distance = (model.C * x - p_goal).norm();
      int horizon = 0;
      if (LoopEnds(spec, settings, k, distance, &horizon, &result)) break;
      if (k == 0 && spec.avoid() != nullptr) {
        // The loop's set-up, in no step's time: the first step's structure, at x_start.
        const auto prepare_start = std::chrono::steady_clock::now();
        HybridMpcSpec first = spec;
        first.horizon = horizon;
        first.stage_references.clear();  // the step's own come with its spec
        solver.Fit(builder.Build(first, x_start));
        result.prepare_time_s =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - prepare_start).count();
      }
      // solver.time_limit bounds the whole step: from here to the end of its search.
      const auto step_start = std::chrono::steady_clock::now();
      const auto since = [](std::chrono::steady_clock::time_point start) {
        return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
      };
      GuideSamples samples;
      if (needs_guide || (settings.stall_steps > 0 && guide)) samples = guide(x, k, horizon);
      const auto setup_start = std::chrono::steady_clock::now();
      bool replanned = false;
      if (!ReplanIfStuck(settings, guide, replan, x, k, horizon, distance, &watch, &samples,
                         &replanned, &result)) {
        break;
      }
      const HybridMpcSpec step_spec = StepSpec(spec, settings, samples, x, k);
      // The disjunctive form alone for the avoid steps (FaceBranchAndBound), with
      // what no x0 moves kept from the step before (HybridMpcBuilder).
      const HybridMpcProblem& problem = builder.Build(step_spec, x);
      solver.Fit(problem);  // the search's workspaces are set-up too
      const double setup_s = since(setup_start);
      const StepReport* previous = result.steps.empty() ? nullptr : &result.steps.back();
      // The guide timed by the root relaxation's plan, whose positions fly at the
      // model's pace: faces that the dynamics can meet. It replaces the guide's
      // own samples, which run at top speed ahead of a vehicle that starts from
      // rest (their faces were infeasible in most suite steps that branch).
      const bool timed = (settings.warm_start == WarmStartStrategy::kGuide ||
                          settings.warm_start == WarmStartStrategy::kGuideAndShift) &&
                         !samples.path_ahead.empty() && !problem.paper;
      const bool shifted_hint = settings.warm_start == WarmStartStrategy::kGuideAndShift &&
                                previous != nullptr && previous->delta.size() > 0;
      BinaryHint hint = timed && !shifted_hint
                            ? std::nullopt
                            : MakeHint(settings.warm_start, problem, samples, previous);
      if (timed && !shifted_hint && settings.bnb.max_qp_solves > 0) {
        // Under a QP budget the first QP must already give a plan, before the
        // root can time the guide: the guide's samples, flown at kRepairPace of
        // the pace the limits allow and timed the same way, are tried first
        // (FaceBranchAndBound tries a full hint first under a budget).
        hint = TimedGuideHint(problem, samples.path_ahead, samples.positions, kRepairPace);
      }
      const double before_search_s = since(step_start);
      if (settings.warm_start == WarmStartStrategy::kOptimal) {
        solver.set_time_limit(settings.bnb.time_limit_s);  // not the step's: it is not counted
        solver.Solve(problem, std::nullopt, &bnb_result);  // the oracle's answer, not reported
        if (bnb_result.status == BnbStatus::kOptimal) hint = bnb_result.delta;
      }

      // The previous plan, one sample on, as the first relaxation's starting
      // point: only the QP's work changes.
      const Eigen::VectorXd shifted = ShiftedInputs(previous, horizon, nu);
      const RootHint root_hint = [&](const Eigen::VectorXd& y, int attempt, Eigen::VectorXi* out) {
        Eigen::VectorXd w = Eigen::VectorXd::Zero(problem.index.num_variables);
        for (std::size_t a = 0; a < problem.disjunctive.continuous.size(); ++a) {
          w[problem.disjunctive.continuous[a]] = y[static_cast<Eigen::Index>(a)];
        }
        std::vector<Eigen::Vector3d> plan;
        for (int j = 0; j <= horizon; ++j) plan.push_back(model.C * problem.PredictedState(j, w));
        // The repair: the same plan flown slower, faces later (the root's pace
        // ignores the boxes; the detour round them is longer).
        *out = TimedGuideHint(problem, samples.path_ahead, std::move(plan),
                              std::pow(kRepairPace, attempt));
        return true;
      };
      const double search_time_s = settings.bnb.time_limit_s - before_search_s;
      if (settings.bnb.time_limit_s > 0.0 && search_time_s <= 0.0) {
        // The set-up took the step's time: no search (the fallback flies, if it can).
        bnb_result.status = BnbStatus::kLimitNoSolution;
        bnb_result.info = BnbInfo{};
        bnb_result.info.message = "time limit: the step's set-up took all of it";
      } else {
        // The search gets what the set-up left of the step's time.
        if (settings.bnb.time_limit_s > 0.0) solver.set_time_limit(search_time_s);
        solver.Solve(problem, hint, &bnb_result, shifted.size() > 0 ? &shifted : nullptr,
                     timed ? &root_hint : nullptr);
      }

      StepReport step;
      step.k = k;
      step.state = x;
      step.status = bnb_result.status;
      step.info = bnb_result.info;
      step.setup_time_s = setup_s;
      step.step_time_s = before_search_s + bnb_result.info.solve_time_s;
      step.replanned = replanned;
      step.off_guide_m = samples.off_guide_m;
      step.hint_given = hint.has_value() || timed;
      step.incumbent_from_warm_start = bnb_result.info.first_incumbent_from_hint;
      if (bnb_result.status == BnbStatus::kFeasible) ++result.steps_at_limit;
      result.total_nodes += step.info.nodes_explored;
      result.total_qp_solves += step.info.qp_solves;
      result.total_qp_iterations += step.info.qp_iterations;
      result.total_solve_time_s += step.info.solve_time_s;
      result.total_setup_time_s += step.setup_time_s;
      const bool has_solution = HasSolution(bnb_result.status);
      if (has_solution) RecordPlan(model, problem, horizon, bnb_result, &step);
      if (!has_solution && settings.fallback && FlyPreviousPlan(model, x, previous, &step)) {
        ++result.fallbacks;
      }
      result.steps.push_back(step);
      if (on_step) on_step(result.steps.back());
      if (!has_solution && !step.fallback) {
        EndWithoutPlan(settings, k, bnb_result, &result);
        break;
      }
      result.states.push_back(model.Ad * x + model.Bd * result.steps.back().input);
    }
  } catch (const std::bad_alloc&) {
    result.status = ClosedLoopStatus::kError;
    result.message = "step " + std::to_string(k) + ": out of memory";
    // Every recorded step has its next state.
    while (!result.steps.empty() && result.states.size() <= result.steps.size()) {
      result.steps.pop_back();
    }
  }
  return result;
}

}  // namespace hmpc::mpc
