#pragma once

/// @file
/// `hmpc compare` as a library call: the same closed loop under several
/// warm-start strategies with one guide, whether every step's optimum agrees
/// across them, and the same loops again under QP budgets per step.

#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "hmpc/mpc/closed_loop.h"
#include "hmpc/planning/guide_path.h"
#include "hmpc/scenarios/scenario.h"
#include "hmpc/tools/query/query.h"

namespace hmpc::query {

/// Two strategies agree on a step when their optima differ by at most this,
/// relative to the size of the terms J is a difference of (StepReport::
/// objective_scale, max(1, |J|, |constant|): near its reference J is small
/// against them, and the QPs solve to a relative accuracy of those terms).
inline constexpr double kAgreementTolerance = 1e-6;

/// One strategy's closed loop.
struct StrategyRun {
  mpc::WarmStartStrategy strategy = mpc::WarmStartStrategy::kNone;
  LoopOutcome outcome;
};

/// One strategy's closed loop under a QP budget per step (solver.qp_limit).
struct BudgetRun {
  int qp_limit = 0;
  mpc::WarmStartStrategy strategy = mpc::WarmStartStrategy::kNone;
  LoopOutcome outcome;
  double closed_loop_cost = 0.0;   ///< ClosedLoopCost() of this loop.
  double cost_vs_unlimited = 0.0;  ///< Its ratio to the unlimited loop's of the same strategy.
};

struct Comparison {
  planning::GuidePath guide;  ///< Planned once; every loop follows it.
  std::vector<StrategyRun> runs;
  /// Every budget with every strategy, budget-major.
  std::vector<BudgetRun> budget_runs;
  /// Empty if every compared step's optimum agrees with the first strategy's
  /// (and loops at the same state through their last step end alike); else the
  /// first disagreement.
  std::string disagreement;
};

/// The strategy named `name` (none, guide, shift, guide+shift, optimal), or
/// std::nullopt.
[[nodiscard]] std::optional<mpc::WarmStartStrategy> ParseStrategy(std::string_view name);

/// Plans the guide, runs the loop of every strategy with it, then again under
/// every budget.
/// @pre strategies is not empty and every budget is ≥ 1 (else std::invalid_argument).
/// @throws scenarios::ScenarioError as RunLoop() (the path margins need more
///         than the file gives).
[[nodiscard]] Comparison Compare(const scenarios::Scenario& scenario,
                                 const std::vector<mpc::WarmStartStrategy>& strategies,
                                 const std::vector<int>& budgets = {});

/// The steps of runs[i] that start where runs[0]'s do (to 1e-6 relative): the
/// steps whose optima are compared. Past them the loops solve different problems.
[[nodiscard]] std::size_t ComparedSteps(const std::vector<StrategyRun>& runs, std::size_t i);

/// Whether the strategy's loop plans the guide before its first step (its
/// warm start uses it), so that the guide's time is part of its first step.
[[nodiscard]] bool UsesGuide(mpc::WarmStartStrategy strategy);

}  // namespace hmpc::query
