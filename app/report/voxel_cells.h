#pragma once
// The occupied voxels of a map reduced to what a browser can draw: voxels are merged into cubic
// cells of 2^k voxels per edge, with the smallest k that keeps the cell count within a budget, and
// each cell takes the most probable class of its voxels. Classes are source B's (Table 6 colours):
// p > 0.95, 0.8 ≤ p ≤ 0.95, 0.7 < p < 0.8, and below 0.7 down to the map's occupancy threshold.
#include <cstdint>
#include <string>
#include <vector>

#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::report {

struct ProbabilityClass {
  std::string name;
  std::string colour;  // CSS colour
};

// The four classes, most probable first; index = the class number stored per cell.
const std::vector<ProbabilityClass>& probabilityClasses();
// The class of an occupancy probability (0 = most probable).
std::uint8_t probabilityClass(double p);

struct VoxelCells {
  double voxel_size_m = 0.0;
  double cell_size_m = 0.0;
  int coarsening = 1;             // voxels per cell edge
  std::size_t total_occupied = 0; // occupied voxels in the map
  std::vector<float> centres;     // x, y, z per cell (world, m)
  std::vector<std::uint8_t> classes;
  std::size_t size() const { return classes.size(); }
};

// max_cells ≥ 1. Cells are ordered by index, so the output is deterministic.
VoxelCells occupiedCells(const map::OccupancyMap& map, std::size_t max_cells);

}  // namespace sonarmap::report
