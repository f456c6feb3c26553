// The streaming Mapper (engine/mapper.h) against plain references: the batch MultiSensorIntegrator fed
// in the same order (bit-identical maps), brute-force change sets, a brute-force ray/box raycast, and
// counted drops in constructed situations (missing poses, overload, gaps).
#include <gtest/gtest.h>

#include <algorithm>
#include <condition_variable>
#include <limits>
#include <map>
#include <mutex>
#include <set>
#include <tuple>

#include "engine_fixtures.h"
#include "sonarmap/engine/mapper.h"
#include "sonarmap/geometry/ray_box.h"
#include "sonarmap/integrate/multi_sensor.h"
#include "sonarmap/map/raycast.h"

namespace sonarmap::engine {
namespace {

using test::kDeg;

struct Stream {
  std::vector<SonarDescription> sensors;
  PoseRecord poses;
  struct Frame {
    size_t sensor;
    double time;
    PolarImage image;
  };
  std::vector<Frame> frames;
};

// Two sensors (one looking ahead, one to the side) at alternating times inside the pose record.
Stream twoSensorStream(int frames, unsigned seed = 7) {
  Stream s;
  s.sensors = {test::smallSonar("ahead"), test::smallSonar("side", 70.0)};
  s.poses = test::straightTrack(0.0, 0.25 * frames + 2.0, 0.1);
  std::mt19937 rng(seed);
  for (int i = 0; i < frames; ++i) {
    const size_t sensor = static_cast<size_t>(i % 2);
    s.frames.push_back({sensor, 0.5 + 0.25 * i, test::randomFrame(s.sensors[sensor], rng)});
  }
  return s;
}

MappingConfig smallConfig(integrate::FusionMode fusion = integrate::FusionMode::kSharedMap) {
  MappingConfig c;
  c.map.voxel_size = 0.1;
  c.map.block_size = 8;
  c.fusion = fusion;
  c.mapper.overload = OverloadPolicy::kBlock;
  c.mapper.pose_history_s = 0.0;
  return c;
}

// The batch path: MultiSensorIntegrator, frame by frame in order.
map::OccupancyMap batchMap(const Stream& s, const MappingConfig& config) {
  std::vector<integrate::SensorSetup> setups;
  for (const auto& sonar : s.sensors) setups.push_back({sonar, config.integratorFor(sonar.id)});
  integrate::MultiSensorIntegrator batch({config.fusion, config.map}, setups);
  for (const auto& f : s.frames)
    batch.integrate(f.sensor, s.poses.at(f.time + config.navigation.clock_offset_s, config.navigation.max_pose_gap_s), f.image);
  return batch.fusedMap();
}

void pushAll(Mapper& mapper, const Stream& s) {
  for (const auto& p : s.poses.samples()) mapper.pushPose(p.time, p.pose);
  for (const auto& f : s.frames) mapper.pushFrame(f.sensor, f.time, f.image);
}

TEST(PoseRecordAppend, AppendsInOrderAndRejectsOthersUnchanged) {
  PoseRecord r;
  r.append({1.0, Pose::Identity()});
  r.append({2.0, Pose(Vec3(1, 0, 0), Quat::Identity())});
  EXPECT_THROW(r.append({2.0, Pose::Identity()}), std::invalid_argument);
  EXPECT_THROW(r.append({1.5, Pose::Identity()}), std::invalid_argument);
  EXPECT_THROW(r.append({std::numeric_limits<double>::quiet_NaN(), Pose::Identity()}), std::invalid_argument);
  ASSERT_EQ(r.samples().size(), 2u);
  EXPECT_DOUBLE_EQ(r.at(1.5, 2.0).position().x(), 0.5);
}

TEST(PoseRecordAppend, EraseBeforeKeepsEveryLookupAtOrAfterTheTime) {
  const PoseRecord full = test::straightTrack(0.0, 10.0, 0.1);
  const double end = full.endTime();
  for (double cut : {0.0, 3.05, 3.1, 9.95, end}) {
    PoseRecord r = full;
    r.eraseBefore(cut);
    EXPECT_LE(r.samples().front().time, cut);
    if (cut > 0.2) {
      EXPECT_LT(r.samples().size(), full.samples().size());
    }
    for (double t = cut; t <= end; t += 0.037) {
      const Pose a = full.at(t, 1.0), b = r.at(t, 1.0);
      EXPECT_EQ(a.position(), b.position()) << "cut " << cut << " t " << t;
      EXPECT_EQ(a.rotation().coeffs(), b.rotation().coeffs());
    }
  }
}

TEST(IntegratorSplit, ApplyOfPrepareIsIntegrateAndReportsExactlyTheChangedBlocks) {
  const Stream s = twoSensorStream(12);
  for (bool attribution : {false, true}) {
    integrate::TensorIntegratorConfig c;
    c.elevation_attribution.enabled = attribution;
    const integrate::TensorIntegrator integrator(c);
    map::OccupancyMap whole(smallConfig().map), split(smallConfig().map);
    for (const auto& f : s.frames) {
      const SonarDescription& sonar = s.sensors[f.sensor];
      const Pose pose = s.poses.at(f.time, 1.0) * sonar.mounting;
      // Brute force: which blocks' bytes change, from a copy of the map before the frame.
      std::map<std::tuple<std::int64_t, std::int64_t, std::int64_t>, std::vector<map::OccupancyVoxel>> before;
      for (const auto& [b, block] : split.layer().blocks()) before[{b.x(), b.y(), b.z()}] = block->voxels();
      integrator.integrate(whole, sonar, pose, f.image);
      const std::vector<map::Index3> touched = integrator.apply(split, sonar, pose, integrator.prepare(sonar, f.image)).touched_blocks;
      std::set<std::tuple<std::int64_t, std::int64_t, std::int64_t>> expected, reported;
      for (const auto& [b, block] : split.layer().blocks()) {
        const auto it = before.find({b.x(), b.y(), b.z()});
        if (it == before.end() ||
            std::memcmp(it->second.data(), block->data(), block->voxels().size() * sizeof(map::OccupancyVoxel)) != 0)
          expected.insert({b.x(), b.y(), b.z()});
      }
      for (const auto& b : touched) reported.insert({b.x(), b.y(), b.z()});
      EXPECT_EQ(reported.size(), touched.size()) << "a block reported twice";
      EXPECT_EQ(reported, expected);
    }
    std::string why;
    EXPECT_TRUE(test::sameMap(whole, split, &why)) << why;
  }
}

TEST(Raycast, FirstOccupiedVoxelMatchesBruteForceRayBoxIntersection) {
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> cell(-12, 12);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  const double voxel = 0.25;
  std::set<std::tuple<std::int64_t, std::int64_t, std::int64_t>> occupied;
  for (int i = 0; i < 300; ++i) occupied.insert({cell(rng), cell(rng), cell(rng)});
  int hits = 0;
  for (int ray = 0; ray < 400; ++ray) {
    const Vec3 origin(u(rng), u(rng), u(rng));
    const Vec3 dir = Vec3(u(rng), u(rng), u(rng)).normalized();
    const double range = 4.0;
    const map::RaycastHit hit = map::raycastVoxels(voxel, origin, dir, range, [&](const map::Index3& v) {
      return occupied.count({v.x(), v.y(), v.z()}) > 0;
    });
    double best = std::numeric_limits<double>::infinity();
    std::tuple<std::int64_t, std::int64_t, std::int64_t> best_voxel{};
    for (const auto& c : occupied) {
      const Vec3 lo = Vec3(static_cast<double>(std::get<0>(c)), static_cast<double>(std::get<1>(c)),
                           static_cast<double>(std::get<2>(c))) * voxel;
      const auto entry = rayBoxEntry(origin, dir, lo, lo + Vec3::Constant(voxel));
      const double t = entry ? entry->t : std::numeric_limits<double>::infinity();
      if (t < best) {
        best = t;
        best_voxel = c;
      }
    }
    ASSERT_EQ(hit.hit, best <= range) << "ray " << ray;
    if (!hit.hit) continue;
    ++hits;
    EXPECT_EQ(std::tuple(hit.voxel.x(), hit.voxel.y(), hit.voxel.z()), best_voxel) << "ray " << ray;
    EXPECT_NEAR(hit.distance, best, 1e-9) << "ray " << ray;
  }
  EXPECT_GT(hits, 50);  // the scene is dense enough that the comparison covers many hits
  EXPECT_THROW(map::raycastVoxels(voxel, Vec3::Zero(), Vec3::Zero(), 1.0, [](const map::Index3&) { return true; }),
               std::invalid_argument);
}

TEST(Mapper, BlockingModeIsBitIdenticalToTheBatchIntegratorInBothFusionModes) {
  const Stream s = twoSensorStream(30);
  for (auto fusion : {integrate::FusionMode::kSharedMap, integrate::FusionMode::kPerSensorLayers}) {
    for (bool attribution : {false, true}) {  // attribution reads the map: order matters
      MappingConfig c = smallConfig(fusion);
      c.integrator.elevation_attribution.enabled = attribution;
      c.mapper.queue_capacity = 2;  // the pusher blocks: preparation and application overlap
      c.navigation.clock_offset_s = 0.3;
      const map::OccupancyMap expected = batchMap(s, c);
      Mapper mapper(c, s.sensors);
      pushAll(mapper, s);
      mapper.finish();
      const MapperStats st = mapper.stats();
      for (const auto& ss : st.sensors) {
        EXPECT_EQ(ss.applied, ss.pushed);
        EXPECT_EQ(ss.dropped_overload + ss.dropped_pose_timeout + ss.dropped_no_pose + ss.rejected, 0u);
      }
      std::string why;
      EXPECT_GT(expected.countObserved(), 1000u);
      EXPECT_TRUE(test::sameMap(mapper.snapshot(), expected, &why)) << toString(fusion) << " attribution " << attribution << ": " << why;
      // Point queries agree with the batch map.
      for (const auto& [b, block] : expected.layer().blocks()) {
        const Vec3 p = expected.layer().voxelCentre(expected.layer().blockOrigin(b));
        EXPECT_EQ(mapper.probability(p), expected.probability(p));
        EXPECT_EQ(mapper.classify(p), expected.classify(p));
      }
      // takeMap() gives the same map (moved out of a shared map, which the mapper then no longer
      // holds; a fused copy of per-sensor layers, which stay).
      const map::OccupancyMap taken = mapper.takeMap();
      EXPECT_TRUE(test::sameMap(taken, expected, &why)) << toString(fusion) << " takeMap: " << why;
      EXPECT_EQ(taken.layer().blockCount(), expected.layer().blockCount());
      EXPECT_EQ(mapper.snapshot().layer().blockCount(),
                fusion == integrate::FusionMode::kSharedMap ? 0u : expected.layer().blockCount());
    }
  }
}

TEST(Mapper, FramesWaitForTheirPosesInAnyInterleaving) {
  const Stream s = twoSensorStream(20);
  MappingConfig c = smallConfig();
  c.mapper.queue_capacity = 64;
  c.mapper.max_pose_wait_s = 100.0;
  const map::OccupancyMap expected = batchMap(s, c);
  Mapper mapper(c, s.sensors);
  // Frames first (nothing can be applied), then the poses one by one.
  for (const auto& f : s.frames) mapper.pushFrame(f.sensor, f.time, f.image);
  mapper.waitIdle();
  EXPECT_EQ(mapper.stats().sensors[0].applied + mapper.stats().sensors[1].applied, 0u);
  EXPECT_EQ(mapper.stats().sensors[0].queued + mapper.stats().sensors[1].queued, s.frames.size());
  for (const auto& p : s.poses.samples()) mapper.pushPose(p.time, p.pose);
  mapper.finish();
  EXPECT_EQ(mapper.stats().sensors[0].applied + mapper.stats().sensors[1].applied, s.frames.size());
  std::string why;
  EXPECT_TRUE(test::sameMap(mapper.snapshot(), expected, &why)) << why;
}

TEST(Mapper, ClockOffsetPicksThePoseAtNavigationTime) {
  const Stream s = twoSensorStream(6);
  MappingConfig c = smallConfig();
  c.navigation.clock_offset_s = 0.45;
  Mapper mapper(c, s.sensors);
  std::mutex m;
  std::vector<FrameUpdate> updates;
  mapper.setFrameCallback([&](const FrameUpdate& u) {
    const std::lock_guard lock(m);
    updates.push_back(u);
  });
  pushAll(mapper, s);
  mapper.finish();
  ASSERT_EQ(updates.size(), s.frames.size());
  for (const auto& u : updates) {
    const Pose want = s.poses.at(u.time + 0.45, c.navigation.max_pose_gap_s);
    EXPECT_EQ(u.world_from_robot.position(), want.position());
    EXPECT_EQ(u.world_from_robot.rotation().coeffs(), want.rotation().coeffs());
  }
}

TEST(Mapper, CountsFramesThatCanNeverOrDoNotInTimeGetAPose) {
  const SonarDescription sonar = test::smallSonar("s");
  std::mt19937 rng(1);
  MappingConfig c = smallConfig();
  c.mapper.overload = OverloadPolicy::kDropOldest;
  c.mapper.queue_capacity = 16;
  c.mapper.max_pose_wait_s = 1.0;
  c.navigation.max_pose_gap_s = 0.5;
  Mapper mapper(c, {sonar});
  mapper.pushPose(10.0, Pose::Identity());
  mapper.pushPose(10.2, Pose::Identity());
  mapper.pushFrame("s", 9.0, test::randomFrame(sonar, rng));   // before the first pose: never
  mapper.pushFrame("s", 10.1, test::randomFrame(sonar, rng));  // bracketed: applied
  mapper.pushPose(11.0, Pose::Identity());                     // a 0.8 s gap
  mapper.pushFrame("s", 10.5, test::randomFrame(sonar, rng));  // in the gap: never
  mapper.pushFrame("s", 11.5, test::randomFrame(sonar, rng));  // waits for a pose after 11.5 s …
  mapper.waitIdle();
  EXPECT_EQ(mapper.stats().sensors[0].queued, 1u);
  mapper.pushFrame("s", 12.6, test::randomFrame(sonar, rng));  // … until the stream is 1 s past it
  mapper.waitIdle();
  MapperStats st = mapper.stats();
  EXPECT_EQ(st.sensors[0].applied, 1u);
  EXPECT_EQ(st.sensors[0].dropped_no_pose, 2u);
  EXPECT_EQ(st.sensors[0].dropped_pose_timeout, 1u);
  EXPECT_EQ(st.sensors[0].queued, 1u);
  mapper.finish();  // end of stream: the frame at 12.6 s never gets its pose
  st = mapper.stats();
  EXPECT_EQ(st.sensors[0].dropped_pose_timeout, 2u);
  EXPECT_EQ(st.sensors[0].queued, 0u);
  EXPECT_EQ(st.sensors[0].pushed, 5u);
}

TEST(Mapper, OverloadDropsTheOldestAndCountsIt) {
  const SonarDescription sonar = test::smallSonar("s");
  std::mt19937 rng(2);
  MappingConfig c = smallConfig();
  c.mapper.overload = OverloadPolicy::kDropOldest;
  c.mapper.queue_capacity = 3;
  c.mapper.max_pose_wait_s = 100.0;
  c.navigation.max_pose_gap_s = 100.0;
  Mapper mapper(c, {sonar});
  std::mutex m;
  std::vector<double> applied;
  mapper.setFrameCallback([&](const FrameUpdate& u) {
    const std::lock_guard lock(m);
    applied.push_back(u.time);
  });
  for (int i = 0; i < 10; ++i) mapper.pushFrame("s", 1.0 + i, test::randomFrame(sonar, rng));  // no poses yet
  EXPECT_LE(mapper.stats().sensors[0].queued, 3u);
  EXPECT_EQ(mapper.stats().sensors[0].dropped_overload, 7u);
  mapper.pushPose(0.0, Pose::Identity());
  mapper.pushPose(20.0, Pose(Vec3(10, 0, 0), Quat::Identity()));
  mapper.finish();
  EXPECT_EQ(applied, (std::vector<double>{8.0, 9.0, 10.0}));  // the three newest survive
}

TEST(Mapper, RejectsBadInputAndCountsIt) {
  const SonarDescription sonar = test::smallSonar("s");
  std::mt19937 rng(2);
  Mapper mapper(smallConfig(), {sonar});
  EXPECT_THROW(mapper.pushFrame("nope", 1.0, test::randomFrame(sonar, rng)), std::invalid_argument);
  EXPECT_THROW(mapper.pushFrame("s", 1.0, PolarImage(3, 3)), std::invalid_argument);
  mapper.pushFrame("s", 1.0, test::randomFrame(sonar, rng));
  EXPECT_THROW(mapper.pushFrame("s", 1.0, test::randomFrame(sonar, rng)), std::invalid_argument);  // not after
  EXPECT_THROW(mapper.pushFrame("s", std::numeric_limits<double>::infinity(), test::randomFrame(sonar, rng)),
               std::invalid_argument);
  mapper.pushPose(1.0, Pose::Identity());
  EXPECT_THROW(mapper.pushPose(0.5, Pose::Identity()), std::invalid_argument);
  EXPECT_THROW(mapper.pushPose(2.0, Vec3::Zero(), Quat(2, 0, 0, 0)), std::invalid_argument);
  EXPECT_THROW(mapper.pushPose(2.0, Vec3(std::numeric_limits<double>::quiet_NaN(), 0, 0), Quat::Identity()),
               std::invalid_argument);
  mapper.pushPose(2.0, Vec3::Zero(), Quat(1.0005, 0, 0, 0));  // within tolerance
  const MapperStats st = mapper.stats();
  EXPECT_EQ(st.sensors[0].rejected, 3u);
  EXPECT_EQ(st.poses_rejected, 3u);
  EXPECT_EQ(st.poses, 2u);
}

TEST(Mapper, ChangeNotificationsNameExactlyTheBlocksEachFrameChanged) {
  const Stream s = twoSensorStream(10);
  MappingConfig c = smallConfig();
  Mapper mapper(c, s.sensors);
  std::vector<std::vector<map::Index3>> reported;
  std::mutex m;
  mapper.setFrameCallback([&](const FrameUpdate& u) {
    const std::lock_guard lock(m);
    reported.push_back(u.changed_blocks);
  });
  for (const auto& p : s.poses.samples()) mapper.pushPose(p.time, p.pose);
  map::OccupancyMap before = mapper.snapshot();
  std::set<std::tuple<std::int64_t, std::int64_t, std::int64_t>> all_changed;
  for (size_t i = 0; i < s.frames.size(); ++i) {
    mapper.pushFrame(s.frames[i].sensor, s.frames[i].time, s.frames[i].image);
    mapper.waitIdle();
    map::OccupancyMap after = mapper.snapshot();
    std::set<std::tuple<std::int64_t, std::int64_t, std::int64_t>> expected, got;
    for (const auto& [b, block] : after.layer().blocks()) {
      const auto* old = before.layer().findBlock(b);
      if (!old || std::memcmp(old->data(), block->data(), block->voxels().size() * sizeof(map::OccupancyVoxel)) != 0)
        expected.insert({b.x(), b.y(), b.z()});
    }
    {
      const std::lock_guard lock(m);
      ASSERT_EQ(reported.size(), i + 1);
      for (const auto& b : reported[i]) got.insert({b.x(), b.y(), b.z()});
    }
    EXPECT_FALSE(expected.empty());
    EXPECT_EQ(got, expected) << "frame " << i;
    all_changed.insert(expected.begin(), expected.end());
    before = std::move(after);
  }
  std::set<std::tuple<std::int64_t, std::int64_t, std::int64_t>> taken;
  for (const auto& b : mapper.takeChangedBlocks()) taken.insert({b.x(), b.y(), b.z()});
  EXPECT_EQ(taken, all_changed);
  EXPECT_TRUE(mapper.takeChangedBlocks().empty());
}

TEST(Mapper, RegionAndBlockSnapshotsHoldExactlyTheBlocksAsked) {
  const Stream s = twoSensorStream(16);
  const MappingConfig c = smallConfig(integrate::FusionMode::kPerSensorLayers);
  Mapper mapper(c, s.sensors);
  pushAll(mapper, s);
  mapper.finish();
  const map::OccupancyMap all = mapper.snapshot();
  for (const AlignedBox& region : {AlignedBox(Vec3(1, -1, -1), Vec3(3, 1, 2)), AlignedBox(Vec3(-100, -100, -100), Vec3(100, 100, 100))}) {
    const map::OccupancyMap part = mapper.snapshot(region);
    const auto& l = all.layer();
    const map::Index3 lo = l.pointToBlock(region.min), hi = l.pointToBlock(region.max);
    size_t expected = 0;
    for (const auto& [b, block] : l.blocks()) {
      const bool inside = (b.array() >= lo.array()).all() && (b.array() <= hi.array()).all();
      expected += inside;
      const auto* got = part.layer().findBlock(b);
      ASSERT_EQ(got != nullptr, inside);
      if (got) {
        EXPECT_EQ(std::memcmp(got->data(), block->data(), block->voxels().size() * sizeof(map::OccupancyVoxel)), 0);
      }
    }
    EXPECT_EQ(part.layer().blockCount(), expected);
  }
  std::vector<map::Index3> some;
  for (const auto& [b, block] : all.layer().blocks())
    if (some.size() < 5) some.push_back(b);
  EXPECT_EQ(mapper.snapshotBlocks(some).layer().blockCount(), some.size());
}

TEST(Mapper, MemoryBoundEvictsFarBlocksAndTheStoreRoundTripRestoresThemExactly) {
  // Out along +x and back: blocks behind the vehicle are evicted to the store and reloaded on return.
  Stream s;
  s.sensors = {test::smallSonar("ahead"), test::smallSonar("back", 180.0)};
  std::vector<TimedPose> poses;
  for (int i = 0; i <= 400; ++i) {
    const double t = 0.1 * i;
    const double x = t <= 20.0 ? t : 40.0 - t;  // 1 m/s out for 20 s, then back
    poses.push_back({t, Pose::FromRollPitchYaw(Vec3(x, 0, 2), {0, 0, 0})});
  }
  s.poses = PoseRecord(poses);
  std::mt19937 rng(5);
  for (int i = 0; i < 76; ++i) {
    const size_t sensor = static_cast<size_t>(i % 2);
    s.frames.push_back({sensor, 1.0 + 0.5 * i, test::randomFrame(s.sensors[sensor], rng)});
  }
  MappingConfig c = smallConfig();
  const map::OccupancyMap expected = batchMap(s, c);
  c.mapper.max_block_distance_from_vehicle_m = 6.0;  // above the 4.5 m range
  MemoryBlockStore store;
  Mapper mapper(c, s.sensors, &store);
  std::mutex m;
  size_t max_resident = 0, evicted = 0, reloaded = 0;
  double worst_distance = 0.0;
  mapper.setFrameCallback([&](const FrameUpdate& u) {
    const map::OccupancyMap resident = mapper.snapshot(false);
    const std::lock_guard lock(m);
    max_resident = std::max(max_resident, resident.layer().blockCount());
    evicted += u.evicted_blocks.size();
    reloaded += u.reloaded_blocks.size();
    for (const auto& [b, block] : resident.layer().blocks()) {
      const Vec3 centre = (resident.layer().blockOrigin(b).cast<double>().array() + 4.0).matrix() * 0.1;
      worst_distance = std::max(worst_distance, (centre - u.world_from_robot.position()).norm());
    }
  });
  pushAll(mapper, s);
  mapper.finish();
  EXPECT_LE(worst_distance, 6.0);  // after each frame, nothing farther is in memory
  EXPECT_GT(evicted, 100u);
  EXPECT_GT(reloaded, 50u);
  EXPECT_LT(max_resident, expected.layer().blockCount());
  const MapperStats st = mapper.stats();
  EXPECT_EQ(st.stored_blocks, store.size());
  EXPECT_EQ(st.evicted_blocks, evicted);
  EXPECT_EQ(st.store_errors, 0u);
  std::string why;
  EXPECT_TRUE(test::sameMap(mapper.snapshot(true), expected, &why)) << why;
  EXPECT_TRUE(test::sameMap(mapper.takeMap(), expected, &why)) << "takeMap with blocks in the store: " << why;
  // Without a store the far blocks are simply forgotten: fewer blocks, and never more than the bound.
  Mapper forgetful(c, s.sensors);
  pushAll(forgetful, s);
  forgetful.finish();
  EXPECT_LT(forgetful.snapshot().layer().blockCount(), expected.layer().blockCount());
}

TEST(Mapper, ResetMapContinuesASavedMapAndClearEmptiesIt) {
  const Stream s = twoSensorStream(20);
  const MappingConfig c = smallConfig();
  const map::OccupancyMap expected = batchMap(s, c);
  Stream first = s, second = s;
  first.frames.resize(10);
  second.frames.erase(second.frames.begin(), second.frames.begin() + 10);
  map::OccupancyMap half;
  {
    Mapper a(c, s.sensors);
    pushAll(a, first);
    a.finish();
    half = a.snapshot();
  }
  Mapper b(c, s.sensors);
  b.resetMap(std::move(half));
  pushAll(b, second);
  b.finish();
  std::string why;
  EXPECT_TRUE(test::sameMap(b.snapshot(), expected, &why)) << why;
  b.clearMap();
  EXPECT_EQ(b.snapshot().layer().blockCount(), 0u);
  map::OccupancyMapConfig other = c.map;
  other.voxel_size = 0.2;
  EXPECT_THROW(b.resetMap(map::OccupancyMap(other)), std::invalid_argument);
  Mapper layers(smallConfig(integrate::FusionMode::kPerSensorLayers), s.sensors);
  EXPECT_THROW(layers.resetMap(map::OccupancyMap(c.map)), std::invalid_argument);
}

TEST(Mapper, RaycastFindsTheFirstOccupiedVoxelOfTheMap) {
  const Stream s = twoSensorStream(20);
  const MappingConfig c = smallConfig();
  Mapper mapper(c, s.sensors);
  pushAll(mapper, s);
  mapper.finish();
  const map::OccupancyMap m = mapper.snapshot();
  ASSERT_GT(m.countOccupied(), 0u);
  int hits = 0;
  for (double x = 0.5; x < 5.0; x += 0.5) {
    // Irrational-looking offsets: the reference cannot resolve a ray through a voxel edge exactly.
    const Vec3 origin(x + 0.0123, 0.0537, 2.0071), down(0.2137, 0.0311, -1.0);
    const map::RaycastHit hit = mapper.raycast(origin, down, 5.0);
    // Reference: sample the ray finely and take the first occupied voxel.
    map::Index3 first = map::Index3::Zero();
    bool found = false;
    for (double t = 0.0; t <= 5.0 && !found; t += 1e-4) {
      const Vec3 p = origin + down.normalized() * t;
      if (m.classify(p) == map::Occupancy::kOccupied) {
        first = m.layer().pointToVoxel(p);
        found = true;
      }
    }
    ASSERT_EQ(hit.hit, found) << "x " << x;
    if (found) {
      ++hits;
      EXPECT_EQ(hit.voxel, first) << "x " << x;
    }
  }
  EXPECT_GT(hits, 0);
}

}  // namespace
}  // namespace sonarmap::engine
