#pragma once
// Horizontal slices through the occupancy map (source A, Fig. 7.5): one image per height, each pixel
// one voxel of the plane, coloured by log-odds (blue free → white 0 → red occupied) and dark grey where
// nothing was observed. North (+y) is up in the image.
#include <cstdint>
#include <vector>

#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::report {

struct SliceImage {
  double z_m = 0.0;
  int rows = 0, cols = 0;
  std::vector<std::uint8_t> rgb;  // rows × cols × 3
  double x_min = 0, y_min = 0, pixel_m = 0;  // world position of pixel (row rows−1, col 0)'s corner, pixel size
};

// The slice through the voxel layer that contains height z, over the map's observed extent.
// Images larger than max_side pixels per side are sampled at a coarser pixel (a whole number of voxels).
SliceImage horizontalSlice(const map::OccupancyMap& map, double z, int max_side = 1200);

// Heights for default slices: the quartiles of the occupied voxels' heights (empty map: none).
std::vector<double> defaultSliceHeights(const map::OccupancyMap& map);

}  // namespace sonarmap::report
