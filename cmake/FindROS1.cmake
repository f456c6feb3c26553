# Finds ROS 1 (Noetic-era) as Debian 12 packages it and defines the imported target ROS1::ros
# (roscpp, rosbag, tf2_ros and the message headers) plus ROS1_GENCPP (the message generator).
#
# Debian ships pkg-config files for roscpp and tf2_ros, but rosbag.pc requires a pluginlib.pc that
# Debian's pluginlib (the ROS 2 one, which rosbag's headers include) does not install; so rosbag's
# libraries and the include folders its headers need are found by hand here.
find_package(PkgConfig QUIET)
set(ROS1_FOUND FALSE)
if(NOT PkgConfig_FOUND)
  set(ROS1_NOT_FOUND_REASON "pkg-config missing")
  return()
endif()
pkg_check_modules(ROS1_PC QUIET IMPORTED_TARGET roscpp tf2_ros roslz4)
find_library(ROS1_ROSBAG_LIBRARY rosbag)
find_library(ROS1_ROSBAG_STORAGE_LIBRARY rosbag_storage)
find_path(ROS1_ROSBAG_INCLUDE_DIR rosbag/bag.h)
find_path(ROS1_SENSOR_MSGS_INCLUDE_DIR sensor_msgs/Image.h)
find_path(ROS1_NAV_MSGS_INCLUDE_DIR nav_msgs/Odometry.h)
find_path(ROS1_VIS_MSGS_INCLUDE_DIR visualization_msgs/MarkerArray.h)
find_path(ROS1_STD_SRVS_INCLUDE_DIR std_srvs/Trigger.h)
find_path(ROS1_DIAG_MSGS_INCLUDE_DIR diagnostic_msgs/DiagnosticArray.h)
# rosbag/bag.h → pluginlib (ROS 2 layout) → class_loader → rcpputils, rcutils, ament_index_cpp.
set(ROS1_EXTRA_INCLUDE_DIRS)
foreach(sub pluginlib class_loader rcpputils rcutils ament_index_cpp)
  if(EXISTS /usr/include/${sub}/${sub})
    list(APPEND ROS1_EXTRA_INCLUDE_DIRS /usr/include/${sub})
  endif()
endforeach()
find_program(ROS1_PYTHON NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)  # Debian's genmsg is for /usr/bin/python3
find_file(ROS1_GENCPP_SCRIPT gen_cpp.py PATHS /usr/lib/gencpp NO_DEFAULT_PATH)
find_path(ROS1_GENCPP_TEMPLATES msg.h.template PATHS /usr/share/gencpp NO_DEFAULT_PATH)
find_program(ROS1_ROSCORE roscore)

set(ROS1_MISSING)
foreach(var ROS1_PC_FOUND ROS1_ROSBAG_LIBRARY ROS1_ROSBAG_STORAGE_LIBRARY ROS1_ROSBAG_INCLUDE_DIR
            ROS1_SENSOR_MSGS_INCLUDE_DIR ROS1_NAV_MSGS_INCLUDE_DIR ROS1_VIS_MSGS_INCLUDE_DIR
            ROS1_STD_SRVS_INCLUDE_DIR ROS1_DIAG_MSGS_INCLUDE_DIR ROS1_PYTHON ROS1_GENCPP_SCRIPT ROS1_GENCPP_TEMPLATES)
  if(NOT ${var})
    list(APPEND ROS1_MISSING ${var})
  endif()
endforeach()
if(ROS1_MISSING)
  set(ROS1_NOT_FOUND_REASON "not found: ${ROS1_MISSING}")
  return()
endif()
execute_process(COMMAND ${ROS1_PYTHON} -c "import genmsg, gencpp" RESULT_VARIABLE ROS1_GENMSG_RC OUTPUT_QUIET ERROR_QUIET)
if(NOT ROS1_GENMSG_RC EQUAL 0)
  set(ROS1_NOT_FOUND_REASON "python3-genmsg / python3-gencpp not importable by ${ROS1_PYTHON}")
  return()
endif()

set(ROS1_FOUND TRUE)
if(NOT TARGET ROS1::ros)
  add_library(ROS1::ros INTERFACE IMPORTED)
  # SYSTEM: ROS headers do not pass sonarmap's warnings (old-style casts, shadowing).
  set_target_properties(ROS1::ros PROPERTIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${ROS1_EXTRA_INCLUDE_DIRS}")
  target_include_directories(ROS1::ros SYSTEM INTERFACE ${ROS1_EXTRA_INCLUDE_DIRS})
  target_link_libraries(ROS1::ros INTERFACE PkgConfig::ROS1_PC ${ROS1_ROSBAG_LIBRARY} ${ROS1_ROSBAG_STORAGE_LIBRARY})
endif()
