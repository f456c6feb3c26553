find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(sonarmap_tests ${test_sources})
target_link_libraries(sonarmap_tests PRIVATE sonarmap::sonarmap GTest::gtest GTest::gtest_main GTest::gmock
                                             PNG::PNG octomap OpenVDB::openvdb)
target_include_directories(sonarmap_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(sonarmap_tests PRIVATE
  SONARMAP_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  SONARMAP_TEST_DATA_DIR="${PROJECT_SOURCE_DIR}/tests/data"
  SONARMAP_CLI="$<TARGET_FILE:sonarmap_cli>")
# The occupancy server's map side (ros/node/mapper_facade.cpp needs the engine only, no ROS): its
# tests (node_facade_test.cpp) run in every build, with or without ROS.
target_sources(sonarmap_tests PRIVATE ${PROJECT_SOURCE_DIR}/ros/node/mapper_facade.cpp)
target_include_directories(sonarmap_tests PRIVATE ${PROJECT_SOURCE_DIR}/ros/node)
sonarmap_target_defaults(sonarmap_tests)
add_dependencies(sonarmap_tests sonarmap_cli)
gtest_discover_tests(sonarmap_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

# OMPL's planners on the grid planner's test scene, where OMPL was found (src/CMakeLists.txt).
if(SONARMAP_HAVE_OMPL)
  add_executable(sonarmap_plan_ompl_tests ompl/plan_ompl_test.cpp)
  target_link_libraries(sonarmap_plan_ompl_tests PRIVATE sonarmap::plan_ompl GTest::gtest GTest::gtest_main)
  target_include_directories(sonarmap_plan_ompl_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  sonarmap_target_defaults(sonarmap_plan_ompl_tests)
  gtest_discover_tests(sonarmap_plan_ompl_tests DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)
endif()

# The engine's concurrency tests alone, on the core and the engine only: scripts/tsan.sh builds just
# this target under ThreadSanitizer (the same tests also run in sonarmap_tests): the Mapper's stress
# test, runMapping with its callbacks (engine/mapping_run.cpp), and the occupancy server's Mapper +
# ESDF + planner (ros/node/mapper_facade.cpp, no ROS needed), and the ESDF's parallel batch
# (esdf_parallel_test.cpp).
add_executable(sonarmap_engine_stress EXCLUDE_FROM_ALL mapper_stress_test.cpp mapping_run_stress_test.cpp node_facade_test.cpp
                                                       esdf_parallel_test.cpp
                                                       ${PROJECT_SOURCE_DIR}/ros/node/mapper_facade.cpp)
target_link_libraries(sonarmap_engine_stress PRIVATE sonarmap::engine GTest::gtest GTest::gtest_main)
target_include_directories(sonarmap_engine_stress PRIVATE ${CMAKE_CURRENT_SOURCE_DIR} ${PROJECT_SOURCE_DIR}/ros/node)
sonarmap_target_defaults(sonarmap_engine_stress)
# A deliberate race between two parts of a core loop, which scripts/tsan.sh requires TSan to report.
add_executable(sonarmap_tsan_canary EXCLUDE_FROM_ALL tsan/loop_race_canary.cpp)
target_link_libraries(sonarmap_tsan_canary PRIVATE sonarmap::core)
sonarmap_target_defaults(sonarmap_tsan_canary)

# Shell-level tests of the CLI and of the installed package.
file(GLOB script_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scripts/*.sh)
foreach(script IN LISTS script_tests)
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME script.${name} COMMAND bash ${script} $<TARGET_FILE:sonarmap_cli> ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  # Exit code 77 marks a script that does not apply to this build (ctest reports it as skipped).
  set_tests_properties(script.${name} PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
endforeach()

# pytest tests of the Python module, one CTest per file. They run against the module in the build
# tree (PYTHONPATH) and exit 77 (skipped) with the reason when the module was not built (no
# pybind11, sanitizer build) or pytest/numpy are missing.
file(GLOB python_tests CONFIGURE_DEPENDS ${PROJECT_SOURCE_DIR}/python/tests/test_*.py)
foreach(test_file IN LISTS python_tests)
  get_filename_component(name ${test_file} NAME_WE)
  add_test(NAME python.${name}
           COMMAND bash ${PROJECT_SOURCE_DIR}/python/tests/run_pytest.sh ${test_file} $<TARGET_FILE:sonarmap_cli> ${PROJECT_SOURCE_DIR}
                   "${SONARMAP_PYTHON_EXECUTABLE}" "${SONARMAP_PYTHON_MODULE_DIR}" "${SONARMAP_PYTHON_SKIP_REASON}")
  set_tests_properties(python.${name} PROPERTIES TIMEOUT 900 SKIP_RETURN_CODE 77)
endforeach()
