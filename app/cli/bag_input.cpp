#include "bag_input.h"

#include <fstream>
#include <memory>
#include <stdexcept>

namespace sonarmap::cli {
namespace {
std::unique_ptr<BagInput>& slot() {
  static std::unique_ptr<BagInput> input;
  return input;
}
}  // namespace

void addBagOptions(CLI::App& sub, BagInputOptions& o) {
  sub.add_option("--image-topic", o.image_topics, "Bag input: sonar image topic(s), sensor_msgs/Image or marine_acoustic_msgs/ProjectedSonarImage");
  sub.add_option("--sonar", o.sonar_files, "Bag input: sensor YAML of each --image-topic, in order (required for sensor_msgs/Image)");
  sub.add_option("--pose-topic", o.pose_topic, "Bag input: PoseStamped, PoseWithCovarianceStamped, Odometry or tf (/tf) topic");
  sub.add_option("--world-frame", o.world_frame, "Bag input, tf poses: world (parent) frame")->capture_default_str();
  sub.add_option("--vehicle-frame", o.vehicle_frame, "Bag input, tf poses: vehicle (child) frame")->capture_default_str();
  sub.add_flag("--ned", o.ned, "Bag input: the world frame is NED (ROS's convention, REP 103, is ENU)");
}

const BagInput* bagInput() { return slot().get(); }

bool registerBagInput(BagInput input) {
  slot() = std::make_unique<BagInput>(std::move(input));
  return true;
}

bool isBagPath(const std::string& path) {
  if (path.size() >= 4 && path.compare(path.size() - 4, 4, ".bag") == 0) return true;
  std::ifstream in(path, std::ios::binary);
  char magic[13] = {};
  return in.read(magic, 13) && std::string(magic, 13) == "#ROSBAG V2.0\n";
}

const BagInput& requireBagInput(const std::string& path) {
  if (!bagInput())
    throw std::runtime_error(path + ": a ROS bag, but this sonarmap was built without ROS 1 (install the ROS packages with "
                                    "scripts/setup.sh and rebuild)");
  return *bagInput();
}

}  // namespace sonarmap::cli
