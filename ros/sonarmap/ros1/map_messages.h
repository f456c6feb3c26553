#pragma once
// The map as ROS messages: occupied voxels as sensor_msgs/PointCloud2 and source B's probability
// classes as a visualization_msgs/MarkerArray, built from the blocks that changed (or from all of
// them on a full resend), so a message costs what changed, not what the map holds.
#include <ros/time.h>
#include <sensor_msgs/PointCloud2.h>
#include <visualization_msgs/MarkerArray.h>

#include <cstdint>
#include <string>
#include <unordered_map>
#include <vector>

#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::ros1 {

// Source B's display classes of the occupancy probability: > 0.95, [0.8, 0.95], (0.7, 0.8), (0.5, 0.7].
// kNone: p ≤ 0.5 or never observed.
enum class ProbabilityClass { kAbove095 = 0, kFrom080 = 1, kAbove070 = 2, kAbove050 = 3, kNone = 4 };
inline constexpr int kProbabilityClasses = 4;
ProbabilityClass probabilityClass(double probability);
// Marker namespace of a class: "p>0.95", "0.8<=p<=0.95", "0.7<p<0.8", "0.5<p<=0.7".
const char* probabilityClassName(ProbabilityClass c);

// A point with one scalar; `pointCloud` writes such points as fields x, y, z, `value_field` (float32).
struct ValuedPoint {
  float x, y, z, value;
};
sensor_msgs::PointCloud2 pointCloud(const std::vector<ValuedPoint>& points, const char* value_field, const std::string& frame_id,
                                    const ::ros::Time& stamp);

// Every occupied voxel (OccupancyMap::classify == kOccupied) of the given blocks of `map` (all blocks
// when `blocks` is null), as points at voxel centres with fields x, y, z, probability (float32).
sensor_msgs::PointCloud2 occupiedCloud(const map::OccupancyMap& map, const std::vector<map::Index3>* blocks,
                                       const std::string& frame_id, const ::ros::Time& stamp);

// One CUBE_LIST marker per (block, class): a changed block replaces its four markers (DELETE for the
// classes it no longer has), so a viewer that saw every message shows the map. Marker ids are given
// to blocks in order of first appearance, so they never collide.
class ClassMarkers {
 public:
  // `blocks`: the changed blocks (their contents taken from `map`); full = a DELETEALL first, then
  // every block of `map`.
  visualization_msgs::MarkerArray update(const map::OccupancyMap& map, const std::vector<map::Index3>& blocks, bool full,
                                         const std::string& frame_id, const ::ros::Time& stamp);
  void clear() { ids_.clear(); }

 private:
  std::unordered_map<map::Index3, std::int32_t, map::Index3Hash> ids_;
};

}  // namespace sonarmap::ros1
