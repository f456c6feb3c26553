#pragma once
// ROS bags as input of `convert` and `map`. The reader lives in ros/ (it needs ROS 1) and registers
// itself here when sonarmap is built with ROS; without ROS, bagInput() is null and the commands say
// so. This keeps the CLI free of ROS headers and of #ifdefs.
#include <CLI/CLI.hpp>
#include <functional>
#include <string>
#include <vector>

namespace sonarmap::cli {

// Options of a bag read, as given on the command line.
struct BagInputOptions {
  std::vector<std::string> image_topics;  // one per sensor
  std::vector<std::string> sonar_files;   // sensor YAML of the i-th image topic (required for sensor_msgs/Image)
  std::string pose_topic;                 // PoseStamped, PoseWithCovarianceStamped, Odometry or /tf
  std::string world_frame = "world";      // tf poses: parent frame
  std::string vehicle_frame = "base_link";  // tf poses: child frame
  bool ned = false;                       // the bag's world frame is NED (ROS's convention is ENU)
};

// Adds --image-topic, --sonar, --pose-topic, --world-frame, --vehicle-frame, --ned to `sub`.
void addBagOptions(CLI::App& sub, BagInputOptions& options);

struct BagInput {
  // Writes a dataset directory from a bag; returns a one-line summary. Throws std::runtime_error.
  std::function<std::string(const std::string& bag, const std::string& out_dir, const BagInputOptions& options,
                            std::size_t max_frames, bool overwrite)>
      convert;
};

// Null when sonarmap was built without ROS 1.
const BagInput* bagInput();
bool registerBagInput(BagInput input);
// A .bag file name, or a file starting with rosbag's "#ROSBAG V2.0" magic.
bool isBagPath(const std::string& path);
// Throws the "built without ROS" error when bagInput() is null.
const BagInput& requireBagInput(const std::string& path);

}  // namespace sonarmap::cli
