#pragma once
// Exports of an occupancy map for tools outside sonarmap (SPEC §9). Every file is written
// atomically; errors name the file. Voxels are written in a deterministic order (blocks sorted by
// index, voxels in block order: x fastest).
//
//   CSV   header `x,y,z,log_odds,probability`, one row per observed voxel (observations > 0):
//         the voxel centre in world metres, the log-odds, p = logistic(l). Numbers use the shortest
//         text that reads back to the same value (std::to_chars: double centres and probability,
//         float log-odds).
//   PLY   binary little-endian point cloud of the occupied voxels (l ≥ the map's occupancy
//         threshold): `float x, y, z` (voxel centre, m), `float probability`, `float log_odds`.
//   .ot   OctoMap OcTree (full probabilities): every observed voxel inserted at its centre with its
//         exact log-odds. The octree resolution is the voxel size and the keys are the map's own voxel
//         indices (+32768), so voxels align one to one; indices must lie in [−32768, 32767].
//         The tree's clamping limits and occupancy threshold are set to the map's. (OctoMap clamps
//         values passed to setNodeValue to its own limits; we write the leaf value directly so it is
//         kept bit-exact.) Inner nodes hold the maximum of their children; the tree is pruned.
//   .bt   OctoMap binary maximum-likelihood tree: only voxels the map classifies as occupied or free
//         (observed voxels between −τ_log and τ_log are "unknown" and left out).
//   .vdb  The map file itself (see map_file.h) plus a "probability" fog-volume grid for viewers.
#include <cstddef>
#include <string>

#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::io {

enum class ExportFormat { kCsv, kPly, kOctomap, kVdb };
ExportFormat exportFormatFromString(const std::string& s);  // "csv" | "ply" | "octomap" | "vdb"
std::string toString(ExportFormat format);

void exportCsv(const map::OccupancyMap& map, const std::string& path);
void exportPly(const map::OccupancyMap& map, const std::string& path);
// The same when the caller knows the map's occupied count (MapSummary::occupied), saving a pass over
// every voxel. A count that is not the map's is a std::logic_error, and nothing is written.
void exportPly(const map::OccupancyMap& map, const std::string& path, std::size_t occupied_voxels);
// Picks .bt or .ot from the file name's extension (throws for anything else).
void exportOctomap(const map::OccupancyMap& map, const std::string& path);
void exportOctomapBinary(const map::OccupancyMap& map, const std::string& path);  // .bt
void exportOctomapFull(const map::OccupancyMap& map, const std::string& path);    // .ot
void exportVdb(const map::OccupancyMap& map, const std::string& path);
void exportMap(const map::OccupancyMap& map, ExportFormat format, const std::string& path);

}  // namespace sonarmap::io
