#pragma once
// Reading sonar frames and vehicle poses from a ROS 1 bag through the rosbag C++ API, for
// `sonarmap convert BAG` and `sonarmap map BAG`.
//
//   * Image topics: sensor_msgs/Image (polar, see messages.h) with the sonar description of the
//     topic's sensor YAML; or marine_acoustic_msgs/ProjectedSonarImage, whose geometry comes from the
//     message (a sensor YAML, if given, supplies id, aperture and mounting, and its geometry must match).
//     The frame time is header.stamp (the sonar clock), not the bag's receipt time.
//   * Pose topic: geometry_msgs/PoseStamped, geometry_msgs/PoseWithCovarianceStamped,
//     nav_msgs/Odometry (header.stamp and pose), or tf2_msgs/TFMessage (/tf): the transforms from
//     `world_frame` to `vehicle_frame` (direct parent → child only).
// This header is free of ROS headers (and valid C++17 and C++20): ROS 1's message headers compile
// only as C++17, so ros/ is built as C++17 and the C++20 CLI includes only ROS-free headers.
// Errors name the bag, topic and message index. Times must increase per topic; an exact repeat of
// the previous pose (same stamp, same pose, as tf republishers emit) is skipped and counted.
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sonarmap/geometry/pose_record.h"
#include "sonarmap/geometry/sonar.h"
#include "sonarmap/image/polar_image.h"

namespace sonarmap::ros1 {

struct BagImageTopic {
  std::string topic;
  // For sensor_msgs/Image: the sensor (required). For ProjectedSonarImage: optional (has_sonar).
  SonarDescription sonar;
  bool has_sonar = false;
};

struct BagReadOptions {
  std::vector<BagImageTopic> images;
  std::string pose_topic;
  std::string world_frame = "world";        // tf only: parent frame of the vehicle pose
  std::string vehicle_frame = "base_link";  // tf only: child frame
};

struct BagPoses {
  PoseRecord record;
  std::uint64_t repeats_skipped = 0;
  std::string message_type;  // of the pose topic
};

// Reads every pose of options.pose_topic. Throws std::runtime_error (bag, topic, message index) for a
// missing topic, an unsupported type, bad values, times that go backwards, or no pose at all.
BagPoses readBagPoses(const std::string& bag_path, const BagReadOptions& options);

struct BagFrame {
  double time = 0.0;       // header.stamp, s
  SonarDescription sonar;  // of the frame's sensor (sonar.id names it)
  PolarImage image;
  std::string source;      // "BAG:TOPIC#INDEX"
};

// The frames of options.images in bag order (by record time; frames recorded at the same time in
// the order of options.images). Every topic must exist in the bag with a supported
// type (checked on opening). Like io::SonarReader (whose header is C++20-only), next() is false at
// the end and throws std::runtime_error for a bad message.
class BagSonarReader {
 public:
  BagSonarReader(const std::string& bag_path, BagReadOptions options);
  ~BagSonarReader();
  BagSonarReader(const BagSonarReader&) = delete;
  BagSonarReader& operator=(const BagSonarReader&) = delete;
  bool next(BagFrame& frame);
  // The sensors as known so far (for ProjectedSonarImage topics: after their first frame).
  const std::vector<BagImageTopic>& topics() const;

 private:
  struct State;
  std::unique_ptr<State> state_;
};

}  // namespace sonarmap::ros1
