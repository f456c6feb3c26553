// The map as messages, against a brute-force pass over the voxels: the cloud holds exactly the
// occupied voxels at their centres; the markers put every observed voxel with p > 0.5 in exactly one
// of source B's classes (by the thresholds, checked on the log-odds each class boundary maps to);
// an update replaces a block's markers and deletes a class the block no longer has.
#include <gtest/gtest.h>
#include <sensor_msgs/point_cloud2_iterator.h>

#include <cmath>
#include <map>
#include <set>
#include <tuple>

#include "sonarmap/ros1/map_messages.h"

namespace sonarmap::ros1 {
namespace {

double logit(double p) { return std::log(p / (1 - p)); }

map::OccupancyMap testMap() {
  map::OccupancyMapConfig c;
  c.voxel_size = 0.5;
  c.block_size = 4;
  map::OccupancyMap m(c);
  // Voxels in two blocks at probabilities around each class boundary.
  const double ps[] = {0.99, 0.951, 0.95, 0.9, 0.8, 0.799, 0.71, 0.7, 0.6, 0.501, 0.5, 0.3, 0.01};
  int i = 0;
  for (double p : ps) {
    map::OccupancyVoxel& v = m.layer().allocateVoxel(map::Index3(i % 6, i / 6, 0) + (i % 2 ? map::Index3(8, 0, 0) : map::Index3(0, 0, 0)));
    v.log_odds = static_cast<float>(logit(p));
    v.observations = 1;
    ++i;
  }
  m.layer().allocateVoxel(map::Index3(1, 3, 2)).log_odds = 3.0f;  // never observed: not shown
  return m;
}

TEST(RosMapMessages, ProbabilityClassesFollowSourceB) {
  EXPECT_EQ(probabilityClass(0.951), ProbabilityClass::kAbove095);
  EXPECT_EQ(probabilityClass(0.95), ProbabilityClass::kFrom080);
  EXPECT_EQ(probabilityClass(0.8), ProbabilityClass::kFrom080);
  EXPECT_EQ(probabilityClass(0.7999), ProbabilityClass::kAbove070);
  EXPECT_EQ(probabilityClass(0.7), ProbabilityClass::kAbove050);
  EXPECT_EQ(probabilityClass(0.5001), ProbabilityClass::kAbove050);
  EXPECT_EQ(probabilityClass(0.5), ProbabilityClass::kNone);
}

TEST(RosMapMessages, CloudHoldsExactlyTheOccupiedVoxels) {
  const map::OccupancyMap m = testMap();
  std::set<std::tuple<float, float, float>> expected;
  m.layer().forEachVoxel([&](const map::Index3& v, const map::OccupancyVoxel& voxel) {
    if (m.classify(voxel) != map::Occupancy::kOccupied) return;
    const Vec3 c = m.layer().voxelCentre(v);
    expected.insert({static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z())});
  });
  ASSERT_FALSE(expected.empty());
  const sensor_msgs::PointCloud2 cloud = occupiedCloud(m, nullptr, "world", ::ros::Time(1.0));
  EXPECT_EQ(cloud.header.frame_id, "world");
  ASSERT_EQ(cloud.width * cloud.height, expected.size());
  std::set<std::tuple<float, float, float>> got;
  sensor_msgs::PointCloud2ConstIterator<float> x(cloud, "x"), y(cloud, "y"), z(cloud, "z"), p(cloud, "probability");
  for (; x != x.end(); ++x, ++y, ++z, ++p) {
    got.insert({*x, *y, *z});
    EXPECT_GT(*p, 0.5f);
  }
  EXPECT_EQ(got, expected);
  // Only the blocks asked for.
  const std::vector<map::Index3> first = {map::Index3(0, 0, 0)};
  const sensor_msgs::PointCloud2 part = occupiedCloud(m, &first, "world", ::ros::Time(1.0));
  std::size_t in_first = 0;
  for (const auto& [px, py, pz] : expected) in_first += px < 2.0f;  // block 0 spans x ∈ [0, 2) m
  EXPECT_EQ(part.width, in_first);
}

TEST(RosMapMessages, MarkersPartitionTheObservedVoxelsAboveOneHalf) {
  map::OccupancyMap m = testMap();
  ClassMarkers markers;
  const auto full = markers.update(m, {}, true, "world", ::ros::Time(1.0));
  ASSERT_FALSE(full.markers.empty());
  EXPECT_EQ(full.markers.front().action, visualization_msgs::Marker::DELETEALL);
  std::map<std::string, std::size_t> per_class;
  std::size_t shown = 0;
  for (const auto& mk : full.markers) {
    if (mk.action != visualization_msgs::Marker::ADD) continue;
    per_class[mk.ns] += mk.points.size();
    shown += mk.points.size();
    EXPECT_DOUBLE_EQ(mk.scale.x, 0.5);
  }
  std::size_t expected = 0;
  std::map<std::string, std::size_t> expected_class;
  m.layer().forEachVoxel([&](const map::Index3&, const map::OccupancyVoxel& v) {
    const double p = 1 / (1 + std::exp(-static_cast<double>(v.log_odds)));
    if (!v.observations || !(p > 0.5)) return;
    ++expected;
    ++expected_class[probabilityClassName(probabilityClass(p))];
  });
  EXPECT_EQ(shown, expected);
  EXPECT_EQ(per_class, expected_class);
  EXPECT_EQ(per_class["p>0.95"], 2u);  // 0.99, 0.951

  // Block 0 loses its p > 0.95 voxel (0.99 → 0.3): the update deletes that class's marker of block 0.
  m.layer().findVoxel(map::Index3(0, 0, 0))->log_odds = static_cast<float>(logit(0.3));
  const auto upd = markers.update(m, {map::Index3(0, 0, 0)}, false, "world", ::ros::Time(2.0));
  bool deleted = false;
  for (const auto& mk : upd.markers) {
    EXPECT_NE(mk.action, visualization_msgs::Marker::DELETEALL);
    if (mk.ns == "p>0.95") deleted = mk.action == visualization_msgs::Marker::DELETE;
  }
  EXPECT_TRUE(deleted);
  // Marker ids: one per block, the same in the full resend and the update.
  int id_full = -1, id_update = -1;
  for (const auto& mk : full.markers)
    if (mk.ns == "p>0.95" && mk.action == visualization_msgs::Marker::ADD && !mk.points.empty() && mk.points[0].x < 2.0) id_full = mk.id;
  for (const auto& mk : upd.markers)
    if (mk.ns == "p>0.95") id_update = mk.id;
  EXPECT_EQ(id_full, id_update);
}

}  // namespace
}  // namespace sonarmap::ros1
