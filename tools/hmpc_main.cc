// The `hmpc` command-line tool. Exit status: 0 success, 1 a planning or solving
// outcome that is not success, 2 bad input (command line, file or value).

#include <algorithm>
#include <exception>
#include <iostream>
#include <new>
#include <string>
#include <vector>

#include "hmpc/tools/commands.h"
#include "hmpc/tools/outputs.h"

namespace {

// Levenshtein distance: insertions, deletions and substitutions.
std::size_t EditDistance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t above = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = above;
    }
  }
  return row[b.size()];
}

// For every argument the command did not take that looks like an option, the
// command's closest option if it is a couple of edits away.
void SuggestOptions(const CLI::App& app) {
  const CLI::App* command = &app;
  while (!command->get_subcommands().empty()) command = command->get_subcommands().front();
  for (const std::string& arg : command->remaining()) {
    if (arg.rfind("--", 0) != 0) continue;
    const std::string given =
        arg.substr(2, arg.find('=') == std::string::npos ? std::string::npos : arg.find('=') - 2);
    std::string best;
    std::size_t best_distance = std::max<std::size_t>(2, given.size() / 4) + 1;
    for (const CLI::Option* option : command->get_options()) {
      for (const std::string& name : option->get_lnames()) {
        const std::size_t distance = EditDistance(given, name);
        if (distance < best_distance) {
          best_distance = distance;
          best = name;
        }
      }
    }
    if (!best.empty()) std::cerr << "did you mean --" << best << " (not " << arg << ")?\n";
  }
}

}  // namespace

int main(int argc, char** argv) {
  using namespace hmpc::tools;
  CLI::App app{"hmpc: sampling-guided hybrid MPC for a small-scale helicopter among box obstacles"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "hmpc " + std::string(Version()));
  app.footer(
      "Exit status of every command: 0 success; 1 it ran, but the outcome is not a success (plan: "
      "the goal not reached, or a collision, a sample outside the workspace or a state limit "
      "exceeded anywhere along the flown path; compare: any strategy so, or the optima disagree; "
      "solve: not proven optimal); 2 bad input (command line, file or value: nothing is "
      "written).\nThe scenario and result formats: scenarios/FORMAT.md (installed as "
      "share/hmpc/scenarios/FORMAT.md).");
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
  } catch (const CLI::ExtrasError& e) {
    app.exit(e);
    SuggestOptions(app);
    return kExitBadInput;
  } catch (const CLI::ParseError& e) {
    // --help and --version end in success; every other parse error is bad input.
    return app.exit(e) == 0 ? kExitOk : kExitBadInput;
  }
  try {
    return run ? run() : kExitBadInput;
  } catch (const std::bad_alloc&) {  // a resource failure is an outcome, not bad input
    std::cerr << "hmpc: out of memory\n";
    return kExitFailed;
  } catch (const std::exception& e) {
    std::cerr << "hmpc: error: " << e.what() << "\n";
    return kExitBadInput;
  }
}
