#pragma once
// The sonarmap dataset directory, format version 1 (SPEC §8): dataset.yaml, poses.csv,
// frames.csv, images/, and optionally ground_truth/.
#include <optional>
#include <string>
#include <vector>

#include "sonarmap/geometry/pose_record.h"
#include "sonarmap/model/sensor_model.h"
#include "sonarmap/geometry/sonar.h"

namespace sonarmap::io {

inline constexpr const char* kDatasetFormat = "sonarmap-dataset/1";

struct FrameEntry {
  double time = 0.0;   // s, on the sonar's clock
  std::string sensor;  // a sensors[].id
  std::string image;   // path relative to the dataset folder
};

// Origin of the local tangent plane when poses.csv gives lat,lon,depth.
struct GeodeticOrigin {
  double latitude_deg = 0.0;
  double longitude_deg = 0.0;
  double altitude_m = 0.0;  // ellipsoidal height of the origin
};

struct Dataset {
  std::string directory;
  WorldFrame world_frame = WorldFrame::kENU;
  std::vector<SonarDescription> sensors;
  PoseRecord poses;  // H_IR in the world frame
  // Per pose sample (same order), from poses.csv's optional columns pos_std_m, yaw_std_rad,
  // pitch_roll_std_rad (an absent column is 0); empty when the file has none of them.
  std::vector<model::PoseUncertainty> pose_uncertainty;
  std::vector<FrameEntry> frames;
  std::optional<GeodeticOrigin> origin;
  std::string poses_file = "poses.csv";
  std::string frames_file = "frames.csv";

  // Throws std::invalid_argument naming the id if there is no such sensor.
  const SonarDescription& sensor(const std::string& id) const;
  std::string imagePath(const FrameEntry& frame) const { return directory + "/" + frame.image; }
};

// Reads and validates dataset.yaml, poses.csv and frames.csv (images are not opened). Errors name
// the file, line and field: unknown keys, a wrong format string, bad numbers, non-increasing
// times, frames naming unknown sensors, lat/lon poses without an origin.
Dataset readDataset(const std::string& directory);

// Writes dataset.yaml, poses.csv (t,x,y,z,qw,qx,qy,qz, plus the std columns when pose_uncertainty
// has one entry per pose) and frames.csv atomically into
// `dataset.directory` (created if needed). Images are the caller's to write.
void writeDatasetIndex(const Dataset& dataset);

// lat/lon/depth (depth positive down) to the local tangent plane around `origin`, in the world frame.
Vec3 geodeticToLocal(const GeodeticOrigin& origin, WorldFrame frame, double latitude_deg, double longitude_deg,
                     double depth_m);

}  // namespace sonarmap::io
