// `hmpc export FILE.yaml [--step 0] --out PROBLEM.qps [overrides]`: writes the
// MIQP of one MPC step as QPS (free MPS with QUADOBJ, binaries between MARKER
// INTORG/INTEND lines; mpc/miqp/qps.h), so that Gurobi, CPLEX, SCIP or HiGHS
// can solve the same problem that `hmpc plan` solves at that step. The spec is
// the one `hmpc plan` uses (tools/pipeline.h MakeSpec(), mpc::StepSpec()), with
// the cost's reference the loop would have there; step 0 starts from the
// scenario's start state, step k > 0 from the state the closed loop of `hmpc
// plan` reaches after k steps (OMPL is seeded, so the run is reproducible).

#include <iostream>
#include <memory>
#include <string>
#include <utility>
#include <vector>

#include "mpc/hybrid_mpc_problem.h"
#include "mpc/miqp/qps.h"
#include "scenarios/load_scenario.h"
#include "tools/commands.h"
#include "tools/pipeline.h"
#include "tools/scenario_overrides.h"

namespace hmpc::tools {
namespace {

struct ExportOptions {
  std::string file;
  std::string out;
  int step = 0;
  ScenarioOverrideOptions overrides;
};

// The states x_0..x_step of the closed loop of `hmpc plan` (same guide, warm
// start and solver settings), and the guides it planned again up to and with
// step `step` (each with the step it was planned before). Returns false
// (after printing why) if the loop stops earlier.
bool StatesUpToStep(const scenarios::Scenario& scenario,
                    const std::shared_ptr<const geometry::CollisionWorld>& world,
                    const planning::GuidePath& guide, int step,
                    std::vector<Eigen::VectorXd>* states,
                    std::vector<std::pair<int, planning::GuidePath>>* replanned) {
  scenarios::Scenario upto = scenario;
  upto.mpc.max_steps = step + 1;  // step `step` itself, with its replanning, runs too
  const LoopOutcome outcome = RunLoop(upto, world, guide, ToStrategy(upto.solver.warm_start));
  *replanned = outcome.replanned_guides;
  if (static_cast<int>(outcome.loop.states.size()) <= step) {
    std::cerr << "hmpc export: --step " << step << ": the closed loop stopped after "
              << outcome.loop.states.size() - 1 << " steps (" << outcome.loop.message
              << "), so step " << step << " has no state\n";
    return false;
  }
  states->assign(outcome.loop.states.begin(), outcome.loop.states.begin() + step + 1);
  return true;
}

int Export(const ExportOptions& options) {
  if (options.step < 0) {
    std::cerr << "hmpc export: --step " << options.step << ": must be >= 0\n";
    return kExitBadInput;
  }
  scenarios::Scenario scenario;
  try {
    scenario = scenarios::LoadScenario(options.file);
    scenarios::ApplyOverrides(&scenario, options.overrides.Given());
  } catch (const scenarios::ScenarioError& e) {
    std::cerr << e.what() << "\n";
    return kExitBadInput;
  }
  mpc::HybridMpcSpec spec;
  try {
    spec = MakeSpec(scenario);  // first: it rejects what the path margins cannot take
  } catch (const scenarios::ScenarioError& e) {
    std::cerr << "hmpc export: " << e.what() << "\n";
    return kExitBadInput;
  }
  const mpc::ClosedLoopSettings settings =
      MakeLoopSettings(scenario, ToStrategy(scenario.solver.warm_start));
  if (mpc::StepHorizon(spec, settings, options.step) < 1) {
    std::cerr << "hmpc export: --step " << options.step << ": the terminal equality's arrival "
              << "step " << spec.horizon << " has passed, so step " << options.step
              << " has no MIQP\n";
    return kExitBadInput;
  }
  const std::shared_ptr<const geometry::CollisionWorld> world = MakeWorld(scenario);
  const planning::GuidePath guide = PlanGuide(scenario, world);
  std::vector<Eigen::VectorXd> states;
  std::vector<std::pair<int, planning::GuidePath>> replanned;
  if (!StatesUpToStep(scenario, world, guide, options.step, &states, &replanned)) {
    return kExitFailed;
  }
  // The guide's samples as the closed loop takes them at every step up to this
  // one (its progress along the guide is the loop's, and so are its guides
  // planned again), for the cost's reference.
  const GuideFollower follower =
      MakeGuideFollower(UsableGuide(scenario, guide), spec, world, MakeGuidePace(scenario));
  mpc::GuideSamples samples;
  for (int k = 0; k <= options.step; ++k) {
    const Eigen::VectorXd& x = states[static_cast<std::size_t>(k)];
    const int horizon = mpc::StepHorizon(spec, settings, k);
    samples = follower.sample(x, k, horizon);
    for (const auto& [at, fresh] : replanned) {
      if (at != k) continue;
      follower.replace(fresh);
      samples = follower.sample(x, k, horizon);
    }
  }
  const Eigen::VectorXd& x = states.back();
  const mpc::HybridMpcSpec step_spec = mpc::StepSpec(spec, settings, samples, x, options.step);
  const mpc::HybridMpcProblem problem = mpc::BuildHybridMpcProblem(step_spec, x);
  try {
    mpc::WriteQpsFile(problem.miqp, options.out,
                      scenario.name + "_step" + std::to_string(options.step));
  } catch (const std::runtime_error& e) {
    std::cerr << "hmpc export: " << e.what() << "\n";
    return kExitBadInput;
  }
  std::cout << "wrote " << options.out << ": step " << options.step << ", "
            << problem.miqp.num_variables() << " variables (" << problem.miqp.num_binaries()
            << " binary), " << problem.miqp.num_constraints()
            << " rows; objective = 1/2 x'Hx + f'x + " << problem.miqp.constant << "\n";
  return kExitOk;
}

}  // namespace

void RegisterExportCommand(CLI::App& app, CommandRun* run) {
  CLI::App* cmd =
      app.add_subcommand("export", "Write one MPC step's MIQP as QPS (free MPS with QUADOBJ)");
  auto options = std::make_shared<ExportOptions>();
  cmd->add_option("file", options->file, "Scenario YAML file")->required();
  cmd->add_option("--out", options->out, "QPS file to write")->required();
  cmd->add_option("--step", options->step,
                  "MPC step to export: 0 = from the start; k > 0 runs the closed loop k steps")
      ->capture_default_str();
  options->overrides.AddTo(cmd);
  cmd->callback([run, options] {
    *run = [options] {
      return Export(*options);
    };
  });
}

}  // namespace hmpc::tools
