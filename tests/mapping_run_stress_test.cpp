// engine::runMapping (the orchestration of `sonarmap map`, engine/mapping_run.cpp) with every callback
// it offers busy at once, for ThreadSanitizer (scripts/tsan.sh): the caller's thread reads images and
// fills the frame records while the Mapper's integration thread runs the callbacks on them — an
// incremental ESDF kept as `sonarmap map --esdf` keeps it, checkpoints copying the map, progress —
// and a watcher thread asks for the stop once enough frames are in. References, computed on one
// thread: each checkpoint is the batch integrator's map after the same number of frames, the result
// is its map after the frames the run integrated, and the ESDF is the one the same per-frame updates
// give on the batch integrator's maps. Core and engine only (no io), so the TSan build stays small.
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstring>
#include <functional>
#include <mutex>
#include <optional>
#include <thread>

#include "engine_fixtures.h"
#include "sonarmap/engine/mapping_run.h"
#include "sonarmap/esdf/esdf_map.h"
#include "sonarmap/integrate/multi_sensor.h"

namespace sonarmap::engine {
namespace {

// Frames with their images in memory, two sensors alternating along a straight track.
class MemorySource : public MappingSource {
 public:
  std::vector<SonarDescription> sonars{test::smallSonar("ahead"), test::smallSonar("side", 70.0)};
  PoseRecord record = test::straightTrack(0.0, 20.0, 0.05);
  std::vector<std::pair<SourceFrame, PolarImage>> frames;

