# `cmake --install` puts the libraries, the public headers, `hmpc` and a package config in the
# prefix, so that another project can `find_package(hmpc)` and link hmpc::query, hmpc::scenarios etc.
include(CMakePackageConfigHelpers)

set(HMPC_INSTALL_CMAKEDIR "${CMAKE_INSTALL_LIBDIR}/cmake/hmpc")

# hmpc_warnings and hmpc_ompl are linked privately into static libraries, so the export set must
# name them; consumers get only their link dependencies, never our warning flags.
install(TARGETS hmpc_warnings hmpc_ompl hmpc_geometry_types hmpc_geometry hmpc_planning
                hmpc_mpc_qp hmpc_mpc hmpc_scenarios hmpc_query hmpc_outputs
        EXPORT hmpcTargets
        ARCHIVE DESTINATION "${CMAKE_INSTALL_LIBDIR}"
        LIBRARY DESTINATION "${CMAKE_INSTALL_LIBDIR}"
        INCLUDES DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}")
install(TARGETS hmpc RUNTIME DESTINATION "${CMAKE_INSTALL_BINDIR}")
install(DIRECTORY geometry planning mpc scenarios
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/hmpc"
        FILES_MATCHING PATTERN "*.h"
        PATTERN "internal" EXCLUDE)  # every internal/ folder: no public header includes one
# The query's headers, and its writers'; the command-line tool's own files stay out.
install(FILES tools/query/query.h tools/query/comparison.h
        DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/hmpc/tools/query")
install(FILES tools/outputs.h tools/svg_plot.h DESTINATION "${CMAKE_INSTALL_INCLUDEDIR}/hmpc/tools")
# The scenario suite and its format, for the README's quick start from an install.
install(DIRECTORY scenarios/ DESTINATION "${CMAKE_INSTALL_DATADIR}/hmpc/scenarios"
        FILES_MATCHING PATTERN "*.yaml" PATTERN "*.md")
install(EXPORT hmpcTargets NAMESPACE hmpc:: DESTINATION "${HMPC_INSTALL_CMAKEDIR}")

configure_package_config_file(cmake/hmpcConfig.cmake.in
  "${PROJECT_BINARY_DIR}/hmpcConfig.cmake" INSTALL_DESTINATION "${HMPC_INSTALL_CMAKEDIR}")
write_basic_package_version_file("${PROJECT_BINARY_DIR}/hmpcConfigVersion.cmake"
  COMPATIBILITY SameMinorVersion)
install(FILES "${PROJECT_BINARY_DIR}/hmpcConfig.cmake" "${PROJECT_BINARY_DIR}/hmpcConfigVersion.cmake"
        DESTINATION "${HMPC_INSTALL_CMAKEDIR}")
