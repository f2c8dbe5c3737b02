#pragma once

/// @file
/// The subcommands of the `hmpc` tool. Each Register*Command() adds one
/// subcommand to `app`; when the user picks it, its callback stores in *run the
/// work to do, which returns the process exit status (0 success, 1 a planning
/// or solving outcome that is not success, 2 bad input).

#include <functional>

#include <CLI/CLI.hpp>

namespace hmpc::tools {

using CommandRun = std::function<int()>;

inline constexpr int kExitOk = 0;
inline constexpr int kExitFailed = 1;    ///< Ran, but the outcome is not success.
inline constexpr int kExitBadInput = 2;  ///< Bad command line, file or value.

void RegisterModelCommand(CLI::App& app, CommandRun* run);
void RegisterPlanCommand(CLI::App& app, CommandRun* run);
void RegisterCheckCommand(CLI::App& app, CommandRun* run);
void RegisterBenchCommand(CLI::App& app, CommandRun* run);
void RegisterCompareCommand(CLI::App& app, CommandRun* run);
void RegisterExportCommand(CLI::App& app, CommandRun* run);
void RegisterSolveCommand(CLI::App& app, CommandRun* run);
// COMMAND-DECLARATIONS

}  // namespace hmpc::tools
