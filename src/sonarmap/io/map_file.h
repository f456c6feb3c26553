#pragma once
// The sonarmap map file: an OpenVDB file (format "sonarmap-map", version 2) holding one occupancy
// map bit-exactly. See docs/map.md for the layout; in short:
//
//   grid "log_odds"      FloatGrid, one active voxel per stored voxel (its log-odds, 32-bit float)
//   grid "observations"  Int32Grid, the same active voxels (the uint32 count, bit-cast to int32)
//   grid "blocks"        BoolGrid over block indices, one active voxel per allocated block
//
// A voxel is *stored* when it was observed or its log-odds bits are non-zero; every other voxel of
// an allocated block is the default (0, 0) and is restored as such, so the block structure —
// including blocks that hold only unobserved voxels — survives the round trip. The voxel grids'
// transform puts index (i, j, k) at the voxel centre ((i, j, k) + ½)·voxel_size, so other OpenVDB
// tools see the map at its world position.
//
// OpenVDB files carry no checksum, so there are two of our own (XXH3-64 of xxHash, seed 0, as 16 hex
// digits):
//   * file level: metadata "sonarmap_file_checksum_xxh3_64" over every byte of the file (with its
//     own 16 digits replaced by '.'), verified before OpenVDB parses anything — every flipped or
//     missing byte is an error, and a corrupt length field never reaches OpenVDB's decoder;
//   * data level: "checksum_xxh3_64" on the "log_odds" grid over the map parameters and the voxel
//     data (blocks sorted by index, voxels in block order), verified after decoding — it catches a
//     file rewritten by another tool that changed the data.
// The "log_odds" grid's metadata also carries the format name, its version and every map parameter.
//
// Version 1 files (until Dec 2026) are the same but for the hash: FNV-1a 64 under the keys
// "sonarmap_file_checksum_fnv1a64" and "checksum_fnv1a64". Both readers read them; saveMap writes
// version 2 (FNV-1a is one multiply per byte in a serial chain: a quarter of the lakebed's save).
#include <cstdint>
#include <string>

#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::io {

inline constexpr const char* kMapFormat = "sonarmap-map";
inline constexpr int kMapFormatVersion = 2;        // what saveMap writes
inline constexpr int kOldestMapFormatVersion = 1;  // the oldest loadMap and MapFileStream read

struct SaveMapOptions {
  // Adds a fourth grid "probability" (FloatGrid, fog volume, p = logistic(l) of the observed voxels)
  // for viewers; loadMap ignores it. `sonarmap export --format vdb` sets it.
  bool probability_grid = false;
};

// Writes atomically (temporary file, then rename): on failure an existing `path` is untouched and
// std::runtime_error names the file.
void saveMap(const map::OccupancyMap& map, const std::string& path, const SaveMapOptions& options = {});

// Throws std::runtime_error naming the file when it is missing, not an OpenVDB file, not a sonarmap
// map, of an unsupported version, inconsistent, or fails the checksum. `format_version`, when given,
// receives the file's version (1 or 2; `sonarmap info` prints it).
map::OccupancyMap loadMap(const std::string& path, int* format_version = nullptr);

// The data checksum saveMap writes (kMapFormatVersion's): XXH3-64 over the format version, the map
// parameters, the sorted block indices and every voxel's (log-odds bits, observations) in block order.
std::uint64_t mapChecksum(const map::OccupancyMap& map);

// Recomputes and writes the file-level checksum of an existing map file, for tools that rewrite a
// map file with OpenVDB directly (keeping the file metadata entry; the hash its key names, FNV-1a 64
// for a version-1 key). The data checksum is not changed.
void stampFileChecksum(const std::string& path);

// Counts and extents for `sonarmap info` and run.json.
struct MapSummary {
  std::size_t blocks = 0;
  std::size_t allocated_voxels = 0;  // blocks × block_size³
  std::size_t observed = 0;          // observations > 0
  std::size_t occupied = 0;          // classify() == kOccupied
  std::size_t free = 0;              // classify() == kFree
  std::size_t unknown_observed = 0;  // observed but between the thresholds
  AlignedBox observed_box;           // world box of the observed voxels (their cubes), empty if none
  std::size_t memory_bytes = 0;      // voxel storage + per-block overhead (estimate, see docs/map.md)
};
MapSummary summarizeMap(const map::OccupancyMap& map);
// Estimated in-memory bytes of one allocated block (voxels, Block object, hash-map node).
std::size_t blockMemoryBytes(int block_size);

}  // namespace sonarmap::io
