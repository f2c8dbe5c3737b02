# The Python package `hmpc`: hmpc/__init__.py over the compiled module _hmpc (hmpc_module.cc),
# laid out in the build tree as python/hmpc/ (PYTHONPATH=build/python imports it) and installed
# into the prefix's site-packages.
set(HMPC_PYTHON_BUILD_DIR "${PROJECT_BINARY_DIR}/python" CACHE INTERNAL "")
if(Python3_SITEARCH MATCHES "dist-packages")  # Debian's interpreter looks in dist-packages
  set(site_dir "dist-packages")
else()
  set(site_dir "site-packages")
endif()
set(HMPC_PYTHON_INSTALL_DIR
    "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/${site_dir}"
    CACHE STRING "Where `cmake --install` puts the Python package, relative to the prefix")

pybind11_add_module(hmpc_python MODULE NO_EXTRAS hmpc_module.cc)
set_target_properties(hmpc_python PROPERTIES
  OUTPUT_NAME _hmpc
  LIBRARY_OUTPUT_DIRECTORY "${HMPC_PYTHON_BUILD_DIR}/hmpc")
target_link_libraries(hmpc_python PRIVATE hmpc_outputs hmpc::warnings)
configure_file(hmpc/__init__.py "${HMPC_PYTHON_BUILD_DIR}/hmpc/__init__.py" COPYONLY)

install(TARGETS hmpc_python LIBRARY DESTINATION "${HMPC_PYTHON_INSTALL_DIR}/hmpc")
install(FILES hmpc/__init__.py DESTINATION "${HMPC_PYTHON_INSTALL_DIR}/hmpc")
