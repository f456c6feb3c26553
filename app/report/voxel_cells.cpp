#include "voxel_cells.h"

#include <algorithm>
#include <cmath>
#include <map>
#include <stdexcept>

namespace sonarmap::report {

const std::vector<ProbabilityClass>& probabilityClasses() {
  static const std::vector<ProbabilityClass> classes = {
      {"p > 0.95", "#d7191c"}, {"0.8 ≤ p ≤ 0.95", "#fdae61"}, {"0.7 < p < 0.8", "#ffffbf"}, {"occupied, p ≤ 0.7", "#abd9e9"}};
  return classes;
}

std::uint8_t probabilityClass(double p) {
  if (p > 0.95) return 0;
  if (p >= 0.8) return 1;
  if (p > 0.7) return 2;
  return 3;
}

namespace {

struct IndexLess {
  bool operator()(const map::Index3& a, const map::Index3& b) const {
    return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
  }
};

// Floor division, exact for negative indices (the map's indices are signed).
map::Index3 cellOf(const map::Index3& voxel, int factor) {
  map::Index3 c;
  for (int a = 0; a < 3; ++a) {
    const std::int64_t v = voxel[a];
    c[a] = v >= 0 ? v / factor : -((-v + factor - 1) / factor);
  }
  return c;
}

}  // namespace

VoxelCells occupiedCells(const map::OccupancyMap& map, std::size_t max_cells) {
  if (max_cells == 0) throw std::invalid_argument("occupiedCells: the cell budget must be at least 1");
  // Occupied voxels with their class, gathered once; the coarsening passes reuse them.
  std::vector<std::pair<map::Index3, std::uint8_t>> occupied;
  const auto& layer = map.layer();
  const int n = layer.blockSize();
  for (const auto& [block_index, block] : layer.blocks()) {
    const map::Index3 origin = layer.blockOrigin(block_index);
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          const auto& v = block->at(x, y, z);
          if (map.classify(v) != map::Occupancy::kOccupied) continue;
          const double p = 1.0 / (1.0 + std::exp(-static_cast<double>(v.log_odds)));
          occupied.emplace_back(origin + map::Index3(x, y, z), probabilityClass(p));
        }
  }
  VoxelCells out;
  out.voxel_size_m = map.config().voxel_size;
  out.total_occupied = occupied.size();
  std::map<map::Index3, std::uint8_t, IndexLess> cells;
  for (int factor = 1;; factor *= 2) {
    cells.clear();
    for (const auto& [voxel, cls] : occupied) {
      auto [it, inserted] = cells.emplace(cellOf(voxel, factor), cls);
      if (!inserted) it->second = std::min(it->second, cls);
    }
    if (cells.size() <= max_cells || factor >= (1 << 20)) {
      out.coarsening = factor;
      break;
    }
  }
  out.cell_size_m = out.voxel_size_m * out.coarsening;
  out.centres.reserve(cells.size() * 3);
  out.classes.reserve(cells.size());
  for (const auto& [cell, cls] : cells) {
    for (int a = 0; a < 3; ++a)
      out.centres.push_back(static_cast<float>((static_cast<double>(cell[a]) + 0.5) * out.cell_size_m));
    out.classes.push_back(cls);
  }
  return out;
}

}  // namespace sonarmap::report
