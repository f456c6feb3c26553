#include "sonarmap/eval/segmentation.h"

#include <algorithm>
#include <cmath>
#include <deque>
#include <limits>
#include <string>
#include <tuple>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>
#include <utility>

namespace sonarmap::eval {

namespace {

using map::Index3;
using map::Index3Hash;

constexpr double kInf = std::numeric_limits<double>::infinity();
// A dense column grid larger than this is refused rather than allocated (a map whose occupied
// voxels spread over more than 20 km² at 0.1 m is not one scene).
constexpr size_t kMaxColumnCells = size_t{2} << 30;

// One chamfer sweep pair over a `cols` × `rows` grid: v ← better(v, neighbour ± step), first
// forward (left, up-left, up, up-right), then backward. `better` is min for erosion (step > 0)
// and max for dilation (step < 0). Two passes give the exact 8-neighbour path metric.
template <class Better>
void chamferSweep(std::vector<double>& v, int cols, int rows, double axial, double diagonal, Better better) {
  auto at = [&](int x, int y) -> double& { return v[static_cast<size_t>(y) * static_cast<size_t>(cols) + static_cast<size_t>(x)]; };
  for (int y = 0; y < rows; ++y)
    for (int x = 0; x < cols; ++x) {
      double& c = at(x, y);
      if (x > 0) c = better(c, at(x - 1, y) + axial);
      if (y > 0) {
        c = better(c, at(x, y - 1) + axial);
        if (x > 0) c = better(c, at(x - 1, y - 1) + diagonal);
        if (x + 1 < cols) c = better(c, at(x + 1, y - 1) + diagonal);
      }
    }
  for (int y = rows - 1; y >= 0; --y)
    for (int x = cols - 1; x >= 0; --x) {
      double& c = at(x, y);
      if (x + 1 < cols) c = better(c, at(x + 1, y) + axial);
      if (y + 1 < rows) {
        c = better(c, at(x, y + 1) + axial);
        if (x + 1 < cols) c = better(c, at(x + 1, y + 1) + diagonal);
        if (x > 0) c = better(c, at(x - 1, y + 1) + diagonal);
      }
    }
}

}  // namespace

void SegmentationConfig::validate() const {
  auto bad = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument("segmentation." + field + ": " + why);
  };
  if (!(max_floor_slope > 0.0) || !std::isfinite(max_floor_slope)) bad("max_floor_slope", "must be positive and finite");
  if (!(min_height_above_floor >= 0.0) || !std::isfinite(min_height_above_floor))
    bad("min_height_above_floor", "must be non-negative and finite");
  if (!(min_segment_volume >= 0.0) || !std::isfinite(min_segment_volume)) bad("min_segment_volume", "must be non-negative and finite");
  axis_fit.validate();
}

std::vector<double> coneOpening(const std::vector<double>& height, int cols, int rows, double cell, double slope) {
  if (cols < 0 || rows < 0 || height.size() != static_cast<size_t>(cols) * static_cast<size_t>(rows))
    throw std::invalid_argument("coneOpening: height must hold cols × rows values");
  const double axial = slope * cell, diagonal = slope * cell * std::sqrt(2.0);
  std::vector<double> e(height.size());
  for (size_t i = 0; i < height.size(); ++i) e[i] = std::isnan(height[i]) ? kInf : height[i];
  chamferSweep(e, cols, rows, axial, diagonal, [](double a, double b) { return std::min(a, b); });
  // Dilation: only cells with data are sources (an eroded value that spread into a gap is not a
  // surface of the map).
  for (size_t i = 0; i < e.size(); ++i)
    if (std::isnan(height[i])) e[i] = -kInf;
  chamferSweep(e, cols, rows, -axial, -diagonal, [](double a, double b) { return std::max(a, b); });
  for (size_t i = 0; i < e.size(); ++i)
    if (std::isnan(height[i])) e[i] = std::numeric_limits<double>::quiet_NaN();
  return e;
}

