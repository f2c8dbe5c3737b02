// `hmpc export FILE.yaml [--step 0] --out PROBLEM.qps [overrides]`: writes the
// MIQP of one MPC step as QPS (free MPS with QUADOBJ, binaries between MARKER
// INTORG/INTEND lines; mpc/miqp/qps.h), so that Gurobi, CPLEX, SCIP or HiGHS
// can solve the same problem that `hmpc plan` solves at that step
// (tools/query/query.h StepProblem(): step 0 starts from the scenario's start
// state, step k > 0 from the state the closed loop of `hmpc plan` reaches after
// k steps, with the cost's reference the loop has there).

#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>

#include "hmpc/mpc/hybrid_mpc_problem.h"
#include "hmpc/mpc/miqp/qps.h"
#include "hmpc/scenarios/load_scenario.h"
#include "hmpc/tools/commands.h"
#include "hmpc/tools/query/query.h"
#include "hmpc/tools/scenario_overrides.h"

namespace hmpc::tools {
namespace {

struct ExportOptions {
  std::string file;
  std::string out;
  int step = 0;
  ScenarioOverrideOptions overrides;
};

int Export(const ExportOptions& options) {
  scenarios::Scenario scenario;
  try {
    scenario = scenarios::LoadScenario(options.file);
    scenarios::ApplyOverrides(&scenario, options.overrides.Given());
  } catch (const scenarios::ScenarioError& e) {
    std::cerr << e.what() << "\n";
    return kExitBadInput;
  }
  mpc::HybridMpcProblem problem;
  try {
    problem = query::StepProblem(scenario, options.step);
  } catch (const scenarios::ScenarioError& e) {
    std::cerr << "hmpc export: " << e.what() << "\n";
    return kExitBadInput;
  } catch (const std::invalid_argument& e) {
    std::cerr << "hmpc export: --" << e.what() << "\n";
    return kExitBadInput;
  } catch (const query::StepNotReached& e) {
    std::cerr << "hmpc export: --" << e.what() << "\n";
    return kExitFailed;
  }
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
