cmake_minimum_required(VERSION 3.22)
project(hmpc VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Sampling-guided hybrid MPC for a small-scale helicopter among box obstacles")

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
# The static libraries are linked into the Python package's shared module too.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

option(HMPC_BUILD_TESTS "Build the GoogleTest suites" ON)
option(HMPC_BUILD_BENCHMARKS "Build the Google Benchmark programs in tools/benchmarks" ON)
option(HMPC_BUILD_FUZZERS "Build the libFuzzer targets (needs clang)" OFF)
option(HMPC_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
set(HMPC_SANITIZE "" CACHE STRING "Comma-separated sanitizers, e.g. address,undefined")

list(APPEND CMAKE_MODULE_PATH "${PROJECT_SOURCE_DIR}/cmake")
include(GNUInstallDirs)  # CMAKE_INSTALL_LIBDIR etc., which the folders' install rules use
include(HmpcWarnings)
include(HmpcDependencies)

# Every header is included as "hmpc/<folder>/<file>.h", in the build as from an install: the
# build tree's include/hmpc/ holds links to the source folders (the install copies their public
# headers to include/hmpc/), and hmpc::geometry_types, which every library links, adds it.
set(HMPC_BUILD_INCLUDE_DIR "${PROJECT_BINARY_DIR}/include")
file(MAKE_DIRECTORY "${HMPC_BUILD_INCLUDE_DIR}/hmpc")
foreach(folder geometry planning mpc scenarios tools)
  file(CREATE_LINK "${PROJECT_SOURCE_DIR}/${folder}" "${HMPC_BUILD_INCLUDE_DIR}/hmpc/${folder}"
       SYMBOLIC)
endforeach()

add_subdirectory(geometry)
add_subdirectory(planning)
add_subdirectory(mpc)
add_subdirectory(scenarios)
add_subdirectory(tools)

if(HMPC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()

include(HmpcInstall)
