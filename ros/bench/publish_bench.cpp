// What the node's publisher costs (node/occupancy_server.cpp, OccupancyServer::publish), against the
// size of the map: the incremental update (snapshot of the changed blocks, their occupied cloud and
// markers, serialized as roscpp sends them) and the full resend a joining subscriber triggers (the
// whole map). The map is a synthetic seabed of N blocks of 16³ voxels (per voxel column: a free water
// column over a two-voxel occupied surface, the rest unknown), held by the Mapper as in the node.
//   sonarmap_ros_bench --benchmark_filter=Publish
// Args: blocks in the map, changed blocks per update.
#include <benchmark/benchmark.h>
#include <ros/serialization.h>

#include <cmath>
#include <vector>

#include "../node/mapper_facade.h"
#include "sonarmap/ros1/map_messages.h"

namespace sonarmap::ros1 {
namespace {

constexpr int kBlock = 16;

// N blocks on a square grid in x, y (one layer of blocks in z): every voxel column observed, free above
// a surface whose height varies smoothly, occupied for two voxels at the surface (probabilities over
// all four of source B's classes), unknown below.
map::OccupancyMap seabed(int blocks, double voxel) {
  map::OccupancyMapConfig c;
  c.voxel_size = voxel;
  c.block_size = kBlock;
  map::OccupancyMap m(c);
  const int side = static_cast<int>(std::ceil(std::sqrt(static_cast<double>(blocks))));
  int made = 0;
  for (int by = 0; by < side && made < blocks; ++by)
    for (int bx = 0; bx < side && made < blocks; ++bx, ++made)
      for (int y = 0; y < kBlock; ++y)
        for (int x = 0; x < kBlock; ++x) {
          const std::int64_t gx = bx * kBlock + x, gy = by * kBlock + y;
          const int surface = 4 + static_cast<int>(4 + 3.5 * std::sin(0.05 * gx) * std::cos(0.07 * gy));
          for (int z = surface - 1; z < kBlock; ++z) {
            map::OccupancyVoxel& v = m.layer().allocateVoxel(map::Index3(gx, gy, z));
            v.observations = 3;
            const float occupied = z == surface ? 4.0f : 1.5f + 0.5f * static_cast<float>((gx + gy) % 3);
            v.log_odds = z <= surface ? occupied : -2.0f;
          }
        }
  return m;
}

template <class M>
std::size_t serializedBytes(const M& message) {
  const ::ros::SerializedMessage s = ::ros::serialization::serializeMessage(message);
  return s.num_bytes;
}

struct Fixture {
  MapperFacade mapper;
  std::vector<map::Index3> all_blocks;
  Fixture(int blocks)
      : mapper("map: {voxel_size_m: 0.1, block_size: 16}\n", "publish_bench",
               {SonarDescription::Uniform("fls", 256, 1.0, 400, 0.5, 20.0, 0.2)}) {
    map::OccupancyMap m = seabed(blocks, 0.1);
    for (const auto& entry : m.layer().blocks()) all_blocks.push_back(entry.first);
    mapper.resetMap(std::move(m));
  }
};

// One update of `changed` blocks spread over the map, as publish() does it after a frame.
void BM_PublishChangedBlocks(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)));
  const std::size_t k = static_cast<std::size_t>(state.range(1));
  std::vector<map::Index3> changed;
  for (std::size_t i = 0; i < k; ++i) changed.push_back(f.all_blocks[(i * f.all_blocks.size()) / k]);
  ClassMarkers markers;
  markers.update(f.mapper.snapshot(false), {}, true, "world", ::ros::Time(1.0));  // ids assigned, as in a running node
  std::size_t bytes = 0;
  for (auto _ : state) {
    const map::OccupancyMap part = f.mapper.snapshotBlocks(changed);
    const sensor_msgs::PointCloud2 cloud = occupiedCloud(part, &changed, "world", ::ros::Time(1.0));
    const visualization_msgs::MarkerArray m = markers.update(part, changed, false, "world", ::ros::Time(1.0));
    bytes = serializedBytes(cloud) + serializedBytes(m);
    benchmark::DoNotOptimize(bytes);
  }
  state.counters["map_blocks"] = static_cast<double>(f.all_blocks.size());
  state.counters["message_MB"] = static_cast<double>(bytes) / 1e6;
}
BENCHMARK(BM_PublishChangedBlocks)
    ->Apply([](benchmark::internal::Benchmark* b) {
      // 32 changed blocks: a small frame; 256: about what one lakebed frame at 0.1 m changes (docs/ros.md).
      for (int blocks : {64, 256, 1024, 4096})
        for (int changed : {32, 256})
          if (changed <= blocks) b->Args({blocks, changed});
    })
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.5)
    ->ReportAggregatesOnly(true)
    ->Repetitions(5);

// The full resend when a subscriber joins (every block of the map).
void BM_PublishFullResend(benchmark::State& state) {
  Fixture f(static_cast<int>(state.range(0)));
  ClassMarkers markers;
  std::size_t bytes = 0;
  for (auto _ : state) {
    const map::OccupancyMap all = f.mapper.snapshot(false);
    const sensor_msgs::PointCloud2 cloud = occupiedCloud(all, nullptr, "world", ::ros::Time(1.0));
    const visualization_msgs::MarkerArray m = markers.update(all, {}, true, "world", ::ros::Time(1.0));
    bytes = serializedBytes(cloud) + serializedBytes(m);
    benchmark::DoNotOptimize(bytes);
  }
  state.counters["map_blocks"] = static_cast<double>(f.all_blocks.size());
  state.counters["message_MB"] = static_cast<double>(bytes) / 1e6;
}
BENCHMARK(BM_PublishFullResend)
    ->Arg(64)
    ->Arg(256)
    ->Arg(1024)
    ->Arg(4096)
    ->Unit(benchmark::kMillisecond)
    ->MinTime(0.5)
    ->ReportAggregatesOnly(true)
    ->Repetitions(5);

}  // namespace
}  // namespace sonarmap::ros1
