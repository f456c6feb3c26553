// The ESDF file (io::saveEsdf / loadEsdf) round trip: every stored voxel reads back as the field's
// value, and the background (what a reader sees outside the stored voxels) is the value the field
// gives unallocated space — the same as deep unknown voxels inside the blocks, beyond the capped
// negative range (before, the background was −max_distance and deep unknown voxels −0.5 m).
#include <gtest/gtest.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <map>
#include <string>
#include <tuple>

#include "sonarmap/esdf/esdf_map.h"
#include "sonarmap/io/colormap.h"
#include "sonarmap/io/esdf_file.h"

namespace sonarmap {
namespace {

namespace fs = std::filesystem;
using map::Index3;

// An empty map of 0.25 m voxels in blocks of 8³, small enough to reason about voxel by voxel.
map::OccupancyMap smallMap() {
  map::OccupancyMapConfig mc;
  mc.voxel_size = 0.25;
  mc.block_size = 8;
  return map::OccupancyMap(mc);
}

// Two blocks of 8³ at 0.25 m: a free slab with one occupied voxel, beside a block left unknown (so
// that it holds voxels deeper than the negative cap).
map::OccupancyMap slabAndUnknownBlock() {
  map::OccupancyMap m = smallMap();
  for (int z = 0; z < 8; ++z)
    for (int y = 0; y < 8; ++y)
      for (int x = 0; x < 8; ++x) m.layer().allocateVoxel(Index3(x, y, z)) = {z < 4 ? -4.0f : 0.0f, z < 4 ? 3u : 0u};
  m.layer().allocateVoxel(Index3(3, 3, 1)) = {4.0f, 3};
  m.layer().allocateBlock(Index3(1, 0, 0));  // every voxel unknown
  return m;
}

TEST(EsdfFile, RoundTripKeepsEveryVoxelAndTheBackgroundIsTheUnknownClassExtreme) {
  const map::OccupancyMap m = slabAndUnknownBlock();
  for (const bool unknown_is_occupied : {true, false}) {
    SCOPED_TRACE(unknown_is_occupied ? "unknown occupied" : "unknown free");
    esdf::EsdfConfig cfg;
    cfg.unknown_is_occupied = unknown_is_occupied;
    cfg.max_distance = 1.5;
    cfg.max_negative_distance = 0.5;
    esdf::EsdfMap e(m, cfg);
    e.rebuild();
    const fs::path path = fs::temp_directory_path() / ("sonarmap_esdf_file_" + std::to_string(::getpid()) + ".vdb");
    io::saveEsdf(e, path.string());
    const io::EsdfFileContents back = io::loadEsdf(path.string());
    fs::remove(path);

    EXPECT_EQ(back.voxel_size, 0.25);
    EXPECT_EQ(back.max_distance, 1.5);
    EXPECT_EQ(back.max_negative_distance, 0.5);
    EXPECT_EQ(back.unknown_is_occupied, unknown_is_occupied);
    // Every voxel of the blocks, at float precision (OpenVDB may drop voxels equal to the background
    // from the active set: those read back as the background).
    size_t stored = 0, at_background = 0;
    std::map<std::tuple<std::int64_t, std::int64_t, std::int64_t>, float> file;
    for (const auto& [v, d] : back.voxels) file[{v.x(), v.y(), v.z()}] = d;
    e.layer().forEachVoxel([&](const Index3& v, const esdf::EsdfVoxel&) {
      const auto it = file.find({v.x(), v.y(), v.z()});
      const double got = it == file.end() ? back.background : static_cast<double>(it->second);
      EXPECT_FLOAT_EQ(static_cast<float>(got), static_cast<float>(e.distance(v))) << v.transpose();
      stored += it != file.end();
      at_background += e.distance(v) == e.unallocatedDistance();
    });
    EXPECT_EQ(stored, back.voxels.size());
    // The background is what the field gives outside its blocks, and what its deep unknown voxels hold.
    EXPECT_EQ(back.background, static_cast<double>(static_cast<float>(e.distance(Index3(-40, 0, 0)))));
    EXPECT_EQ(e.distance(Index3(-40, 0, 0)), unknown_is_occupied ? -0.5 : 1.5);
    EXPECT_GT(at_background, 50u);  // the unknown block holds voxels beyond the range (both settings)
    // A deep voxel of the unknown block: the same value as the background.
    EXPECT_EQ(e.distance(Index3(15, 4, 6)), e.unallocatedDistance());
  }
}

// The slice's colours, on a field whose distances are known by construction: a wall x ≥ 2 m of
// occupied voxels in free space (outside the blocks too: unknown is free here), so along x the distance is (wall − x) outside it and negative inside.
TEST(EsdfFile, SliceColoursReachFullRedAtTheNegativeCapAndFullBlueAtMaxDistance) {
  map::OccupancyMap m = smallMap();
  for (int z = 0; z < 8; ++z)
    for (int y = 0; y < 8; ++y)
      for (int x = -16; x < 16; ++x) m.layer().allocateVoxel(Index3(x, y, z)) = {x >= 8 ? 4.0f : -4.0f, 3u};
  esdf::EsdfConfig cfg;
  cfg.max_distance = 1.5;
  cfg.max_negative_distance = 0.5;
  cfg.unknown_is_occupied = false;  // the box's outside would otherwise be an obstacle 2 voxels away
  esdf::EsdfMap e(m, cfg);
  e.rebuild();
  const io::EsdfSliceImage image = io::esdfSliceImage(e, 1.0);
  ASSERT_EQ(image.cols, 32);
  ASSERT_EQ(image.rows, 8);
  using C = std::array<std::uint8_t, 3>;
  const auto pixel = [&](int x) {  // column of voxel x (the box starts at x = −16), a middle row
    const size_t i = 3 * (static_cast<size_t>(4) * 32 + static_cast<size_t>(x + 16));
    return C{image.rgb[i], image.rgb[i + 1], image.rgb[i + 2]};
  };
  // Deep inside the wall (x = 12: ≥ 0.75 m from free space on every side): the full red, as at
  // divergingColour's limit.
  EXPECT_EQ(pixel(12), io::divergingColour(1.0, 1.0));
  EXPECT_EQ(pixel(12), (C{255, 38, 25}));
  // Far in free space (≥ 1.5 m away): the full blue.
  EXPECT_EQ(pixel(-14), io::divergingColour(-1.0, 1.0));
  // Between: each side on its own scale (the wall's first voxel by the 0.5 m cap, a voxel 1 m out by
  // the 1.5 m range); one scale for both would leave the inside pale.
  const double inside = -e.distance(Index3(8, 4, 4)), outside = e.distance(Index3(4, 4, 4));
  EXPECT_EQ(pixel(8), io::divergingColour(inside / 0.5, 1.0));
  EXPECT_EQ(pixel(4), io::divergingColour(-outside / 1.5, 1.0));
  EXPECT_GT(inside, 0.0);
  EXPECT_GT(outside, 0.5);
  // A slice outside the field names the height.
  EXPECT_THROW(
      {
        try {
          io::esdfSliceImage(e, 50.0);
        } catch (const std::runtime_error& err) {
          EXPECT_NE(std::string(err.what()).find("--slice-z 50"), std::string::npos) << err.what();
          throw;
        }
      },
      std::runtime_error);
}

}  // namespace
}  // namespace sonarmap