  explicit MemorySource(int count) {
    std::mt19937 rng(17);
    for (int i = 0; i < count; ++i) {
      const std::size_t k = static_cast<std::size_t>(i % 2);
      frames.push_back({{0.5 + 0.25 * i, sonars[k].id, "img" + std::to_string(i)}, test::randomFrame(sonars[k], rng)});
    }
  }
  const std::vector<SonarDescription>& sensors() const override { return sonars; }
  const PoseRecord& poses() const override { return record; }
  std::size_t frameCount() const override { return frames.size(); }
  SourceFrame frame(std::size_t i) const override { return frames.at(i).first; }
  std::string name() const override { return "the memory source"; }
  std::string framesName() const override { return "memory frames"; }
  std::string where(std::size_t i) const override { return "memory frame #" + std::to_string(i); }
  PolarImage readImage(std::size_t i, const SonarDescription&) override {
    if (before_read) before_read(i);
    return frames.at(i).second;
  }
  std::function<void(std::size_t)> before_read;  // a slow reader (the disk, a bag)
};

// The ESDF of `sonarmap map --esdf` (app/cli/cmd_map.cpp, IncrementalEsdf): created on the first
// frame's map, then per frame the track segment and an update of the blocks the frame touched.
struct IncrementalEsdf {
  esdf::EsdfConfig config;
  std::optional<esdf::EsdfMap> field;
  std::optional<Vec3> last;
  void onFrame(const map::OccupancyMap& updated, const std::vector<map::Index3>& touched, const Vec3& p) {
    if (!field) field.emplace(updated, config);
    field->addTrackSegment(last.value_or(p), p);
    last = p;
    field->update(touched, p);
  }
};

// A copy of a map (OccupancyMap is move-only): the same config and every block's voxels.
map::OccupancyMap copyOf(const map::OccupancyMap& m) {
  map::OccupancyMap out(m.config());
  for (const auto& [index, block] : m.layer().blocks()) out.layer().allocateBlock(index).voxels() = block->voxels();
  return out;
}

bool sameField(const esdf::EsdfMap& a, const esdf::EsdfMap& b, std::string& why) {
  if (a.layer().blockCount() != b.layer().blockCount()) {
    why = "block counts " + std::to_string(a.layer().blockCount()) + " vs " + std::to_string(b.layer().blockCount());
    return false;
  }
  const int n = a.layer().blockSize();
  for (const auto& [bi, block] : a.layer().blocks()) {
    if (!b.layer().findBlock(bi)) {
      why = "a block missing";
      return false;
    }
    const map::Index3 o = a.layer().blockOrigin(bi);
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          const map::Index3 v = o + map::Index3(x, y, z);
          if (a.distance(v) != b.distance(v)) {
            why = "distances differ at a voxel";
            return false;
          }
        }
  }
  return true;
}

TEST(MappingRunStress, EsdfCheckpointsProgressAndAStopFromAnotherThread) {
  MemorySource source(16);
  MappingConfig config;
  config.map.voxel_size = 0.1;
  config.map.block_size = 8;
  config.esdf.max_distance = 1.0;  // small waves: the point is the interleaving

  IncrementalEsdf esdf;
  esdf.config = config.esdf;
  std::mutex checkpoints_mutex;
  std::vector<std::pair<std::size_t, map::OccupancyMap>> checkpoints;
  std::atomic<std::size_t> progressed{0};
  std::atomic<bool> stop{false};
  constexpr std::size_t kStopAfter = 9;

  MappingRunOptions options;
  options.checkpoint_every = 3;
  options.checkpoint = [&](const map::OccupancyMap& m, std::size_t frames) {
    const std::lock_guard lock(checkpoints_mutex);
    checkpoints.emplace_back(frames, copyOf(m));
  };
  options.on_frame = [&](const map::OccupancyMap& updated, const FrameRecord& frame, const Pose& world_from_robot) {
    esdf.onFrame(updated, frame.stats.touched_blocks, world_from_robot.position());
  };
  options.stop_requested = [&] { return stop.load(); };
  // Reads keep pace with the integration (a frame is read once all but two before it are in), and the
  // read after the stop point waits for the watcher's stop: so the stop lands mid-run, not after the
  // last frame was read (memory reads would all be done before the first frame is integrated).
  const auto wait_until = [](const auto& ready) {
    const auto give_up = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (!ready() && std::chrono::steady_clock::now() < give_up) std::this_thread::sleep_for(std::chrono::microseconds(200));
  };
  source.before_read = [&](std::size_t i) {
    wait_until([&] { return progressed.load() + 2 >= i; });
    if (i > kStopAfter + 1) wait_until([&] { return stop.load(); });
  };
  std::thread watcher([&] {
    while (progressed.load() < kStopAfter) std::this_thread::sleep_for(std::chrono::microseconds(200));
    stop.store(true);
  });
  const MappingResult r = runMapping(source, config, [&](std::size_t done, std::size_t) { progressed.store(done); }, options);
  watcher.join();

  EXPECT_TRUE(r.interrupted);
  const std::size_t n = r.frames.size();
  EXPECT_GE(n, kStopAfter);
  EXPECT_LT(n, source.frames.size());  // the stop came before the last frame was read
  EXPECT_EQ(progressed.load(), n);
  ASSERT_EQ(checkpoints.size(), n / 3);

  // The references, on this thread: the batch integrator frame by frame, its map at each checkpoint,
  // and the same ESDF updates on its maps.
  std::vector<integrate::SensorSetup> setups;
  for (const auto& sonar : source.sonars) setups.push_back({sonar, config.integratorFor(sonar.id)});
  integrate::MultiSensorIntegrator batch({config.fusion, config.map}, setups);
  IncrementalEsdf reference;
  reference.config = config.esdf;
  std::size_t next_checkpoint = 0;
  for (std::size_t i = 0; i < n; ++i) {
    const auto& [frame, image] = source.frames[i];
    EXPECT_EQ(r.frames[i].image, frame.image);
    const std::size_t k = frame.sensor == "ahead" ? 0u : 1u;
    const Pose pose = source.record.at(frame.time, config.navigation.max_pose_gap_s);
    const integrate::FrameStats stats = batch.integrate(k, pose, image);
    EXPECT_EQ(stats.touched_blocks, r.frames[i].stats.touched_blocks) << "frame " << i;
    reference.onFrame(batch.sharedMap(), stats.touched_blocks, pose.position());
    if ((i + 1) % 3 == 0) {
      ASSERT_LT(next_checkpoint, checkpoints.size());
      EXPECT_EQ(checkpoints[next_checkpoint].first, i + 1);
      std::string why;
      EXPECT_TRUE(test::sameMap(checkpoints[next_checkpoint].second, batch.fusedMap(), &why)) << "checkpoint " << i + 1 << ": " << why;
      ++next_checkpoint;
    }
  }
  std::string why;
  EXPECT_TRUE(test::sameMap(r.map, batch.fusedMap(), &why)) << why;
  ASSERT_TRUE(esdf.field && reference.field);
  esdf.field->rebind(r.map);  // the live map was the mapper's; the result holds its copy
  EXPECT_GT(esdf.field->layer().blockCount(), 10u);
  EXPECT_TRUE(sameField(*esdf.field, *reference.field, why)) << why;
}

}  // namespace
}  // namespace sonarmap::engine
