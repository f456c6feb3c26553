// Exports (SPEC §9) read back with the real libraries: OctoMap, OpenVDB; CSV and PLY parsed here.
#include <gtest/gtest.h>
#include <octomap/AbstractOcTree.h>
#include <octomap/OcTree.h>
#include <openvdb/io/File.h>
#include <openvdb/openvdb.h>
#include <unistd.h>

#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>

#include "sonarmap/io/csv.h"
#include "sonarmap/io/map_export.h"
#include "sonarmap/io/map_file.h"
#include "sonarmap/model/sensor_model.h"

namespace sonarmap {
namespace {

namespace fs = std::filesystem;

std::string tempDir(const std::string& name) {
  const fs::path dir = fs::temp_directory_path() / ("sonarmap_export_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir.string();
}

// Observed voxels spread over occupied, free and in-between values, negative indices included.
map::OccupancyMap testMap(int voxels = 3000) {
  map::OccupancyMapConfig c;
  c.voxel_size = 0.2;
  c.block_size = 8;
  map::OccupancyMap m(c);
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> coord(-30, 30);
  std::uniform_real_distribution<float> value(m.clampLow(), m.clampHigh());
  for (int i = 0; i < voxels; ++i) {
    auto& v = m.layer().allocateVoxel(map::Index3(coord(rng), coord(rng), coord(rng) / 3));
    v.log_odds = i % 10 == 0 ? m.clampHigh() : value(rng);
    v.observations = 1 + static_cast<std::uint32_t>(i % 5);
  }
  m.layer().allocateVoxel(map::Index3(100, 100, 100));  // allocated, never observed: not exported
  return m;
}

using VoxelMap = std::map<std::tuple<std::int64_t, std::int64_t, std::int64_t>, map::OccupancyVoxel>;
VoxelMap observedVoxels(const map::OccupancyMap& m) {
  VoxelMap out;
  m.layer().forEachVoxel([&](const map::Index3& i, const map::OccupancyVoxel& v) {
    if (v.observations > 0) out[{i.x(), i.y(), i.z()}] = v;
  });
  return out;
}

TEST(MapExport, CsvRowsAreTheObservedVoxels) {
  const std::string dir = tempDir("csv");
  const auto m = testMap();
  io::exportCsv(m, dir + "/v.csv");
  const io::CsvTable t = io::readCsv(dir + "/v.csv");
  ASSERT_EQ(t.header, (std::vector<std::string>{"x", "y", "z", "log_odds", "probability"}));
  const auto expected = observedVoxels(m);
  ASSERT_EQ(t.rows.size(), expected.size());
  for (size_t r = 0; r < t.rows.size(); ++r) {
    const Vec3 c(t.number(r, 0), t.number(r, 1), t.number(r, 2));
    const map::Index3 i = m.layer().pointToVoxel(c);
    EXPECT_EQ(m.layer().voxelCentre(i), c);  // exact centre, shortest round-trip text
    const auto it = expected.find({i.x(), i.y(), i.z()});
    ASSERT_NE(it, expected.end());
    EXPECT_EQ(std::stof(t.rows[r][3]), it->second.log_odds);
    EXPECT_EQ(t.number(r, 4), model::logistic(it->second.log_odds));
  }
  fs::remove_all(dir);
}

// The map of 3000 voxels and one of 20 000, whose occupied voxels fill the exporter's vertex buffer
// (3276 vertices) more than once.
class PlyExport : public ::testing::TestWithParam<int> {};

TEST_P(PlyExport, HoldsTheOccupiedVoxels) {
  const std::string dir = tempDir("ply");
  const auto m = testMap(GetParam());
  io::exportPly(m, dir + "/o.ply");
  std::ifstream in(dir + "/o.ply", std::ios::binary);
  std::string line;
  size_t vertices = 0;
  std::vector<std::string> properties;
  std::getline(in, line);
  ASSERT_EQ(line, "ply");
  std::getline(in, line);
  ASSERT_EQ(line, "format binary_little_endian 1.0");
  while (std::getline(in, line) && line != "end_header") {
    std::istringstream ls(line);
    std::string word, type, name;
    ls >> word;
    if (word == "element") ls >> name >> vertices;
    if (word == "property") {
      ls >> type >> name;
      EXPECT_EQ(type, "float");
      properties.push_back(name);
    }
  }
  ASSERT_EQ(properties, (std::vector<std::string>{"x", "y", "z", "probability", "log_odds"}));
  ASSERT_EQ(vertices, m.countOccupied());
  ASSERT_GT(vertices, 100u);
  size_t found = 0;
  for (size_t k = 0; k < vertices; ++k) {
    unsigned char b[20];
    in.read(reinterpret_cast<char*>(b), 20);
    ASSERT_TRUE(in);
    float f[5];
    for (int j = 0; j < 5; ++j) {
      const std::uint32_t bits = std::uint32_t{b[4 * j]} | std::uint32_t{b[4 * j + 1]} << 8 |
                                 std::uint32_t{b[4 * j + 2]} << 16 | std::uint32_t{b[4 * j + 3]} << 24;
      f[j] = std::bit_cast<float>(bits);
    }
    const map::OccupancyVoxel* v = m.layer().findVoxel(Vec3(f[0], f[1], f[2]));
    ASSERT_NE(v, nullptr);
    EXPECT_EQ(m.classify(*v), map::Occupancy::kOccupied);
    EXPECT_EQ(f[4], v->log_odds);
    EXPECT_FLOAT_EQ(f[3], static_cast<float>(model::logistic(v->log_odds)));
    ++found;
  }
  EXPECT_EQ(found, vertices);
  in.peek();
  EXPECT_TRUE(in.eof()) << "bytes after the last vertex";
  if (GetParam() > 3000) {
    EXPECT_GT(vertices, 2u * 3276u);
  }
  // Told the count (as `sonarmap map` is, by the summary): the same bytes; told a wrong one: an
  // error, and no file.
  const auto bytesOf = [](const std::string& path) {
    std::ifstream f(path, std::ios::binary);
    std::string bytes(static_cast<size_t>(fs::file_size(path)), '\0');
    f.read(bytes.data(), static_cast<std::streamsize>(bytes.size()));
    return bytes;
  };
  io::exportPly(m, dir + "/counted.ply", m.countOccupied());
  EXPECT_EQ(bytesOf(dir + "/counted.ply"), bytesOf(dir + "/o.ply"));
  EXPECT_THROW(io::exportPly(m, dir + "/wrong.ply", m.countOccupied() + 1), std::logic_error);
  EXPECT_FALSE(fs::exists(dir + "/wrong.ply"));
  fs::remove_all(dir);
}
INSTANTIATE_TEST_SUITE_P(MapExport, PlyExport, ::testing::Values(3000, 20000));

TEST(MapExport, OctomapFullTreeHasEveryLogOdds) {
  const std::string dir = tempDir("ot");
  const auto m = testMap();
  io::exportOctomap(m, dir + "/m.ot");
  std::unique_ptr<octomap::AbstractOcTree> base(octomap::AbstractOcTree::read(dir + "/m.ot"));
  ASSERT_NE(base, nullptr);
  auto* tree = dynamic_cast<octomap::OcTree*>(base.get());
  ASSERT_NE(tree, nullptr);
  EXPECT_DOUBLE_EQ(tree->getResolution(), m.config().voxel_size);
  const auto expected = observedVoxels(m);
  size_t leaves = 0;
  for (auto it = tree->begin_leafs(); it != tree->end_leafs(); ++it)
    leaves += static_cast<size_t>(1) << (3 * (tree->getTreeDepth() - it.getDepth()));
  EXPECT_EQ(leaves, expected.size());  // pruned leaves count for all the voxels they cover
  // .ot stores no thresholds: a reader sees OctoMap's defaults until it sets the map's.
  tree->setOccupancyThres(model::logistic(m.occupiedLogOdds()));
  for (const auto& [k, v] : expected) {
    const Vec3 c = m.layer().voxelCentre(map::Index3(std::get<0>(k), std::get<1>(k), std::get<2>(k)));
    const octomap::OcTreeNode* node = tree->search(c.x(), c.y(), c.z());
    ASSERT_NE(node, nullptr) << c.transpose();
    EXPECT_EQ(node->getLogOdds(), v.log_odds) << c.transpose();
    EXPECT_EQ(tree->isNodeOccupied(node), m.classify(v) == map::Occupancy::kOccupied) << v.log_odds;
  }
  // Unobserved space is unknown to OctoMap too.
  EXPECT_EQ(tree->search(20.1, 20.1, 20.1), nullptr);
  fs::remove_all(dir);
}

TEST(MapExport, OctomapBinaryTreeIsMaximumLikelihood) {
  const std::string dir = tempDir("bt");
  const auto m = testMap();
  io::exportOctomap(m, dir + "/m.bt");
  octomap::OcTree tree(0.1);
  ASSERT_TRUE(tree.readBinary(dir + "/m.bt"));
  EXPECT_DOUBLE_EQ(tree.getResolution(), m.config().voxel_size);
  size_t occupied = 0, free = 0, unknown = 0;
  for (const auto& [k, v] : observedVoxels(m)) {
    const Vec3 c = m.layer().voxelCentre(map::Index3(std::get<0>(k), std::get<1>(k), std::get<2>(k)));
    const octomap::OcTreeNode* node = tree.search(c.x(), c.y(), c.z());
    switch (m.classify(v)) {
      case map::Occupancy::kOccupied:
        ASSERT_NE(node, nullptr);
        EXPECT_TRUE(tree.isNodeOccupied(node));
        ++occupied;
        break;
      case map::Occupancy::kFree:
        ASSERT_NE(node, nullptr);
        EXPECT_FALSE(tree.isNodeOccupied(node));
        ++free;
        break;
      case map::Occupancy::kUnknown:
        EXPECT_EQ(node, nullptr) << "in-between voxel written to the ML tree";
        ++unknown;
        break;
    }
  }
  EXPECT_GT(occupied, 0u);
  EXPECT_GT(free, 0u);
  EXPECT_GT(unknown, 0u);
  EXPECT_THROW(io::exportOctomap(m, dir + "/m.octo"), std::invalid_argument);
  fs::remove_all(dir);
}

TEST(MapExport, OpenVdbGridsReadByOpenVdb) {
  const std::string dir = tempDir("vdb");
  const auto m = testMap();
  io::exportMap(m, io::exportFormatFromString("vdb"), dir + "/m.vdb");
  openvdb::initialize();
  openvdb::io::File file(dir + "/m.vdb");
  file.open(false);
  auto log_odds = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("log_odds"));
  auto probability = openvdb::gridPtrCast<openvdb::FloatGrid>(file.readGrid("probability"));
  file.close();
  ASSERT_TRUE(log_odds && probability);
  const auto expected = observedVoxels(m);
  EXPECT_EQ(probability->activeVoxelCount(), expected.size());
  auto la = log_odds->getConstAccessor();
  auto pa = probability->getConstAccessor();
  for (const auto& [k, v] : expected) {
    const Vec3 c = m.layer().voxelCentre(map::Index3(std::get<0>(k), std::get<1>(k), std::get<2>(k)));
    // World → index through the grid's own transform: centres land on integer coordinates.
    const openvdb::Vec3d idx = log_odds->transform().worldToIndex(openvdb::Vec3d(c.x(), c.y(), c.z()));
    const openvdb::Coord ijk(static_cast<int>(std::lround(idx.x())), static_cast<int>(std::lround(idx.y())),
                             static_cast<int>(std::lround(idx.z())));
    EXPECT_NEAR(idx.x(), ijk.x(), 1e-9);
    EXPECT_EQ(ijk, openvdb::Coord(static_cast<int>(std::get<0>(k)), static_cast<int>(std::get<1>(k)), static_cast<int>(std::get<2>(k))));
    EXPECT_EQ(la.getValue(ijk), v.log_odds);
    EXPECT_FLOAT_EQ(pa.getValue(ijk), static_cast<float>(model::logistic(v.log_odds)));
  }
  // And the export is still a loadable map.
  EXPECT_EQ(io::mapChecksum(io::loadMap(dir + "/m.vdb")), io::mapChecksum(m));
  fs::remove_all(dir);
}

TEST(MapExport, FormatNames) {
  for (const char* f : {"csv", "ply", "octomap", "vdb"}) EXPECT_EQ(io::toString(io::exportFormatFromString(f)), f);
  EXPECT_THROW(io::exportFormatFromString("obj"), std::invalid_argument);
}

}  // namespace
}  // namespace sonarmap
