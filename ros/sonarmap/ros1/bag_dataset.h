#pragma once
// Bags ↔ SPEC §8 datasets: `sonarmap convert BAG` (bag → dataset) and `sonarmap bag` (dataset → bag,
// how the tests and the README's bag walkthrough get a bag from a simulated sequence).
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sonarmap/io/dataset.h"
#include "sonarmap/ros1/bag_reader.h"

namespace sonarmap::ros1 {

struct BagConvertOptions {
  BagReadOptions read;
  WorldFrame world_frame = WorldFrame::kENU;  // the convention of the bag's world frame (ROS: ENU, REP 103)
  std::size_t max_frames = 0;                 // 0 = all
  bool overwrite = false;                     // replace an existing dataset.yaml
};

struct BagConvertResult {
  std::size_t frames = 0, poses = 0;
  std::uint64_t pose_repeats_skipped = 0;
  std::string pose_type;
  std::vector<std::string> sensor_ids;
  double t_first = 0.0, t_last = 0.0;
};

// Writes out_dir/{dataset.yaml, poses.csv, frames.csv, images/NNNNNN.png}; the index files are written
// atomically and last, so a failed conversion leaves no dataset.yaml. Frames keep the bag's order.
// Throws std::runtime_error naming the bag, topic and message for bad input.
BagConvertResult convertBagToDataset(const std::string& bag_path, const std::string& out_dir, const BagConvertOptions& options);

enum class BagImageType { kImage, kProjectedSonarImage };

struct BagWriteOptions {
  BagImageType image_type = BagImageType::kImage;
  std::string topic_prefix = "/sonarmap";  // image topic of sensor S: PREFIX/S/image
  std::string pose_topic = "/sonarmap/pose";  // geometry_msgs/PoseStamped in world_frame; empty = none
  bool tf = true;  // also /tf (world_frame → vehicle_frame) and /tf_static (vehicle_frame → S, the mounting)
  std::string world_frame = "world";
  std::string vehicle_frame = "base_link";
};

std::string imageTopicFor(const BagWriteOptions& options, const std::string& sensor_id);

// Every pose and frame of the dataset, stamped with its dataset time (frames on the sonar clock,
// poses on the navigation clock) and recorded at that time; images keep their integer intensities.
// Written to a temporary file and renamed. Throws for negative times (ROS times are unsigned).
void writeDatasetBag(const io::Dataset& dataset, const std::string& bag_path, const BagWriteOptions& options);

}  // namespace sonarmap::ros1
