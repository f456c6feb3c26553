#pragma once
// The Mapper's block store on disk (engine/block_store.h): one small binary file per evicted block,
// DIR/layer<L>/<x>_<y>_<z>.block, written atomically. Format "sonarmap-block/1", little-endian:
//   8 bytes  magic "SMBLOCK1"
//   u64      layer;  i64 x, y, z (block index);  u64 voxel count n
//   n × (f32 log-odds, u32 observations)
//   u64      FNV-1a 64 of every byte before it
// A file that is short, has another magic, index or layer than its name, or fails the checksum is an
// error naming the file. The directory is the store's: files left by an earlier run are not read
// unless the Mapper asks for them (it only asks for blocks it evicted itself).
#include <string>

#include "sonarmap/engine/block_store.h"

namespace sonarmap::io {

class DirectoryBlockStore : public engine::BlockStore {
 public:
  // Creates `directory` if needed; throws std::runtime_error naming it if that fails.
  explicit DirectoryBlockStore(std::string directory);

  void save(std::size_t layer, const map::Index3& index, const std::vector<map::OccupancyVoxel>& voxels) override;
  bool load(std::size_t layer, const map::Index3& index, std::vector<map::OccupancyVoxel>& voxels) override;
  void erase(std::size_t layer, const map::Index3& index) override;

  std::string pathOf(std::size_t layer, const map::Index3& index) const;

 private:
  std::string directory_;
};

}  // namespace sonarmap::io
