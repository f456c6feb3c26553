#pragma once
// Conversions between ROS 1 messages and sonarmap's types. Every converter that reads a message
// checks it and throws std::invalid_argument with a message naming the field, so a caller (the
// bag reader, the node) can count and report bad input instead of crashing.
//
// sensor_msgs/Image of a polar image: height = range bins (row 0 nearest), width = beams (column 0
// = most negative azimuth), i.e. sonarmap's layout; encodings mono8/8UC1, mono16/16UC1 (either byte
// order, `is_bigendian`) and 32FC1. The sonar description comes from elsewhere (a sensor YAML).
//
// marine_acoustic_msgs/ProjectedSonarImage (ros/msg/, defined field for field): its frame is x
// forward, z down (y to starboard), so a beam direction (x, y, z) has sonarmap azimuth atan2(−y, x)
// (sonarmap: y to port, positive azimuth to port). `ranges` are bin centres and must be uniformly
// spaced (within 0.1 % of a bin); `image.data` is row-major by range with beam index fastest, of
// `image.dtype`. Columns are reordered by increasing azimuth.
#include <geometry_msgs/Pose.h>
#include <geometry_msgs/Transform.h>
#include <marine_acoustic_msgs/ProjectedSonarImage.h>
#include <ros/time.h>
#include <sensor_msgs/Image.h>

#include <string>

#include "sonarmap/geometry/pose.h"
#include "sonarmap/geometry/sonar.h"
#include "sonarmap/image/polar_image.h"

namespace sonarmap::ros1 {

// Seconds of a stamp (ns resolution).
inline double toSeconds(const ::ros::Time& t) { return t.toSec(); }
// Throws std::invalid_argument for a negative or non-finite time (ROS times are unsigned).
::ros::Time toRosTime(double seconds);

// The image's intensities; throws std::invalid_argument if its size is not sonar.range_bins ×
// sonar.beams, the encoding is unsupported, or step/data do not match.
PolarImage polarImageFromMsg(const sensor_msgs::Image& msg, const SonarDescription& sonar);
// mono8 for intensity_bits ≤ 8, else mono16 (little endian); values are rounded and clamped.
sensor_msgs::Image polarImageToMsg(const PolarImage& image, int intensity_bits);

// A ProjectedSonarImage as a sonar description and image. `base` gives what the message lacks:
// id, elevation aperture (when ping_info.tx_beamwidths is empty), intensity bits (when the dtype
// is wider than 16 bits or floating) and mounting.
struct ProjectedFrame {
  SonarDescription sonar;
  PolarImage image;
};
ProjectedFrame projectedSonarImageFromMsg(const marine_acoustic_msgs::ProjectedSonarImage& msg, const SonarDescription& base);
// The inverse, for tests and bags made from datasets: uint8 or uint16 data, ranges at the bin
// centres, beam directions in the message's frame, tx_beamwidths = {elevation aperture}.
marine_acoustic_msgs::ProjectedSonarImage projectedSonarImageToMsg(const SonarDescription& sonar, const PolarImage& image);

// A pose message; throws std::invalid_argument for non-finite values or a quaternion whose norm is
// not 1 ± 1e-3 (drivers that publish unnormalised attitude are a bug worth reporting).
Pose poseFromMsg(const geometry_msgs::Pose& msg);
Pose poseFromMsg(const geometry_msgs::Transform& msg);
geometry_msgs::Pose poseToMsg(const Pose& pose);
geometry_msgs::Transform transformToMsg(const Pose& pose);

// "/base_link" → "base_link": tf2 frame ids carry no leading slash.
std::string normalizeFrameId(const std::string& frame);

}  // namespace sonarmap::ros1
