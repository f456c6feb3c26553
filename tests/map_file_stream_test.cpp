// Streaming a map file slab by slab (io::MapFileStream) against loading it whole (io::loadMap).
#include <gtest/gtest.h>

#include <unistd.h>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include <bit>
#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <random>
#include <tuple>

#include "sonarmap/io/map_file.h"
#include "sonarmap/io/map_file_stream.h"

namespace sonarmap::io {
namespace {

namespace fs = std::filesystem;

fs::path tempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("sonarmap_map_stream_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

using Key = std::tuple<std::int64_t, std::int64_t, std::int64_t>;

// A map of random voxels spread over many blocks along x, with negative indices, some observed, some
// with a log-odds but no observation (stored all the same), and whole blocks left unobserved.
map::OccupancyMap randomMap(std::map<Key, map::OccupancyVoxel>& stored) {
  map::OccupancyMapConfig c;
  c.voxel_size = 0.2;
  c.block_size = 8;
  map::OccupancyMap m(c);
  std::mt19937_64 rng(5);
  std::uniform_int_distribution<int> x(-200, 200), yz(-40, 40), kind(0, 3);
  std::uniform_real_distribution<float> l(-4.0f, 4.0f);
  for (int i = 0; i < 20000; ++i) {
    const map::Index3 v(x(rng), yz(rng), yz(rng));
    auto& voxel = m.layer().allocateVoxel(v);
    const int k = kind(rng);
    voxel.log_odds = k == 0 ? 0.0f : l(rng);
    voxel.observations = k == 3 ? 0u : static_cast<std::uint32_t>(1 + k);
  }
  m.layer().allocateBlock(map::Index3(40, 40, 40));  // an empty block
  m.layer().forEachVoxel([&](const map::Index3& i, const map::OccupancyVoxel& v) {
    if (v.observations != 0 || v.log_odds != 0.0f) stored[{i.x(), i.y(), i.z()}] = v;
  });
  return m;
}

TEST(MapFileStream, VisitsExactlyTheStoredVoxelsInEverySlabSize) {
  const fs::path dir = tempDir("slabs");
  std::map<Key, map::OccupancyVoxel> stored;
  const auto m = randomMap(stored);
  const std::string path = (dir / "m.vdb").string();
  saveMap(m, path);
  for (std::size_t budget : {std::size_t{512}, std::size_t{100000}, std::size_t{1} << 30}) {
    const MapFileStream s(path, budget);
    EXPECT_EQ(s.config().voxel_size, 0.2);
    EXPECT_EQ(s.config().block_size, 8);
    EXPECT_EQ(s.storedVoxels(), stored.size());
    if (budget == 512) {
      EXPECT_GT(s.slabs(), 40u);  // one x column of blocks per slab at most
    }
    if (budget == std::size_t{1} << 30) {
      EXPECT_EQ(s.slabs(), 1u);
    }
    std::map<Key, map::OccupancyVoxel> seen;
    for (int pass = 0; pass < 2; ++pass) {  // the evaluation passes more than once
      seen.clear();
      s.forEachStoredVoxel([&](const map::Index3& i, const map::OccupancyVoxel& v) {
        EXPECT_TRUE(seen.emplace(Key{i.x(), i.y(), i.z()}, v).second) << "visited twice";
      });
      ASSERT_EQ(seen.size(), stored.size()) << budget;
      for (const auto& [k, v] : stored) {
        const auto it = seen.find(k);
        ASSERT_NE(it, seen.end());
        EXPECT_EQ(std::bit_cast<std::uint32_t>(it->second.log_odds), std::bit_cast<std::uint32_t>(v.log_odds));
        EXPECT_EQ(it->second.observations, v.observations);
      }
    }
  }
  fs::remove_all(dir);
}

TEST(MapFileStream, ACorruptFileIsRefusedNamingIt) {
  const fs::path dir = tempDir("corrupt");
  std::map<Key, map::OccupancyVoxel> stored;
  const std::string path = (dir / "m.vdb").string();
  saveMap(randomMap(stored), path);
  {  // flip one byte in the middle of the voxel data
    std::fstream f(path, std::ios::binary | std::ios::in | std::ios::out);
    f.seekp(static_cast<std::streamoff>(fs::file_size(path) / 2));
    char c = 0;
    f.seekg(static_cast<std::streamoff>(fs::file_size(path) / 2));
    f.read(&c, 1);
    c = static_cast<char>(c ^ 0x5a);
    f.seekp(static_cast<std::streamoff>(fs::file_size(path) / 2));
    f.write(&c, 1);
  }
  try {
    MapFileStream s(path);
    FAIL() << "a corrupt file was accepted";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("checksum"), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadMap(path), std::runtime_error);  // the same check, now streamed, in loadMap
  std::ofstream(dir / "not.vdb") << "not a map";
  EXPECT_THROW(MapFileStream((dir / "not.vdb").string()), std::runtime_error);
  EXPECT_THROW(MapFileStream((dir / "missing.vdb").string()), std::runtime_error);
  fs::remove_all(dir);
}

// Reads a map file with OpenVDB, lets `edit` change its grids, writes it back and re-stamps the file
// checksum, as another tool would (the data checksum is loadMap's, not the stream's).
void rewriteWithOpenVdb(const std::string& path, const std::function<void(openvdb::GridPtrVec&)>& edit) {
  openvdb::initialize();
  openvdb::GridPtrVecPtr grids;
  openvdb::MetaMap::Ptr meta;
  {
    openvdb::io::File file(path);
    file.open(false);
    grids = file.getGrids();
    meta = file.getMetadata();
    file.close();
  }
  edit(*grids);
  openvdb::io::File file(path);
  file.write(*grids, *meta);
  file.close();
  stampFileChecksum(path);
}

std::string streamError(const std::string& path) {
  try {
    MapFileStream s(path);
    s.forEachStoredVoxel([](const map::Index3&, const map::OccupancyVoxel&) {});
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

void setMeta(openvdb::GridPtrVec& grids, const std::string& key, std::int64_t value) {
  for (auto& g : grids)
    if (g->getName() == "log_odds") g->insertMeta(key, openvdb::Int64Metadata(value));
}

TEST(MapFileStream, HugeBlockCountIsRefusedBeforeReadingVoxels) {
  // docs/bad_input.md, map_blocks_too_large_streamed. A few hundred bytes of OpenVDB tiles mark
  // 512³ = 2^27 blocks active and the metadata agrees; the file checksum is valid. The stream, whose
  // point is a bounded memory, must refuse it from the counts: it never loads blocks, but it cuts
  // its slabs block by block and would visit the tiles' voxels one by one.
  const fs::path dir = tempDir("huge_blocks");
  const std::string path = (dir / "huge.vdb").string();
  map::OccupancyMapConfig c;
  c.block_size = 16;
  saveMap(map::OccupancyMap(c), path);
  constexpr std::int64_t kBlocks = std::int64_t{512} * 512 * 512;
  rewriteWithOpenVdb(path, [&](openvdb::GridPtrVec& grids) {
    for (auto& g : grids)
      if (const auto b = openvdb::gridPtrCast<openvdb::BoolGrid>(g); b && g->getName() == "blocks")
        b->fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(511)), true);
    setMeta(grids, "block_count", kBlocks);
  });
  ASSERT_LT(fs::file_size(path), 100000u);
  std::string msg = streamError(path);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("active tiles standing for 134217728 blocks"), std::string::npos) << msg;
  EXPECT_NE(msg.find("refused before reading voxels"), std::string::npos) << msg;
  EXPECT_NE(msg.find("corrupt map"), std::string::npos) << msg;
  fs::remove_all(dir);
}

TEST(MapFileStream, CountsThatDisagreeAreRefused) {
  const fs::path dir = tempDir("counts");
  std::map<Key, map::OccupancyVoxel> stored;
  const auto m = randomMap(stored);
  const std::string path = (dir / "m.vdb").string();
  const auto blocks = static_cast<std::int64_t>(m.layer().blockCount());
  // block_count says one block less than the grid holds.
  saveMap(m, path);
  rewriteWithOpenVdb(path, [&](openvdb::GridPtrVec& grids) { setMeta(grids, "block_count", blocks - 1); });
  std::string msg = streamError(path);
  EXPECT_NE(msg.find("has " + std::to_string(blocks) + " active blocks, the metadata 'block_count' says " + std::to_string(blocks - 1)),
            std::string::npos)
      << msg;
  // More stored voxels than the blocks can hold (8³ voxels each).
  saveMap(m, path);
  rewriteWithOpenVdb(path, [&](openvdb::GridPtrVec& grids) { setMeta(grids, "stored_voxels", blocks * 512 + 1); });
  msg = streamError(path);
  EXPECT_NE(msg.find(std::to_string(blocks * 512 + 1) + " stored voxels do not fit in " + std::to_string(blocks) + " blocks"),
            std::string::npos)
      << msg;
  // Fewer stored voxels than the file holds: refused while visiting, at the first voxel too many.
  saveMap(m, path);
  rewriteWithOpenVdb(path, [&](openvdb::GridPtrVec& grids) { setMeta(grids, "stored_voxels", 100); });
  msg = streamError(path);
  EXPECT_NE(msg.find("more voxels than the 100 the file says it stores"), std::string::npos) << msg;
  // The honest file still streams every voxel (the edits above changed only metadata).
  saveMap(m, path);
  EXPECT_EQ(streamError(path), "");
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sonarmap::io
