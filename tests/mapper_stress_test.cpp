// Concurrency stress test of the Mapper: two producers (one per sensor, poses from a third thread) push
// far faster than the map integrates, while four threads query (points, rays, regions, changed blocks,
// statistics) and one clears the map once. Built on its own by scripts/tsan.sh and run under
// ThreadSanitizer, which reports any data race or lock-order inversion; in the ordinary builds it
// checks the counters' invariants. Core and engine only (no io), so the TSan build stays small.
#include <gtest/gtest.h>

#include <atomic>
#include <cstdio>
#include <chrono>
#include <thread>
#include <vector>

#include "engine_fixtures.h"
#include "sonarmap/engine/mapper.h"

namespace sonarmap::engine {
namespace {

TEST(MapperStress, ConcurrentPushesQueriesAndClearsKeepEveryCounterConsistent) {
  const std::vector<SonarDescription> sensors = {test::smallSonar("ahead"), test::smallSonar("side", 70.0)};
  MappingConfig c;
  c.map.voxel_size = 0.1;
  c.map.block_size = 8;
  c.mapper.queue_capacity = 2;  // small: overload drops happen
  c.mapper.overload = OverloadPolicy::kDropOldest;
  c.mapper.max_pose_wait_s = 0.5;
  c.mapper.pose_history_s = 5.0;
  c.mapper.max_block_distance_from_vehicle_m = 3.0;  // inside the sonar's reach: evictions every frame
  MemoryBlockStore store;
  Mapper mapper(c, sensors, &store);
  std::atomic<std::uint64_t> callbacks{0}, changed_reported{0};
  mapper.setFrameCallback([&](const FrameUpdate& u) {
    callbacks.fetch_add(1);
    changed_reported.fetch_add(u.changed_blocks.size());
    (void)mapper.probability(u.world_from_robot.position());  // queries from the callback are allowed
  });

  constexpr int kFrames = 40;
  const PoseRecord track = test::straightTrack(0.0, 0.1 * kFrames + 2.0, 0.05, 1.0);
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> queries{0}, bad_values{0};

  std::thread poses([&] {
    for (const auto& p : track.samples()) mapper.pushPose(p.time, p.pose);
  });
  std::vector<std::thread> producers;
  for (size_t s = 0; s < sensors.size(); ++s)
    producers.emplace_back([&, s] {
      std::mt19937 rng(static_cast<unsigned>(11 + s));
      for (int i = 0; i < kFrames; ++i) {
        mapper.pushFrame(s, 0.2 + 0.1 * i + 0.03 * static_cast<double>(s), test::randomFrame(sensors[s], rng));
        std::this_thread::sleep_for(std::chrono::milliseconds(2));  // a burst per frame, not one burst
      }
    });
  std::vector<std::thread> readers;
  for (int r = 0; r < 4; ++r)
    readers.emplace_back([&, r] {
      std::mt19937 rng(static_cast<unsigned>(100 + r));
      std::uniform_real_distribution<double> u(-1.0, 1.0);
      while (!done.load()) {
        const Vec3 p(3.0 + 3.0 * u(rng), 2.0 * u(rng), 1.0 + u(rng));
        const double prob = mapper.probability(p);
        if (!(prob >= 0.0 && prob <= 1.0)) bad_values.fetch_add(1);
        (void)mapper.classify(p);
        const map::RaycastHit hit = mapper.raycast(p, Vec3(u(rng), u(rng), -1.0), 4.0);
        if (hit.hit && !(hit.distance >= 0.0 && hit.distance <= 4.0)) bad_values.fetch_add(1);
        switch (r) {
          case 0: (void)mapper.snapshot(AlignedBox(p - Vec3::Constant(1.0), p + Vec3::Constant(1.0))); break;
          case 1: (void)mapper.snapshotBlocks(mapper.takeChangedBlocks()); break;
          case 2: {
            const MapperStats st = mapper.stats();
            for (const auto& ss : st.sensors)
              if (ss.queued > c.mapper.queue_capacity) bad_values.fetch_add(1);
            break;
          }
          default: (void)mapper.snapshot(false); break;
        }
        queries.fetch_add(1);
        // Pause between queries: on a 2-core machine four spinning readers would starve the
        // integration threads, and the point is interleaving, not throughput.
        std::this_thread::sleep_for(std::chrono::microseconds(300));
      }
    });
  std::thread clearer([&] {
    while (callbacks.load() < 5 && !done.load()) std::this_thread::yield();
    mapper.clearMap();
  });

  poses.join();
  for (auto& t : producers) t.join();
  mapper.finish();
  done.store(true);
  for (auto& t : readers) t.join();
  clearer.join();

  const MapperStats st = mapper.stats();
  std::uint64_t applied = 0;
  for (const auto& s : st.sensors) {
    EXPECT_EQ(s.pushed, static_cast<std::uint64_t>(kFrames));
    EXPECT_EQ(s.queued, 0u);
    EXPECT_EQ(s.pushed, s.applied + s.dropped_overload + s.dropped_pose_timeout + s.dropped_no_pose + s.rejected)
        << s.sensor;
    EXPECT_EQ(s.rejected, 0u);
    applied += s.applied;
  }
  EXPECT_GT(applied, 0u);
  EXPECT_EQ(callbacks.load(), applied);
  EXPECT_EQ(st.latency.count, applied);
  EXPECT_GT(queries.load(), 0u);
  EXPECT_EQ(bad_values.load(), 0u);
  EXPECT_LE(st.pose_buffer, track.samples().size());
  EXPECT_EQ(st.stored_blocks, store.size());
  std::uint64_t overload = 0;
  for (const auto& s : st.sensors) overload += s.dropped_overload;
  std::printf("stress: %llu frames applied, %llu dropped on overload, %llu queries, %llu blocks evicted\n",
              static_cast<unsigned long long>(applied), static_cast<unsigned long long>(overload),
              static_cast<unsigned long long>(queries.load()), static_cast<unsigned long long>(st.evicted_blocks));
}

}  // namespace
}  // namespace sonarmap::engine
