# Tests of the ROS 1 parts: GoogleTest (messages, bags; no ROS master needed) and shell tests that
# start a real roscore on loopback (scripts/*.sh get $1 = sonarmap, $2 = source dir, $3 = build dir).
find_package(GTest REQUIRED)
include(GoogleTest)
file(GLOB ros_test_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*_test.cpp)
add_executable(sonarmap_ros_tests ${ros_test_sources})
target_link_libraries(sonarmap_ros_tests PRIVATE sonarmap_ros sonarmap::sim GTest::gtest GTest::gtest_main)
target_compile_definitions(sonarmap_ros_tests PRIVATE SONARMAP_CLI="$<TARGET_FILE:sonarmap_cli>")
set_target_properties(sonarmap_ros_tests PROPERTIES CXX_STANDARD ${SONARMAP_ROS_CXX_STANDARD})
sonarmap_target_defaults(sonarmap_ros_tests)
add_dependencies(sonarmap_ros_tests sonarmap_cli)
gtest_discover_tests(sonarmap_ros_tests TEST_PREFIX "ros." DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 600)

file(GLOB ros_script_tests CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/scripts/*.sh)
foreach(script IN LISTS ros_script_tests)
  get_filename_component(name ${script} NAME_WE)
  add_test(NAME ros.script.${name} COMMAND bash ${script} $<TARGET_FILE:sonarmap_cli> ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR})
  # 77 = skipped (e.g. no roscore on PATH). RUN_SERIAL: each starts its own roscore on a free port,
  # but two masters and nodes at once would only compete for the 2 cores.
  set_tests_properties(ros.script.${name} PROPERTIES TIMEOUT 600 SKIP_RETURN_CODE 77 RUN_SERIAL TRUE)
endforeach()

# Helpers of the shell tests: exact map comparison, ESDF file lookups, and the overload / bad-input
# publisher.
add_executable(sonarmap_map_equal tools/map_equal.cpp)
target_link_libraries(sonarmap_map_equal PRIVATE sonarmap::io)
add_executable(sonarmap_esdf_lookup tools/esdf_lookup.cpp)
target_link_libraries(sonarmap_esdf_lookup PRIVATE sonarmap::io)
add_executable(sonarmap_ros_flood tools/flood_publisher.cpp)
target_link_libraries(sonarmap_ros_flood PRIVATE sonarmap_ros)
set_target_properties(sonarmap_ros_flood PROPERTIES CXX_STANDARD ${SONARMAP_ROS_CXX_STANDARD})
foreach(tool sonarmap_map_equal sonarmap_esdf_lookup sonarmap_ros_flood)
  set_target_properties(${tool} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
  sonarmap_target_defaults(${tool})
endforeach()
