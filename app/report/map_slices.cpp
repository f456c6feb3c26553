#include "map_slices.h"

#include <algorithm>
#include <cmath>
#include <limits>

#include "sonarmap/io/colormap.h"

namespace sonarmap::report {

namespace {
constexpr std::uint8_t kUnknownGrey = 48;
}

SliceImage horizontalSlice(const map::OccupancyMap& map, double z, int max_side) {
  const auto& layer = map.layer();
  const int n = layer.blockSize();
  // Extent (in voxels) of the blocks that intersect the slice's layer of voxels.
  const std::int64_t kz = layer.pointToVoxel(Vec3(0, 0, z)).z();
  std::int64_t x0 = std::numeric_limits<std::int64_t>::max(), y0 = x0, x1 = std::numeric_limits<std::int64_t>::min(), y1 = x1;
  for (const auto& [index, block] : layer.blocks()) {
    const map::Index3 o = layer.blockOrigin(index);
    if (kz < o.z() || kz >= o.z() + n) continue;
    x0 = std::min(x0, o.x());
    y0 = std::min(y0, o.y());
    x1 = std::max(x1, o.x() + n);
    y1 = std::max(y1, o.y() + n);
  }
  SliceImage s;
  s.z_m = z;
  if (x0 > x1) return s;  // nothing allocated at this height
  const std::int64_t span = std::max(x1 - x0, y1 - y0);
  const std::int64_t step = std::max<std::int64_t>(1, (span + max_side - 1) / max_side);
  s.cols = static_cast<int>((x1 - x0 + step - 1) / step);
  s.rows = static_cast<int>((y1 - y0 + step - 1) / step);
  s.pixel_m = static_cast<double>(step) * map.config().voxel_size;
  s.x_min = static_cast<double>(x0) * map.config().voxel_size;
  s.y_min = static_cast<double>(y0) * map.config().voxel_size;
  s.rgb.assign(static_cast<std::size_t>(s.rows) * static_cast<std::size_t>(s.cols) * 3, kUnknownGrey);
  const double limit = std::max(std::abs(map.clampLow()), std::abs(map.clampHigh()));
  for (int r = 0; r < s.rows; ++r)
    for (int c = 0; c < s.cols; ++c) {
      const map::Index3 v(x0 + c * step, y0 + (s.rows - 1 - r) * step, kz);
      const auto* voxel = layer.findVoxel(v);
      if (!voxel || voxel->observations == 0) continue;
      const auto colour = io::divergingColour(voxel->log_odds, limit);
      std::copy(colour.begin(), colour.end(),
                s.rgb.begin() + static_cast<std::ptrdiff_t>((static_cast<std::size_t>(r) * static_cast<std::size_t>(s.cols) + static_cast<std::size_t>(c)) * 3));
    }
  return s;
}

std::vector<double> defaultSliceHeights(const map::OccupancyMap& map) {
  std::vector<double> z;
  const auto& layer = map.layer();
  const int n = layer.blockSize();
  for (const auto& [index, block] : layer.blocks()) {
    const map::Index3 o = layer.blockOrigin(index);
    for (int k = 0; k < n; ++k)
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i)
          if (map.classify(block->at(i, j, k)) == map::Occupancy::kOccupied)
            z.push_back(layer.voxelCentre(o + map::Index3(i, j, k)).z());
  }
  if (z.empty()) return {};
  std::sort(z.begin(), z.end());
  std::vector<double> out;
  for (double q : {0.25, 0.5, 0.75}) {
    const double h = z[static_cast<std::size_t>(q * static_cast<double>(z.size() - 1))];
    if (out.empty() || std::abs(h - out.back()) > 1e-9) out.push_back(h);
  }
  return out;
}

}  // namespace sonarmap::report
