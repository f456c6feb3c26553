#pragma once
// ESDF outputs: an OpenVDB file (format "sonarmap-esdf/1") with one FloatGrid "distance" holding the
// signed distance (m) of every voxel of the ESDF's allocated blocks (background +max_distance, or
// −max_distance when unknown space is an obstacle), at the map's voxel transform (index (i, j, k) at
// the voxel centre); and a colour-mapped horizontal slice as PNG. A track file (`track.csv`, x,y,z
// per line, written by `sonarmap map` next to the map) gives the vehicle's track.
#include <string>
#include <vector>

#include "sonarmap/esdf/esdf_map.h"

namespace sonarmap::io {

inline constexpr const char* kEsdfFormat = "sonarmap-esdf";
inline constexpr int kEsdfFormatVersion = 1;

// Written atomically; std::runtime_error names the file.
void saveEsdf(const esdf::EsdfMap& esdf, const std::string& path);

struct EsdfFileContents {
  double voxel_size = 0, max_distance = 0;
  bool unknown_is_occupied = true;
  std::vector<std::pair<map::Index3, float>> voxels;  // every stored voxel, sorted (z, y, x)
};
// Reads a file written by saveEsdf (for tests and tools); throws std::runtime_error naming the file.
EsdfFileContents loadEsdf(const std::string& path);

// The slice z = `z` (m) over the allocated blocks' x–y box: one pixel per voxel, row 0 at the largest
// y (north up), colour = divergingColour(−distance, max_distance): white at 0, blue with growing
// clearance, red inside obstacles. Returns the pixel size (cols, rows). Throws if the slice misses the
// ESDF.
std::pair<int, int> writeEsdfSlicePng(const esdf::EsdfMap& esdf, double z, const std::string& path);

// The vehicle track: "x,y,z" header, one position per line (m, world frame).
void writeTrackCsv(const std::vector<Vec3>& track, const std::string& path);
std::vector<Vec3> readTrackCsv(const std::string& path);  // errors name the file and line

}  // namespace sonarmap::io
