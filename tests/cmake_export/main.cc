// Plans a scenario with an installed hmpc: the README's "Use it from C++" example, built and run
// outside the checkout by tests/cmake_export/run_export_test.sh.
#include <iostream>

#include "hmpc/scenarios/load_scenario.h"
#include "hmpc/tools/query/query.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: consumer SCENARIO.yaml (e.g. PREFIX/share/hmpc/scenarios/box.yaml)\n";
    return 2;
  }
  namespace query = hmpc::query;
  try {
    const hmpc::scenarios::Scenario scenario = hmpc::scenarios::LoadScenario(argv[1]);
    const query::Query planned = query::RunQuery(scenario);  // guide, closed loop, verification
    const query::LoopOutcome& outcome = planned.outcome;
    std::cout << scenario.name << ": " << hmpc::mpc::ToString(outcome.loop.status) << " in "
              << outcome.loop.steps.size() << " steps, " << outcome.loop.total_nodes << " nodes, "
              << outcome.check.sample_collisions << " sample, " << outcome.check.segment_collisions
              << " segment and " << outcome.flown.path_collisions << " flown-path collisions, "
              << outcome.flown.limit_violations << " limit violations\n";
    for (const hmpc::mpc::StepReport& step : outcome.loop.steps) {  // one per MPC step
      std::cout << "  step " << step.k << ": " << hmpc::mpc::ToString(step.status) << ", objective "
                << step.objective << ", u0 = " << step.input.transpose() << "\n";
    }
    const bool reached = outcome.loop.status == hmpc::mpc::ClosedLoopStatus::kReached;
    return reached && outcome.IsSafe() ? 0 : 1;
  } catch (const hmpc::scenarios::ScenarioError& e) {  // FILE:LINE: key: rule
    std::cerr << e.what() << "\n";
    return 2;
  }
}
