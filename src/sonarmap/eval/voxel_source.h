#pragma once
// The voxels an evaluation reads: a map in memory, or a map file streamed block by block
// (io::MapFileVoxels), so that evaluating a large map never needs the whole map in memory.
#include <functional>

#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::eval {

using VoxelVisitor = std::function<void(const map::Index3&, const map::OccupancyVoxel&)>;

class VoxelSource {
 public:
  virtual ~VoxelSource() = default;
  // The map's parameters (voxel size, clamping, occupancy threshold).
  virtual const map::OccupancyMapConfig& config() const = 0;
  // Calls `visit` once for every observed voxel (observations > 0), in any order. The evaluation
  // calls it several times (three passes), so it must visit the same voxels each time.
  virtual void forEachObserved(const VoxelVisitor& visit) const = 0;
};

// An OccupancyMap already in memory.
class MapVoxels final : public VoxelSource {
 public:
  explicit MapVoxels(const map::OccupancyMap& map) : map_(map) {}
  const map::OccupancyMapConfig& config() const override { return map_.config(); }
  void forEachObserved(const VoxelVisitor& visit) const override {
    map_.layer().forEachVoxel([&](const map::Index3& i, const map::OccupancyVoxel& v) {
      if (v.observations > 0) visit(i, v);
    });
  }

 private:
  const map::OccupancyMap& map_;
};

}  // namespace sonarmap::eval
