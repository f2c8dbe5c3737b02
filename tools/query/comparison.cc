#include "hmpc/tools/query/comparison.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

#include <Eigen/Core>

namespace hmpc::query {
namespace {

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

}  // namespace hmpc::query
