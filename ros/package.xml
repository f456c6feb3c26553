<?xml version="1.0"?>
<!-- Lets roslaunch find sonarmap_node (`<node pkg="sonarmap" type="sonarmap_node">`); sonarmap is
     built with CMake (scripts/build.sh), not catkin. -->
<package format="2">
  <name>sonarmap</name>
  <version>0.1.0</version>
  <description>Probabilistic 3-D occupancy maps from forward-looking imaging sonar: the occupancy server node.</description>
  <maintainer email="sonarmap@example.invalid">sonarmap</maintainer>
  <license>See the repository</license>
  <buildtool_depend>cmake</buildtool_depend>
  <depend>roscpp</depend>
  <depend>rosbag</depend>
  <depend>tf2_ros</depend>
  <depend>sensor_msgs</depend>
  <depend>geometry_msgs</depend>
  <depend>nav_msgs</depend>
  <depend>visualization_msgs</depend>
  <depend>std_srvs</depend>
  <depend>diagnostic_msgs</depend>
</package>
