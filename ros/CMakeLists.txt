# The ROS 1 parts of sonarmap: bag input for the CLI, the occupancy server node, and their tests.
# Built only where ROS 1 (as Debian 12 packages it) is found; skipped cleanly otherwise. Nothing here
# is a dependency of the core, io or sim components.
set(SONARMAP_BUILD_ROS AUTO CACHE STRING "Build the ROS 1 parts: AUTO (if found), ON (required), OFF")
set_property(CACHE SONARMAP_BUILD_ROS PROPERTY STRINGS AUTO ON OFF)

set(SONARMAP_ROS_SKIP_REASON "")
if(SONARMAP_BUILD_ROS STREQUAL "OFF")
  set(SONARMAP_ROS_SKIP_REASON "SONARMAP_BUILD_ROS=OFF")
else()
  list(APPEND CMAKE_MODULE_PATH ${PROJECT_SOURCE_DIR}/cmake)
  find_package(ROS1)
  if(NOT ROS1_FOUND)
    if(SONARMAP_BUILD_ROS STREQUAL "ON")
      message(FATAL_ERROR "SONARMAP_BUILD_ROS=ON but ROS 1 is missing: ${ROS1_NOT_FOUND_REASON}")
    endif()
    set(SONARMAP_ROS_SKIP_REASON "ROS 1 not found (${ROS1_NOT_FOUND_REASON}); install it with scripts/setup.sh")
  endif()
endif()

if(SONARMAP_ROS_SKIP_REASON)
  message(STATUS "sonarmap: ROS 1 parts skipped: ${SONARMAP_ROS_SKIP_REASON}")
  if(SONARMAP_BUILD_TESTS)
    # One visible skipped test instead of silence (exit 77 = skipped).
    add_test(NAME ros.skipped COMMAND sh -c "echo 'skipped: ${SONARMAP_ROS_SKIP_REASON}'; exit 77")
    set_tests_properties(ros.skipped PROPERTIES SKIP_RETURN_CODE 77)
  endif()
  return()
endif()
message(STATUS "sonarmap: building the ROS 1 parts (bags)")

# marine_acoustic_msgs is not in Debian: its messages are defined field for field in msg/ and their
# C++ headers generated here with gencpp (the same generator catkin runs). std_msgs/Header and
# geometry_msgs/Vector3 are copied into msg/deps/ because Debian ships their headers, not their .msg.
set(msg_package marine_acoustic_msgs)
set(msg_dir ${CMAKE_CURRENT_SOURCE_DIR}/msg/${msg_package})
set(gen_include ${CMAKE_CURRENT_BINARY_DIR}/gen/include)
set(generated_headers)
set(msg_files)
foreach(msg PingInfo SonarImageData ProjectedSonarImage)
  list(APPEND msg_files ${msg_dir}/${msg}.msg)
endforeach()
foreach(msg PingInfo SonarImageData ProjectedSonarImage)
  set(header ${gen_include}/${msg_package}/${msg}.h)
  add_custom_command(
    OUTPUT ${header}
    COMMAND ${ROS1_PYTHON} ${ROS1_GENCPP_SCRIPT} ${msg_dir}/${msg}.msg -p ${msg_package} -o ${gen_include}/${msg_package}
            -e ${ROS1_GENCPP_TEMPLATES} -I${msg_package}:${msg_dir}
            -Istd_msgs:${CMAKE_CURRENT_SOURCE_DIR}/msg/deps/std_msgs -Igeometry_msgs:${CMAKE_CURRENT_SOURCE_DIR}/msg/deps/geometry_msgs
    DEPENDS ${msg_files} ${CMAKE_CURRENT_SOURCE_DIR}/msg/deps/std_msgs/Header.msg
            ${CMAKE_CURRENT_SOURCE_DIR}/msg/deps/geometry_msgs/Vector3.msg
    COMMENT "gencpp ${msg_package}/${msg}"
    VERBATIM)
  list(APPEND generated_headers ${header})
endforeach()
add_custom_target(sonarmap_ros_msgs DEPENDS ${generated_headers})
add_library(sonarmap_ros_msgs_headers INTERFACE)
target_include_directories(sonarmap_ros_msgs_headers SYSTEM INTERFACE ${gen_include})
add_dependencies(sonarmap_ros_msgs_headers sonarmap_ros_msgs)

# ROS 1's generated message headers do not compile as C++20 (they use std::allocator<void>::rebind,
# removed in C++20), so every translation unit that includes ROS headers is built as C++17. Headers
# that C++20 code (the CLI) includes from here are ROS-free: bag_reader.h, bag_dataset.h.
set(SONARMAP_ROS_CXX_STANDARD 17)

