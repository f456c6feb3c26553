// engine::runMapping (the orchestration of `sonarmap map`) on a source held in memory, so no file is
// read: its map is bit-identical to the batch MultiSensorIntegrator fed the same frames in order (both
// fusion modes, and under a memory bound whose evicted blocks come back), its records and track follow
// the frames, and its errors name the frame the source describes.
#include <gtest/gtest.h>

#include <atomic>
#include <stdexcept>

#include "engine_fixtures.h"
#include "sonarmap/engine/mapping_run.h"
#include "sonarmap/integrate/multi_sensor.h"

namespace sonarmap::engine {
namespace {

// Frames with their images in memory; where(i) and readImage are what a dataset would say and read.
class MemorySource : public MappingSource {
 public:
  std::vector<SonarDescription> sonars;
  PoseRecord record;
  struct Frame {
    SourceFrame frame;
    PolarImage image;
  };
  std::vector<Frame> frames;
  std::size_t reads = 0;
  std::size_t unreadable = static_cast<std::size_t>(-1);  // this frame's image cannot be read

  const std::vector<SonarDescription>& sensors() const override { return sonars; }
  const PoseRecord& poses() const override { return record; }
  std::size_t frameCount() const override { return frames.size(); }
  SourceFrame frame(std::size_t i) const override { return frames.at(i).frame; }
  std::string name() const override { return "the memory source"; }
  std::string framesName() const override { return "memory frames"; }
  std::string where(std::size_t i) const override { return "memory frame #" + std::to_string(i); }
  PolarImage readImage(std::size_t i, const SonarDescription& sonar) override {
    ++reads;
    if (i == unreadable) throw std::runtime_error(frames[i].frame.image + ": unreadable (" + where(i) + ")");
    EXPECT_EQ(sonar.id, frames[i].frame.sensor);
    return frames.at(i).image;
  }
};

// Two sensors (ahead, to the side) at alternating times along a track that goes out and comes back,
// so a memory bound evicts blocks and reloads them on the way back.
MemorySource outAndBack(int count) {
  MemorySource s;
  s.sonars = {test::smallSonar("ahead"), test::smallSonar("side", 70.0)};
  std::vector<TimedPose> poses;
  for (int i = 0; i <= 300; ++i) {
    const double t = 0.1 * i;
    poses.push_back({t, Pose::FromRollPitchYaw(Vec3(t <= 15.0 ? t : 30.0 - t, 0, 2), {0, 0, 0})});
  }
  s.record = PoseRecord(poses);
  std::mt19937 rng(5);
  for (int i = 0; i < count; ++i) {
    const std::size_t k = static_cast<std::size_t>(i % 2);
    s.frames.push_back({{1.0 + 0.5 * i, s.sonars[k].id, "img" + std::to_string(i)}, test::randomFrame(s.sonars[k], rng)});
  }
  return s;
}

MappingConfig smallConfig(integrate::FusionMode fusion) {
  MappingConfig c;
  c.map.voxel_size = 0.1;
  c.map.block_size = 8;
  c.fusion = fusion;
  return c;
}

// The reference: MultiSensorIntegrator, frame by frame in the source's order.
map::OccupancyMap batchMap(const MemorySource& s, const MappingConfig& config) {
  std::vector<integrate::SensorSetup> setups;
  for (const auto& sonar : s.sonars) setups.push_back({sonar, config.integratorFor(sonar.id)});
  integrate::MultiSensorIntegrator batch({config.fusion, config.map}, setups);
  for (const auto& f : s.frames) {
    const std::size_t k = f.frame.sensor == "ahead" ? 0 : 1;
    batch.integrate(k, s.record.at(f.frame.time + config.navigation.clock_offset_s, config.navigation.max_pose_gap_s), f.image);
  }
  return batch.fusedMap();
}

// Counts what the memory bound sends to the store.
class CountingStore : public MemoryBlockStore {
 public:
  std::atomic<std::size_t> saves{0}, loads{0};
  void save(std::size_t layer, const map::Index3& index, const std::vector<map::OccupancyVoxel>& voxels) override {
    ++saves;
    MemoryBlockStore::save(layer, index, voxels);
  }
  bool load(std::size_t layer, const map::Index3& index, std::vector<map::OccupancyVoxel>& voxels) override {
    ++loads;
    return MemoryBlockStore::load(layer, index, voxels);
  }
};

TEST(MappingRun, MapIsBitIdenticalToTheBatchIntegratorInBothFusionModes) {
  for (const auto fusion : {integrate::FusionMode::kSharedMap, integrate::FusionMode::kPerSensorLayers}) {
    MemorySource source = outAndBack(24);
    MappingConfig config = smallConfig(fusion);
    config.navigation.clock_offset_s = 0.05;
    std::size_t last_done = 0;
    const MappingResult r = runMapping(source, config, [&](std::size_t done, std::size_t total) {
      EXPECT_EQ(done, last_done + 1);
      EXPECT_EQ(total, 24u);
      last_done = done;
    });
    std::string why;
    EXPECT_TRUE(test::sameMap(r.map, batchMap(source, config), &why)) << why;
    EXPECT_GT(r.map.layer().blockCount(), 10u);
    EXPECT_EQ(last_done, 24u);
    EXPECT_EQ(source.reads, 24u);
    EXPECT_FALSE(r.interrupted);
    ASSERT_EQ(r.frames.size(), 24u);
    for (std::size_t i = 0; i < r.frames.size(); ++i) {
      EXPECT_EQ(r.frames[i].time, source.frames[i].frame.time);
      EXPECT_EQ(r.frames[i].image, source.frames[i].frame.image);
      EXPECT_GT(r.frames[i].stats.voxels_updated, 0u);
    }
    // The track: the vehicle position at each frame's navigation time (every frame moves it here).
    ASSERT_EQ(r.track.size(), 24u);
    EXPECT_EQ(r.track[3], source.record.at(source.frames[3].frame.time + 0.05, config.navigation.max_pose_gap_s).position());
  }
}

TEST(MappingRun, MemoryBoundEvictsAndTheResultHoldsEveryBlock) {
  MemorySource source = outAndBack(56);
  MappingConfig config = smallConfig(integrate::FusionMode::kSharedMap);
  const map::OccupancyMap reference = batchMap(source, config);
  config.mapper.max_block_distance_from_vehicle_m = 6.0;
  CountingStore store;
  MappingRunOptions options;
  options.block_store = &store;
  std::string why;
  EXPECT_TRUE(test::sameMap(runMapping(source, config, {}, options).map, reference, &why)) << why;
  EXPECT_GT(store.saves.load(), 50u);  // the bound did evict
  EXPECT_GT(store.loads.load(), 0u);   // and blocks came back on the way home
  // Without a store of the caller's, the run keeps the evicted blocks in memory: the same map.
  EXPECT_TRUE(test::sameMap(runMapping(source, config).map, reference, &why)) << why;
}

TEST(MappingRun, ErrorsNameTheFrameAndAStopKeepsWhatWasIntegrated) {
  const MappingConfig config = smallConfig(integrate::FusionMode::kSharedMap);
  {  // a frame after the pose record
    MemorySource source = outAndBack(6);
    source.frames[4].frame.time = 500.0;
    source.frames.resize(5);
    try {
      runMapping(source, config);
      FAIL() << "a frame without a pose was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("memory frame #4: no vehicle pose at navigation time 500"), std::string::npos) << e.what();
    }
  }
  {  // an image the source cannot read
    MemorySource source = outAndBack(6);
    source.unreadable = 2;
    try {
      runMapping(source, config);
      FAIL() << "an unreadable image was accepted";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("img2: unreadable (memory frame #2)"), std::string::npos) << e.what();
    }
  }
  {  // an override for a sensor the source lacks, refused before any image is read
    MemorySource source = outAndBack(6);
    MappingConfig typo = config;
    typo.sensors["aheda"] = typo.integrator;
    try {
      runMapping(source, typo);
      FAIL() << "an override of an unknown sensor was accepted";
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("config sensors.aheda: the memory source has no sensor 'aheda'"), std::string::npos) << e.what();
    }
    EXPECT_EQ(source.reads, 0u);
  }
  {  // a stop after three frames: those three are integrated, the rest never read
    MemorySource source = outAndBack(8);
    MappingRunOptions options;
    options.stop_requested = [&] { return source.reads == 3; };
    const MappingResult r = runMapping(source, config, {}, options);
    EXPECT_TRUE(r.interrupted);
    EXPECT_EQ(r.frames.size(), 3u);
    MemorySource first3 = outAndBack(8);
    first3.frames.resize(3);
    std::string why;
    EXPECT_TRUE(test::sameMap(r.map, batchMap(first3, config), &why)) << why;
  }
}

}  // namespace
}  // namespace sonarmap::engine
