// The map of the checked-in version-1 map file tests/data/maps/v1_fixture.vdb (written by the
// version-1 writer, commit db277e1; tests/data/maps/README.md). Built from closed forms only (no
// random distributions, whose output differs between standard libraries), so a test on any platform
// rebuilds the same voxels and compares them with what the reader restores.
#pragma once

#include <cstdint>
#include <limits>

#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::test {

inline map::OccupancyMap v1FixtureMap() {
  map::OccupancyMapConfig c;
  c.voxel_size = 0.125;
  c.block_size = 4;
  c.clamp_low = 0.12;
  c.clamp_high = 0.97;
  c.occupancy_threshold = 0.7;
  c.threshold_lambda = 0.4;
  map::OccupancyMap m(c);
  // Six blocks, one at negative indices (few OpenVDB top nodes keep the file small); the last holds
  // only unobserved voxels.
  const map::Index3 blocks[] = {{0, 0, 0}, {1, 2, 3}, {5, 4, 1}, {-1, -1, -1}, {3, 3, 0}, {2, 1, 4}};
  for (int b = 0; b < 6; ++b) {
    auto& block = m.layer().allocateBlock(blocks[b]);
    if (b == 5) continue;
    for (int i = 0; i < 64; ++i) {
      auto& v = block.voxels()[static_cast<std::size_t>(i)];
      const int k = (i * 7 + b * 3) % 11;
      if (k < 3) continue;  // unobserved
      v.observations = static_cast<std::uint32_t>(1 + (i * 37 + b * 101) % 4000);
      v.log_odds = k == 3 ? m.clampHigh() : k == 4 ? m.clampLow() : k == 5 ? -0.0f
                                                                            : static_cast<float>(i - 32) / 16.0f;
    }
  }
  // Oddities: a huge count, a non-zero log-odds never observed, a denormal.
  m.layer().allocateVoxel(map::Index3(100, 5, 3)).observations = 0xfffffff0u;
  m.layer().allocateVoxel(map::Index3(-3, -4, -2)).log_odds = 0.25f;
  m.layer().allocateVoxel(map::Index3(7, 7, 7)) = {std::numeric_limits<float>::denorm_min(), 2};
  return m;
}

}  // namespace sonarmap::test