# Message conversions, bag reading and writing, map messages.
file(GLOB ros_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/sonarmap/ros1/*.cpp)
add_library(sonarmap_ros ${ros_sources})
add_library(sonarmap::ros ALIAS sonarmap_ros)
add_dependencies(sonarmap_ros sonarmap_ros_msgs)
target_include_directories(sonarmap_ros PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sonarmap_ros PUBLIC sonarmap::io ROS1::ros sonarmap_ros_msgs_headers PRIVATE PNG::PNG)
set_target_properties(sonarmap_ros PROPERTIES CXX_STANDARD ${SONARMAP_ROS_CXX_STANDARD})
sonarmap_target_defaults(sonarmap_ros)
# The installed `sonarmap` links it (not exported: consumers of find_package(sonarmap) stay ROS-free).
include(GNUInstallDirs)
install(TARGETS sonarmap_ros LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR})

# `sonarmap convert BAG`, `sonarmap map BAG`, `sonarmap bag`.
file(GLOB ros_cli_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cli/*.cpp)
target_sources(sonarmap_cli PRIVATE ${ros_cli_sources})
target_include_directories(sonarmap_cli PRIVATE ${PROJECT_SOURCE_DIR}/app/cli)
target_link_libraries(sonarmap_cli PRIVATE sonarmap_ros)

# The occupancy server, on the streaming Mapper (sonarmap::engine); built wherever ROS 1 is found.
option(SONARMAP_BUILD_ROS_NODE "Build sonarmap_node (needs the streaming Mapper)" ON)
if(SONARMAP_BUILD_ROS_NODE AND TARGET sonarmap::engine)
  # The Mapper and the config parser behind a C++17 header (mapper_facade.h), built as C++20.
  # mapper_facade.cpp needs only the engine (tests/CMakeLists.txt builds it into the engine's
  # ThreadSanitizer test); mapper_facade_config.cpp adds the io parts.
  add_library(sonarmap_node_engine STATIC node/mapper_facade.cpp node/mapper_facade_config.cpp)
  set_target_properties(sonarmap_node_engine PROPERTIES POSITION_INDEPENDENT_CODE ON)
  target_link_libraries(sonarmap_node_engine PUBLIC sonarmap::engine sonarmap::io)
  sonarmap_target_defaults(sonarmap_node_engine)
  file(GLOB node_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/node/*.cpp)
  list(REMOVE_ITEM node_sources ${CMAKE_CURRENT_SOURCE_DIR}/node/mapper_facade.cpp ${CMAKE_CURRENT_SOURCE_DIR}/node/mapper_facade_config.cpp)
  add_executable(sonarmap_node ${node_sources})
  set_target_properties(sonarmap_node PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin
                                                 CXX_STANDARD ${SONARMAP_ROS_CXX_STANDARD})
  target_link_libraries(sonarmap_node PRIVATE sonarmap_ros sonarmap_node_engine)
  sonarmap_target_defaults(sonarmap_node)
  install(TARGETS sonarmap_node RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
  # A ROS package folder (package.xml, launch/, config/, the node) for roslaunch: put
  # build/ros_package on ROS_PACKAGE_PATH, or the installed share/ folder.
  set(pkg_dir ${PROJECT_BINARY_DIR}/ros_package/sonarmap)
  file(MAKE_DIRECTORY ${pkg_dir})
  configure_file(package.xml ${pkg_dir}/package.xml COPYONLY)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/launch ${pkg_dir}/launch SYMBOLIC)
  file(CREATE_LINK ${CMAKE_CURRENT_SOURCE_DIR}/config ${pkg_dir}/config SYMBOLIC)
  file(CREATE_LINK ${PROJECT_BINARY_DIR}/bin/sonarmap_node ${pkg_dir}/sonarmap_node SYMBOLIC)
  install(FILES package.xml DESTINATION ${CMAKE_INSTALL_DATADIR}/sonarmap)
  install(DIRECTORY launch config DESTINATION ${CMAKE_INSTALL_DATADIR}/sonarmap)
  install(CODE "file(CREATE_LINK ../../bin/sonarmap_node \$ENV{DESTDIR}\${CMAKE_INSTALL_PREFIX}/${CMAKE_INSTALL_DATADIR}/sonarmap/sonarmap_node SYMBOLIC)")
  # The publisher's cost against the map's size (docs/ros.md).
  if(SONARMAP_BUILD_BENCHMARKS)
    find_package(benchmark REQUIRED)
    add_executable(sonarmap_ros_bench bench/publish_bench.cpp)
    target_link_libraries(sonarmap_ros_bench PRIVATE sonarmap_ros sonarmap_node_engine benchmark::benchmark benchmark::benchmark_main)
    set_target_properties(sonarmap_ros_bench PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin
                                                       CXX_STANDARD ${SONARMAP_ROS_CXX_STANDARD})
    sonarmap_target_defaults(sonarmap_ros_bench)
  endif()
else()
  message(STATUS "sonarmap: sonarmap_node not built (SONARMAP_BUILD_ROS_NODE=${SONARMAP_BUILD_ROS_NODE}; needs sonarmap::engine)")
endif()

if(SONARMAP_BUILD_TESTS)
  add_subdirectory(tests)
endif()
