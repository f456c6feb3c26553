#pragma once
// Truth-free object segmentation of an occupancy map (docs/evaluation.md, "Objects").
//
// The map's own floor is estimated first, then whatever stands clearly above it is cut into
// connected pieces. Nothing here looks at the ground truth: the truth only enters afterwards, when
// the segments are matched to the true objects (metrics.cpp).
//
//  1. Height image: for every map column (x, y) at the voxel size, the top face of its highest
//     occupied voxel.
//  2. Floor: the morphological opening of the height image by a cone of slope `max_floor_slope`
//     (erosion then dilation, both with the chamfer distance of the 8-neighbour grid). An opening by
//     a cone leaves every surface whose slope stays below the cone's unchanged (a bed, a berm, a
//     sand bank) and cuts away whatever rises more steeply (a pile, a block, a wall face).
//  3. Object voxels: occupied voxels whose centre is more than `min_height_above_floor` above the
//     floor of their column.
//  4. Segments: 26-connected components of the object voxels, kept if their volume is at least
//     `min_segment_volume` (a single voxel of speckle is not an object).
//  5. Each segment's horizontal projection (its voxels' columns) and the vertical axis fitted to it
//     (axis_fit.h), for the objects that stand on one: piles, pylons.
#include <cstddef>
#include <functional>
#include <vector>

#include "sonarmap/eval/axis_fit.h"
#include "sonarmap/geometry/aabb.h"
#include "sonarmap/map/block_layer.h"

namespace sonarmap::eval {

struct SegmentationConfig {
  // Steepest bed the floor estimate follows (rise over run). 1.5 (56°): above the steepest bed of
  // the built-in scenes (the bridge's berm, 0.9) with room for blur; well below the vertical sides
  // of piles, pylons, blocks and walls.
  double max_floor_slope = 1.5;
  // m. A voxel is part of an object when its centre is this far above the estimated floor: above
  // the dunes and the bumps of a blurred bed, below the height of the smallest object (A's chair
  // seat, 0.46 m).
  double min_height_above_floor = 0.3;
  // m³. Smaller connected pieces are dropped as speckle: 20 voxels at 0.1 m; any single voxel of
  // 0.3 m or more counts.
  double min_segment_volume = 0.02;
  // Step 5: when a circle fitted to a segment's columns is trusted as its axis (axis_fit.h).
  AxisFitConfig axis_fit;

  void validate() const;  // throws std::invalid_argument naming the field
};

struct Segment {
  size_t voxels = 0;
  Vec3 centroid = Vec3::Zero();  // mean of the voxel centres
  AlignedBox box;                // of the voxels' cubes
  double volume = 0.0;           // m³
  // The centre of every map column (x, y) holding a voxel of the segment, weighted by their number,
  // sorted by (x, y).
  std::vector<AxisColumn> columns;
  AxisFit axis;  // fitVerticalAxis(columns): the circle's centre, or the centroid with the reason
};

// The occupied voxels, visited as often as the segmentation needs (twice). `visit` calls its
// argument once per occupied voxel index.
using OccupiedVoxelPass = std::function<void(const std::function<void(const map::Index3&)>&)>;

struct SegmentationResult {
  std::vector<Segment> segments;  // by decreasing voxel count
  size_t object_voxels = 0;       // occupied voxels above the floor, before the volume cut
  size_t columns = 0;             // map columns holding an occupied voxel
};

// The segments of the occupied voxels of a map of edge `voxel_size` (metres). Memory is
// proportional to the map's columns plus the object voxels, never to all voxels.
SegmentationResult segmentObjects(const OccupiedVoxelPass& occupied, double voxel_size, const SegmentationConfig& config = {});

// Step 2 on its own, for tests: the cone opening of a height image of `cols` × `rows` cells of edge
// `cell` (row-major; NaN = no data, left NaN in the result). Every other cell's result is ≤ its
// height, and equal to it wherever the image is `slope`-Lipschitz in the chamfer metric.
std::vector<double> coneOpening(const std::vector<double>& height, int cols, int rows, double cell, double slope);

}  // namespace sonarmap::eval
