// `hmpc compare`: the same closed loop under several warm-start strategies, with
// the same guide path, and whether every step's optimum agrees across them.

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hmpc/scenarios/load_scenario.h"
#include "hmpc/tools/commands.h"
#include "hmpc/tools/outputs.h"
#include "hmpc/tools/query/comparison.h"
#include "hmpc/tools/query/query.h"
#include "hmpc/tools/scenario_overrides.h"
#include "hmpc/tools/svg_plot.h"

namespace hmpc::tools {
namespace {

struct CompareOptions {
  std::string file;
  std::string strategies = "none,guide,shift,guide+shift";
  std::string out;
  std::string budgets;  // comma-separated QP budgets per step, or empty
  std::string svg;      // the anytime plot, or empty
  ScenarioOverrideOptions overrides;
};

// The strategies of --strategies, or a message naming the bad one.
std::optional<std::string> ParseStrategies(const std::string& list,
                                           std::vector<mpc::WarmStartStrategy>* strategies) {
  std::stringstream names(list);
  for (std::string name; std::getline(names, name, ',');) {
    const std::optional<mpc::WarmStartStrategy> s = query::ParseStrategy(name);
    if (!s) {
      return "--strategies: unknown strategy \"" + name +
             "\"; must be none, guide, shift, guide+shift or optimal";
    }
    strategies->push_back(*s);
  }
  if (strategies->empty()) return "--strategies: must name at least one strategy";
  return std::nullopt;
}

// The QP budgets of --budgets, or a message naming the bad one.
std::optional<std::string> ParseBudgets(const std::string& list, std::vector<int>* budgets) {
  std::stringstream items(list);
  for (std::string item; std::getline(items, item, ',');) {
    std::size_t used = 0;
    int value = 0;
    try {
      value = std::stoi(item, &used);
    } catch (const std::exception&) {
      used = 0;
    }
    if (used == 0 || used != item.size() || value < 1) {
      return "--budgets: \"" + item +
             "\" is not a QP budget; must be comma-separated integers >= 1";
    }
    budgets->push_back(value);
  }
  return std::nullopt;
}

// Whether --out and --svg can be written, before any work is done.
std::optional<std::string> CheckOutputs(const CompareOptions& options) {
  for (const std::string& path : {options.out, options.svg}) {
    if (path.empty()) continue;
    if (std::optional<std::string> error = CheckWritable(path)) return error;
  }
  if (options.out == "-" && options.svg == "-") {
    return "--out and --svg: only one of them can be - (standard output)";
  }
  return std::nullopt;
}

// The unlimited loops: per strategy its status, nodes, QP solves and times.
void PrintStrategyTable(std::FILE* text, const scenarios::Scenario& scenario,
                        const query::Comparison& comparison) {
  const planning::GuidePath& guide = comparison.guide;
  std::fprintf(text, "%s (%s, horizon %d, guide: %s %s, %.1f ms)\n", scenario.name.c_str(),
               std::string(mpc::ToString(scenario.mpc.formulation)).c_str(), scenario.mpc.horizon,
               std::string(planning::ToString(scenario.planner.algorithm)).c_str(),
               std::string(GuideOutcome(guide.status)).c_str(), 1e3 * guide.time_s);
  std::fprintf(text, "%-12s %-12s %5s | %8s %6s %6s %6s | %8s %6s %6s %6s | %9s %9s | %11s | %s\n",
               "strategy", "status", "steps", "nodes", "first", "median", "max", "QPs", "first",
               "median", "max", "t med ms", "t max ms", "1st+guide", "all optimal");
  for (const query::StrategyRun& run : comparison.runs) {
    const mpc::ClosedLoopResult& loop = run.outcome.loop;
    std::vector<double> nodes, qps, times_ms;
    bool all_optimal = !loop.steps.empty();
    for (const mpc::StepReport& step : loop.steps) {
      nodes.push_back(step.info.nodes_explored);
      qps.push_back(step.info.qp_solves);
      times_ms.push_back(1e3 * step.info.solve_time_s);
      all_optimal = all_optimal && step.status == mpc::BnbStatus::kOptimal;
    }
    const double first_ms = times_ms.empty() ? 0.0 : times_ms.front();
    const double guide_ms = query::UsesGuide(run.strategy) ? 1e3 * guide.time_s : 0.0;
    std::fprintf(
        text,
        "%-12s %-12s %5zu | %8lld %6.0f %6.0f %6.0f | %8lld %6.0f %6.0f %6.0f | %9.3f %9.3f | "
        "%11.3f | %s\n",
        std::string(mpc::ToString(run.strategy)).c_str(),
        std::string(mpc::ToString(loop.status)).c_str(), loop.steps.size(), loop.total_nodes,
        nodes.empty() ? 0.0 : nodes.front(), Median(nodes), Max(nodes), loop.total_qp_solves,
        qps.empty() ? 0.0 : qps.front(), Median(qps), Max(qps), Median(times_ms), Max(times_ms),
        first_ms + guide_ms, all_optimal ? "yes" : "no");
  }
}

// The same loops under a QP budget per step (what a real-time step gets);
// returns the budget runs that collided or exceeded a limit.
std::vector<std::string> PrintBudgetTable(std::FILE* text, const query::Comparison& comparison) {
  std::vector<std::string> unsafe;
  if (comparison.budget_runs.empty()) return unsafe;
  std::fprintf(text, "\n%-8s %-12s %-12s %5s %10s %9s %9s %13s\n", "budget", "strategy", "status",
               "steps", "collisions", "at limit", "fallbacks", "cost/unlim.");
  for (const query::BudgetRun& run : comparison.budget_runs) {
    const mpc::ClosedLoopResult& loop = run.outcome.loop;
    const int collisions = run.outcome.check.sample_collisions +
                           run.outcome.check.segment_collisions + run.outcome.flown.path_collisions;
    if (!run.outcome.IsSafe()) {
      unsafe.push_back("budget " + std::to_string(run.qp_limit) + " " +
                       std::string(mpc::ToString(run.strategy)));
    }
    std::fprintf(text, "%-8d %-12s %-12s %5zu %10d %9d %9d %13.3f\n", run.qp_limit,
                 std::string(mpc::ToString(run.strategy)).c_str(),
                 std::string(mpc::ToString(loop.status)).c_str(), loop.steps.size(), collisions,
                 loop.steps_at_limit, loop.fallbacks, run.cost_vs_unlimited);
  }
  return unsafe;
}

// Per strategy, the first step's relative gap (bnb_types.h) against QP solves
// and the QP solves of every step: the anytime plot's series.
std::vector<AnytimeSeries> AnytimeSeriesOf(const std::vector<query::StrategyRun>& runs) {
  std::vector<AnytimeSeries> series;
  for (const query::StrategyRun& run : runs) {
    AnytimeSeries one;
    one.name = std::string(mpc::ToString(run.strategy));
    const std::vector<mpc::StepReport>& steps = run.outcome.loop.steps;
    if (!steps.empty()) {
      for (const mpc::BnbTraceEvent& event : steps.front().info.trace) {
        if (!std::isfinite(event.incumbent) || !std::isfinite(event.bound)) continue;
        one.first_step_gap.emplace_back(event.qp_solves,
                                        std::max(0.0, event.incumbent - event.bound) /
                                            std::max(1.0, std::abs(event.incumbent)));
      }
    }
    for (const mpc::StepReport& step : steps) one.qp_solves_per_step.push_back(step.info.qp_solves);
    series.push_back(std::move(one));
  }
  return series;
}

// The exit status: the strategies' optima agree, every budget run is safe,
// and every strategy reaches the goal safely (as `hmpc plan`).
int Verdict(std::FILE* text, const query::Comparison& comparison,
            const std::vector<std::string>& unsafe) {
  if (!comparison.disagreement.empty()) {
    std::fprintf(text, "objectives: DISAGREE (%s)\n", comparison.disagreement.c_str());
    std::cerr << "hmpc compare: the strategies' optima disagree: " << comparison.disagreement
              << "\n";
    return kExitFailed;
  }
  std::fprintf(
      text,
      "objectives: every step agrees across strategies (to %g relative, while the loops are at "
      "the same state)\n",
      query::kAgreementTolerance);
  std::vector<std::string> failed;
  for (const query::StrategyRun& run : comparison.runs) {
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

int RunCompare(const CompareOptions& options) {
  scenarios::Scenario scenario;
  try {
    scenario = scenarios::LoadScenario(options.file);
    scenarios::ApplyOverrides(&scenario, options.overrides.Given());
  } catch (const scenarios::ScenarioError& e) {
    std::cerr << "hmpc compare: " << e.what() << "\n";
    return kExitBadInput;
  }
  std::vector<mpc::WarmStartStrategy> strategies;
  std::vector<int> budgets;
  std::optional<std::string> error = ParseStrategies(options.strategies, &strategies);
  if (!error) error = ParseBudgets(options.budgets, &budgets);
  if (!error) error = CheckOutputs(options);
  if (error) {
    std::cerr << "hmpc compare: " << *error << "\n";
    return kExitBadInput;
  }
  // With an output on stdout, the tables go to stderr.
  std::FILE* const text = options.out == "-" || options.svg == "-" ? stderr : stdout;

  query::Comparison comparison;
  try {
    comparison = query::Compare(scenario, strategies, budgets);
  } catch (const scenarios::ScenarioError& e) {  // the path margins need more than the file gives
    std::cerr << "hmpc compare: " << e.what() << "\n";
    return kExitBadInput;
  }
  PrintStrategyTable(text, scenario, comparison);
  const std::vector<std::string> unsafe = PrintBudgetTable(text, comparison);
  try {
    if (!options.out.empty()) {
      WriteOutput(options.out, ComparisonJson(scenario, comparison).dump(1) + "\n");
    }
    if (!options.svg.empty()) {
      WriteOutput(options.svg, RenderAnytimeSvg(scenario.name + ": the search over QP solves",
                                                AnytimeSeriesOf(comparison.runs)));
    }
  } catch (const std::runtime_error& e) {
    std::cerr << "hmpc compare: " << e.what() << "\n";
    return kExitFailed;
  }
  return Verdict(text, comparison, unsafe);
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
  cmd->add_option("--out", options->out,
                  "Write the comparison JSON here (- for standard output; the tables then go to "
                  "stderr)");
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
