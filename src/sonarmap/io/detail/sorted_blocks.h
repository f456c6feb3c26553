#pragma once
// The occupancy blocks in one deterministic order (by block index: x, then y, then z), so that the map
// files and the exports do not depend on the hash table's iteration order.
#include <algorithm>
#include <utility>
#include <vector>

#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::io::detail {

using BlockRef = std::pair<map::Index3, const map::Block<map::OccupancyVoxel>*>;

inline std::vector<BlockRef> sortedBlocks(const map::OccupancyMap& map) {
  std::vector<BlockRef> blocks;
  blocks.reserve(map.layer().blockCount());
  for (const auto& [index, block] : map.layer().blocks()) blocks.emplace_back(index, block.get());
  std::sort(blocks.begin(), blocks.end(), [](const BlockRef& a, const BlockRef& b) {
    return std::lexicographical_compare(a.first.data(), a.first.data() + 3, b.first.data(), b.first.data() + 3);
  });
  return blocks;
}

}  // namespace sonarmap::io::detail
