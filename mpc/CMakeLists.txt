# hmpc::mpc_qp: the dense QP solver, usable alone (Eigen only).
add_library(hmpc_mpc_qp
  qp/dense_qp.cc
  qp/dense_qp_solver.cc
  qp/qp_settings.cc
  qp/qp_status.cc
)
add_library(hmpc::mpc_qp ALIAS hmpc_mpc_qp)
set_target_properties(hmpc_mpc_qp PROPERTIES EXPORT_NAME mpc_qp)
target_compile_features(hmpc_mpc_qp PUBLIC cxx_std_17)
target_link_libraries(hmpc_mpc_qp PUBLIC hmpc::geometry_types Eigen3::Eigen PRIVATE hmpc::warnings)

# The built-in models are compiled in, so `--model r50` works from any directory and after install.
file(READ "${CMAKE_CURRENT_SOURCE_DIR}/models/r50.json" HMPC_R50_MODEL_JSON)
configure_file(models/builtin_models.cc.in "${CMAKE_CURRENT_BINARY_DIR}/builtin_models.cc" @ONLY)
set_property(DIRECTORY APPEND PROPERTY CMAKE_CONFIGURE_DEPENDS models/r50.json)

# hmpc::mpc: models, MLD, hybrid MPC, branch and bound. Eigen, and nlohmann-json privately to read
# the model files: no OMPL, no FCL, no planning/.
add_library(hmpc_mpc
  model.cc
  state_limits.cc
  flown_path.cc
  "${CMAKE_CURRENT_BINARY_DIR}/builtin_models.cc"
  miqp/miqp.cc
  miqp/disjunctive_qp.cc
  closed_loop.cc
  mld/mld_system.cc
  mld/mld_builder.cc
  mld/pwa_system.cc
  mld/obstacle_encoding.cc
  hybrid_mpc_problem.cc
  internal/problem_build.cc
  internal/avoid_rows.cc
  internal/paper_rows.cc
  miqp/qps.cc
  miqp/bnb_types.cc
  miqp/bnb_search.cc
  miqp/branch_and_bound.cc
  miqp/internal/binary_groups.cc
  miqp/face_branch_and_bound.cc
)
add_library(hmpc::mpc ALIAS hmpc_mpc)
set_target_properties(hmpc_mpc PROPERTIES EXPORT_NAME mpc)
target_compile_features(hmpc_mpc PUBLIC cxx_std_17)
target_link_libraries(hmpc_mpc
  PUBLIC hmpc::geometry_types hmpc::mpc_qp Eigen3::Eigen
  PRIVATE nlohmann_json::nlohmann_json hmpc::warnings)
