#include "tools/comparison.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Core>

#include "tools/outputs.h"

namespace hmpc::tools {
namespace {

using nlohmann::json;

json Finite(double v) {
  return std::isfinite(v) ? json(v) : json(nullptr);
}

// Two closed loops are at the same state while they agree to this, relative to
// 1 + ‖x‖∞. Each optimum is proven to the QP's tolerances, so two loops can part
// by that much where the cost is flat in some direction of the inputs; from
// there on their steps are different problems, and their optima are not compared.
constexpr double kSameStateTolerance = 1e-6;

bool SameState(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  return a.size() == b.size() &&
         (a - b).cwiseAbs().maxCoeff() <=
             kSameStateTolerance *
                 (1.0 + std::max(a.cwiseAbs().maxCoeff(), b.cwiseAbs().maxCoeff()));
}

std::string FindDisagreement(const std::vector<StrategyRun>& runs) {
  const std::vector<mpc::StepReport>& reference = runs.front().outcome.loop.steps;
  for (std::size_t i = 0; i < runs.size(); ++i) {
    const StrategyRun& run = runs[i];
    const std::vector<mpc::StepReport>& steps = run.outcome.loop.steps;
    std::ostringstream message;
    const std::size_t compared = ComparedSteps(runs, i);
    for (std::size_t k = 0; k < compared; ++k) {
      const double a = reference[k].objective;
      const double b = steps[k].objective;
      const bool both_infinite = !std::isfinite(a) && !std::isfinite(b);
      if (!both_infinite &&
          !(std::abs(a - b) <= kAgreementTolerance * std::max(reference[k].objective_scale,
                                                              steps[k].objective_scale))) {
        message.precision(12);
        message << "step " << k << ": " << mpc::ToString(run.strategy) << " J = " << b << ", "
                << mpc::ToString(runs.front().strategy) << " J = " << a;
        return message.str();
      }
    }
    // Loops at the same state through their last step must end alike.
    if (compared == steps.size() && compared == reference.size() &&
        run.outcome.loop.status != runs.front().outcome.loop.status) {
      message << mpc::ToString(run.strategy) << " ended " << mpc::ToString(run.outcome.loop.status)
              << ", " << mpc::ToString(runs.front().strategy) << " "
              << mpc::ToString(runs.front().outcome.loop.status);
      return message.str();
    }
  }
  return "";
}

json VerificationJson(const scenarios::Scenario& scenario, const LoopOutcome& outcome) {
  const geometry::TrajectoryCheck& check = outcome.check;
  const FlownPathCheck& flown = outcome.flown;
  return {{"sample_collisions", check.sample_collisions},
          {"segment_collisions", check.segment_collisions},
          {"path_collisions", flown.path_collisions},
          {"path_outside_workspace", flown.path_outside_workspace},
          {"min_clearance", Finite(check.min_clearance)},
          {"min_segment_clearance", Finite(check.min_segment_clearance)},
          {"min_path_clearance", Finite(flown.min_path_clearance)},
          {"limit_violations", flown.limit_violations},
          {"max_chord_deviation", flown.max_chord_deviation},
          {"max_flown", MaxFlownJson(scenario, flown)}};
}

json StepsJson(const LoopOutcome& outcome) {
  json steps = json::array();
  const FlownPathCheck& flown = outcome.flown;
  for (const mpc::StepReport& step : outcome.loop.steps) {
    const std::size_t k = steps.size();
    steps.push_back(
        {{"k", step.k},
         {"objective", Finite(step.objective)},
         {"status", std::string(mpc::ToString(step.status))},
         {"nodes", step.info.nodes_explored},
         {"qp_solves", step.info.qp_solves},
         {"solve_time_ms", 1e3 * step.info.solve_time_s},
         {"setup_ms", 1e3 * step.setup_time_s},
         {"step_ms", 1e3 * step.step_time_s},
         {"hint_feasible", step.info.hint_feasible},
         {"hint_skipped", step.info.hint_skipped},
         {"incumbent_from_warm_start", step.incumbent_from_warm_start},
         {"fallback", step.fallback},
         {"path_depth", k < flown.step_depth.size() ? json(flown.step_depth[k]) : json(nullptr)}});
    steps.back().update(AnytimeJson(step.info, /*with_trace=*/true));
  }
  return steps;
}

}  // namespace

std::optional<mpc::WarmStartStrategy> ParseStrategy(std::string_view name) {
  for (const mpc::WarmStartStrategy s :
       {mpc::WarmStartStrategy::kNone, mpc::WarmStartStrategy::kGuide,
        mpc::WarmStartStrategy::kShift, mpc::WarmStartStrategy::kGuideAndShift,
        mpc::WarmStartStrategy::kOptimal}) {
    if (mpc::ToString(s) == name) return s;
  }
  return std::nullopt;
}

bool UsesGuide(mpc::WarmStartStrategy strategy) {
  return strategy == mpc::WarmStartStrategy::kGuide ||
         strategy == mpc::WarmStartStrategy::kGuideAndShift;
}

std::size_t ComparedSteps(const std::vector<StrategyRun>& runs, std::size_t i) {
  const std::vector<mpc::StepReport>& reference = runs.front().outcome.loop.steps;
  const std::vector<mpc::StepReport>& steps = runs.at(i).outcome.loop.steps;
  std::size_t k = 0;
  while (k < steps.size() && k < reference.size() &&
         SameState(steps[k].state, reference[k].state)) {
    ++k;
  }
  return k;
}

Comparison Compare(const scenarios::Scenario& scenario,
                   const std::vector<mpc::WarmStartStrategy>& strategies,
                   const std::vector<int>& budgets) {
  if (strategies.empty()) throw std::invalid_argument("strategies: must name at least one");
  for (const int budget : budgets) {
    if (budget < 1) {
      throw std::invalid_argument("budgets: " + std::to_string(budget) +
                                  " is not a QP budget; must be integers >= 1");
    }
  }
  Comparison comparison;
  const auto world = MakeWorld(scenario);
  comparison.guide = PlanGuide(scenario, world);
  for (const mpc::WarmStartStrategy strategy : strategies) {
    comparison.runs.push_back({strategy, RunLoop(scenario, world, comparison.guide, strategy)});
  }
  comparison.disagreement = FindDisagreement(comparison.runs);
  for (const int budget : budgets) {
    scenarios::Scenario limited = scenario;
    limited.solver.qp_limit = budget;
    for (const StrategyRun& unlimited : comparison.runs) {
      BudgetRun run;
      run.qp_limit = budget;
      run.strategy = unlimited.strategy;
      run.outcome = RunLoop(limited, world, comparison.guide, unlimited.strategy);
      run.closed_loop_cost = ClosedLoopCost(limited, run.outcome.loop);
      run.cost_vs_unlimited =
          run.closed_loop_cost / ClosedLoopCost(scenario, unlimited.outcome.loop);
      comparison.budget_runs.push_back(std::move(run));
    }
  }
  return comparison;
}

json ComparisonJson(const scenarios::Scenario& scenario, const Comparison& comparison) {
  json strategies = json::array();
  for (std::size_t i = 0; i < comparison.runs.size(); ++i) {
    const StrategyRun& run = comparison.runs[i];
    const mpc::ClosedLoopResult& loop = run.outcome.loop;
    const bool all_optimal =
        !loop.steps.empty() &&
        std::all_of(loop.steps.begin(), loop.steps.end(), [](const mpc::StepReport& step) {
          return step.status == mpc::BnbStatus::kOptimal;
        });
    strategies.push_back(
        {{"name", std::string(mpc::ToString(run.strategy))},
         {"status", std::string(mpc::ToString(loop.status))},
         {"all_optimal", all_optimal},
         {"compared_steps", ComparedSteps(comparison.runs, i)},
         {"steps", StepsJson(run.outcome)},
         {"guide_time_ms", UsesGuide(run.strategy) ? 1e3 * comparison.guide.time_s : 0.0},
         {"verification", VerificationJson(scenario, run.outcome)},
         {"totals",
          {{"nodes", loop.total_nodes},
           {"qp_solves", loop.total_qp_solves},
           {"solve_time_ms", 1e3 * loop.total_solve_time_s},
           {"setup_ms", 1e3 * loop.total_setup_time_s},
           {"fallbacks", loop.fallbacks},
           {"steps_at_limit", loop.steps_at_limit},
           {"closed_loop_cost", Finite(ClosedLoopCost(scenario, loop))}}}});
  }
  json budgets = json::array();
  for (const BudgetRun& run : comparison.budget_runs) {
    const LoopOutcome& outcome = run.outcome;
    const mpc::ClosedLoopResult& loop = outcome.loop;
    budgets.push_back(
        {{"qp_limit", run.qp_limit},
         {"strategy", std::string(mpc::ToString(run.strategy))},
         {"status", std::string(mpc::ToString(loop.status))},
         {"steps", loop.steps.size()},
         {"collisions", outcome.check.sample_collisions + outcome.check.segment_collisions +
                            outcome.flown.path_collisions},
         {"limit_violations", outcome.flown.limit_violations},
         {"outside_workspace",
          outcome.check.outside_workspace_samples + outcome.flown.path_outside_workspace},
         {"steps_at_limit", loop.steps_at_limit},
         {"fallbacks", loop.fallbacks},
         {"qp_solves", loop.total_qp_solves},
         {"closed_loop_cost", Finite(run.closed_loop_cost)},
         {"cost_vs_unlimited", Finite(run.cost_vs_unlimited)}});
  }
  json out = {{"scenario", scenario.name},
              {"objectives_agree", comparison.disagreement.empty()},
              {"strategies", std::move(strategies)},
              {"budgets", std::move(budgets)}};
  Stamp(&out);
  return out;
}

}  // namespace hmpc::tools
