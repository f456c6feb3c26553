// The sonarmap map file (OpenVDB): bit-exact round trips, corruption detection, atomic saves.
#include <gtest/gtest.h>

#include <algorithm>
#include <bit>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <fstream>
#include <iterator>
#include <random>
#include <set>
#include <cstring>
#include <unistd.h>

#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>

#include "sonarmap/io/map_file.h"
#include "sonarmap/io/map_file_stream.h"
#include "map_file_fixture.h"
#include "test_data.h"

#define XXH_INLINE_ALL
#include <xxhash.h>

namespace sonarmap {
namespace {

namespace fs = std::filesystem;

std::string tempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("sonarmap_map_file_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

// A random map: blocks scattered around the origin (negative indices too), some holding only
// unobserved voxels, voxels with random log-odds (including ±0, clamp limits, denormals) and counts.
map::OccupancyMap randomMap(std::uint32_t seed, int blocks = 40) {
  std::mt19937 rng(seed);
  map::OccupancyMapConfig c;
  c.voxel_size = std::uniform_real_distribution<double>(0.01, 0.5)(rng);
  c.block_size = 1 << std::uniform_int_distribution<int>(0, 4)(rng);
  c.clamp_low = 0.02 + 0.1 * std::uniform_real_distribution<double>(0, 1)(rng);
  c.clamp_high = 0.97 - 0.1 * std::uniform_real_distribution<double>(0, 1)(rng);
  c.occupancy_threshold = 0.7;
  c.threshold_lambda = 0.4;
  map::OccupancyMap m(c);
  std::uniform_int_distribution<int> coord(-20, 20);
  std::uniform_real_distribution<float> value(m.clampLow(), m.clampHigh());
  for (int b = 0; b < blocks; ++b) {
    auto& block = m.layer().allocateBlock(map::Index3(coord(rng), coord(rng), coord(rng)));
    if (b % 7 == 0) continue;  // only unobserved voxels
    for (auto& v : block.voxels()) {
      const int kind = std::uniform_int_distribution<int>(0, 9)(rng);
      if (kind < 3) continue;
      v.observations = std::uniform_int_distribution<std::uint32_t>(1, 5000)(rng);
      v.log_odds = kind == 3 ? m.clampHigh() : kind == 4 ? m.clampLow() : kind == 5 ? -0.0f : value(rng);
    }
  }
  // Oddities: a voxel with a huge count, a non-zero log-odds never "observed", a denormal.
  m.layer().allocateVoxel(map::Index3(1000, -1000, 3)).observations = 0xfffffff0u;
  m.layer().allocateVoxel(map::Index3(-3, 4, -5)).log_odds = 0.25f;
  m.layer().allocateVoxel(map::Index3(7, 7, 7)) = {std::numeric_limits<float>::denorm_min(), 2};
  return m;
}

void expectBitExact(const map::OccupancyMap& a, const map::OccupancyMap& b) {
  EXPECT_EQ(a.config().voxel_size, b.config().voxel_size);
  EXPECT_EQ(a.config().block_size, b.config().block_size);
  EXPECT_EQ(a.config().clamp_low, b.config().clamp_low);
  EXPECT_EQ(a.config().clamp_high, b.config().clamp_high);
  EXPECT_EQ(a.config().occupancy_threshold, b.config().occupancy_threshold);
  EXPECT_EQ(a.config().threshold_lambda, b.config().threshold_lambda);
  ASSERT_EQ(a.layer().blockCount(), b.layer().blockCount());
  size_t mismatches = 0;
  for (const auto& [index, block] : a.layer().blocks()) {
    const auto* other = b.layer().findBlock(index);
    ASSERT_NE(other, nullptr) << "block " << index.transpose() << " lost";
    for (size_t i = 0; i < block->voxels().size(); ++i) {
      const auto& va = block->voxels()[i];
      const auto& vb = other->voxels()[i];
      mismatches += std::bit_cast<std::uint32_t>(va.log_odds) != std::bit_cast<std::uint32_t>(vb.log_odds) ||
                    va.observations != vb.observations;
    }
  }
  EXPECT_EQ(mismatches, 0u);
  EXPECT_EQ(io::mapChecksum(a), io::mapChecksum(b));
}

std::string readBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::string bytes(static_cast<size_t>(fs::file_size(path)), '\0');
  in.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  return bytes;
}
void writeBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
}

TEST(MapFile, RandomMapsRoundTripBitExact) {
  const std::string dir = tempDir("roundtrip");
  for (std::uint32_t seed = 1; seed <= 8; ++seed) {
    const map::OccupancyMap m = randomMap(seed);
    const std::string path = dir + "/map_" + std::to_string(seed) + ".vdb";
    io::saveMap(m, path);
    const map::OccupancyMap back = io::loadMap(path);
    SCOPED_TRACE("seed " + std::to_string(seed));
    expectBitExact(m, back);
    // Saving the loaded map gives the same checksum again (stable canonical order).
    io::saveMap(back, path);
    expectBitExact(m, io::loadMap(path));
  }
  fs::remove_all(dir);
}

TEST(MapFile, EmptyMapAndProbabilityGridRoundTrip) {
  const std::string dir = tempDir("empty");
  map::OccupancyMap empty;
  io::saveMap(empty, dir + "/empty.vdb");
  expectBitExact(empty, io::loadMap(dir + "/empty.vdb"));
  const auto m = randomMap(42, 10);
  io::saveMap(m, dir + "/with_p.vdb", {.probability_grid = true});
  expectBitExact(m, io::loadMap(dir + "/with_p.vdb"));
  fs::remove_all(dir);
}

TEST(MapFile, ChecksumSeesEveryBit) {
  auto m = randomMap(3, 5);
  const auto before = io::mapChecksum(m);
  auto& v = m.layer().blocks().begin()->second->voxels()[0];
  v.log_odds = std::bit_cast<float>(std::bit_cast<std::uint32_t>(v.log_odds) ^ 1u);
  EXPECT_NE(io::mapChecksum(m), before);
}

TEST(MapFile, FlippedOrMissingBytesAreErrorsNamingTheFile) {
  const std::string dir = tempDir("corrupt");
  const auto m = randomMap(7, 30);
  const std::string good = dir + "/good.vdb";
  io::saveMap(m, good);
  const std::string bytes = readBytes(good);
  ASSERT_GT(bytes.size(), 1000u);
  const std::string bad = dir + "/bad.vdb";
  auto expectError = [&](const std::string& what) {
    try {
      io::loadMap(bad);
      ADD_FAILURE() << what << ": loaded without error";
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << what << ": " << e.what();
    }
  };
  for (double fraction : {0.0, 0.001, 0.1, 0.5, 0.9, 0.999}) {
    writeBytes(bad, bytes.substr(0, static_cast<size_t>(fraction * static_cast<double>(bytes.size()))));
    expectError("truncated to " + std::to_string(fraction));
  }
  writeBytes(bad, bytes + "x");
  expectError("a byte appended");
  // A flipped byte every ~1/400 of the file, and every byte of the first 300 (header, metadata).
  std::vector<size_t> positions;
  for (size_t pos = 0; pos < 300; ++pos) positions.push_back(pos);
  for (size_t pos = 300; pos < bytes.size(); pos += bytes.size() / 400) positions.push_back(pos);
  positions.push_back(bytes.size() - 1);
  for (size_t pos : positions) {
    std::string flipped = bytes;
    flipped[pos] = static_cast<char>(flipped[pos] ^ 0x10);
    writeBytes(bad, flipped);
    expectError("byte " + std::to_string(pos) + " flipped");
  }
  expectBitExact(m, io::loadMap(good));
  fs::remove_all(dir);
}

TEST(MapFile, DataChecksumCatchesDataRewrittenByAnotherTool) {
  // Another program changes one voxel through OpenVDB, keeps all metadata and even re-stamps the file
  // checksum: the data checksum still tells.
  const std::string dir = tempDir("checksum");
  const auto m = randomMap(9, 10);
  const std::string path = dir + "/m.vdb";
  io::saveMap(m, path);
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
  for (auto& g : *grids)
    if (g->getName() == "log_odds") {
      auto grid = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
      auto it = grid->beginValueOn();
      it.setValue(std::bit_cast<float>(std::bit_cast<std::uint32_t>(*it) ^ 1u));  // one bit of one voxel
    }
  {
    openvdb::io::File file(path);
    file.write(*grids, *meta);
    file.close();
  }
  io::stampFileChecksum(path);
  try {
    io::loadMap(path);
    FAIL() << "changed voxel not detected";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("checksum mismatch"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

// Reads a map file's grids and file metadata with OpenVDB, lets `edit` change them, writes the file
// back and re-stamps the file checksum, as another tool would.
void rewriteWithOpenVdb(const std::string& path, const std::function<void(openvdb::GridPtrVec&, openvdb::MetaMap&)>& edit) {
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
  edit(*grids, *meta);
  openvdb::io::File file(path);
  file.write(*grids, *meta);
  file.close();
  io::stampFileChecksum(path);
}

std::string loadError(const std::string& path) {
  try {
    io::loadMap(path);
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(MapFile, HugeBlockCountIsRefusedBeforeAllocation) {
  // A few hundred bytes of OpenVDB tiles mark 512³ = 2^27 blocks active (4.4 TB of 16³ blocks); the
  // metadata agrees and both checksums are valid, so only the memory check can refuse it — from the
  // counts, before a single block is allocated (this test would exhaust memory otherwise).
  const std::string dir = tempDir("huge_blocks");
  const std::string path = dir + "/huge.vdb";
  map::OccupancyMapConfig c;
  c.block_size = 16;
  io::saveMap(map::OccupancyMap(c), path);
  constexpr std::int64_t kBlocks = std::int64_t{512} * 512 * 512;
  rewriteWithOpenVdb(path, [&](openvdb::GridPtrVec& grids, openvdb::MetaMap&) {
    for (auto& g : grids) {
      if (g->getName() == "blocks")
        openvdb::gridPtrCast<openvdb::BoolGrid>(g)->fill(openvdb::CoordBBox(openvdb::Coord(0), openvdb::Coord(511)), true);
      if (g->getName() == "log_odds") g->insertMeta("block_count", openvdb::Int64Metadata(kBlocks));
    }
  });
  ASSERT_LT(fs::file_size(path), 100000u);
  const std::string msg = loadError(path);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("134217728 blocks"), std::string::npos) << msg;
  EXPECT_NE(msg.find("refused before loading"), std::string::npos) << msg;
  // The same tiles with the true small count in the metadata: the counts disagree.
  rewriteWithOpenVdb(path, [&](openvdb::GridPtrVec& grids, openvdb::MetaMap&) {
    for (auto& g : grids)
      if (g->getName() == "log_odds") g->insertMeta("block_count", openvdb::Int64Metadata(0));
  });
  EXPECT_NE(loadError(path).find("'block_count' says 0"), std::string::npos) << loadError(path);
  fs::remove_all(dir);
}

TEST(MapFile, OpenVdbFileOfAnotherProgramIsRefused) {
  // A valid OpenVDB file with a float grid named like ours but none of sonarmap's metadata.
  const std::string dir = tempDir("foreign");
  const std::string path = dir + "/density.vdb";
  openvdb::initialize();
  auto grid = openvdb::FloatGrid::create(0.0f);
  grid->setName("log_odds");
  grid->tree().setValue(openvdb::Coord(1, 2, 3), 0.5f);
  openvdb::io::File(path).write({grid});
  std::string msg = loadError(path);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("not a sonarmap map file"), std::string::npos) << msg;
  // The same after another tool "helpfully" adds our checksum entry: still not a map.
  openvdb::MetaMap meta;
  meta.insertMeta("sonarmap_file_checksum_fnv1a64", openvdb::StringMetadata("................"));
  openvdb::io::File(path).write({grid}, meta);
  io::stampFileChecksum(path);
  msg = loadError(path);
  EXPECT_NE(msg.find("not a sonarmap map file"), std::string::npos) << msg;
  fs::remove_all(dir);
}

TEST(MapFile, NotAMapFileIsAnError) {
  const std::string dir = tempDir("notamap");
  writeBytes(dir + "/text.vdb", "hello, this is not OpenVDB\n");
  EXPECT_THROW(io::loadMap(dir + "/text.vdb"), std::runtime_error);
  EXPECT_THROW(io::loadMap(dir + "/missing.vdb"), std::runtime_error);
  fs::remove_all(dir);
}

TEST(MapFile, FailedSaveLeavesExistingFileUntouched) {
  const std::string dir = tempDir("atomic");
  const auto m = randomMap(11, 10);
  const std::string path = dir + "/map.vdb";
  io::saveMap(m, path);
  const std::string before = readBytes(path);
  // A voxel index OpenVDB cannot address makes the save fail after it has started.
  auto huge = randomMap(12, 10);
  huge.layer().allocateVoxel(map::Index3(std::int64_t{1} << 40, 0, 0)).observations = 1;
  try {
    io::saveMap(huge, path);
    FAIL() << "save of an unaddressable voxel succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  EXPECT_EQ(readBytes(path), before);
  // (A failure in the middle of the write itself: tests/atomic_file_test.cpp.)
  // No temporary left behind.
  size_t files = 0;
  for ([[maybe_unused]] const auto& entry : fs::directory_iterator(dir)) ++files;
  EXPECT_EQ(files, 1u);
  // A directory that does not exist: error, nothing created.
  EXPECT_THROW(io::saveMap(m, dir + "/no/such/dir/map.vdb"), std::runtime_error);
  fs::remove_all(dir);
}

TEST(MapFile, SummaryCounts) {
  map::OccupancyMap m;  // threshold: λ 0.5, τ 0.75 → 0.511
  m.layer().allocateVoxel(map::Index3(0, 0, 0)) = {2.0f, 4};
  m.layer().allocateVoxel(map::Index3(1, 0, 0)) = {-2.0f, 4};
  m.layer().allocateVoxel(map::Index3(2, 0, 0)) = {0.1f, 1};
  m.layer().allocateVoxel(map::Index3(-1, 0, 0));
  const auto s = io::summarizeMap(m);
  EXPECT_EQ(s.blocks, 2u);
  EXPECT_EQ(s.observed, 3u);
  EXPECT_EQ(s.occupied, 1u);
  EXPECT_EQ(s.free, 1u);
  EXPECT_EQ(s.unknown_observed, 1u);
  EXPECT_NEAR(s.observed_box.min.x(), 0.0, 1e-12);
  EXPECT_NEAR(s.observed_box.max.x(), 0.3, 1e-12);
  EXPECT_GE(s.memory_bytes, 2u * 16 * 16 * 16 * sizeof(map::OccupancyVoxel));
}

// The summary (per-block bounds of the observed voxels) against a plain pass over every voxel, extending
// the box by each observed voxel's cube: the same counts and exactly the same box, on a sparse random
// map with negative indices and voxel size 0.1 (not exact in binary).
TEST(MapFile, SummaryEqualsAPlainPassOverEveryVoxel) {
  map::OccupancyMapConfig config;
  config.voxel_size = 0.1;
  map::OccupancyMap m(config);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> coord(-70, 50);
  std::uniform_real_distribution<float> lo(-3.0f, 3.0f);
  for (int k = 0; k < 3000; ++k) {
    auto& v = m.layer().allocateVoxel(map::Index3(coord(rng), coord(rng), coord(rng) / 4));
    v = {lo(rng), k % 5 == 0 ? 0u : static_cast<std::uint32_t>(1 + k % 3)};
  }
  m.layer().allocateBlock(map::Index3(40, 40, 40));  // a block with nothing observed
  io::MapSummary plain;
  const double vs = m.layer().voxelSize();
  m.layer().forEachVoxel([&](const map::Index3& i, const map::OccupancyVoxel& v) {
    if (v.observations == 0) return;
    ++plain.observed;
    const auto c = m.classify(v);
    plain.occupied += c == map::Occupancy::kOccupied;
    plain.free += c == map::Occupancy::kFree;
    plain.unknown_observed += c == map::Occupancy::kUnknown;
    plain.observed_box.extend(i.cast<double>() * vs);
    plain.observed_box.extend((i.cast<double>().array() + 1.0).matrix() * vs);
  });
  const io::MapSummary s = io::summarizeMap(m);
  EXPECT_GT(plain.occupied, 0u);
  EXPECT_GT(plain.free, 0u);
  EXPECT_EQ(s.observed, plain.observed);
  EXPECT_EQ(s.occupied, plain.occupied);
  EXPECT_EQ(s.free, plain.free);
  EXPECT_EQ(s.unknown_observed, plain.unknown_observed);
  for (int a = 0; a < 3; ++a) {
    EXPECT_EQ(s.observed_box.min[a], plain.observed_box.min[a]) << "axis " << a;
    EXPECT_EQ(s.observed_box.max[a], plain.observed_box.max[a]) << "axis " << a;
  }
}

// The saved grids (filled leaf by leaf) against grids built the plain way, every stored voxel set
// through an accessor: the same leaves (no empty one), the same active masks and bit-identical
// values, in the log-odds, observation and probability grids, for every block size 1 … 16 (blocks of
// 8 and 16 are whole leaves; smaller blocks share leaves).
template <class GridT>
void expectSameTree(const GridT& expected, const GridT& saved, const std::string& what) {
  SCOPED_TRACE(what);
  EXPECT_EQ(saved.tree().leafCount(), expected.tree().leafCount());
  EXPECT_EQ(saved.tree().activeVoxelCount(), expected.tree().activeVoxelCount());
  size_t differing = 0;
  for (auto leaf = expected.tree().cbeginLeaf(); leaf; ++leaf) {
    const auto* other = saved.tree().probeConstLeaf(leaf->origin());
    ASSERT_NE(other, nullptr) << "no leaf at " << leaf->origin();
    EXPECT_TRUE(other->getValueMask() == leaf->getValueMask()) << "active mask of the leaf at " << leaf->origin();
    for (openvdb::Index i = 0; i < openvdb::FloatTree::LeafNodeType::SIZE; ++i)
      differing += std::memcmp(&leaf->getValue(i), &other->getValue(i), sizeof(typename GridT::ValueType)) != 0;
  }
  EXPECT_EQ(differing, 0u);
}

TEST(MapFile, LeafFilledGridsEqualGridsSetVoxelByVoxel) {
  const std::string dir = tempDir("leaves");
  openvdb::initialize();
  std::set<int> block_sizes;
  for (std::uint32_t seed = 1; block_sizes.size() < 5 && seed < 200; ++seed) {
    const map::OccupancyMap m = randomMap(seed, 12);
    if (!block_sizes.insert(m.layer().blockSize()).second) continue;
    SCOPED_TRACE("block size " + std::to_string(m.layer().blockSize()));
    const std::string path = dir + "/m.vdb";
    io::saveMap(m, path, {.probability_grid = true});
    auto log_odds = openvdb::FloatGrid::create(0.0f);
    auto observations = openvdb::Int32Grid::create(0);
    auto probability = openvdb::FloatGrid::create(0.0f);
    auto la = log_odds->getAccessor();
    auto oa = observations->getAccessor();
    auto pa = probability->getAccessor();
    m.layer().forEachVoxel([&](const map::Index3& i, const map::OccupancyVoxel& v) {
      if (v.observations == 0 && std::bit_cast<std::uint32_t>(v.log_odds) == 0) return;
      const openvdb::Coord c(static_cast<int>(i.x()), static_cast<int>(i.y()), static_cast<int>(i.z()));
      la.setValueOn(c, v.log_odds);
      oa.setValueOn(c, std::bit_cast<std::int32_t>(v.observations));
      if (v.observations > 0) pa.setValueOn(c, static_cast<float>(1.0 / (1.0 + std::exp(-static_cast<double>(v.log_odds)))));
    });
    openvdb::io::File file(path);
    file.open(false);
    const auto grids = file.getGrids();
    file.close();
    auto find = [&](const std::string& name) {
      for (const auto& g : *grids)
        if (g->getName() == name) return g;
      return openvdb::GridBase::Ptr();
    };
    ASSERT_TRUE(find("log_odds") && find("observations") && find("probability"));
    EXPECT_GT(log_odds->tree().leafCount(), 1u);
    expectSameTree(*log_odds, *openvdb::gridPtrCast<openvdb::FloatGrid>(find("log_odds")), "log_odds");
    expectSameTree(*observations, *openvdb::gridPtrCast<openvdb::Int32Grid>(find("observations")), "observations");
    expectSameTree(*probability, *openvdb::gridPtrCast<openvdb::FloatGrid>(find("probability")), "probability");
  }
  EXPECT_EQ(block_sizes, (std::set<int>{1, 2, 4, 8, 16}));
  fs::remove_all(dir);
}

// --- format versions ---------------------------------------------------------------------------------

// The data checksum's bytes written out plainly, field by field (docs/map.md), for a reference hash.
std::string dataChecksumBytes(const map::OccupancyMap& m, std::uint32_t version) {
  std::string out;
  const auto put = [&](std::uint64_t v, int n) {
    for (int i = 0; i < n; ++i) out.push_back(static_cast<char>((v >> (8 * i)) & 0xffu));
  };
  const auto& c = m.config();
  put(version, 4);
  put(std::bit_cast<std::uint64_t>(c.voxel_size), 8);
  put(static_cast<std::uint32_t>(c.block_size), 4);
  for (double d : {c.clamp_low, c.clamp_high, c.occupancy_threshold, c.threshold_lambda}) put(std::bit_cast<std::uint64_t>(d), 8);
  std::vector<map::Index3> blocks;
  for (const auto& [index, block] : m.layer().blocks()) blocks.push_back(index);
  std::sort(blocks.begin(), blocks.end(), [](const map::Index3& a, const map::Index3& b) {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  });
  put(blocks.size(), 8);
  for (const auto& b : blocks) {
    for (int a = 0; a < 3; ++a) put(static_cast<std::uint64_t>(b[a]), 8);
    const auto* block = m.layer().findBlock(b);
    if (!block) continue;  // listed above: never
    for (const auto& v : block->voxels()) {
      put(std::bit_cast<std::uint32_t>(v.log_odds), 4);
      put(v.observations, 4);
    }
  }
  return out;
}

std::uint64_t fnv1a64(const std::string& bytes) {
  std::uint64_t h = 1469598103934665603ULL;
  for (unsigned char b : bytes) h = (h ^ b) * 1099511628211ULL;
  return h;
}

std::string hex16(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(v));
  return buf;
}

// The digits after a file-checksum key and the file's bytes with them replaced by the placeholder.
std::pair<std::string, std::string> fileChecksumOf(const std::string& bytes, const std::string& key) {
  const size_t at = bytes.find(key);
  EXPECT_NE(at, std::string::npos) << key;
  if (at == std::string::npos) return {};
  const size_t pos = at + key.size() + 4 + 6 + 4;  // name, then type "string" and value lengths
  std::string placeholder = bytes;
  placeholder.replace(pos, 16, "................");
  return {bytes.substr(pos, 16), placeholder};
}

TEST(MapFile, SavesVersion2WithXxh3ChecksumsOfTheDocumentedBytes) {
  const std::string dir = tempDir("v2");
  for (std::uint32_t seed : {1u, 5u}) {
    const auto m = randomMap(seed, 12);
    const std::string path = dir + "/m.vdb";
    io::saveMap(m, path);
    // The data checksum: XXH3-64 of the byte sequence written out field by field, as stored.
    const std::string data = dataChecksumBytes(m, 2);
    EXPECT_EQ(io::mapChecksum(m), XXH3_64bits(data.data(), data.size()));
    openvdb::initialize();
    openvdb::io::File file(path);
    file.open(false);
    const auto grid = file.readGridMetadata("log_odds");
    file.close();
    EXPECT_EQ(grid->metaValue<std::int32_t>("sonarmap_format_version"), 2);
    EXPECT_EQ(grid->metaValue<std::string>("checksum_xxh3_64"), hex16(XXH3_64bits(data.data(), data.size())));
    EXPECT_FALSE(grid->getMetadata<openvdb::StringMetadata>("checksum_fnv1a64"));
    // The file checksum: XXH3-64 of every byte, its own digits read as '.'.
    const std::string bytes = readBytes(path);
    EXPECT_EQ(bytes.find("sonarmap_file_checksum_fnv1a64"), std::string::npos);
    const auto [digits, placeholder] = fileChecksumOf(bytes, "sonarmap_file_checksum_xxh3_64");
    EXPECT_EQ(digits, hex16(XXH3_64bits(placeholder.data(), placeholder.size())));
    expectBitExact(m, io::loadMap(path));
  }
  fs::remove_all(dir);
}

TEST(MapFile, ReadsTheCheckedInVersion1File) {
  // tests/data/maps/v1_fixture.vdb was written by the version-1 writer (FNV-1a 64 checksums).
  const std::string path = test::testData("maps/v1_fixture.vdb");
  const std::string bytes = readBytes(path);
  const map::OccupancyMap expected = test::v1FixtureMap();
  // It is a version-1 file: FNV-1a of the same field-by-field bytes, and of the whole file.
  const auto [digits, placeholder] = fileChecksumOf(bytes, "sonarmap_file_checksum_fnv1a64");
  EXPECT_EQ(digits, hex16(fnv1a64(placeholder)));
  EXPECT_NE(bytes.find("05f19b29130d3c9a"), std::string::npos);  // its data checksum, README.md
  EXPECT_EQ(hex16(fnv1a64(dataChecksumBytes(expected, 1))), "05f19b29130d3c9a");
  int version = 0;
  expectBitExact(expected, io::loadMap(path, &version));
  EXPECT_EQ(version, 1);
  // The streaming reader visits the same stored voxels.
  std::size_t stored = 0, same = 0;
  io::MapFileStream stream(path);
  stream.forEachStoredVoxel([&](const map::Index3& i, const map::OccupancyVoxel& v) {
    ++stored;
    const auto* e = expected.layer().findVoxel(i);
    same += e && std::bit_cast<std::uint32_t>(e->log_odds) == std::bit_cast<std::uint32_t>(v.log_odds) &&
            e->observations == v.observations;
  });
  std::size_t expected_stored = 0;
  expected.layer().forEachVoxel([&](const map::Index3&, const map::OccupancyVoxel& v) {
    expected_stored += v.observations != 0 || std::bit_cast<std::uint32_t>(v.log_odds) != 0;
  });
  EXPECT_EQ(stored, expected_stored);
  EXPECT_EQ(same, expected_stored);
  // Saved again it becomes a version-2 file of the same map.
  const std::string dir = tempDir("v1_resave");
  io::saveMap(io::loadMap(path), dir + "/m.vdb");
  EXPECT_NE(readBytes(dir + "/m.vdb").find("sonarmap_file_checksum_xxh3_64"), std::string::npos);
  expectBitExact(expected, io::loadMap(dir + "/m.vdb"));
  fs::remove_all(dir);
}

TEST(MapFile, Version1ChecksumsStillCatchCorruption) {
  const std::string dir = tempDir("v1_corrupt");
  const std::string bytes = readBytes(test::testData("maps/v1_fixture.vdb"));
  const std::string bad = dir + "/bad.vdb";
  // A flipped byte every ~1/200 of the file: the FNV-1a file checksum refuses each.
  for (size_t pos = 0; pos < bytes.size(); pos += bytes.size() / 200) {
    std::string flipped = bytes;
    flipped[pos] = static_cast<char>(flipped[pos] ^ 0x10);
    writeBytes(bad, flipped);
    EXPECT_THROW(io::loadMap(bad), std::runtime_error) << "byte " << pos;
  }
  // One voxel changed through OpenVDB and the file checksum re-stamped (with FNV-1a: the file keeps
  // its version-1 key): the version-1 data checksum tells.
  writeBytes(bad, bytes);
  rewriteWithOpenVdb(bad, [](openvdb::GridPtrVec& grids, openvdb::MetaMap&) {
    for (auto& g : grids)
      if (g->getName() == "log_odds") {
        auto it = openvdb::gridPtrCast<openvdb::FloatGrid>(g)->beginValueOn();
        it.setValue(std::bit_cast<float>(std::bit_cast<std::uint32_t>(*it) ^ 1u));
      }
  });
  const auto [digits, placeholder] = fileChecksumOf(readBytes(bad), "sonarmap_file_checksum_fnv1a64");
  EXPECT_EQ(digits, hex16(fnv1a64(placeholder)));
  const std::string msg = loadError(bad);
  EXPECT_NE(msg.find("checksum mismatch (stored 05f19b29130d3c9a"), std::string::npos) << msg;
  fs::remove_all(dir);
}

TEST(MapFile, AFutureVersionIsRefusedNamingTheVersionsRead) {
  const std::string dir = tempDir("v3");
  const std::string path = dir + "/m.vdb";
  io::saveMap(randomMap(2, 4), path);
  rewriteWithOpenVdb(path, [](openvdb::GridPtrVec& grids, openvdb::MetaMap&) {
    for (auto& g : grids)
      if (g->getName() == "log_odds") g->insertMeta("sonarmap_format_version", openvdb::Int32Metadata(3));
  });
  const std::string msg = loadError(path);
  EXPECT_NE(msg.find(path + ": unsupported sonarmap map format version 3 (this build reads versions 1 to 2)"), std::string::npos) << msg;
  try {
    io::MapFileStream stream(path);
    ADD_FAILURE() << "version 3 streamed";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("unsupported sonarmap map format version 3"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sonarmap
