// `hmpc compare`: the same closed loop under several warm-start strategies, with
// the same guide path, and whether every step's optimum agrees across them.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include "scenarios/load_scenario.h"
#include "tools/commands.h"
#include "tools/outputs.h"
#include "tools/pipeline.h"
#include "tools/scenario_overrides.h"
#include "tools/svg_plot.h"

namespace hmpc::tools {
namespace {

using nlohmann::json;

// Two strategies agree on a step when their optima differ by at most this,
// relative to the size of the terms J is a difference of (StepReport::
// objective_scale, max(1, |J|, |constant|): near its reference J is small
// against them, and the QPs solve to a relative accuracy of those terms).
constexpr double kAgreementTolerance = 1e-6;

struct CompareOptions {
  std::string file;
  std::string strategies = "none,guide,shift,guide+shift";
  std::string out;
  std::string budgets;  // comma-separated QP budgets per step, or empty
  std::string svg;      // the anytime plot, or empty
  ScenarioOverrideOptions overrides;
};

struct StrategyRun {
  mpc::WarmStartStrategy strategy;
  LoopOutcome outcome;
};

std::optional<mpc::WarmStartStrategy> ParseStrategy(const std::string& name) {
  for (const mpc::WarmStartStrategy s :
       {mpc::WarmStartStrategy::kNone, mpc::WarmStartStrategy::kGuide,
        mpc::WarmStartStrategy::kShift, mpc::WarmStartStrategy::kGuideAndShift,
        mpc::WarmStartStrategy::kOptimal}) {
    if (mpc::ToString(s) == name) return s;
  }
  return std::nullopt;
}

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

// The steps of `run` that start where the first strategy's do: the compared ones.
std::size_t ComparedSteps(const std::vector<StrategyRun>& runs, const StrategyRun& run) {
  const std::vector<mpc::StepReport>& reference = runs.front().outcome.loop.steps;
  const std::vector<mpc::StepReport>& steps = run.outcome.loop.steps;
  std::size_t k = 0;
  while (k < steps.size() && k < reference.size() &&
         SameState(steps[k].state, reference[k].state)) {
    ++k;
  }
  return k;
}

// Empty if every compared step's objective agrees with the first strategy's; else
// the first disagreement.
std::string FindDisagreement(const std::vector<StrategyRun>& runs) {
  const std::vector<mpc::StepReport>& reference = runs.front().outcome.loop.steps;
  for (const StrategyRun& run : runs) {
    const std::vector<mpc::StepReport>& steps = run.outcome.loop.steps;
    std::ostringstream message;
    const std::size_t compared = ComparedSteps(runs, run);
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

int RunCompare(const CompareOptions& options) {
  scenarios::Scenario scenario;
  std::vector<mpc::WarmStartStrategy> strategies;
  try {
    scenario = scenarios::LoadScenario(options.file);
    scenarios::ApplyOverrides(&scenario, options.overrides.Given());
  } catch (const scenarios::ScenarioError& e) {
    std::cerr << "hmpc compare: " << e.what() << "\n";
    return kExitBadInput;
  }
  std::stringstream names(options.strategies);
  for (std::string name; std::getline(names, name, ',');) {
    const std::optional<mpc::WarmStartStrategy> s = ParseStrategy(name);
    if (!s) {
      std::cerr << "hmpc compare: --strategies: unknown strategy \"" << name
                << "\"; must be none, guide, shift, guide+shift or optimal\n";
      return kExitBadInput;
    }
    strategies.push_back(*s);
  }
  if (strategies.empty()) {
    std::cerr << "hmpc compare: --strategies: must name at least one strategy\n";
    return kExitBadInput;
  }
  std::vector<int> budgets;
  std::stringstream budget_list(options.budgets);
  for (std::string item; std::getline(budget_list, item, ',');) {
    std::size_t used = 0;
    int value = 0;
    try {
      value = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || value < 1) {
      std::cerr << "hmpc compare: --budgets: \"" << item
                << "\" is not a QP budget; must be comma-separated integers >= 1\n";
      return kExitBadInput;
    }
    budgets.push_back(value);
  }
  for (const std::string& path : {options.out, options.svg}) {
    if (path.empty()) continue;
    if (std::optional<std::string> error = CheckWritable(path)) {
      std::cerr << "hmpc compare: " << *error << "\n";
      return kExitBadInput;
    }
  }

  const auto world = MakeWorld(scenario);
  const planning::GuidePath guide = PlanGuide(scenario, world);
  std::vector<StrategyRun> runs;
  try {
    for (const mpc::WarmStartStrategy strategy : strategies) {
      runs.push_back({strategy, RunLoop(scenario, world, guide, strategy)});
    }
  } catch (const scenarios::ScenarioError& e) {  // the path margins need more than the file gives
    std::cerr << "hmpc compare: " << e.what() << "\n";
    return kExitBadInput;
  }
  const std::string disagreement = FindDisagreement(runs);

  std::printf("%s (%s, horizon %d, guide: %s %s, %.1f ms)\n", scenario.name.c_str(),
              std::string(scenarios::ToString(scenario.mpc.formulation)).c_str(),
              scenario.mpc.horizon,
              std::string(scenarios::ToString(scenario.planner.algorithm)).c_str(),
              std::string(planning::ToString(guide.status)).c_str(), 1e3 * guide.time_s);
  std::printf("%-12s %-12s %5s | %8s %6s %6s %6s | %8s %6s %6s %6s | %9s %9s | %11s | %s\n",
              "strategy", "status", "steps", "nodes", "first", "median", "max", "QPs", "first",
              "median", "max", "t med ms", "t max ms", "1st+guide", "all optimal");
  json strategies_json = json::array();
  for (const StrategyRun& run : runs) {
    const mpc::ClosedLoopResult& loop = run.outcome.loop;
    std::vector<double> nodes, qps, times_ms;
    json steps = json::array();
    bool all_optimal = !loop.steps.empty();
    for (const mpc::StepReport& step : loop.steps) {
      nodes.push_back(step.info.nodes_explored);
      qps.push_back(step.info.qp_solves);
      times_ms.push_back(1e3 * step.info.solve_time_s);
      all_optimal = all_optimal && step.status == mpc::BnbStatus::kOptimal;
      const std::size_t k = steps.size();
      const FlownPathCheck& flown = run.outcome.flown;
      steps.push_back({{"k", step.k},
                       {"objective", Finite(step.objective)},
                       {"status", std::string(mpc::ToString(step.status))},
                       {"nodes", step.info.nodes_explored},
                       {"qp_solves", step.info.qp_solves},
                       {"solve_time_ms", 1e3 * step.info.solve_time_s},
                       {"setup_ms", 1e3 * step.setup_time_s},
                       {"hint_feasible", step.info.hint_feasible},
                       {"hint_skipped", step.info.hint_skipped},
                       {"incumbent_from_warm_start", step.incumbent_from_warm_start},
                       {"fallback", step.fallback},
                       {"path_depth",
                        k < flown.step_depth.size() ? json(flown.step_depth[k]) : json(nullptr)}});
      steps.back().update(AnytimeJson(step.info, /*with_trace=*/true));
    }
    const double first_ms = times_ms.empty() ? 0.0 : times_ms.front();
    const double guide_ms = run.strategy == mpc::WarmStartStrategy::kNone ||
                                    run.strategy == mpc::WarmStartStrategy::kShift ||
                                    run.strategy == mpc::WarmStartStrategy::kOptimal
                                ? 0.0
                                : 1e3 * guide.time_s;
    std::printf(
        "%-12s %-12s %5zu | %8lld %6.0f %6.0f %6.0f | %8lld %6.0f %6.0f %6.0f | %9.3f %9.3f | "
        "%11.3f | %s\n",
        std::string(mpc::ToString(run.strategy)).c_str(),
        std::string(mpc::ToString(loop.status)).c_str(), loop.steps.size(), loop.total_nodes,
        nodes.empty() ? 0.0 : nodes.front(), Median(nodes), Max(nodes), loop.total_qp_solves,
        qps.empty() ? 0.0 : qps.front(), Median(qps), Max(qps), Median(times_ms), Max(times_ms),
        first_ms + guide_ms, all_optimal ? "yes" : "no");
    const geometry::TrajectoryCheck& check = run.outcome.check;
    const FlownPathCheck& flown = run.outcome.flown;
    strategies_json.push_back({{"name", std::string(mpc::ToString(run.strategy))},
                               {"status", std::string(mpc::ToString(loop.status))},
                               {"all_optimal", all_optimal},
                               {"compared_steps", ComparedSteps(runs, run)},
                               {"steps", std::move(steps)},
                               {"guide_time_ms", guide_ms},
                               {"verification",
                                {{"sample_collisions", check.sample_collisions},
                                 {"segment_collisions", check.segment_collisions},
                                 {"path_collisions", flown.path_collisions},
                                 {"path_outside_workspace", flown.path_outside_workspace},
                                 {"min_clearance", Finite(check.min_clearance)},
                                 {"min_segment_clearance", Finite(check.min_segment_clearance)},
                                 {"min_path_clearance", Finite(flown.min_path_clearance)},
                                 {"limit_violations", flown.limit_violations},
                                 {"max_chord_deviation", flown.max_chord_deviation},
                                 {"max_flown", MaxFlownJson(scenario, flown)}}},
                               {"totals",
                                {{"nodes", loop.total_nodes},
                                 {"qp_solves", loop.total_qp_solves},
                                 {"solve_time_ms", 1e3 * loop.total_solve_time_s},
                                 {"setup_ms", 1e3 * loop.total_setup_time_s},
                                 {"fallbacks", loop.fallbacks},
                                 {"steps_at_limit", loop.steps_at_limit},
                                 {"closed_loop_cost", Finite(ClosedLoopCost(scenario, loop))}}}});
  }
  // The same loops under a QP budget per step: what a real-time step gets.
  json budgets_json = json::array();
  std::vector<std::string> unsafe;
  if (!budgets.empty()) {
    std::printf("\n%-8s %-12s %-12s %5s %10s %9s %9s %13s\n", "budget", "strategy", "status",
                "steps", "collisions", "at limit", "fallbacks", "cost/unlim.");
  }
  for (const int budget : budgets) {
    scenarios::Scenario limited = scenario;
    limited.solver.qp_limit = budget;
    for (const StrategyRun& unlimited : runs) {
      LoopOutcome outcome;
      try {
        outcome = RunLoop(limited, world, guide, unlimited.strategy);
      } catch (const scenarios::ScenarioError& e) {
        std::cerr << "hmpc compare: " << e.what() << "\n";
        return kExitBadInput;
      }
      const mpc::ClosedLoopResult& loop = outcome.loop;
      const int collisions = outcome.check.sample_collisions + outcome.check.segment_collisions +
                             outcome.flown.path_collisions;
      const double cost = ClosedLoopCost(limited, loop);
      const double unlimited_cost = ClosedLoopCost(scenario, unlimited.outcome.loop);
      const double ratio = cost / unlimited_cost;
      if (!outcome.IsSafe()) {
        unsafe.push_back("budget " + std::to_string(budget) + " " +
                         std::string(mpc::ToString(unlimited.strategy)));
      }
      std::printf("%-8d %-12s %-12s %5zu %10d %9d %9d %13.3f\n", budget,
                  std::string(mpc::ToString(unlimited.strategy)).c_str(),
                  std::string(mpc::ToString(loop.status)).c_str(), loop.steps.size(), collisions,
                  loop.steps_at_limit, loop.fallbacks, ratio);
      budgets_json.push_back({{"qp_limit", budget},
                              {"strategy", std::string(mpc::ToString(unlimited.strategy))},
                              {"status", std::string(mpc::ToString(loop.status))},
                              {"steps", loop.steps.size()},
                              {"collisions", collisions},
                              {"limit_violations", outcome.flown.limit_violations},
                              {"outside_workspace", outcome.check.outside_workspace_samples +
                                                        outcome.flown.path_outside_workspace},
                              {"steps_at_limit", loop.steps_at_limit},
                              {"fallbacks", loop.fallbacks},
                              {"qp_solves", loop.total_qp_solves},
                              {"closed_loop_cost", Finite(cost)},
                              {"cost_vs_unlimited", Finite(ratio)}});
    }
  }
  const json result = {{"scenario", scenario.name},
                       {"objectives_agree", disagreement.empty()},
                       {"strategies", std::move(strategies_json)},
                       {"budgets", std::move(budgets_json)}};
  try {
    if (!options.out.empty()) WriteFileAtomically(options.out, result.dump(1) + "\n");
    if (!options.svg.empty()) {
      std::vector<AnytimeSeries> series;
      for (const StrategyRun& run : runs) {
        AnytimeSeries one;
        one.name = std::string(mpc::ToString(run.strategy));
        const std::vector<mpc::StepReport>& steps = run.outcome.loop.steps;
        if (!steps.empty()) {
          for (const mpc::BnbTraceEvent& event : steps.front().info.trace) {
            if (!std::isfinite(event.incumbent) || !std::isfinite(event.bound)) continue;
            // The gap of bnb_types.h.
            one.first_step_gap.emplace_back(event.qp_solves,
                                            std::max(0.0, event.incumbent - event.bound) /
                                                std::max(1.0, std::abs(event.incumbent)));
          }
        }
        for (const mpc::StepReport& step : steps)
          one.qp_solves_per_step.push_back(step.info.qp_solves);
        series.push_back(std::move(one));
      }
      WriteFileAtomically(options.svg,
                          RenderAnytimeSvg(scenario.name + ": the search over QP solves", series));
    }
  } catch (const std::runtime_error& e) {
    std::cerr << "hmpc compare: " << e.what() << "\n";
    return kExitFailed;
  }
  if (!disagreement.empty()) {
    std::printf("objectives: DISAGREE (%s)\n", disagreement.c_str());
    std::cerr << "hmpc compare: the strategies' optima disagree: " << disagreement << "\n";
    return kExitFailed;
  }
  std::printf(
      "objectives: every step agrees across strategies (to %g relative, while the loops are at "
      "the same state)\n",
      kAgreementTolerance);
  // As `hmpc plan`: success is every strategy reaching the goal safely.
  std::vector<std::string> failed;
  for (const StrategyRun& run : runs) {
    if (run.outcome.loop.status != mpc::ClosedLoopStatus::kReached || !run.outcome.IsSafe()) {
      failed.push_back(std::string(mpc::ToString(run.strategy)) + " " +
                       std::string(mpc::ToString(run.outcome.loop.status)) +
                       (run.outcome.IsSafe() ? "" : " (collides or exceeds a limit)"));
    }
  }
  if (!unsafe.empty()) {
    std::cerr << "hmpc compare: a loop under a QP budget collided or exceeded a limit:";
    for (const std::string& u : unsafe) std::cerr << " " << u << ";";
    std::cerr << "\n";
    return kExitFailed;
  }
  if (!failed.empty()) {
    std::cerr << "hmpc compare: not every strategy reached the goal safely:";
    for (const std::string& f : failed) std::cerr << " " << f << ";";
    std::cerr << "\n";
    return kExitFailed;
  }
  return kExitOk;
}

}  // namespace

void RegisterCompareCommand(CLI::App& app, CommandRun* run) {
  CLI::App* cmd = app.add_subcommand(
      "compare", "Run one scenario under several warm-start strategies and compare the work");
  auto options = std::make_shared<CompareOptions>();
  cmd->add_option("file", options->file, "Scenario YAML file")->required();
  cmd->add_option("--strategies", options->strategies,
                  "Comma-separated: none, guide, shift, guide+shift; also optimal (a bound, "
                  "not a warm start: each step's own optimum, from an uncounted cold solve, "
                  "as the hint)")
      ->capture_default_str();
  cmd->add_option("--out", options->out, "Write the comparison JSON here");
  cmd->add_option("--svg", options->svg,
                  "Write the anytime plot here: per strategy the first step's relative gap "
                  "against QP solves, and the QP solves of every step");
  cmd->add_option("--budgets", options->budgets,
                  "Comma-separated QP budgets per step (e.g. 1,5,20): each strategy's loop again "
                  "under each, reported against the unlimited run");
  options->overrides.AddTo(cmd, {"warm-start"});  // the strategies are the point of compare
  cmd->callback([run, options] {
    *run = [options] {
      return RunCompare(*options);
    };
  });
}

}  // namespace hmpc::tools
