# hmpc::geometry_types: plain types and argument checks, Eigen only. Every other library may use it.
add_library(hmpc_geometry_types INTERFACE)
add_library(hmpc::geometry_types ALIAS hmpc_geometry_types)
set_target_properties(hmpc_geometry_types PROPERTIES EXPORT_NAME geometry_types)
target_include_directories(hmpc_geometry_types INTERFACE
  "$<BUILD_INTERFACE:${HMPC_BUILD_INCLUDE_DIR}>" "$<INSTALL_INTERFACE:include>")
target_compile_features(hmpc_geometry_types INTERFACE cxx_std_17)
target_link_libraries(hmpc_geometry_types INTERFACE Eigen3::Eigen)

# hmpc::geometry: collision queries against the boxes; FCL stays private to the .cc files.
add_library(hmpc_geometry
  collision_world.cc
  curve_check.cc
  path_checks.cc
)
add_library(hmpc::geometry ALIAS hmpc_geometry)
set_target_properties(hmpc_geometry PROPERTIES EXPORT_NAME geometry)
target_compile_features(hmpc_geometry PUBLIC cxx_std_17)
target_link_libraries(hmpc_geometry
  PUBLIC hmpc::geometry_types Eigen3::Eigen
  PRIVATE fcl hmpc::warnings)
