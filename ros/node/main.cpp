// sonarmap_node: the occupancy server. Parameters, topics and services: node_config.h, ros/README.md.
#include <ros/ros.h>

#include "node_config.h"
#include "occupancy_server.h"

int main(int argc, char** argv) {
  ros::init(argc, argv, "sonarmap_node");
  ros::NodeHandle nh, pnh("~");
  std::unique_ptr<sonarmap::ros1::OccupancyServer> server;
  try {
    server = std::make_unique<sonarmap::ros1::OccupancyServer>(nh, pnh, sonarmap::ros1::loadNodeConfig(pnh));
  } catch (const std::exception& e) {
    ROS_FATAL("sonarmap_node: %s", e.what());
    return 1;
  }
  ros::spin();
  server.reset();
  return 0;
}
