#include "sonarmap/ros1/map_messages.h"

#include <sensor_msgs/point_cloud2_iterator.h>

#include <array>
#include <cmath>

namespace sonarmap::ros1 {
namespace {

double probabilityOf(float log_odds) { return 1.0 / (1.0 + std::exp(-static_cast<double>(log_odds))); }

template <class Fn>
void forEachVoxelOf(const map::OccupancyMap& map, const map::Index3& block_index, Fn&& fn) {
  const auto& layer = map.layer();
  const auto* block = layer.findBlock(block_index);
  if (!block) return;
  const map::Index3 origin = layer.blockOrigin(block_index);
  const int n = layer.blockSize();
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) fn(map::Index3(origin.x() + x, origin.y() + y, origin.z() + z), block->at(x, y, z));
}

std::vector<map::Index3> allBlocks(const map::OccupancyMap& map) {
  std::vector<map::Index3> out;
  out.reserve(map.layer().blockCount());
  for (const auto& [index, block] : map.layer().blocks()) out.push_back(index);
  return out;
}

std_msgs::ColorRGBA classColour(ProbabilityClass c) {
  // red, orange, yellow, green: most to least certain.
  static const std::array<std::array<float, 3>, kProbabilityClasses> rgb = {{{1.0f, 0.0f, 0.0f}, {1.0f, 0.5f, 0.0f}, {1.0f, 1.0f, 0.0f}, {0.0f, 0.8f, 0.0f}}};
  std_msgs::ColorRGBA colour;
  const auto& v = rgb[static_cast<std::size_t>(c)];
  colour.r = v[0], colour.g = v[1], colour.b = v[2], colour.a = 1.0f;
  return colour;
}

}  // namespace

ProbabilityClass probabilityClass(double p) {
  if (p > 0.95) return ProbabilityClass::kAbove095;
  if (p >= 0.8) return ProbabilityClass::kFrom080;
  if (p > 0.7) return ProbabilityClass::kAbove070;
  if (p > 0.5) return ProbabilityClass::kAbove050;
  return ProbabilityClass::kNone;
}

const char* probabilityClassName(ProbabilityClass c) {
  switch (c) {
    case ProbabilityClass::kAbove095: return "p>0.95";
    case ProbabilityClass::kFrom080: return "0.8<=p<=0.95";
    case ProbabilityClass::kAbove070: return "0.7<p<0.8";
    case ProbabilityClass::kAbove050: return "0.5<p<=0.7";
    case ProbabilityClass::kNone: break;
  }
  return "none";
}

sensor_msgs::PointCloud2 pointCloud(const std::vector<ValuedPoint>& points, const char* value_field, const std::string& frame_id,
                                    const ::ros::Time& stamp) {
  sensor_msgs::PointCloud2 cloud;
  cloud.header.frame_id = frame_id;
  cloud.header.stamp = stamp;
  sensor_msgs::PointCloud2Modifier modifier(cloud);
  modifier.setPointCloud2Fields(4, "x", 1, sensor_msgs::PointField::FLOAT32, "y", 1, sensor_msgs::PointField::FLOAT32, "z", 1,
                                sensor_msgs::PointField::FLOAT32, value_field, 1, sensor_msgs::PointField::FLOAT32);
  modifier.resize(points.size());
  cloud.height = 1;
  cloud.width = static_cast<std::uint32_t>(points.size());
  cloud.is_dense = true;
  sensor_msgs::PointCloud2Iterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z"), v(cloud, value_field);
  for (const ValuedPoint& q : points) {
    *x = q.x, *y = q.y, *z = q.z, *v = q.value;
    ++x, ++y, ++z, ++v;
  }
  return cloud;
}

sensor_msgs::PointCloud2 occupiedCloud(const map::OccupancyMap& map, const std::vector<map::Index3>* blocks,
                                       const std::string& frame_id, const ::ros::Time& stamp) {
  std::vector<ValuedPoint> points;
  const std::vector<map::Index3> every = blocks ? std::vector<map::Index3>{} : allBlocks(map);
  for (const map::Index3& b : blocks ? *blocks : every)
    forEachVoxelOf(map, b, [&](const map::Index3& v, const map::OccupancyVoxel& voxel) {
      if (map.classify(voxel) != map::Occupancy::kOccupied) return;
      const Vec3 c = map.layer().voxelCentre(v);
      points.push_back({static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z()),
                        static_cast<float>(probabilityOf(voxel.log_odds))});
    });
  return pointCloud(points, "probability", frame_id, stamp);
}

visualization_msgs::MarkerArray ClassMarkers::update(const map::OccupancyMap& map, const std::vector<map::Index3>& changed, bool full,
                                                     const std::string& frame_id, const ::ros::Time& stamp) {
  visualization_msgs::MarkerArray out;
  if (full) {
    visualization_msgs::Marker clear;
    clear.header.frame_id = frame_id;
    clear.header.stamp = stamp;
    clear.action = visualization_msgs::Marker::DELETEALL;
    out.markers.push_back(clear);
    ids_.clear();
  }
  const std::vector<map::Index3> every = full ? allBlocks(map) : std::vector<map::Index3>{};
  const double voxel = map.layer().voxelSize();
  for (const map::Index3& b : full ? every : changed) {
    std::array<std::vector<geometry_msgs::Point>, kProbabilityClasses> cubes;
    forEachVoxelOf(map, b, [&](const map::Index3& v, const map::OccupancyVoxel& voxel_data) {
      if (voxel_data.observations == 0) return;
      const ProbabilityClass c = probabilityClass(probabilityOf(voxel_data.log_odds));
      if (c == ProbabilityClass::kNone) return;
      const Vec3 centre = map.layer().voxelCentre(v);
      geometry_msgs::Point q;
      q.x = centre.x(), q.y = centre.y(), q.z = centre.z();
      cubes[static_cast<std::size_t>(c)].push_back(q);
    });
    const auto [it, inserted] = ids_.emplace(b, static_cast<std::int32_t>(ids_.size()));
    for (int c = 0; c < kProbabilityClasses; ++c) {
      auto& points = cubes[static_cast<std::size_t>(c)];
      if (points.empty() && (inserted || full)) continue;  // nothing to show, nothing shown before
      visualization_msgs::Marker m;
      m.header.frame_id = frame_id;
      m.header.stamp = stamp;
      m.ns = probabilityClassName(static_cast<ProbabilityClass>(c));
      m.id = it->second;
      if (points.empty()) {
        m.action = visualization_msgs::Marker::DELETE;
      } else {
        m.action = visualization_msgs::Marker::ADD;
        m.type = visualization_msgs::Marker::CUBE_LIST;
        m.pose.orientation.w = 1.0;
        m.scale.x = m.scale.y = m.scale.z = voxel;
        m.color = classColour(static_cast<ProbabilityClass>(c));
        m.points = std::move(points);
      }
      out.markers.push_back(std::move(m));
    }
  }
  return out;
}

}  // namespace sonarmap::ros1
