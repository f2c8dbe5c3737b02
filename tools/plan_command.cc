#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "hmpc/mpc/model.h"
#include "hmpc/scenarios/load_scenario.h"
#include "hmpc/tools/commands.h"
#include "hmpc/tools/outputs.h"
#include "hmpc/tools/query/query.h"
#include "hmpc/tools/scenario_overrides.h"

#include <unistd.h>

namespace hmpc::tools {
namespace {

struct PlanOptions {
  std::string file;
  std::string out;
  std::string csv;
  std::string svg;
  bool quiet = false;
  bool progress = false;
  ScenarioOverrideOptions overrides;
};

void PrintSummary(std::FILE* out, const scenarios::Scenario& scenario,
                  const planning::GuidePath& guide, const query::LoopOutcome& outcome) {
  const mpc::ClosedLoopResult& loop = outcome.loop;
  std::vector<double> nodes, qp_solves, times_ms;
  for (const mpc::StepReport& step : loop.steps) {
    nodes.push_back(step.info.nodes_explored);
    qp_solves.push_back(step.info.qp_solves);
    times_ms.push_back(1e3 * step.info.solve_time_s);
  }
  std::fprintf(out, "%s: %s: %s\n", scenario.name.c_str(),
               std::string(mpc::ToString(loop.status)).c_str(), loop.message.c_str());
  std::fprintf(out, "guide: %s %s, %zu waypoints, %.1f m, %.1f ms",
               std::string(planning::ToString(scenario.planner.algorithm)).c_str(),
               std::string(GuideOutcome(guide.status)).c_str(), guide.waypoints.size(),
               guide.length_m, 1e3 * guide.time_s);
  if (guide.attempts > 1) {
    std::fprintf(out, " (the fastest to fly of %d attempts: seed %u)", guide.attempts, guide.seed);
  }
  std::fprintf(out, "\n");
  if (!planning::HasSolution(guide.status)) {
    std::fprintf(
        out,
        "guide: no collision-free path to the goal within the planner's time limit (the goal may "
        "be enclosed); the MPC ran with the straight start-goal segment as its warm start\n");
  }
  for (const auto& [k, fresh] : outcome.replanned_guides) {
    std::fprintf(out,
                 "guide: planned again before step %d (no progress, or off the guide): %zu "
                 "waypoints, %.1f m\n",
                 k, fresh.waypoints.size(), fresh.length_m);
  }
  std::fprintf(
      out,
      "mpc: %zu steps; nodes %lld (per step median %.0f, max %.0f); QP solves %lld (median %.0f, "
      "max %.0f); solve time %.2f ms (per step median %.3f ms, max %.3f ms)\n",
      loop.steps.size(), loop.total_nodes, Median(nodes), Max(nodes), loop.total_qp_solves,
      Median(qp_solves), Max(qp_solves), 1e3 * loop.total_solve_time_s, Median(times_ms),
      Max(times_ms));
  if (loop.steps_at_limit > 0) {
    double worst_gap = 0.0;
    for (const mpc::StepReport& step : loop.steps) {
      if (step.status == mpc::BnbStatus::kFeasible) worst_gap = std::max(worst_gap, step.info.gap);
    }
    char gap[96];
    if (std::isfinite(worst_gap)) {
      std::snprintf(gap, sizeof gap, "largest gap %.2g", worst_gap);
    } else {  // the limit came before the root relaxation proved a bound
      std::snprintf(gap, sizeof gap, "largest gap unknown: a step stopped before any bound");
    }
    std::fprintf(out,
                 "mpc: %d steps ended at a limit with a feasible plan, not proven optimal (%s)\n",
                 loop.steps_at_limit, gap);
  }
  if (loop.fallbacks > 0) {
    std::fprintf(out, "mpc: %d steps without a solution flew the previous plan one sample on\n",
                 loop.fallbacks);
  }
  const query::FlownPathCheck& flown = outcome.flown;
  std::fprintf(
      out,
      "verification: %d sample, %d segment and %d flown-path collisions, %d samples and %d flown "
      "samples outside the workspace; least clearance %.3f m at the samples, %.3f m on the "
      "segments, %.3f m along the flown path\n",
      outcome.check.sample_collisions, outcome.check.segment_collisions, flown.path_collisions,
      outcome.check.outside_workspace_samples, flown.path_outside_workspace,
      outcome.check.min_clearance, outcome.check.min_segment_clearance, flown.min_path_clearance);
  std::fprintf(out, "%s\n", FlightSummary(scenario, flown).c_str());
}

int RunPlan(const PlanOptions& options) {
  scenarios::Scenario scenario;
  try {
    scenario = scenarios::LoadScenario(options.file);
    scenarios::ApplyOverrides(&scenario, options.overrides.Given());
  } catch (const scenarios::ScenarioError& e) {
    std::cerr << "hmpc plan: " << e.what() << "\n";
    return kExitBadInput;
  }
  for (const std::string& warning : scenario.warnings) {
    std::cerr << "hmpc plan: warning: " << warning << "\n";
  }
  int to_stdout = 0;
  for (const std::string* path : {&options.out, &options.csv, &options.svg}) {
    if (path->empty()) continue;
    to_stdout += *path == "-";
    if (std::optional<std::string> error = CheckWritable(*path)) {
      std::cerr << "hmpc plan: " << *error << "\n";
      return kExitBadInput;
    }
  }
  if (to_stdout > 1) {
    std::cerr << "hmpc plan: --out, --csv and --svg: only one of them can be - (standard output)\n";
    return kExitBadInput;
  }
  // With an output on stdout, the summary goes to stderr.
  std::FILE* const summary = to_stdout > 0 ? stderr : stdout;

  const bool progress = !options.quiet && (options.progress || isatty(STDERR_FILENO) != 0);
  const Eigen::Vector3d p_goal = scenario.goal.p_W;
  const Eigen::MatrixXd C = scenario.model.C;
  int searching = 0;  // the step whose search runs
  auto on_step = [&](const mpc::StepReport& step) {
    searching = step.k + 1;
    if (!progress) return;
    std::fprintf(stderr,
                 "step %3d: %-10s J = %-12.6g nodes %5d  QP solves %5d  %8.3f ms  %.2f m to go\n",
                 step.k, std::string(mpc::ToString(step.status)).c_str(), step.objective,
                 step.info.nodes_explored, step.info.qp_solves, 1e3 * step.info.solve_time_s,
                 (C * step.state - p_goal).norm());
  };
  // A step that searches for more than a second says how far it has got, once a second.
  auto on_search = [&](const mpc::BnbProgress& search) {
    if (!progress) return;
    std::fprintf(stderr,
                 "step %3d: searching  %.0f s: nodes %d  QP solves %d  incumbent %.6g  bound "
                 "%.6g  gap %.2g\n",
                 searching, search.elapsed_s, search.nodes_explored, search.qp_solves,
                 search.incumbent, search.bound,
                 std::isfinite(search.incumbent) && std::isfinite(search.bound)
                     ? std::max(0.0, search.incumbent - search.bound) /
                           std::max(1.0, std::abs(search.incumbent))
                     : std::numeric_limits<double>::infinity());
    std::fflush(stderr);
  };
  query::Query planned;
  try {
    planned = query::RunQuery(scenario, on_step, on_search);
  } catch (const scenarios::ScenarioError& e) {  // the path margins need more than the file gives
    std::cerr << "hmpc plan: " << e.what() << "\n";
    return kExitBadInput;
  }
  const planning::GuidePath& guide = planned.guide;
  const query::LoopOutcome& outcome = planned.outcome;
  const mpc::WarmStartStrategy strategy = planned.strategy;

  try {
    if (!options.out.empty()) {
      WriteOutput(options.out, ResultJson(scenario, guide, outcome, strategy).dump(1) + "\n");
    }
    if (!options.csv.empty()) WriteOutput(options.csv, TrajectoryCsv(scenario, outcome));
    if (!options.svg.empty()) {
      WriteOutput(options.svg, RenderSvg(MakePlotData(scenario, guide, outcome)));
    }
  } catch (const std::runtime_error& e) {
    std::cerr << "hmpc plan: " << e.what() << "\n";
    return kExitFailed;
  }
  PrintSummary(summary, scenario, guide, outcome);
  const bool reached = outcome.loop.status == mpc::ClosedLoopStatus::kReached;
  if (reached && !outcome.IsSafe()) {
    std::cerr << "hmpc plan: the goal was reached, but "
              << (outcome.flown.limit_violations > 0 && outcome.check.IsCollisionFree() &&
                          outcome.flown.path_collisions == 0
                      ? "the flown path exceeds the state limits\n"
                      : "the trajectory collides or leaves the workspace\n");
  }
  return reached && outcome.IsSafe() ? kExitOk : kExitFailed;
}

}  // namespace

void RegisterPlanCommand(CLI::App& app, CommandRun* run) {
  CLI::App* cmd = app.add_subcommand(
      "plan", "Plan one scenario: guide path, closed-loop hybrid MPC, independent verification");
  auto options = std::make_shared<PlanOptions>();
  cmd->add_option("file", options->file, "Scenario YAML file")->required();
  cmd->add_option("--out", options->out,
                  "Write the result JSON here (- for standard output; the summary then goes to "
                  "stderr)");
  cmd->add_option("--csv", options->csv, "Write the executed trajectory as CSV here (- as --out)");
  cmd->add_option("--svg", options->svg,
                  "Write a plot (top and side views, inputs) here (- as --out)");
  cmd->add_flag("--progress", options->progress,
                "A line per step on stderr, and one a second while a step searches, even when "
                "stderr is not a terminal (the default only on a terminal)");
  cmd->add_flag("--quiet", options->quiet, "No progress lines at all");
  options->overrides.AddTo(cmd);
  cmd->footer(
      "The scenario format, every key with its default, and the result file: scenarios/FORMAT.md "
      "(installed as share/hmpc/scenarios/FORMAT.md).");
  cmd->callback([run, options] {
    *run = [options] {
      return RunPlan(*options);
    };
  });
}

}  // namespace hmpc::tools
