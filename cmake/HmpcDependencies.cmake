# Every third-party dependency is a Debian package found here (tools/setup.sh installs them).
find_package(Eigen3 3.3 REQUIRED NO_MODULE)  # Eigen3::Eigen
find_package(fcl 0.6 REQUIRED)               # imported target `fcl` (no namespace); brings ccd
find_package(ompl 1.5 REQUIRED)              # Debian's 1.5.2 sets OMPL_* variables only
find_package(yaml-cpp 0.6 REQUIRED)          # imported target `yaml-cpp`
find_package(nlohmann_json 3.9 REQUIRED)     # nlohmann_json::nlohmann_json
find_package(CLI11 2.0 REQUIRED)             # CLI11::CLI11

# One name for OMPL whatever its version provides; SYSTEM keeps its warnings out of ours.
add_library(hmpc_ompl INTERFACE)
if(TARGET ompl::ompl)
  target_link_libraries(hmpc_ompl INTERFACE ompl::ompl)
else()
  target_include_directories(hmpc_ompl SYSTEM INTERFACE ${OMPL_INCLUDE_DIRS})
  target_link_libraries(hmpc_ompl INTERFACE ${OMPL_LIBRARIES})
endif()
