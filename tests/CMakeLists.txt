find_package(GTest REQUIRED CONFIG)  # GTest::gtest, GTest::gmock_main
include(GoogleTest)

# One executable per test file; ctest runs every TEST in its own process.
# tests/mpc/model_test.cc -> target mpc_model_test
function(hmpc_add_test source)
  string(REGEX REPLACE "\\.cc$" "" name "${source}")
  string(REPLACE "/" "_" name "${name}")
  add_executable(${name} "${source}")
  target_link_libraries(${name} PRIVATE ${ARGN} hmpc::test_utilities hmpc::warnings)
  target_compile_definitions(${name} PRIVATE
    HMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}" HMPC_BINARY_DIR="${PROJECT_BINARY_DIR}")
  gtest_discover_tests(${name} PROPERTIES TIMEOUT 120 LABELS unit DISCOVERY_TIMEOUT 60)
endfunction()

add_library(hmpc_test_utilities STATIC
  test_utilities/brute_force_miqp.cc
  test_utilities/flown_replay.cc
  test_utilities/random_miqp.cc)
add_library(hmpc::test_utilities ALIAS hmpc_test_utilities)
target_include_directories(hmpc_test_utilities PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(hmpc_test_utilities PUBLIC Eigen3::Eigen hmpc::geometry_types
                      PRIVATE hmpc::mpc_qp hmpc::warnings)

hmpc_add_test(mpc/model_test.cc hmpc::mpc nlohmann_json::nlohmann_json GTest::gmock_main)
hmpc_add_test(mpc/miqp_test.cc hmpc::mpc GTest::gmock_main)
# The QP solver.
hmpc_add_test(mpc/qp/dense_qp_solver_test.cc hmpc::mpc_qp GTest::gmock_main)
hmpc_add_test(mpc/qp/qp_settings_test.cc hmpc::mpc_qp GTest::gmock_main)
hmpc_add_test(mpc/qp/dense_qp_solver_allocation_test.cc hmpc::mpc_qp GTest::gmock_main)
target_sources(mpc_qp_dense_qp_solver_allocation_test PRIVATE test_utilities/counting_new.cc)
hmpc_add_test(mpc/qp/dense_qp_solver_conditioning_test.cc hmpc::mpc GTest::gmock_main)
hmpc_add_test(mpc/mld/mld_builder_test.cc hmpc::mpc GTest::gmock_main)
hmpc_add_test(mpc/mld/pwa_system_test.cc hmpc::mpc GTest::gmock_main)
hmpc_add_test(mpc/mld/obstacle_encoding_test.cc hmpc::mpc GTest::gmock_main)
hmpc_add_test(mpc/hybrid_mpc_problem_test.cc hmpc::mpc GTest::gmock_main)
hmpc_add_test(mpc/binary_hints_test.cc hmpc::mpc GTest::gmock_main)
hmpc_add_test(mpc/hybrid_mpc_builder_test.cc hmpc::mpc GTest::gtest_main)
hmpc_add_test(mpc/flown_path_test.cc hmpc::mpc GTest::gmock_main)
hmpc_add_test(mpc/miqp/qps_test.cc hmpc::mpc GTest::gmock_main)
# The branch and bound searches.
hmpc_add_test(mpc/miqp/branch_and_bound_test.cc hmpc::mpc GTest::gmock_main)
hmpc_add_test(mpc/miqp/bnb_types_test.cc hmpc::mpc GTest::gmock_main)
hmpc_add_test(mpc/miqp/face_branch_and_bound_test.cc hmpc::mpc GTest::gmock_main)
hmpc_add_test(mpc/miqp/paper_formulation_test.cc hmpc::mpc GTest::gmock_main)
hmpc_add_test(mpc/miqp/branch_and_bound_allocation_test.cc hmpc::mpc GTest::gtest_main)
target_sources(mpc_miqp_branch_and_bound_allocation_test PRIVATE test_utilities/counting_new.cc)
# Geometry.
hmpc_add_test(geometry/box_test.cc hmpc::geometry_types GTest::gmock_main)
hmpc_add_test(geometry/path_checks_test.cc hmpc::geometry GTest::gmock_main)
hmpc_add_test(geometry/curve_check_test.cc hmpc::geometry GTest::gmock_main)
hmpc_add_test(geometry/collision_world_test.cc hmpc::geometry GTest::gmock_main)
# Planning.
# main() for OMPL tests: seeds OMPL and sets its log level before RUN_ALL_TESTS().
add_library(hmpc_ompl_test_main STATIC test_utilities/ompl_test_main.cc)
add_library(hmpc::ompl_test_main ALIAS hmpc_ompl_test_main)
target_link_libraries(hmpc_ompl_test_main PUBLIC GTest::gmock PRIVATE hmpc_ompl hmpc::warnings)
hmpc_add_test(planning/guide_settings_test.cc hmpc::planning GTest::gmock_main)
hmpc_add_test(planning/resample_test.cc hmpc::planning GTest::gmock_main)
hmpc_add_test(planning/guide_path_planner_test.cc hmpc::planning hmpc::ompl_test_main)
hmpc_add_test(planning/ompl_adapters_test.cc hmpc::planning hmpc_ompl hmpc::ompl_test_main)
# Scenario files.
hmpc_add_test(scenarios/load_scenario_test.cc hmpc::scenarios nlohmann_json::nlohmann_json
              GTest::gmock_main)
hmpc_add_test(scenarios/apply_overrides_test.cc hmpc::scenarios nlohmann_json::nlohmann_json
              GTest::gmock_main)
hmpc_add_test(scenarios/load_model_and_limits_test.cc hmpc::scenarios GTest::gmock_main)
if(HMPC_BUILD_FUZZERS)
  add_subdirectory(fuzz)  # libFuzzer targets, run by tools/fuzz_scenario.sh
endif()
# The command line (tests that run the hmpc executable)
hmpc_add_test(tools/check_command_test.cc nlohmann_json::nlohmann_json GTest::gmock_main)
target_compile_definitions(tools_check_command_test PRIVATE HMPC_EXECUTABLE="$<TARGET_FILE:hmpc>")
add_dependencies(tools_check_command_test hmpc)
hmpc_add_test(tools/model_command_test.cc hmpc::mpc nlohmann_json::nlohmann_json GTest::gmock_main)
target_compile_definitions(tools_model_command_test PRIVATE HMPC_EXECUTABLE="$<TARGET_FILE:hmpc>")
add_dependencies(tools_model_command_test hmpc)
hmpc_add_test(tools/plan_command_test.cc nlohmann_json::nlohmann_json GTest::gmock_main)
target_compile_definitions(tools_plan_command_test PRIVATE HMPC_EXECUTABLE="$<TARGET_FILE:hmpc>")
add_dependencies(tools_plan_command_test hmpc)
hmpc_add_test(tools/export_solve_command_test.cc nlohmann_json::nlohmann_json GTest::gmock_main)
target_compile_definitions(tools_export_solve_command_test PRIVATE
  HMPC_EXECUTABLE="$<TARGET_FILE:hmpc>")
add_dependencies(tools_export_solve_command_test hmpc)
hmpc_add_test(query/query_test.cc hmpc_query GTest::gmock_main)
hmpc_add_test(tools/cli_outputs_test.cc nlohmann_json::nlohmann_json GTest::gmock_main)
target_compile_definitions(tools_cli_outputs_test PRIVATE HMPC_EXECUTABLE="$<TARGET_FILE:hmpc>")
add_dependencies(tools_cli_outputs_test hmpc)

# The install works for another project: find_package(hmpc) on an installed tree (not a unit test:
# it installs and configures a second project, so it is left out of the sanitizer run).
add_test(NAME cmake_export
         COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/cmake_export/run_export_test.sh"
                 "${PROJECT_SOURCE_DIR}" "${PROJECT_BINARY_DIR}" "${Python3_EXECUTABLE}")
set_tests_properties(cmake_export PROPERTIES LABELS export TIMEOUT 600)

# The scenario suite end to end (not in the sanitizer run: it is the slowest test and its code
# paths are covered by the unit tests). One ctest test per scenario file.
add_executable(integration_scenario_suite_test integration/scenario_suite_test.cc)
target_link_libraries(integration_scenario_suite_test PRIVATE hmpc_query GTest::gmock_main
                      hmpc::test_utilities hmpc::warnings)
target_compile_definitions(integration_scenario_suite_test PRIVATE
  HMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(integration_scenario_suite_test PROPERTIES TIMEOUT 900 LABELS scenario
                     DISCOVERY_TIMEOUT 60)
add_executable(integration_generated_scenes_test integration/generated_scenes_test.cc)
target_link_libraries(integration_generated_scenes_test PRIVATE hmpc_query GTest::gmock_main
                      hmpc::test_utilities hmpc::warnings)
target_compile_definitions(integration_generated_scenes_test PRIVATE
  HMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(integration_generated_scenes_test PROPERTIES TIMEOUT 900 LABELS scenario
                     DISCOVERY_TIMEOUT 60)
# The generated scenes are the generator's output (it is deterministic).
find_package(Python3 COMPONENTS Interpreter)
if(Python3_Interpreter_FOUND)
  add_test(NAME generated_scenes_are_reproducible
           COMMAND "${Python3_EXECUTABLE}" "${PROJECT_SOURCE_DIR}/tools/generate_scenes.py"
                   "${CMAKE_CURRENT_BINARY_DIR}/generated")
  add_test(NAME generated_scenes_match_the_files
           COMMAND diff -r "${CMAKE_CURRENT_BINARY_DIR}/generated"
                   "${PROJECT_SOURCE_DIR}/scenarios/generated")
  set_tests_properties(generated_scenes_match_the_files PROPERTIES
                       DEPENDS generated_scenes_are_reproducible LABELS unit)
  set_tests_properties(generated_scenes_are_reproducible PROPERTIES LABELS unit)
endif()
add_executable(integration_reference_and_segment_safety_test
               integration/reference_and_segment_safety_test.cc)
target_link_libraries(integration_reference_and_segment_safety_test PRIVATE hmpc_query
                      GTest::gmock_main hmpc::test_utilities hmpc::warnings)
target_compile_definitions(integration_reference_and_segment_safety_test PRIVATE
  HMPC_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
gtest_discover_tests(integration_reference_and_segment_safety_test PROPERTIES TIMEOUT 900
                     LABELS scenario DISCOVERY_TIMEOUT 60)

# The Python package under pytest (tests/python), one ctest test per file, with the build tree's
# package on PYTHONPATH. Left out of the sanitizer run, which builds no Python package.
if(HMPC_WITH_PYTHON)
  execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import numpy, pytest"
                  RESULT_VARIABLE python_test_modules_missing OUTPUT_QUIET ERROR_QUIET)
  if(python_test_modules_missing)
    message(WARNING "hmpc: the Python tests are not registered: ${Python3_EXECUTABLE} cannot "
                    "import numpy and pytest (Debian: python3-numpy, python3-pytest)")
  else()
    foreach(name plan inputs_and_tools runtime readme)
      add_test(NAME python_${name}
               COMMAND "${Python3_EXECUTABLE}" -m pytest -q -p no:cacheprovider
                       "${CMAKE_CURRENT_SOURCE_DIR}/python/test_${name}.py")
      set_tests_properties(python_${name} PROPERTIES LABELS python TIMEOUT 900
        ENVIRONMENT "PYTHONPATH=${HMPC_PYTHON_BUILD_DIR};HMPC_SOURCE_DIR=${PROJECT_SOURCE_DIR};HMPC_EXECUTABLE=$<TARGET_FILE:hmpc>")
    endforeach()
  endif()
endif()
