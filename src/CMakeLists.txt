# One folder per module under src/sonarmap/. Sources are globbed per component so a new file in a
# module needs no CMake edit.
set(SONARMAP_ROOT ${CMAKE_CURRENT_SOURCE_DIR}/sonarmap)

function(sonarmap_glob out)
  set(files)
  foreach(module IN LISTS ARGN)
    file(GLOB module_files CONFIGURE_DEPENDS ${SONARMAP_ROOT}/${module}/*.cpp)
    list(APPEND files ${module_files})
  endforeach()
  set(${out} ${files} PARENT_SCOPE)
endfunction()

function(sonarmap_component name)
  cmake_parse_arguments(ARG "" "" "MODULES;PUBLIC_DEPS;PRIVATE_DEPS" ${ARGN})
  sonarmap_glob(sources ${ARG_MODULES})
  if(NOT sources)  # a component whose modules are still empty
    add_library(sonarmap_${name} INTERFACE)
    add_library(sonarmap::${name} ALIAS sonarmap_${name})
    target_link_libraries(sonarmap_${name} INTERFACE ${ARG_PUBLIC_DEPS})
    set_target_properties(sonarmap_${name} PROPERTIES EXPORT_NAME ${name})
    return()
  endif()
  add_library(sonarmap_${name} ${sources})
  add_library(sonarmap::${name} ALIAS sonarmap_${name})
  set_target_properties(sonarmap_${name} PROPERTIES EXPORT_NAME ${name} POSITION_INDEPENDENT_CODE ON)
  target_include_directories(sonarmap_${name} PUBLIC $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
                                                     $<INSTALL_INTERFACE:include>)
  target_link_libraries(sonarmap_${name} PUBLIC ${ARG_PUBLIC_DEPS} PRIVATE ${ARG_PRIVATE_DEPS})
  sonarmap_target_defaults(sonarmap_${name})
  set_property(GLOBAL APPEND PROPERTY SONARMAP_COMPONENTS sonarmap_${name})
endfunction()

# The core: the mapping pipeline, free of I/O and global state; Eigen and TBB only.
sonarmap_component(core MODULES geometry parallel image model map integrate esdf plan
                   PUBLIC_DEPS Eigen3::Eigen TBB::tbb)
# The streaming mapper above the core: queues, background integration, thread-safe queries. No I/O
# (evicted blocks go through an interface that io implements); threads from the standard library.
find_package(Threads REQUIRED)
sonarmap_component(engine MODULES engine
                   PUBLIC_DEPS sonarmap::core Threads::Threads)
# Files in and out: dataset format, sonar readers, map formats, images.
sonarmap_component(io MODULES io
                   PUBLIC_DEPS sonarmap::core sonarmap::engine yaml-cpp nlohmann_json::nlohmann_json
                   PRIVATE_DEPS PNG::PNG PkgConfig::LIBDEFLATE octomap OpenVDB::openvdb ${GeographicLib_LIBRARIES})
# The metrics harness: core types; JSON (nlohmann) only inside report.cpp, whose header gives text. No
# Embree, no assimp, no file formats, so a user of the metrics (or a ground truth of their own) does
# not pull in the simulator.
sonarmap_component(eval MODULES eval
                   PUBLIC_DEPS sonarmap::core
                   PRIVATE_DEPS nlohmann_json::nlohmann_json)
# The simulator (ray casting through Embree, meshes through assimp); its scene is an eval ground truth.
# perf: the benchmark suite of `sonarmap bench` and bench/ (OctoMap is its baseline).
sonarmap_component(sim MODULES sim perf
                   PUBLIC_DEPS sonarmap::io sonarmap::eval
                   PRIVATE_DEPS embree assimp::assimp octomap)

# plan_ompl: OMPL's sampling-based planners over the ESDF, to choose the planner by measurement
# (bench/plan_compare.cpp, docs/esdf_planning.md). Optional: built where OMPL (libompl-dev) is found,
# so OMPL and Boost never reach the core.
find_package(ompl QUIET)
if(OMPL_FOUND)
  sonarmap_component(plan_ompl MODULES plan/ompl PUBLIC_DEPS sonarmap::core PRIVATE_DEPS ${OMPL_LIBRARIES})
  # Only OMPL's own folder (its OMPL_INCLUDE_DIRS also lists /usr/include, which breaks include_next as -isystem).
  target_include_directories(sonarmap_plan_ompl SYSTEM PRIVATE ${OMPL_INCLUDE_DIR})
  message(STATUS "sonarmap plan_ompl: OMPL ${OMPL_VERSION}")
else()
  message(STATUS "sonarmap plan_ompl: skipped (OMPL not found; Debian: libompl-dev)")
endif()
set(SONARMAP_HAVE_OMPL ${OMPL_FOUND} PARENT_SCOPE)

# sonarmap::sonarmap is everything.
add_library(sonarmap INTERFACE)
add_library(sonarmap::sonarmap ALIAS sonarmap)
target_link_libraries(sonarmap INTERFACE sonarmap::core sonarmap::engine sonarmap::io sonarmap::eval sonarmap::sim)
