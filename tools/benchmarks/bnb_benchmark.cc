// Google Benchmark for the branch and bound on one R-50 MPC step, cold (no hint):
//   paper_box: the seed's instance (paper formulation, horizon 4, terminal equality), generic,
//     as the query builds it (trap_eliminated: hybrid_mpc_problem.h's trap lemma) and as
//     the seed's MLD with its trap (seed_mld);
//   avoid_B<b>_N<n>: b boxes on the obstacle-free path (tools/benchmarks/r50_instances.h, seed 1),
//     horizon n, point form, terminal cost; FaceBranchAndBound ("face") and the generic
//     big-M BranchAndBound ("generic", capped at 20000 nodes and 30 s: its status counter
//     says whether it finished).
// Counters: nodes, qp_solves, qp_iterations, optimal (1 if proven), gap.
// Run: build/tools/bnb_benchmark [--benchmark_filter=face] [--benchmark_repetitions=5]

#include <string>

#include <benchmark/benchmark.h>

#include "hmpc/mpc/miqp/branch_and_bound.h"
#include "hmpc/mpc/miqp/face_branch_and_bound.h"
#include "hmpc/tools/benchmarks/r50_instances.h"

namespace hmpc::tools {
namespace {

void Report(benchmark::State& state, const mpc::BnbResult& result) {
  state.counters["nodes"] = result.info.nodes_explored;
  state.counters["qp_solves"] = result.info.qp_solves;
  state.counters["qp_iterations"] = static_cast<double>(result.info.qp_iterations);
  state.counters["optimal"] = result.status == mpc::BnbStatus::kOptimal ? 1 : 0;
  state.counters["gap"] = result.info.gap;
}

void BM_PaperBox(benchmark::State& state, bool eliminate_trap) {
  mpc::r50::InstanceOptions options;
  options.formulation = mpc::Formulation::kPaper;
  options.terminal = mpc::TerminalKind::kEquality;
  options.seed_box = true;
  options.eliminate_trap = eliminate_trap;
  const mpc::HybridMpcProblem problem = mpc::r50::MakeProblem(options);
  const mpc::Miqp& q = problem.miqp;
  mpc::BranchAndBound solver(q.num_variables(), q.num_constraints(), q.num_binaries());
  mpc::BnbResult result;
  for (auto _ : state) solver.Solve(q, std::nullopt, &result);
  Report(state, result);
}

void BM_Avoid(benchmark::State& state, bool face) {
  mpc::r50::InstanceOptions options;
  options.num_boxes = static_cast<int>(state.range(0));
  options.horizon = static_cast<int>(state.range(1));
  const mpc::HybridMpcProblem problem = mpc::r50::MakeProblem(options);
  const mpc::Miqp& q = problem.miqp;
  mpc::BnbSettings settings;
  if (!face) {
    settings.max_nodes = 20'000;
    settings.time_limit_s = 30.0;
  }
  mpc::BranchAndBound generic(q.num_variables(), q.num_constraints(), q.num_binaries(), settings);
  mpc::FaceBranchAndBound faces(q.num_variables(), q.num_constraints(), q.num_binaries(), settings);
  mpc::BnbResult result;
  for (auto _ : state) {
    if (face) {
      faces.Solve(problem.disjunctive, std::nullopt, &result);
    } else {
      generic.Solve(q, std::nullopt, &result);
    }
  }
  Report(state, result);
}

void AvoidSizes(benchmark::internal::Benchmark* b) {
  for (const int boxes : {1, 3, 6}) {
    for (const int horizon : {4, 8, 12}) b->Args({boxes, horizon});
  }
  b->ArgNames({"boxes", "N"})->Unit(benchmark::kMillisecond);
}

BENCHMARK_CAPTURE(BM_PaperBox, trap_eliminated, true)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_PaperBox, seed_mld, false)->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_Avoid, face, true)->Apply(AvoidSizes);
BENCHMARK_CAPTURE(BM_Avoid, generic, false)->Apply(AvoidSizes)->Iterations(1);

}  // namespace
}  // namespace hmpc::tools

BENCHMARK_MAIN();
