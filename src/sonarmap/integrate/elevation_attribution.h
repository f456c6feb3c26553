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
//
// Explaining away (optional, detection_probability P_d > 0): a return says that AT LEAST ONE voxel
// of the arc reflected (a noisy-OR observation). Voxel l's evidence is then what is left for it to
// explain: the probability that no OTHER voxel of the arc would have returned the echo, under the
// map's beliefs, relative to the same probability on an unobserved arc,
//     E_l = Π_{k ≠ l} (1 − P_d d_k π_k) / (1 − P_d d_k π_0),   d_k = T_k / max_k T_k,  π_0 = 0.5,
// the small-probability limit of the noisy-OR likelihood ratio of voxel l, normalised so that an
// unobserved arc is again source A's model. A voxel whose arc-mates other views found empty gets
// more (up to w_max), one whose arc-mates are believed occupied gets less, and an arc re-observed
// from the same pose stops adding full evidence once it is explained. The weight becomes
//     w_l = min(w_max, (π_l / π̄)^γ · E_l)       (γ = 0: explaining away alone; P_d = 0: E_l = 1)
// Unlike (π_l / π̄)^γ, which keeps the arc's total evidence, E_l lowers it where the arc is already
// explained. Measured in docs/detection.md §8.5.
#include "sonarmap/geometry/pose.h"
#include "sonarmap/geometry/sonar.h"
#include "sonarmap/map/occupancy_map.h"
#include "sonarmap/model/probability_tensor.h"

namespace sonarmap::integrate {

// Defaults (docs/detection.md §8): on, γ = 4, w_max = 4. Chosen on the lakebed and the 1 m bridge,
// validated unchanged on the harbour and a noisier 16-bit lakebed: the phantom rate falls on every
// one (lakebed 89 frames 5.8 → 3.8 %, harbour 29.0 → 24.4 %), and at equal recall too, so it is not a
// threshold slide; recall falls by up to 0.06 (harbour 0.928 → 0.870). The 0.1 m bridge at 40–60 m,
// where the levels sample the map 1–1.5 m apart, is 0.2 points worse (52.4 → 52.6 %). The earlier
// γ = 1, w_max = 2 (off by default) gained almost nothing: the cap of 2 kept the arc's voxels that
// other views had already confirmed from taking the evidence away from the rest.
struct ElevationAttributionConfig {
  bool enabled = true;
  double exponent = 4.0;     // γ: how sharply the belief shares the evidence out
  double max_weight = 4.0;   // w_max: a voxel never gets more than this multiple of A's evidence
  // P_d of explaining away, in [0, 1]: the probability that an occupied voxel at the arc's peak
  // returns an echo. 0 (default) = off, the weights are (π_l / π̄)^γ alone.
  double detection_probability = 0.0;

  void validate() const;  // throws std::invalid_argument naming the field
};

// `sonar` describes the tensor's grid (the pooled sonar). Returns the number of arcs re-weighted.
// `mirrored_levels`: the caller knows that levels l and L − 1 − l are bit-identical
// (model::TensorStructure::mirrored_levels); the search for arcs with a positive cell then reads only
// the distinct half of the tensor. The result is the same either way.
size_t attributeElevationToMap(model::ProbabilityTensor& tensor, const SonarDescription& sonar,
                               const map::OccupancyMap& map, const Pose& world_from_sonar,
                               const ElevationAttributionConfig& config, bool mirrored_levels = false);

}  // namespace sonarmap::integrate
