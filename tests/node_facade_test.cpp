// The occupancy server's map side (ros/node/mapper_facade.*: the Mapper, its incremental ESDF and the
// planner behind the node's ~esdf_slice and ~plan) in-process, without ROS or a roscore: it needs only
// the engine, so it also runs in the ThreadSanitizer build (scripts/tsan.sh). References on one thread:
// the batch integrator with the ESDF updated frame by frame as `sonarmap map --esdf` does, the batch
// ESDF (EsdfMap::rebuild) of the resident map, and the planner on those fields.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <optional>
#include <thread>

#include "engine_fixtures.h"
#include "mapper_facade.h"
#include "sonarmap/engine/mapping_config.h"
#include "sonarmap/esdf/esdf_map.h"
#include "sonarmap/integrate/multi_sensor.h"
#include "sonarmap/plan/planner.h"

namespace sonarmap::ros1 {
namespace {

engine::MappingConfig smallConfig() {
  engine::MappingConfig c;
  c.map.voxel_size = 0.1;
  c.map.block_size = 8;
  c.esdf.max_distance = 1.0;  // small waves: the tests are about the field's bookkeeping
  c.mapper.overload = engine::OverloadPolicy::kBlock;  // every frame applied (mapper_stress_test drops)
  return c;
}

struct Frame {
  double time;
  PolarImage image;
};

std::vector<Frame> frames(const SonarDescription& sonar, int count, double t0, double dt) {
  std::mt19937 rng(23);
  std::vector<Frame> out;
  for (int i = 0; i < count; ++i) out.push_back({t0 + dt * i, test::randomFrame(sonar, rng)});
  return out;
}

// `sonarmap map --esdf`'s field (app/cli/cmd_map.cpp): per frame the track segment, then an update of
// the blocks it touched, on the batch integrator's map.
struct SerialReference {
  integrate::MultiSensorIntegrator batch;
  std::optional<esdf::EsdfMap> field;
  std::optional<Vec3> last;
  SerialReference(const engine::MappingConfig& c, const SonarDescription& sonar)
      : batch({c.fusion, c.map}, {{sonar, c.integratorFor(sonar.id)}}) {}
  void add(const engine::MappingConfig& c, const Pose& pose, const PolarImage& image) {
    const integrate::FrameStats stats = batch.integrate(0, pose, image);
    if (!field) field.emplace(batch.sharedMap(), c.esdf);
    const Vec3 p = pose.position();
    field->addTrackSegment(last.value_or(p), p);
    last = p;
    field->update(stats.touched_blocks, p);
  }
};

// Every voxel of either field's blocks: the same distance where either is free space (> 0), the
// only values the planner uses (an obstacle block one field keeps and the other never allocated
// reads as unknown in both).
bool sameFreeSpace(const esdf::EsdfMap& a, const esdf::EsdfMap& b, std::string& why, std::size_t* free_voxels = nullptr) {
  std::size_t n_free = 0;
  for (const esdf::EsdfMap* f : {&a, &b}) {
    const auto& layer = f->layer();
    const int n = layer.blockSize();
    for (const auto& [bi, block] : layer.blocks()) {
      const map::Index3 o = layer.blockOrigin(bi);
      for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
          for (int x = 0; x < n; ++x) {
            const map::Index3 v = o + map::Index3(x, y, z);
            const double da = a.distance(v), db = b.distance(v);
            if ((da > 0 || db > 0) && da != db) {
              why = "voxel (" + std::to_string(v.x()) + ", " + std::to_string(v.y()) + ", " + std::to_string(v.z()) + "): " +
                    std::to_string(da) + " vs " + std::to_string(db);
              return false;
            }
            n_free += f == &a && da > 0;
          }
    }
  }
  if (free_voxels) *free_voxels = n_free;
  return true;
}

std::uint64_t applied(const MapperFacade& f) { return f.stats().sensors.at(0).applied; }

// ~plan holds only the ESDF: frames pushed while the field is held are applied at once (the old
// node waited for the plan), their ESDF updates wait and come in one update afterwards, and the field
// is then the one the per-frame updates give; a plan on it is the planner's on that field.
TEST(NodeFacade, HoldingTheEsdfDoesNotStopIntegrationAndTheFieldCatchesUp) {
  const engine::MappingConfig c = smallConfig();
  const SonarDescription sonar = test::smallSonar("ahead");
  MapperFacade facade(c, {sonar}, true);
  ASSERT_TRUE(facade.hasEsdf());
  const PoseRecord track = test::straightTrack(0.0, 6.0, 0.05);
  for (const auto& p : track.samples()) facade.pushPose(p.time, p.pose);
  const std::vector<Frame> fs = frames(sonar, 8, 0.5, 0.5);
  for (int i = 0; i < 4; ++i) facade.pushFrame(0, fs[i].time, fs[i].image);
  facade.waitIdle();
  ASSERT_EQ(applied(facade), 4u);

  std::uint64_t applied_while_held = 0;
  const bool held = facade.readEsdf([&](const esdf::EsdfMap&) {
    for (int i = 4; i < 8; ++i) facade.pushFrame(0, fs[i].time, fs[i].image);
    // Not a timing threshold: a node that waited for the field would never get here (60 s to fail).
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (applied(facade) < 8 && std::chrono::steady_clock::now() < give_up) std::this_thread::sleep_for(std::chrono::milliseconds(2));
    applied_while_held = applied(facade);
  });
  ASSERT_TRUE(held);
  EXPECT_EQ(applied_while_held, 8u);
  EXPECT_EQ(facade.stats().esdf_deferred_frames, 4u);

  SerialReference ref(c, sonar);
  for (const Frame& f : fs) ref.add(c, track.at(f.time, c.navigation.max_pose_gap_s), f.image);
  std::string why;
  std::size_t free_voxels = 0;
  ASSERT_TRUE(facade.readEsdf([&](const esdf::EsdfMap& field) {
    EXPECT_EQ(field.layer().blockCount(), ref.field->layer().blockCount());
    EXPECT_TRUE(sameFreeSpace(field, *ref.field, why, &free_voxels)) << why;
  }));
  EXPECT_GT(free_voxels, 1000u);

  // A plan along the track: the planner's on the reference field, waypoint for waypoint.
  const Vec3 start = track.at(fs[1].time, 1.0).position(), goal = track.at(fs[7].time, 1.0).position();
  plan::PlannerConfig pc;
  pc.radius = 0.3;
  pc.margin = 0.1;
  const plan::PlanResult expected = plan::planPath(*ref.field, start, goal, pc);
  ASSERT_TRUE(expected.success()) << expected.message;
  const PlanReply got = facade.plan(start, goal, pc.radius, pc.margin);
  ASSERT_TRUE(got.success) << got.message;
  EXPECT_EQ(got.path, expected.path);
  EXPECT_EQ(got.expanded, expected.expanded);
  // Endpoint checks read the occupancy (from the copy plan() takes): outside the map is refused.
  const PlanReply outside = facade.plan(start, Vec3(100, 0, 2), pc.radius, pc.margin);
  EXPECT_FALSE(outside.success);
  EXPECT_NE(outside.message.find("outside the map"), std::string::npos) << outside.message;
}

// The ESDF under mapper.max_block_distance_from_vehicle_m: its blocks stay near the vehicle (the
// Mapper's bound, plus the half bound the vehicle may travel between rebuilds, plus the sonar's
// reach and the track tube) on a drive ten times the bound, and its free space is the batch ESDF of
// the resident map and the kept track.
TEST(NodeFacade, EsdfStaysWithinTheMemoryBound) {
  engine::MappingConfig c = smallConfig();
  const double bound = 3.0;
  c.mapper.max_block_distance_from_vehicle_m = bound;
  const SonarDescription sonar = test::smallSonar("ahead");
  MapperFacade facade(c, {sonar}, true);
  const double speed = 1.0;
  const PoseRecord track = test::straightTrack(0.0, 32.0, 0.05, speed);
  for (const auto& p : track.samples()) facade.pushPose(p.time, p.pose);
  const std::vector<Frame> fs = frames(sonar, 60, 0.5, 0.5);  // 30 m
  const double block_diagonal = std::sqrt(3.0) * c.map.voxel_size * c.map.block_size;
  const double reach = 1.5 * bound + sonar.range_max + sonar.mounting.position().norm() + c.esdf.track_radius + c.esdf.max_distance +
                       block_diagonal;
  std::size_t max_blocks = 0, checks = 0;
  for (std::size_t i = 0; i < fs.size(); ++i) {
    facade.pushFrame(0, fs[i].time, fs[i].image);
    if (i % 10 != 9) continue;
    facade.waitIdle();
    const Vec3 vehicle = track.at(fs[i].time, 1.0).position();
    ASSERT_TRUE(facade.readEsdf([&](const esdf::EsdfMap& field) {
      const auto& layer = field.layer();
      max_blocks = std::max(max_blocks, layer.blockCount());
      for (const auto& [bi, block] : layer.blocks()) {
        const Vec3 centre = (layer.blockOrigin(bi).cast<double>() + Vec3::Constant(0.5 * layer.blockSize())) * layer.voxelSize();
        ASSERT_LE((centre - vehicle).norm(), reach) << "an ESDF block left behind at frame " << i;
      }
    }));
    ++checks;
  }
  facade.waitIdle();
  EXPECT_EQ(checks, 6u);
  const EngineStats s = facade.stats();
  EXPECT_EQ(s.sensors.at(0).applied, fs.size());
  // One rebuild per half bound of travel: the frames are 0.5 m apart along x (and the slow sway in y
  // only adds), so every third frame after the first, 19 times over the 29.5 m.
  EXPECT_EQ(s.esdf_recentres, 19u);
  // The field against the batch ESDF of what the Mapper kept and the track segments the field kept.
  const map::OccupancyMap resident = facade.snapshot(false);
  esdf::EsdfMap batch(resident, c.esdf);
  const std::vector<std::pair<Vec3, Vec3>> segments = facade.esdfTrackSegments();
  // The far track was forgotten: kept are the 0.5 m segments within the 3 m bound of the last rebuild
  // (at most 7, behind it) and the 2 added since.
  EXPECT_LE(segments.size(), 9u);
  EXPECT_GE(segments.size(), 6u);
  for (const auto& [a, b] : segments) batch.addTrackSegment(a, b);
  batch.rebuild();
  std::string why;
  std::size_t free_voxels = 0;
  ASSERT_TRUE(facade.readEsdf([&](const esdf::EsdfMap& field) { EXPECT_TRUE(sameFreeSpace(field, batch, why, &free_voxels)) << why; }));
  EXPECT_GT(free_voxels, 1000u);
  std::printf("bounded ESDF: at most %zu blocks on a %.0f m drive with a %.0f m bound, %llu rebuilds\n", max_blocks, speed * 30.0, bound,
              static_cast<unsigned long long>(s.esdf_recentres));
}

// For ThreadSanitizer: what the node's threads do at once — the subscriber pushing poses and frames
// (dropping on overload), the output thread publishing slices, planning and reading statistics and
// changed blocks, and the services clearing and reloading the map.
TEST(NodeFacadeStress, SlicesPlansStatsAndResetsDuringIntegration) {
  engine::MappingConfig c = smallConfig();
  // Blocking pushes: every frame is applied (TSan's slowdown would otherwise drop nearly all, and the
  // drop path is mapper_stress_test's), so the ESDF is updated, deferred and rebuilt during the run.
  c.mapper.queue_capacity = 2;
  c.mapper.max_pose_wait_s = 0.5;
  c.mapper.max_block_distance_from_vehicle_m = 1.0;  // 0.1 m per frame: a rebuild every 5 frames
  const SonarDescription sonar = test::smallSonar("ahead");
  MapperFacade facade(c, {sonar}, true);
  constexpr int kFrames = 16;
  const PoseRecord track = test::straightTrack(0.0, 0.1 * kFrames + 2.0, 0.05, 1.0);
  const std::vector<Frame> fs = frames(sonar, kFrames, 0.2, 0.1);
  std::atomic<bool> done{false};
  std::atomic<std::uint64_t> slices{0}, plans{0}, bad{0};

  std::thread poses([&] {
    for (const auto& p : track.samples()) facade.pushPose(p.time, p.pose);
  });
  std::thread producer([&] {
    for (const Frame& f : fs) {
      facade.pushFrame(0, f.time, f.image);
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  std::thread output([&] {
    while (!done.load()) {
      for (const SlicePoint& p : facade.esdfSlice(2.0))
        if (!std::isfinite(p.distance) || std::abs(p.distance) > c.esdf.max_distance + 1e-6) bad.fetch_add(1);
      slices.fetch_add(1);
      const auto t = facade.track();
      if (t.size() >= 2) {
        const PlanReply r = facade.plan(t.front(), t.back(), 0.3, 0.1);
        if (r.success && (r.path.empty() || r.path.front() != t.front() || r.path.back() != t.back())) bad.fetch_add(1);
        if (!r.success && r.message.empty()) bad.fetch_add(1);
        plans.fetch_add(1);
      }
      (void)facade.snapshotBlocks(facade.takeChangedBlocks());
      std::this_thread::sleep_for(std::chrono::microseconds(500));
    }
  });
  std::thread stats([&] {
    while (!done.load()) {
      const EngineStats s = facade.stats();
      if (s.sensors.at(0).queued > c.mapper.queue_capacity) bad.fetch_add(1);
      (void)facade.esdfTrackSegments();
      std::this_thread::sleep_for(std::chrono::microseconds(300));
    }
  });
  std::thread services([&] {
    while (applied(facade) < 5 && !done.load()) std::this_thread::yield();
    facade.clearMap();
    while (applied(facade) < 12 && !done.load()) std::this_thread::yield();
    facade.resetMap(facade.snapshot(true), facade.track());
  });

  poses.join();
  producer.join();
  facade.waitIdle();
  done.store(true);
  output.join();
  stats.join();
  services.join();

  const EngineStats s = facade.stats();
  const SensorQueueStats& q = s.sensors.at(0);
  EXPECT_EQ(q.pushed, static_cast<std::uint64_t>(kFrames));
  EXPECT_EQ(q.pushed, q.applied + q.dropped_overload + q.dropped_pose_timeout + q.dropped_no_pose + q.rejected + q.queued);
  EXPECT_EQ(q.applied, static_cast<std::uint64_t>(kFrames));
  EXPECT_GT(s.esdf_recentres, 0u);
  EXPECT_GT(slices.load(), 0u);
  EXPECT_EQ(bad.load(), 0u);
  std::printf("node facade stress: %llu applied, %llu slices, %llu plans, %llu ESDF updates deferred, %llu rebuilds\n",
              static_cast<unsigned long long>(q.applied), static_cast<unsigned long long>(slices.load()),
              static_cast<unsigned long long>(plans.load()), static_cast<unsigned long long>(s.esdf_deferred_frames),
              static_cast<unsigned long long>(s.esdf_recentres));
}

}  // namespace
}  // namespace sonarmap::ros1
