#pragma once
// Small synthetic streams for the engine's tests (header-only, core types only, so the ThreadSanitizer
// build of the stress test needs nothing but the core and the engine).
#include <cstring>
#include <numbers>
#include <random>
#include <vector>

#include "sonarmap/engine/mapping_config.h"
#include "sonarmap/geometry/pose_record.h"
#include "sonarmap/geometry/sonar.h"
#include "sonarmap/image/polar_image.h"
#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::test {

inline constexpr double kDeg = std::numbers::pi / 180.0;

// A small forward-looking sonar, pitched 30° down from the vehicle (FLU: positive pitch = down).
inline SonarDescription smallSonar(const std::string& id, double yaw_deg = 0.0) {
  return SonarDescription::Uniform(id, 24, 60 * kDeg, 40, 0.5, 4.5, 12 * kDeg, 8,
                                   Pose::FromRollPitchYaw(Vec3(0.2, 0, 0), {0, 30 * kDeg, yaw_deg * kDeg}));
}

// A frame whose beams see a "floor" return near a random range bin plus a few random speckles.
inline PolarImage randomFrame(const SonarDescription& s, std::mt19937& rng) {
  PolarImage image(s.range_bins, s.beams);
  std::uniform_int_distribution<int> bin(s.range_bins / 3, s.range_bins - 3);
  std::uniform_real_distribution<float> value(40.0f, 250.0f);
  std::bernoulli_distribution speckle(0.02);
  const int floor_bin = bin(rng);
  for (int b = 0; b < s.beams; ++b) {
    for (int r = 0; r < s.range_bins; ++r)
      if (speckle(rng)) image.at(r, b) = value(rng);
    for (int r = floor_bin; r < std::min(floor_bin + 3, s.range_bins); ++r) image.at(r, b) = value(rng);
  }
  return image;
}

// The vehicle driving along +x at 0.5 m/s with a slow yaw, 2 m above the origin, sampled every dt.
inline PoseRecord straightTrack(double t0, double t1, double dt, double speed = 0.5) {
  std::vector<TimedPose> poses;
  for (double t = t0; t <= t1 + 1e-9; t += dt)
    poses.push_back({t, Pose::FromRollPitchYaw(Vec3(speed * t, 0.3 * std::sin(0.2 * t), 2.0), {0, 0, 0.05 * std::sin(0.3 * t)})});
  return PoseRecord(poses);
}

// Bitwise equality of two maps: the same blocks, every voxel's log-odds bits and count.
inline bool sameMap(const map::OccupancyMap& a, const map::OccupancyMap& b, std::string* why = nullptr) {
  const auto& la = a.layer();
  const auto& lb = b.layer();
  if (la.blockCount() != lb.blockCount()) {
    if (why) *why = "block counts " + std::to_string(la.blockCount()) + " vs " + std::to_string(lb.blockCount());
    return false;
  }
  for (const auto& [index, block] : la.blocks()) {
    const auto* other = lb.findBlock(index);
    if (!other) {
      if (why) *why = "a block missing in the second map";
      return false;
    }
    if (std::memcmp(block->data(), other->data(), block->voxels().size() * sizeof(map::OccupancyVoxel)) != 0) {
      if (why) *why = "voxel bits differ in a block";
      return false;
    }
  }
  return true;
}

}  // namespace sonarmap::test
