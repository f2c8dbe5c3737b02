# libFuzzer targets, built with HMPC_BUILD_FUZZERS (clang only) and run on request by
# tools/fuzz_scenario.sh, never by ctest. The script also instruments the libraries
# (-fsanitize=fuzzer-no-link plus HMPC_SANITIZE=address,undefined), so that coverage and the
# sanitizers reach the loader, not only this file.
if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
  message(FATAL_ERROR "HMPC_BUILD_FUZZERS needs clang for libFuzzer "
                      "(for example -DCMAKE_CXX_COMPILER=clang++-14); see tools/fuzz_scenario.sh")
endif()

add_executable(load_scenario_fuzzer load_scenario_fuzzer.cc)
target_link_libraries(load_scenario_fuzzer
  PRIVATE hmpc::scenarios hmpc::mpc nlohmann_json::nlohmann_json hmpc::warnings)
target_compile_options(load_scenario_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
target_link_options(load_scenario_fuzzer PRIVATE -fsanitize=fuzzer,address,undefined)
