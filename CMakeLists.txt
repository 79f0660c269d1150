cmake_minimum_required(VERSION 3.18)
project(symx VERSION 0.1.0 LANGUAGES CXX)

option(SYMX_BUILD_TESTS "Build the GoogleTest suite" ON)
option(SYMX_BUILD_BENCHMARKS "Build the Google Benchmark programs" ON)
option(SYMX_SANITIZE "Build everything with -fsanitize=address,undefined (tests only, see scripts/test.sh)" OFF)
option(SYMX_BUILD_FUZZERS "Build the libFuzzer targets in fuzz/ (needs clang)" OFF)
option(SYMX_BUILD_PYTHON "Build the symx Python module (needs pybind11; docs/python.md)" ON)

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)

# our code builds with these; third-party headers are included as SYSTEM
set(SYMX_WARNINGS -Wall -Wextra)

if(SYMX_SANITIZE)
  # every target, plugins included, so that the host and its plugins agree
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(GNUInstallDirs)
# build-tree layout mirrors the install layout, so the runtime finds its
# plugins at <exe>/../lib/symx/plugins in both
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/lib)
# fixed (not CMAKE_INSTALL_LIBDIR): the runtime looks at <exe>/../lib/symx/plugins
set(SYMX_PLUGIN_DIR_NAME lib/symx/plugins)

find_package(mujoco REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(Torch REQUIRED)
find_package(Boost 1.74 REQUIRED COMPONENTS filesystem)
find_package(CLI11 REQUIRED)
find_package(fmt REQUIRED)
find_package(Threads REQUIRED)
# optional: `mpirun -n N symx run|train` across ranks (docs/scale-out.md)
# (default off in the sanitizer and fuzz builds: OpenMPI is not instrumented)
set(MPI_CXX_SKIP_MPICXX ON)  # MPI's C API only, not its removed C++ bindings
find_package(MPI QUIET COMPONENTS CXX)
set(SYMX_MPI_DEFAULT OFF)
if(MPI_CXX_FOUND AND NOT SYMX_SANITIZE AND NOT SYMX_BUILD_FUZZERS)
  set(SYMX_MPI_DEFAULT ON)
endif()
option(SYMX_WITH_MPI "Build the MPI layer (mpirun -n N symx run|train)" ${SYMX_MPI_DEFAULT})
if(SYMX_WITH_MPI AND NOT MPI_CXX_FOUND)
  message(FATAL_ERROR "SYMX_WITH_MPI=ON but no MPI found: apt-get install libopenmpi-dev openmpi-bin")
endif()

set(SYMX_PLUGIN_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/${SYMX_PLUGIN_DIR_NAME})
include(cmake/SymxPlugin.cmake)

add_subdirectory(common)
add_subdirectory(envs)
add_subdirectory(runtime)
add_subdirectory(plugins)
add_subdirectory(models)
add_subdirectory(render)
add_subdirectory(cli)
if(SYMX_BUILD_PYTHON)
  add_subdirectory(python)
endif()

if(SYMX_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
if(SYMX_BUILD_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_subdirectory(bench)
endif()
if(SYMX_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()


# install: the symx binary, the shipped plugins, and the plugin SDK as a CMake
# package, so a plugin outside this repository builds with find_package(symx)
include(CMakePackageConfigHelpers)
install(FILES runtime/include/symx/plugin_abi.h runtime/include/symx/plugin_sdk.h
  DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/symx)
install(TARGETS symx_plugin_sdk EXPORT symxTargets)
set(SYMX_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/symx)
install(EXPORT symxTargets NAMESPACE symx:: DESTINATION ${SYMX_CMAKE_DIR})
configure_package_config_file(cmake/symxConfig.cmake.in ${CMAKE_BINARY_DIR}/symxConfig.cmake
  INSTALL_DESTINATION ${SYMX_CMAKE_DIR} PATH_VARS SYMX_PLUGIN_DIR_NAME)
write_basic_package_version_file(${CMAKE_BINARY_DIR}/symxConfigVersion.cmake
  COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_BINARY_DIR}/symxConfig.cmake ${CMAKE_BINARY_DIR}/symxConfigVersion.cmake
  cmake/SymxPlugin.cmake DESTINATION ${SYMX_CMAKE_DIR})
