// Built against an installed hmpc by tests/cmake_export/run_export_test.sh: the README's
// "Use it from C++" example. Loads a scenario, plans it (guide, closed loop, verification) and
// prints what a caller reads from the result.
#include <exception>
#include <iostream>

#include "scenarios/load_scenario.h"
#include "tools/pipeline.h"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::cerr << "usage: consumer SCENARIO.yaml\n";
    return 2;
  }
  try {
    const hmpc::scenarios::Scenario scenario = hmpc::scenarios::LoadScenario(argv[1]);
    const auto world = hmpc::tools::MakeWorld(scenario);
    const hmpc::planning::GuidePath guide = hmpc::tools::PlanGuide(scenario, world);
    const hmpc::tools::LoopOutcome outcome = hmpc::tools::RunLoop(
        scenario, world, guide, hmpc::tools::ToStrategy(scenario.solver.warm_start));
    std::cout << scenario.name << ": " << hmpc::mpc::ToString(outcome.loop.status) << " in "
              << outcome.loop.steps.size() << " steps, " << outcome.loop.total_nodes << " nodes, "
              << outcome.check.sample_collisions << " sample, " << outcome.check.segment_collisions
              << " segment and " << outcome.flown.path_collisions << " flown-path collisions, "
              << outcome.flown.limit_violations << " limit violations\n";
    for (const hmpc::mpc::StepReport& step : outcome.loop.steps) {
      std::cout << "  step " << step.k << ": " << hmpc::mpc::ToString(step.status) << ", objective "
                << step.objective << ", u0 = " << step.input.transpose() << "\n";
    }
    return outcome.loop.status == hmpc::mpc::ClosedLoopStatus::kReached ? 0 : 1;
  } catch (const std::exception& e) {
    std::cerr << e.what() << "\n";
    return 2;
  }
}
