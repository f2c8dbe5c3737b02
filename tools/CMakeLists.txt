# hmpc::query: the planning query end to end (scenario -> guide -> closed loop -> verification)
# and the comparison of warm starts. Shared by the `hmpc` commands, the Python package and the
# scenario tests, and installed for other projects (README, "Use it from C++").
add_library(hmpc_query
  query/query.cc
  query/comparison.cc
)
add_library(hmpc::query ALIAS hmpc_query)
set_target_properties(hmpc_query PROPERTIES EXPORT_NAME query)
target_compile_features(hmpc_query PUBLIC cxx_std_17)
target_link_libraries(hmpc_query
  PUBLIC hmpc::scenarios hmpc::planning hmpc::geometry hmpc::mpc
  PRIVATE hmpc::warnings)

# hmpc::outputs: the query's files (result and comparison JSON, CSV, SVG), beside the CLI.
add_library(hmpc_outputs
  outputs.cc
  svg_plot.cc
)
add_library(hmpc::outputs ALIAS hmpc_outputs)
set_target_properties(hmpc_outputs PROPERTIES EXPORT_NAME outputs)
target_compile_features(hmpc_outputs PUBLIC cxx_std_17)
target_compile_definitions(hmpc_outputs PRIVATE HMPC_VERSION="${PROJECT_VERSION}")
target_link_libraries(hmpc_outputs
  PUBLIC hmpc_query nlohmann_json::nlohmann_json
  PRIVATE hmpc::warnings)

# The `hmpc` command-line tool: one source file per subcommand, registered in hmpc_main.cc.
add_executable(hmpc
  hmpc_main.cc
  model_command.cc
  plan_command.cc
  compare_command.cc
  check_command.cc
  export_command.cc
  # CLI-SOURCES (each subcommand's file)
  solve_command.cc
  bench_command.cc
  benchmarks/qp_cases.cc
  scenario_overrides.cc
)
target_link_libraries(hmpc PRIVATE hmpc_outputs hmpc_query hmpc::mpc hmpc::scenarios CLI11::CLI11 nlohmann_json::nlohmann_json hmpc::warnings)

# BENCHMARKS (Google Benchmark programs, built with HMPC_BUILD_BENCHMARKS, run on request)
if(HMPC_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)  # benchmark::benchmark
  add_executable(qp_benchmark benchmarks/qp_benchmark.cc benchmarks/qp_cases.cc)
  target_link_libraries(qp_benchmark PRIVATE hmpc::mpc benchmark::benchmark hmpc::warnings)
  add_executable(bnb_benchmark benchmarks/bnb_benchmark.cc)
  target_link_libraries(bnb_benchmark PRIVATE hmpc::mpc benchmark::benchmark hmpc::warnings)
endif()

if(HMPC_WITH_PYTHON)
  add_subdirectory(python)
endif()
