#include <algorithm>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include "mpc/model.h"
#include "scenarios/load_scenario.h"
#include "tools/commands.h"
#include "tools/outputs.h"
#include "tools/pipeline.h"
#include "tools/scenario_overrides.h"

#include <unistd.h>

namespace hmpc::tools {
namespace {

struct PlanOptions {
  std::string file;
  std::string out;
  std::string csv;
  std::string svg;
  bool quiet = false;
  ScenarioOverrideOptions overrides;
};

void PrintSummary(const scenarios::Scenario& scenario, const planning::GuidePath& guide,
                  const LoopOutcome& outcome) {
  const mpc::ClosedLoopResult& loop = outcome.loop;
  std::vector<double> nodes, qp_solves, times_ms;
  for (const mpc::StepReport& step : loop.steps) {
    nodes.push_back(step.info.nodes_explored);
    qp_solves.push_back(step.info.qp_solves);
    times_ms.push_back(1e3 * step.info.solve_time_s);
  }
  std::printf("%s: %s: %s\n", scenario.name.c_str(),
              std::string(mpc::ToString(loop.status)).c_str(), loop.message.c_str());
  std::printf("guide: %s %s, %zu waypoints, %.1f m, %.1f ms",
              std::string(scenarios::ToString(scenario.planner.algorithm)).c_str(),
              std::string(planning::ToString(guide.status)).c_str(), guide.waypoints.size(),
              guide.length_m, 1e3 * guide.time_s);
  if (guide.attempts > 1) {
    std::printf(" (the fastest to fly of %d attempts: seed %u)", guide.attempts, guide.seed);
  }
  std::printf("\n");
  if (!planning::HasSolution(guide.status)) {
    std::printf(
        "guide: no collision-free path to the goal within the planner's time limit (the goal may "
        "be enclosed); the MPC ran with the straight start-goal segment as its warm start\n");
  }
  for (const auto& [k, fresh] : outcome.replanned_guides) {
    std::printf(
        "guide: planned again before step %d (no progress, or off the guide): %zu "
        "waypoints, %.1f m\n",
        k, fresh.waypoints.size(), fresh.length_m);
  }
  std::printf(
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
    std::printf(
        "mpc: %d steps ended at a limit with a feasible plan, not proven optimal (largest gap "
        "%.2g)\n",
        loop.steps_at_limit, worst_gap);
  }
  if (loop.fallbacks > 0) {
    std::printf("mpc: %d steps without a solution flew the previous plan one sample on\n",
                loop.fallbacks);
  }
  const FlownPathCheck& flown = outcome.flown;
  std::printf(
      "verification: %d sample, %d segment and %d flown-path collisions, %d samples and %d flown "
      "samples outside the workspace; least clearance %.3f m at the samples, %.3f m on the "
      "segments, %.3f m along the flown path\n",
      outcome.check.sample_collisions, outcome.check.segment_collisions, flown.path_collisions,
      outcome.check.outside_workspace_samples, flown.path_outside_workspace,
      outcome.check.min_clearance, outcome.check.min_segment_clearance, flown.min_path_clearance);
  std::printf("%s\n", FlightSummary(scenario, flown).c_str());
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
  for (const std::string* path : {&options.out, &options.csv, &options.svg}) {
    if (path->empty()) continue;
    if (std::optional<std::string> error = CheckWritable(*path)) {
      std::cerr << "hmpc plan: " << *error << "\n";
      return kExitBadInput;
    }
  }

  const auto world = MakeWorld(scenario);
  const planning::GuidePath guide = PlanGuide(scenario, world);
  const bool progress = !options.quiet && isatty(STDERR_FILENO) != 0;
  const Eigen::Vector3d p_goal = scenario.goal.p_W;
  const Eigen::MatrixXd C = scenario.model.C;
  auto on_step = [&](const mpc::StepReport& step) {
    if (!progress) return;
    std::fprintf(stderr,
                 "step %3d: %-10s J = %-12.6g nodes %5d  QP solves %5d  %8.3f ms  %.2f m to go\n",
                 step.k, std::string(mpc::ToString(step.status)).c_str(), step.objective,
                 step.info.nodes_explored, step.info.qp_solves, 1e3 * step.info.solve_time_s,
                 (C * step.state - p_goal).norm());
  };
  const mpc::WarmStartStrategy strategy = ToStrategy(scenario.solver.warm_start);
  LoopOutcome outcome;
  try {
    outcome = RunLoop(scenario, world, guide, strategy, on_step);
  } catch (const scenarios::ScenarioError& e) {  // the path margins need more than the file gives
    std::cerr << "hmpc plan: " << e.what() << "\n";
    return kExitBadInput;
  }

  try {
    if (!options.out.empty()) {
      WriteFileAtomically(options.out,
                          ResultJson(scenario, guide, outcome, strategy).dump(1) + "\n");
    }
    if (!options.csv.empty()) WriteFileAtomically(options.csv, TrajectoryCsv(scenario, outcome));
    if (!options.svg.empty()) {
      WriteFileAtomically(options.svg, RenderSvg(MakePlotData(scenario, guide, outcome)));
    }
  } catch (const std::runtime_error& e) {
    std::cerr << "hmpc plan: " << e.what() << "\n";
    return kExitFailed;
  }
  PrintSummary(scenario, guide, outcome);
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
  cmd->add_option("--out", options->out, "Write the result JSON here");
  cmd->add_option("--csv", options->csv, "Write the executed trajectory as CSV here");
  cmd->add_option("--svg", options->svg, "Write a plot (top and side views, inputs) here");
  cmd->add_flag("--quiet", options->quiet, "No progress lines on stderr");
  options->overrides.AddTo(cmd);
  cmd->callback([run, options] {
    *run = [options] {
      return RunPlan(*options);
    };
  });
}

}  // namespace hmpc::tools
