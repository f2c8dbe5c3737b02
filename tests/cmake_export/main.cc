// Built against an installed hmpc by tests/cmake_export/run_export_test.sh: loads a scenario,
// discretizes its model and prints what it read.
#include <iostream>

#include "mpc/model.h"
#include "scenarios/load_scenario.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: consumer SCENARIO.yaml\n";
    return 2;
  }
  try {
    const hmpc::scenarios::Scenario scenario = hmpc::scenarios::LoadScenario(argv[1]);
    const hmpc::mpc::DiscreteModel model =
        hmpc::mpc::Discretize(scenario.model, scenario.sample_time_s);
    std::cout << scenario.name << ": " << model.num_states() << " states, " << model.num_inputs()
              << " inputs\n";
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
  return 0;
}
