// The Mapper's block store on disk (io/block_store_directory.h): exact round trips, corrupt files named
// in errors, and the Mapper's memory bound through it restoring the unbounded map bit for bit.
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "engine_fixtures.h"
#include "sonarmap/engine/mapper.h"
#include "sonarmap/integrate/multi_sensor.h"
#include "sonarmap/io/block_store_directory.h"

namespace sonarmap {
namespace {

namespace fs = std::filesystem;

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("sonarmap_blocks_" + std::to_string(::getpid()) + "_" +
                                               ::testing::UnitTest::GetInstance()->current_test_info()->name());
  TempDir() { fs::remove_all(path); }
  ~TempDir() { fs::remove_all(path); }
};

std::vector<map::OccupancyVoxel> randomVoxels(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<float> l(-5.0f, 5.0f);
  std::vector<map::OccupancyVoxel> v(n);
  for (auto& x : v) x = {l(rng), static_cast<std::uint32_t>(rng())};
  v[0].log_odds = -0.0f;  // the bits, not just the value, must survive
  return v;
}

TEST(DirectoryBlockStore, RoundTripIsBitExactPerLayerAndIndex) {
  TempDir dir;
  io::DirectoryBlockStore store(dir.path.string());
  const map::Index3 a(-3, 0, 7), b(5, -100000000000, 2);
  const auto va = randomVoxels(512, 1), vb = randomVoxels(4096, 2);
  store.save(0, a, va);
  store.save(1, a, vb);
  store.save(0, b, vb);
  std::vector<map::OccupancyVoxel> got;
  for (const auto& [layer, index, want] : {std::tuple(0, a, &va), std::tuple(1, a, &vb), std::tuple(0, b, &vb)}) {
    ASSERT_TRUE(store.load(static_cast<size_t>(layer), index, got));
    ASSERT_EQ(got.size(), want->size());
    EXPECT_EQ(std::memcmp(got.data(), want->data(), got.size() * sizeof(map::OccupancyVoxel)), 0);
  }
  EXPECT_FALSE(store.load(1, b, got));
  store.erase(0, a);
  EXPECT_FALSE(store.load(0, a, got));
  for (const auto& e : fs::recursive_directory_iterator(dir.path))
    EXPECT_EQ(e.path().string().find(".tmp"), std::string::npos) << e.path();
}

TEST(DirectoryBlockStore, CorruptOrMisplacedFilesAreErrorsNamingTheFile) {
  TempDir dir;
  io::DirectoryBlockStore store(dir.path.string());
  const map::Index3 a(1, 2, 3);
  store.save(0, a, randomVoxels(64, 3));
  const std::string path = store.pathOf(0, a);
  std::vector<map::OccupancyVoxel> got;
  const auto expectError = [&](const std::string& what) {
    try {
      store.load(0, a, got);
      ADD_FAILURE() << "no error for " << what;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  };
  std::string bytes;
  {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream all;
    all << in.rdbuf();
    bytes = all.str();
  }
  const auto write = [&](const std::string& b) { std::ofstream(path, std::ios::binary | std::ios::trunc) << b; };
  for (size_t flip : {size_t{0}, size_t{9}, size_t{60}, bytes.size() - 1}) {
    std::string b = bytes;
    b[flip] = static_cast<char>(b[flip] ^ 0x10);
    write(b);
    expectError("a flipped byte at " + std::to_string(flip));
  }
  write(bytes.substr(0, bytes.size() - 9));
  expectError("a truncated file");
  write(bytes);
  fs::copy_file(path, store.pathOf(0, map::Index3(1, 2, 4)));
  try {
    store.load(0, map::Index3(1, 2, 4), got);
    ADD_FAILURE() << "a block file under another block's name was accepted";
  } catch (const std::runtime_error&) {
  }
  ASSERT_TRUE(store.load(0, a, got));
}

TEST(DirectoryBlockStore, MapperMemoryBoundThroughTheDiskRestoresTheUnboundedMap) {
  TempDir dir;
  const std::vector<SonarDescription> sensors = {test::smallSonar("ahead"), test::smallSonar("back", 180.0)};
  std::vector<TimedPose> poses;
  for (int i = 0; i <= 300; ++i) {
    const double t = 0.1 * i;
    poses.push_back({t, Pose::FromRollPitchYaw(Vec3(t <= 15.0 ? t : 30.0 - t, 0, 2), {0, 0, 0})});
  }
  const PoseRecord track(poses);
  engine::MappingConfig c;
  c.map.voxel_size = 0.1;
  c.map.block_size = 8;
  c.mapper.overload = engine::OverloadPolicy::kBlock;
  c.mapper.pose_history_s = 0.0;
  std::vector<integrate::SensorSetup> setups;
  for (const auto& s : sensors) setups.push_back({s, c.integrator});
  integrate::MultiSensorIntegrator batch({c.fusion, c.map}, setups);
  c.mapper.max_block_distance_from_vehicle_m = 6.0;
  io::DirectoryBlockStore store(dir.path.string());
  engine::Mapper mapper(c, sensors, &store);
  for (const auto& p : track.samples()) mapper.pushPose(p.time, p.pose);
  std::mt19937 rng(9);
  for (int i = 0; i < 56; ++i) {
    const size_t s = static_cast<size_t>(i % 2);
    const PolarImage image = test::randomFrame(sensors[s], rng);
    const double t = 1.0 + 0.5 * i;
    batch.integrate(s, track.at(t, 1.0), image);
    mapper.pushFrame(s, t, image);
  }
  mapper.finish();
  const engine::MapperStats st = mapper.stats();
  EXPECT_GT(st.evicted_blocks, 50u);
  EXPECT_GT(st.reloaded_blocks, 20u);
  EXPECT_EQ(st.store_errors, 0u);
  size_t files = 0;
  for (const auto& e : fs::recursive_directory_iterator(dir.path)) files += e.is_regular_file();
  EXPECT_EQ(files, st.stored_blocks);
  std::string why;
  EXPECT_TRUE(test::sameMap(mapper.snapshot(true), batch.fusedMap(), &why)) << why;
}

}  // namespace
}  // namespace sonarmap
