// Google Benchmark for DenseQpSolver on the cases of qp_cases.h. Each solve is
// timed alone (manual time), so the untimed set-up solves do not count.
// Run: build-qp/tools/qp_benchmark [--benchmark_repetitions=3]

#include <chrono>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "hmpc/mpc/qp/dense_qp_solver.h"
#include "hmpc/tools/benchmarks/qp_cases.h"

namespace hmpc::tools {
namespace {

enum class Mode { kCold, kColdCached, kWarm, kWarmRebuild };

const std::vector<QpBenchmarkCase>& Cases() {
  static const std::vector<QpBenchmarkCase> cases = MakeQpBenchmarkCases();
  return cases;
}

void BM_Qp(benchmark::State& state, int case_index, Mode mode) {
  const QpBenchmarkCase& c = Cases()[case_index];
  mpc::DenseQpSolver solver(c.qp.num_variables(), c.qp.num_constraints());
  mpc::QpResult parent, result;
  mpc::DenseQp other = c.qp;
  other.H.diagonal().array() += 1.0;
  solver.Solve(c.qp, {}, &parent);
  int iterations = 0;
  for (auto _ : state) {
    std::chrono::steady_clock::time_point start;
    switch (mode) {
      case Mode::kCold:
        solver.Solve(other, {}, &result);  // forget the factorization
        start = std::chrono::steady_clock::now();
        solver.Solve(c.qp, {}, &result);
        break;
      case Mode::kColdCached:
        start = std::chrono::steady_clock::now();
        solver.Solve(c.qp, {}, &result);
        break;
      case Mode::kWarm:
        solver.Solve(c.qp, {}, &parent);  // the parent, just solved
        start = std::chrono::steady_clock::now();
        solver.Solve(c.changed, parent.working_set, &result);
        break;
      case Mode::kWarmRebuild:
        solver.Solve(c.changed, {}, &result);  // something else solved last
        start = std::chrono::steady_clock::now();
        solver.Solve(c.changed, parent.working_set, &result);
        break;
    }
    const auto stop = std::chrono::steady_clock::now();
    state.SetIterationTime(std::chrono::duration<double>(stop - start).count());
    iterations = result.info.iterations;
    benchmark::DoNotOptimize(result.x.data());
  }
  state.counters["qp_iterations"] = iterations;
  state.counters["variables"] = c.qp.num_variables();
  state.counters["rows"] = c.qp.num_constraints();
  state.SetLabel(std::string(mpc::ToString(result.status)));
}

int RegisterAll() {
  const std::pair<Mode, const char*> modes[] = {{Mode::kCold, "cold"},
                                                {Mode::kColdCached, "cold_cached"},
                                                {Mode::kWarm, "warm"},
                                                {Mode::kWarmRebuild, "warm_rebuild"}};
  for (int i = 0; i < static_cast<int>(Cases().size()); ++i) {
    for (const auto& [mode, name] : modes) {
      benchmark::RegisterBenchmark(("Qp/" + Cases()[i].name + "/" + name).c_str(), BM_Qp, i, mode)
          ->UseManualTime()
          ->Unit(benchmark::kMicrosecond);
    }
  }
  return 0;
}

const int kRegistered = RegisterAll();

}  // namespace
}  // namespace hmpc::tools

BENCHMARK_MAIN();
