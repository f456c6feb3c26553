#pragma once
// Elevation attribution from the map (ours, not in the sources): a forward-looking sonar return at
// (range bin, beam) says that something on its elevation arc reflected, not where on the arc. Source
// A's model spreads the evidence over the arc by the elevation B-spline alone, so the voxels of the
// arc that other views have already found empty receive as much as the ones that reflect, and the
// floor grows a slab of false occupancy as thick as the aperture.
//
// Here each arc's positive evidence is shared out by the map's current belief, as the responsibility
// of each voxel for the return: cell (level l, bin i, beam j) with evidence T_l > 0 is scaled by
//     w_l = min(w_max, (π_l / π̄)^γ),   π̄ = Σ_l T_l π_l / Σ_l T_l   (over the arc's cells with T > 0)
// where π_l is the map's occupancy probability at the cell's node (0.5 where unobserved). On an
// unobserved arc every w_l = 1: the first view of anything is source A's model exactly. Negative
// evidence (first-return free space) is left as it is. The map is read before the frame is written,
// so the fast and the reference integrator see the same re-weighted tensor.
#include "sonarmap/geometry/pose.h"
#include "sonarmap/geometry/sonar.h"
#include "sonarmap/map/occupancy_map.h"
#include "sonarmap/model/probability_tensor.h"

namespace sonarmap::integrate {

struct ElevationAttributionConfig {
  bool enabled = false;
  double exponent = 1.0;     // γ: how sharply the belief shares the evidence out
  double max_weight = 2.0;   // w_max: a voxel never gets more than this multiple of A's evidence

  void validate() const;  // throws std::invalid_argument naming the field
};

// `sonar` describes the tensor's grid (the pooled sonar). Returns the number of arcs re-weighted.
size_t attributeElevationToMap(model::ProbabilityTensor& tensor, const SonarDescription& sonar,
                               const map::OccupancyMap& map, const Pose& world_from_sonar,
                               const ElevationAttributionConfig& config);

}  // namespace sonarmap::integrate
