# hmpc::planning: the OMPL guide path over hmpc::geometry. OMPL stays private to planning/internal/.
add_library(hmpc_planning
  guide_path.cc
  guide_settings.cc
  guide_path_planner.cc
  resample.cc
  internal/fcl_state_validity_checker.cc
  internal/ompl_conversions.cc
  internal/ompl_session.cc
)
add_library(hmpc::planning ALIAS hmpc_planning)
set_target_properties(hmpc_planning PROPERTIES EXPORT_NAME planning)
target_compile_features(hmpc_planning PUBLIC cxx_std_17)
target_link_libraries(hmpc_planning
  PUBLIC hmpc::geometry Eigen3::Eigen
  PRIVATE hmpc_ompl hmpc::warnings)
