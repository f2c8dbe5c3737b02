// `hmpc solve PROBLEM.qps [--json] [--verbose] [--repeat K] [--node-limit N] [--time-limit S]`:
// our branch and bound on any MIQP in QPS form (mpc/miqp/qps.h: free MPS by default, --fixed for
// fixed MPS). Prints one line: with --json
//   {"status", "objective", "bound", "gap", "nodes", "qp_solves", "qp_iterations", "time_ms",
//    "first_incumbent_qp_solves", "first_incumbent_ms", "first_incumbent_objective",
//    "qp_solves_to_gap_1pct", "binary_groups", "cold_restarts", ["message"], "hmpc_version",
//    "created"}
// (numbers that are not finite, or counts that never happened, are null), otherwise the status
// and BnbInfo::BriefReport(). time_ms is the median of K solves of the same problem (the counts
// are the last solve's; they are the same every time: the solver is deterministic). --verbose
// prints to stderr what the problem holds, a line a second while the search runs (nodes, QP
// solves, incumbent, bound, gap) and the first incumbent. Exit status: 0 optimal, 1 any other
// outcome, 2 bad input (command line, file, or values the solver rejects as kInvalidInput).

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "hmpc/mpc/miqp/branch_and_bound.h"
#include "hmpc/mpc/miqp/qps.h"
#include "hmpc/tools/commands.h"
#include "hmpc/tools/outputs.h"

namespace hmpc::tools {
namespace {

struct SolveOptions {
  std::string file;
  bool json = false;
  bool verbose = false;
  bool fixed = false;
  int repeat = 1;
  int node_limit = mpc::BnbSettings{}.max_nodes;
  double time_limit_s = 0.0;
};

int RunSolve(const SolveOptions& options) {
  mpc::Miqp problem;
  try {
    problem = mpc::ReadQpsFile(options.file,
                               options.fixed ? mpc::MpsFormat::kFixed : mpc::MpsFormat::kFree);
  } catch (const mpc::QpsError& e) {
    std::cerr << "hmpc solve: " << e.what() << "\n";
    return kExitBadInput;
  }
  mpc::BnbSettings settings;
  settings.max_nodes = options.node_limit;
  settings.time_limit_s = options.time_limit_s;
  if (options.verbose) {
    std::fprintf(stderr, "%s: %d variables (%d binary), %d rows\n", options.file.c_str(),
                 problem.num_variables(), problem.num_binaries(), problem.num_constraints());
    settings.progress = [](const mpc::BnbProgress& search) {
      const bool both = std::isfinite(search.incumbent) && std::isfinite(search.bound);
      const double gap = both ? std::max(0.0, search.incumbent - search.bound) /
                                    std::max(1.0, std::abs(search.incumbent))
                              : std::numeric_limits<double>::infinity();
      std::fprintf(
          stderr, "%7.1f s  nodes %9d  QP solves %9d  incumbent %-14.9g bound %-14.9g gap %.3g%%\n",
          search.elapsed_s, search.nodes_explored, search.qp_solves, search.incumbent, search.bound,
          100.0 * gap);
      std::fflush(stderr);
    };
  }
  mpc::BranchAndBound solver(problem.num_variables(), problem.num_constraints(),
                             problem.num_binaries(), settings);
  mpc::BnbResult result;
  std::vector<double> times_s;
  for (int r = 0; r < options.repeat; ++r) {
    solver.Solve(problem, std::nullopt, &result);
    times_s.push_back(result.info.solve_time_s);
  }
  const double median_s = Median(times_s);
  const mpc::BnbInfo& info = result.info;
  if (options.verbose) {
    std::fprintf(stderr, "groups branched as groups: %d\n", info.binary_groups);
    if (info.first_incumbent_qp_solves >= 0) {
      std::fprintf(stderr, "first incumbent %.9g after %d QP solves, %.3f ms\n",
                   info.first_incumbent_objective, info.first_incumbent_qp_solves,
                   1e3 * info.first_incumbent_s);
    }
  }
  if (options.json) {
    std::cout << SolveJson(result, median_s * 1e3).dump() << "\n";
  } else {
    std::cout << options.file << ": " << mpc::ToString(result.status) << "; " << info.BriefReport()
              << "; median time " << median_s * 1e3 << " ms over " << options.repeat
              << " solve(s)\n";
  }
  switch (result.status) {
    case mpc::BnbStatus::kOptimal:
      return kExitOk;
    case mpc::BnbStatus::kInvalidInput:
      if (!options.json) std::cerr << "hmpc solve: " << info.message << "\n";
      return kExitBadInput;
    case mpc::BnbStatus::kNotSolved:
    case mpc::BnbStatus::kFeasible:
    case mpc::BnbStatus::kInfeasible:
    case mpc::BnbStatus::kLimitNoSolution:
    case mpc::BnbStatus::kRelaxationFailed:
      return kExitFailed;
  }
  return kExitFailed;
}

}  // namespace

void RegisterSolveCommand(CLI::App& app, CommandRun* run) {
  CLI::App* cmd =
      app.add_subcommand("solve", "Solve an MIQP file (QPS) with hmpc's branch and bound");
  auto options = std::make_shared<SolveOptions>();
  cmd->add_option("problem", options->file, "MIQP in QPS form (free MPS; --fixed for fixed MPS)")
      ->required();
  cmd->add_flag("--json", options->json, "Print one JSON line");
  cmd->add_flag("--verbose", options->verbose,
                "Print the problem's size, a progress line a second (nodes, QP solves, incumbent, "
                "bound, gap) and the first incumbent to stderr");
  cmd->add_flag("--fixed", options->fixed, "Read fixed-format MPS");
  cmd->add_option("--repeat", options->repeat, "Solves to time (the median is reported), >= 1")
      ->check(CLI::Range(1, 1'000'000))
      ->capture_default_str();
  cmd->add_option("--node-limit", options->node_limit, "Most node relaxations, > 0")
      ->check(CLI::Range(1, 2'000'000'000))
      ->capture_default_str();
  cmd->add_option("--time-limit", options->time_limit_s, "Seconds per solve; 0 = off")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  cmd->callback([run, options] {
    *run = [options] {
      return RunSolve(*options);
    };
  });
}

}  // namespace hmpc::tools
