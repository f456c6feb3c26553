#pragma once
// ESDF outputs: an OpenVDB file (format "sonarmap-esdf/1") with one FloatGrid "distance" holding the
// signed distance (m) of every voxel of the ESDF's allocated blocks, at the map's voxel transform
// (index (i, j, k) at the voxel centre); its background is EsdfMap::unallocatedDistance() (+max_distance,
// or −max_negative_distance when unknown space is an obstacle: the value of deep unknown voxels inside
// the blocks too, so a reader sees one value for all unknown space beyond the computed range); and a colour-mapped horizontal slice as PNG. A track file (`track.csv`, x,y,z
// per line, written by `sonarmap map` next to the map) gives the vehicle's track.
#include <cstdint>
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
  // m; the obstacle side's range (metadata max_negative_distance_m; files without it: max_distance)
  double max_negative_distance = 0;
  bool unknown_is_occupied = true;
  double background = 0;  // m, the grid's background: the value outside the stored voxels
  std::vector<std::pair<map::Index3, float>> voxels;  // every stored voxel, sorted (z, y, x)
};
// Reads a file written by saveEsdf (for tests and tools); throws std::runtime_error naming the file.
EsdfFileContents loadEsdf(const std::string& path);

// The slice z = `z` (m) over the allocated blocks' x–y box: one pixel per voxel, row 0 at the largest
// y (north up), 8-bit RGB. White at distance 0; blue with growing clearance, full at max_distance;
// red inside obstacles, full at the field's negative cap min(max_negative_distance, max_distance).
// Each side has its own scale because the negative side is capped (0.5 m against 5 m by default):
// one scale would leave every obstacle a pale pink. Throws if the slice misses the ESDF.
struct EsdfSliceImage {
  int cols = 0, rows = 0;
  std::vector<std::uint8_t> rgb;  // rows × cols × 3
};
EsdfSliceImage esdfSliceImage(const esdf::EsdfMap& esdf, double z);
// esdfSliceImage written as a PNG (`path` names the file in the error); returns (cols, rows).
std::pair<int, int> writeEsdfSlicePng(const esdf::EsdfMap& esdf, double z, const std::string& path);

// The vehicle track: "x,y,z" header, one position per line (m, world frame).
void writeTrackCsv(const std::vector<Vec3>& track, const std::string& path);
std::vector<Vec3> readTrackCsv(const std::string& path);  // errors name the file and line

}  // namespace sonarmap::io
