#pragma once
// Reading a map file (io/map_file.h) slab by slab, without loading the whole map: what
// `sonarmap evaluate` uses, so that a map of hundreds of millions of voxels is evaluated in bounded
// memory (docs/evaluation.md, "Memory").
//
// The file's blocks are split into slabs along x holding at most `max_voxels_per_slab` stored
// voxels each; every pass reads each slab's leaves of the "log_odds" and "observations" grids
// (OpenVDB skips the compressed data of leaves outside the slab) and frees them before the next.
// Memory: one slab's voxels plus the grids' topology, never the whole map.
//
// Checks: the file-level checksum (every byte of the file, read in chunks; skipped in fuzz builds,
// SONARMAP_FUZZING, as loadMap does) and the format, version and map parameters, as loadMap does.
// Counts before per-block work: the "blocks" grid must spell out every block (no OpenVDB tiles, which
// can stand for billions of blocks in a few bytes), agree with the "block_count" metadata, and the
// stored voxels must fit in those blocks; a voxel tile larger than the voxels still to come is
// refused before it is visited; the voxels visited must match the stored count in the end. The
// data-level checksum needs every block in sorted order at once and is checked by loadMap only.
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::io {

// Verifies a map file's file-level checksum (every byte, read in 1 MB chunks: memory independent of
// the file's size); throws std::runtime_error naming the file. loadMap and MapFileStream call it
// first. (Implemented in map_file.cpp, beside the checksum it verifies.)
void verifyMapFileChecksum(const std::string& path);
// Throws std::runtime_error naming the file unless this build reads map format `version`
// (kOldestMapFormatVersion … kMapFormatVersion).
void requireReadableMapVersion(int version, const std::string& path);

class MapFileStream {
 public:
  // Opens and checks the file; throws std::runtime_error naming it (as loadMap).
  explicit MapFileStream(const std::string& path, std::size_t max_voxels_per_slab = std::size_t{1} << 24);

  const map::OccupancyMapConfig& config() const { return config_; }
  std::size_t storedVoxels() const { return stored_voxels_; }
  std::size_t slabs() const { return slabs_.size(); }

  // Calls visit(index, voxel) for every stored voxel (observed, or non-zero log-odds), slab by slab.
  void forEachStoredVoxel(const std::function<void(const map::Index3&, const map::OccupancyVoxel&)>& visit) const;

 private:
  struct Slab {
    std::int64_t x_begin, x_end;  // voxel index range [begin, end)
  };
  std::string path_;
  map::OccupancyMapConfig config_;
  std::size_t stored_voxels_ = 0;
  std::int64_t y_min_ = 0, y_max_ = 0, z_min_ = 0, z_max_ = 0;  // voxel index bounds (inclusive)
  std::vector<Slab> slabs_;
};

}  // namespace sonarmap::io
