# hmpc::scenarios: the YAML scenario files of scenarios/FORMAT.md. yaml-cpp stays private to the .cc.
add_library(hmpc_scenarios
  load_scenario.cc
  apply_overrides.cc
  scenario_json.cc
  scenario.cc
  internal/read_values.cc
  internal/settings_table.cc
)
add_library(hmpc::scenarios ALIAS hmpc_scenarios)
set_target_properties(hmpc_scenarios PROPERTIES EXPORT_NAME scenarios)
target_compile_features(hmpc_scenarios PUBLIC cxx_std_17)
target_link_libraries(hmpc_scenarios
  PUBLIC hmpc::geometry_types hmpc::mpc hmpc::planning
  PRIVATE yaml-cpp nlohmann_json::nlohmann_json hmpc::warnings)
