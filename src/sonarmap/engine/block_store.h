#pragma once
// Where the Mapper keeps the blocks it evicts under its memory bound. The engine does no I/O: a store
// on disk is implemented in io (io/block_store_directory.h); MemoryBlockStore keeps them in RAM
// (tests, or a bound on the working set of the queries rather than on the process's memory).
#include <cstddef>
#include <map>
#include <mutex>
#include <tuple>
#include <vector>

#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::engine {

class BlockStore {
 public:
  virtual ~BlockStore() = default;
  // Stores (replacing any earlier copy) the voxels of block `index` of map layer `layer` (0 for a
  // shared map, the sensor's index for per-sensor layers). Throws std::runtime_error on failure.
  virtual void save(std::size_t layer, const map::Index3& index, const std::vector<map::OccupancyVoxel>& voxels) = 0;
  // Reads a stored block into `voxels`; false if the store has no such block. Throws
  // std::runtime_error when a stored copy is unreadable or corrupt.
  virtual bool load(std::size_t layer, const map::Index3& index, std::vector<map::OccupancyVoxel>& voxels) = 0;
  virtual void erase(std::size_t layer, const map::Index3& index) = 0;
};

class MemoryBlockStore : public BlockStore {
 public:
  void save(std::size_t layer, const map::Index3& index, const std::vector<map::OccupancyVoxel>& voxels) override {
    const std::lock_guard lock(mutex_);
    blocks_[key(layer, index)] = voxels;
  }
  bool load(std::size_t layer, const map::Index3& index, std::vector<map::OccupancyVoxel>& voxels) override {
    const std::lock_guard lock(mutex_);
    const auto it = blocks_.find(key(layer, index));
    if (it == blocks_.end()) return false;
    voxels = it->second;
    return true;
  }
  void erase(std::size_t layer, const map::Index3& index) override {
    const std::lock_guard lock(mutex_);
    blocks_.erase(key(layer, index));
  }
  std::size_t size() const {
    const std::lock_guard lock(mutex_);
    return blocks_.size();
  }

 private:
  using Key = std::tuple<std::size_t, std::int64_t, std::int64_t, std::int64_t>;
  static Key key(std::size_t layer, const map::Index3& i) { return {layer, i.x(), i.y(), i.z()}; }
  mutable std::mutex mutex_;
  std::map<Key, std::vector<map::OccupancyVoxel>> blocks_;
};

}  // namespace sonarmap::engine
