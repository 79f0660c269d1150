# python: the `symx` Python module (docs/python.md), for Debian's /usr/bin/python3.
# Optional: skipped with a message when pybind11 is missing, and in the
# sanitizer build (an ASan-built extension cannot load into an uninstrumented
# python) and the fuzz build.
if(SYMX_SANITIZE OR SYMX_BUILD_FUZZERS)
  message(STATUS "python: the symx module is skipped in sanitizer and fuzz builds")
  return()
endif()
set(SYMX_PYTHON_EXECUTABLE /usr/bin/python3 CACHE FILEPATH "the python the symx module is built for")
if(NOT EXISTS ${SYMX_PYTHON_EXECUTABLE})
  message(STATUS "python: ${SYMX_PYTHON_EXECUTABLE} not found, the symx module is skipped")
  return()
endif()
# pybind11's config looks up PYTHON_EXECUTABLE; pin it (a pyenv shim on PATH lacks numpy)
set(PYTHON_EXECUTABLE ${SYMX_PYTHON_EXECUTABLE})
find_package(pybind11 CONFIG QUIET)
if(NOT pybind11_FOUND)
  message(STATUS "python: pybind11 not found (apt-get install pybind11-dev python3-pybind11), the symx module is skipped")
  return()
endif()

# the module is a shared object: the static libraries it links must be PIC
set_property(TARGET symx_runtime symx_model symx_plugins_host symx_isolation symx_build_info
  PROPERTY POSITION_INDEPENDENT_CODE ON)

set(SYMX_PYTHON_INSTALL_DIR lib/python3/dist-packages CACHE STRING "where the symx module is installed, under the prefix")
pybind11_add_module(symx_python MODULE NO_EXTRAS
  symx_module.cc
  py_errors.cc
  py_policy.cc
  py_env.cc
  py_run.cc
  py_yaml.cc
  module_prefix.cc)
set_target_properties(symx_python PROPERTIES OUTPUT_NAME symx
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/python)
target_link_libraries(symx_python PRIVATE symx_runtime)
target_compile_options(symx_python PRIVATE ${SYMX_WARNINGS})
target_compile_definitions(symx_python PRIVATE SYMX_VERSION="${PROJECT_VERSION}"
  SYMX_PYTHON_INSTALL_DIR="${SYMX_PYTHON_INSTALL_DIR}")
# what the module's plugin host runs: the probe, the isolation server and the plugins
add_dependencies(symx_python symx_plugin_probe symx_plugin_server
  symx_plugin_reflection symx_plugin_rotation symx_plugin_permutation symx_plugin_planar_rotation)

# installed beside <prefix>/bin, <prefix>/libexec/symx and <prefix>/lib/symx/plugins,
# which the module finds from its own location (module_prefix.cc)
install(TARGETS symx_python LIBRARY DESTINATION ${SYMX_PYTHON_INSTALL_DIR})
