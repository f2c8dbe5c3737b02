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

# The Python package (tools/python) when Debian's python3-dev and pybind11-dev are there. Not in a
# sanitizer build: an instrumented extension needs the sanitizer preloaded into the interpreter.
option(HMPC_BUILD_PYTHON "Build the Python package hmpc if Python 3 and pybind11 are found" ON)
set(HMPC_WITH_PYTHON OFF)
if(HMPC_BUILD_PYTHON AND HMPC_SANITIZE STREQUAL "")
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  if(Python3_Development.Module_FOUND)
    find_package(pybind11 2.6 CONFIG)  # Debian's pybind11-dev; uses the Python3 found above
  endif()
  if(Python3_Development.Module_FOUND AND pybind11_FOUND)
    set(HMPC_WITH_PYTHON ON)
  else()
    message(STATUS "hmpc: the Python package is not built (needs python3-dev and pybind11-dev)")
  endif()
endif()
