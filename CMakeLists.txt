cmake_minimum_required(VERSION 3.25)
project(sonarmap VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()

# Shared libraries keep the heavy private dependencies (OpenVDB, Embree, …) out of consumers' links.
option(BUILD_SHARED_LIBS "Build sonarmap's libraries as shared libraries" ON)
set(CMAKE_INSTALL_RPATH "$ORIGIN/../lib")
option(SONARMAP_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(SONARMAP_TSAN "Build with ThreadSanitizer (scripts/tsan.sh builds only the engine's stress test)" OFF)
option(SONARMAP_BUILD_TESTS "Build the tests" ON)
option(SONARMAP_BUILD_BENCHMARKS "Build the benchmarks" ON)
option(SONARMAP_BUILD_FUZZERS "Build libFuzzer targets (needs clang)" OFF)
# The `sonarmap` Python module (pybind11); skipped with a message when pybind11 or Python is absent,
# and in the sanitizer build (a sanitized extension does not load into a plain interpreter).
option(SONARMAP_BUILD_PYTHON "Build the sonarmap Python module (needs pybind11)" ON)

find_program(CCACHE_PROGRAM ccache)
if(CCACHE_PROGRAM)
  set(CMAKE_CXX_COMPILER_LAUNCHER ${CCACHE_PROGRAM})
endif()

if(SONARMAP_BUILD_FUZZERS)
  # The fuzz build's compile-time switch: every parser skips its checksum or CRC check, so that
  # mutated inputs reach the decoding code (fuzz/README.md). Never set in a build that is installed.
  add_compile_definitions(SONARMAP_FUZZING=1)
endif()

include(cmake/SonarmapWarnings.cmake)
include(cmake/SonarmapDependencies.cmake)

add_subdirectory(src)
add_subdirectory(app)
add_subdirectory(python)
if(SONARMAP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SONARMAP_BUILD_BENCHMARKS)
  add_subdirectory(bench)
endif()
if(SONARMAP_BUILD_FUZZERS)
  add_subdirectory(fuzz)
endif()
# ROS 1 node, bags (only where ROS is found; SONARMAP_BUILD_ROS=AUTO|ON|OFF).
add_subdirectory(ros)

include(cmake/SonarmapInstall.cmake)
