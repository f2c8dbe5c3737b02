// `hmpc bench`: benchmarks on request. `bench qp` times DenseQpSolver on the
// cases of tools/benchmarks/qp_cases.h; `bench plan` times a whole planning
// query in-process, the baseline of the Python package's overhead
// (tools/benchmarks/python_overhead.py).

#include <chrono>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "hmpc/scenarios/load_scenario.h"
#include "hmpc/tools/benchmarks/qp_cases.h"
#include "hmpc/tools/commands.h"
#include "hmpc/tools/outputs.h"
#include "hmpc/tools/query/query.h"

namespace hmpc::tools {
namespace {

struct BenchQpOptions {
  bool json = false;
  int repeats = 2001;
};

int RunBenchQp(const BenchQpOptions& options) {
  if (options.repeats <= 0) {
    std::cerr << "hmpc bench qp: --repeats = " << options.repeats << "; must be > 0\n";
    return kExitBadInput;
  }
  nlohmann::json list = nlohmann::json::array();
  bool all_solved = true;
  if (!options.json) {
    std::printf("%-11s %5s %5s %10s %10s %10s %10s %6s %6s\n", "case", "vars", "rows", "cold_us",
                "cached_us", "warm_us", "rebuild_us", "c_it", "w_it");
  }
  for (const QpBenchmarkCase& c : MakeQpBenchmarkCases()) {
    const QpCaseTiming t = TimeQpCase(c, options.repeats);
    all_solved = all_solved && t.cold_status == "solved" && t.warm_status == "solved";
    if (options.json) {
      list.push_back({{"case", t.name},
                      {"variables", t.variables},
                      {"rows", t.rows},
                      {"cold_median_us", t.cold_median_us},
                      {"warm_median_us", t.warm_median_us},
                      {"cold_iterations", t.cold_iterations},
                      {"warm_iterations", t.warm_iterations},
                      {"cold_cached_median_us", t.cold_cached_median_us},
                      {"warm_rebuild_median_us", t.warm_rebuild_median_us},
                      {"cold_status", t.cold_status},
                      {"warm_status", t.warm_status}});
    } else {
      std::printf("%-11s %5d %5d %10.2f %10.2f %10.2f %10.2f %6d %6d%s\n", t.name.c_str(),
                  t.variables, t.rows, t.cold_median_us, t.cold_cached_median_us, t.warm_median_us,
                  t.warm_rebuild_median_us, t.cold_iterations, t.warm_iterations,
                  t.cold_status == "solved" && t.warm_status == "solved"
                      ? ""
                      : ("  (" + t.cold_status + " / " + t.warm_status + ")").c_str());
    }
  }
  if (options.json) {
    std::cout << list.dump(2) << "\n";
  } else {
    std::printf(
        "cold: empty working set, Cholesky included; cached: H already factored; warm: one bound "
        "changed, from the parent's working set right after the parent; rebuild: the same warm "
        "start after an unrelated solve. Medians over %d repeats [us].\n",
        options.repeats);
  }
  return all_solved ? kExitOk : kExitFailed;
}

struct BenchPlanOptions {
  std::string file;
  int repeats = 11;
  bool json = false;
};

// What hmpc.plan(FILE) does in C++: load, plan, verify and the result JSON.
int RunBenchPlan(const BenchPlanOptions& options) {
  std::vector<double> times_ms;
  std::string status;
  for (int r = 0; r < options.repeats; ++r) {
    const auto start = std::chrono::steady_clock::now();
    nlohmann::json result;
    try {
      const scenarios::Scenario scenario = scenarios::LoadScenario(options.file);
      const query::Query planned = query::RunQuery(scenario);
      result = ResultJson(scenario, planned.guide, planned.outcome, planned.strategy);
    } catch (const scenarios::ScenarioError& e) {
      std::cerr << "hmpc bench plan: " << e.what() << "\n";
      return kExitBadInput;
    }
    times_ms.push_back(
        std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - start)
            .count());
    status = result["status"].get<std::string>();
  }
  if (options.json) {
    std::cout << nlohmann::json{{"file", options.file},
                                {"status", status},
                                {"repeats", options.repeats},
                                {"median_ms", Median(times_ms)},
                                {"times_ms", times_ms}}
                     .dump()
              << "\n";
  } else {
    std::printf("%s: %s; median %.3f ms over %d plans (load, plan, verify, result JSON)\n",
                options.file.c_str(), status.c_str(), Median(times_ms), options.repeats);
  }
  return kExitOk;
}

}  // namespace

void RegisterBenchCommand(CLI::App& app, CommandRun* run) {
  CLI::App* bench = app.add_subcommand("bench", "Solver benchmarks (medians of repeated solves)");
  bench->require_subcommand(1);
  CLI::App* qp = bench->add_subcommand(
      "qp", "Dense QP solver: condensed R-50 MPC and random QPs at horizons 4, 10, 20");
  auto options = std::make_shared<BenchQpOptions>();
  qp->add_flag("--json", options->json,
               "Print a JSON list of {case, variables, rows, cold_median_us, warm_median_us, "
               "cold_iterations, warm_iterations, ...}");
  qp->add_option("--repeats", options->repeats, "Solves per measurement (median)")
      ->capture_default_str();
  qp->callback([run, options] {
    *run = [options] {
      return RunBenchQp(*options);
    };
  });
  CLI::App* plan = bench->add_subcommand(
      "plan", "A whole planning query in-process (load, plan, verify, result JSON), repeated");
  auto plan_options = std::make_shared<BenchPlanOptions>();
  plan->add_option("file", plan_options->file, "Scenario YAML file")->required();
  plan->add_option("--repeats", plan_options->repeats, "Plans to time (median), >= 1")
      ->check(CLI::Range(1, 1'000'000))
      ->capture_default_str();
  plan->add_flag("--json", plan_options->json,
                 "Print {file, status, repeats, median_ms, times_ms} as one JSON line");
  plan->callback([run, plan_options] {
    *run = [plan_options] {
      return RunBenchPlan(*plan_options);
    };
  });
}

}  // namespace hmpc::tools
