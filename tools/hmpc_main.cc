// The `hmpc` command-line tool. Exit status: 0 success, 1 a planning or solving
// outcome that is not success, 2 bad input (command line, file or value).

#include <exception>
#include <iostream>

#include "tools/commands.h"

int main(int argc, char** argv) {
  using namespace hmpc::tools;
  CLI::App app{"hmpc: sampling-guided hybrid MPC for a small-scale helicopter among box obstacles"};
  app.require_subcommand(1);
  CommandRun run;
  RegisterModelCommand(app, &run);
  RegisterPlanCommand(app, &run);
  RegisterCheckCommand(app, &run);
  RegisterBenchCommand(app, &run);
  RegisterCompareCommand(app, &run);
  RegisterExportCommand(app, &run);
  RegisterSolveCommand(app, &run);
  // COMMAND-REGISTRATIONS
  try {
    app.parse(argc, argv);
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kExitBadInput;
  }
  try {
    return run ? run() : kExitBadInput;
  } catch (const std::exception& e) {
    std::cerr << "hmpc: error: " << e.what() << "\n";
    return kExitBadInput;
  }
}