SegmentationResult segmentObjects(const OccupiedVoxelPass& occupied, double voxel_size, const SegmentationConfig& config) {
  config.validate();
  if (!(voxel_size > 0.0)) throw std::invalid_argument("segmentObjects: voxel_size must be positive");
  const double s = voxel_size;
  SegmentationResult result;

  // 1. Height image: highest occupied voxel index per column.
  std::unordered_map<Index3, std::int64_t, Index3Hash> top;
  occupied([&](const Index3& v) {
    const Index3 column(v.x(), v.y(), 0);
    auto [it, inserted] = top.try_emplace(column, v.z());
    if (!inserted) it->second = std::max(it->second, v.z());
  });
  result.columns = top.size();
  if (top.empty()) return result;
  std::int64_t x0 = std::numeric_limits<std::int64_t>::max(), y0 = x0, x1 = std::numeric_limits<std::int64_t>::min(), y1 = x1;
  for (const auto& [c, z] : top) {
    x0 = std::min(x0, c.x());
    x1 = std::max(x1, c.x());
    y0 = std::min(y0, c.y());
    y1 = std::max(y1, c.y());
  }
  const auto cols64 = x1 - x0 + 1, rows64 = y1 - y0 + 1;
  if (static_cast<double>(cols64) * static_cast<double>(rows64) > static_cast<double>(kMaxColumnCells))
    throw std::runtime_error("segmentObjects: occupied voxels spread over " + std::to_string(cols64) + " × " +
                             std::to_string(rows64) + " columns, too many for one height image");
  const int cols = static_cast<int>(cols64), rows = static_cast<int>(rows64);
  auto cellOf = [&](std::int64_t x, std::int64_t y) {
    return static_cast<size_t>(y - y0) * static_cast<size_t>(cols) + static_cast<size_t>(x - x0);
  };
  std::vector<double> height(static_cast<size_t>(cols) * static_cast<size_t>(rows), std::numeric_limits<double>::quiet_NaN());
  for (const auto& [c, z] : top) height[cellOf(c.x(), c.y())] = static_cast<double>(z + 1) * s;
  top.clear();
  top.rehash(0);

  // 2. The floor.
  const std::vector<double> floor = coneOpening(height, cols, rows, s, config.max_floor_slope);
  height.clear();
  height.shrink_to_fit();

  // 3. Object voxels.
  std::unordered_set<Index3, Index3Hash> above;
  occupied([&](const Index3& v) {
    const double centre_z = (static_cast<double>(v.z()) + 0.5) * s;
    if (centre_z > floor[cellOf(v.x(), v.y())] + config.min_height_above_floor) above.insert(v);
  });
  result.object_voxels = above.size();

  // 4. 26-connected components.
  std::deque<Index3> queue;
  while (!above.empty()) {
    Segment seg;
    std::unordered_map<Index3, size_t, Index3Hash> column_count;
    Index3 sum = Index3::Zero();  // integer sums: the centroid does not depend on the visiting order
    queue.push_back(*above.begin());
    above.erase(above.begin());
    while (!queue.empty()) {
      const Index3 v = queue.front();
      queue.pop_front();
      ++seg.voxels;
      ++column_count[Index3(v.x(), v.y(), 0)];
      const Vec3 lo = v.cast<double>() * s;
      sum += v;
      seg.box.extend(lo);
      seg.box.extend(lo + Vec3::Constant(s));
      for (std::int64_t dz = -1; dz <= 1; ++dz)
        for (std::int64_t dy = -1; dy <= 1; ++dy)
          for (std::int64_t dx = -1; dx <= 1; ++dx) {
            const auto it = above.find(Index3(v.x() + dx, v.y() + dy, v.z() + dz));
            if (it == above.end()) continue;
            queue.push_back(*it);
            above.erase(it);
          }
    }
    seg.centroid = (sum.cast<double>() / static_cast<double>(seg.voxels) + Vec3::Constant(0.5)) * s;
    seg.volume = static_cast<double>(seg.voxels) * s * s * s;
    if (seg.volume < config.min_segment_volume * (1.0 - 1e-9)) continue;
    std::vector<std::pair<Index3, size_t>> seg_columns(column_count.begin(), column_count.end());
    std::sort(seg_columns.begin(), seg_columns.end(), [](const auto& a, const auto& b) {
      return std::tie(a.first.x(), a.first.y()) < std::tie(b.first.x(), b.first.y());
    });
    seg.columns.reserve(seg_columns.size());
    for (const auto& [c, count] : seg_columns)
      seg.columns.push_back({(Eigen::Vector2d(static_cast<double>(c.x()), static_cast<double>(c.y())) + Eigen::Vector2d::Constant(0.5)) * s,
                             static_cast<double>(count)});
    seg.axis = fitVerticalAxis(seg.columns, s, config.axis_fit);
    result.segments.push_back(std::move(seg));
  }
  std::sort(result.segments.begin(), result.segments.end(), [](const Segment& a, const Segment& b) {
    return a.voxels != b.voxels ? a.voxels > b.voxels
                                : std::tie(a.centroid.x(), a.centroid.y(), a.centroid.z()) <
                                      std::tie(b.centroid.x(), b.centroid.y(), b.centroid.z());
  });
  return result;
}

}  // namespace sonarmap::eval
