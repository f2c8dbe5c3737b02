// `hmpc export FILE.yaml [--step 0] --out PROBLEM.qps [overrides]`: writes the
// MIQP of one MPC step as QPS (free MPS with QUADOBJ, binaries between MARKER
// INTORG/INTEND lines; mpc/miqp/qps.h), so that Gurobi, CPLEX, SCIP or HiGHS
// can solve the same problem that `hmpc plan` solves at that step. The spec is
// the one `hmpc plan` uses (tools/pipeline.h MakeSpec()); step 0 starts from the
// scenario's start state; step k > 0 from the state the closed loop of `hmpc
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

// The state at `step`: the scenario's start for step 0; else the closed loop of
// `hmpc plan` (same guide, warm start and solver settings) run for `step` steps.
// Returns false (after printing why) if the loop stops earlier.
bool StateAtStep(const scenarios::Scenario& scenario, int step, Eigen::VectorXd* x) {
  if (step == 0) {
    *x = scenario.start.state;
    return true;
  }
  scenarios::Scenario upto = scenario;
  upto.mpc.max_steps = step;
  const std::shared_ptr<const geometry::CollisionWorld> world = MakeWorld(upto);
  const planning::GuidePath guide = PlanGuide(upto, world);
  const LoopOutcome outcome = RunLoop(upto, world, guide, ToStrategy(upto.solver.warm_start));
  if (static_cast<int>(outcome.loop.states.size()) <= step) {
    std::cerr << "hmpc export: --step " << step << ": the closed loop stopped after "
              << outcome.loop.states.size() - 1 << " steps (" << outcome.loop.message
              << "), so step " << step << " has no state\n";
    return false;
  }
  *x = outcome.loop.states[static_cast<std::size_t>(step)];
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
  if (scenario.mpc.reference != scenarios::Reference::kGoal) {
    std::cerr << "hmpc export " << options.file
              << ": mpc.reference guide needs the guide path's reference point; export writes the "
                 "cost toward the goal only (use --reference goal)\n";
    return kExitBadInput;
  }
  Eigen::VectorXd x;
  if (!StateAtStep(scenario, options.step, &x)) return kExitFailed;
  mpc::HybridMpcSpec spec = MakeSpec(scenario);
  if (spec.formulation == mpc::Formulation::kPaper) {
    // As the closed loop does at every step: the exact reachable hull from x.
    spec.state_bounds = mpc::ReachableStateBounds(spec.model, x, spec.u_lower, spec.u_upper,
                                                  spec.horizon, spec.workspace);
    spec.enforce_state_bounds = false;
  }
  const mpc::HybridMpcProblem problem = mpc::BuildHybridMpcProblem(spec, x);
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
