#pragma once
// Map-quality metrics of an occupancy map against a ground truth (docs/evaluation.md has the
// precise definitions; this header summarises them next to each field).
//
//   * precision / recall / F1 of occupied voxels,
//   * artefacts (occupied voxels far from every surface),
//   * per-object horizontal localisation error (B Table 8),
//   * per-object vertical extent error (A's elevation recovery),
//   * a precision–recall sweep over probability thresholds and its area,
//   * false occupancy in regions of known open water.
//
// A voxel is *occupied* when it was observed (observations > 0) and either
// OccupancyMap::classify says kOccupied (no threshold given: the map's own λ-scaled threshold) or
// its log-odds l ≥ logit(P) for a caller-given probability threshold P. The comparison is made in
// log-odds, in float, exactly as the map stores and clamps (so P = 0.99 includes clamped voxels).
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "sonarmap/eval/ground_truth.h"
#include "sonarmap/geometry/sonar.h"
#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::eval {

// One frame that went into the map: which sonar, and where it was (H_IS = H_IR · H_RS).
struct FrameView {
  SonarDescription sonar;
  Pose world_from_sonar;
};

// A box the caller knows is open water (between pylons, above a berm, …).
struct OpenWaterRegion {
  std::string name;
  AlignedBox box;
};

// Default threshold grid of the precision–recall sweep: 0.55, 0.60, …, 0.95, 0.99.
std::vector<double> defaultSweepThresholds();

struct MetricsConfig {
  // Occupancy probability threshold P in (0.5, 1). Unset: use the map's classify() (its own
  // τ/λ threshold), so the metrics judge the map as its users see it.
  std::optional<double> probability_threshold;
  // Surface sample spacing for recall, as a fraction of the voxel edge. ≤ 0.5 guarantees that every
  // voxel a surface crosses receives a sample (the brief's "spacing ≤ voxel/2"); smaller is slower.
  double surface_sample_fraction = 0.5;
  // m. An occupied voxel whose centre is farther than this from every surface and not inside a
  // solid is an artefact. 1 m: well beyond any model's range/elevation blur at the scales we map.
  double artefact_distance = 1.0;
  // m, horizontal. Occupied voxels within this distance of a vertical_axis object's axis are its
  // reconstruction. 2 m: about B's pylon error spread, a few voxels of B's 1 m grid.
  double localisation_radius = 2.0;
  // Attribute each candidate voxel of an object (localisation and vertical extent) to the nearest
  // ground-truth surface, and drop it if that is another surface (the floor around a pylon). Without
  // this, floor voxels seen on one side only pull a pylon's centroid sideways. On by default.
  bool attribute_to_nearest_surface = true;
  // Thresholds of the precision–recall sweep, each in (0.5, 1).
  std::vector<double> sweep_thresholds = defaultSweepThresholds();
  // Boxes of known free water for the open-water false-occupancy metric.
  std::vector<OpenWaterRegion> open_water;
  // If non-empty, only voxels whose centre lies in this box, and only surface samples in it, are
  // evaluated (every metric). Empty (default): everywhere.
  AlignedBox region;

  void validate() const;  // throws std::invalid_argument naming the field
};

struct ClassificationMetrics {
  size_t occupied = 0;           // occupied voxels (in the region)
  size_t true_positive = 0;      // occupied and truly occupied
  size_t false_positive = 0;     // occupied and not truly occupied
  size_t interior_true_positive = 0;  // of true_positive: inside a solid, farther than half a diagonal from a surface
  size_t surface_voxels = 0;     // voxels holding an exposed surface sample seen in some frame's field of view
  size_t surface_hits = 0;       // of those, occupied
  size_t false_negative = 0;     // surface_voxels − surface_hits
  double precision = 0.0;        // true_positive / occupied (NaN if no voxel is occupied)
  double recall = 0.0;           // surface_hits / surface_voxels (NaN if no surface was in view)
  double f1 = 0.0;               // 2PR/(P+R) (NaN if either is NaN; 0 if both are 0)
};

struct ArtefactMetrics {
  size_t count = 0;       // occupied, > artefact_distance from every surface, not inside a solid
  double fraction = 0.0;  // count / occupied (NaN if no voxel is occupied)
};

struct ObjectLocalisation {
  std::string name;
  Vec3 reference = Vec3::Zero();
  bool found = false;           // at least one occupied voxel attributed to it
  bool in_view = false;         // an exposed surface of it was inside some frame's field of view
  size_t voxels = 0;            // how many
  Vec3 centroid = Vec3::Zero(); // mean of their centres (unweighted)
  double horizontal_error = 0.0;  // m, ‖(centroid − reference).xy‖ (0 if not found)
};

struct LocalisationMetrics {
  std::vector<ObjectLocalisation> objects;  // every vertical_axis object, in objects() order
  size_t found = 0;
  double mean_error = 0.0;  // m, mean horizontal_error over found objects (NaN if none found)
  double max_error = 0.0;   // m (NaN if none found)
  std::vector<std::string> missing;  // names of objects not found
  size_t in_view = 0;                         // objects some frame saw (ObjectLocalisation::in_view)
  std::vector<std::string> missing_in_view;   // of `missing`, those some frame saw: the real misses
};

struct VerticalExtent {
  std::string name;
  bool found = false;   // at least one occupied voxel inside the bounds inflated by one voxel
  size_t voxels = 0;
  double bounds_bottom = 0.0, bounds_top = 0.0;  // m, bounds.min.z / bounds.max.z
  // m, the visible part: z-range of the exposed (not buried) surface samples inside the bounds,
  // clipped to them (= the bounds if no sample is exposed). A pylon standing in the floor starts at
  // the floor, not at its buried base.
  double true_bottom = 0.0, true_top = 0.0;
  double map_bottom = 0.0, map_top = 0.0;    // m, lowest bottom face / highest top face of those voxels
  double bottom_error = 0.0;  // map_bottom − true_bottom (m; > 0 = reconstructed bottom too high)
  double top_error = 0.0;     // map_top − true_top (m; > 0 = reconstructed top too high)
  double extent_error = 0.0;  // (map_top − map_bottom) − (true_top − true_bottom) (m; > 0 = too tall)
};

struct PrPoint {
  double threshold = 0.0;  // P
  size_t occupied = 0;     // occupied voxels at P
  double precision = 0.0;  // NaN if occupied == 0
  double recall = 0.0;     // NaN if no surface voxel
};

struct PrCurve {
  std::vector<PrPoint> points;  // in sweep_thresholds order
  // Trapezoid-rule area under precision(recall), see prCurveArea(). NaN if no point is defined.
  double area = 0.0;
  double recall_min = 0.0, recall_max = 0.0;  // recall span of the defined points
};

struct OpenWaterMetrics {
  std::string name;
  AlignedBox box;
  size_t observed = 0;    // observed voxels whose centre is in the box
  size_t occupied = 0;    // of those, occupied
  double fraction = 0.0;  // occupied / observed (NaN if none observed)
};

struct EvaluationResult {
  double voxel_size = 0.0;             // m
  std::string threshold_rule;          // "map classify (l >= ...)" or "P >= ..."
  double threshold_log_odds = 0.0;     // the log-odds an occupied voxel reaches
  size_t observed_voxels = 0;          // observed voxels in the region
  size_t frames = 0;                   // frames given for the recall field-of-view restriction
  size_t surface_samples = 0;          // surface samples drawn (before the FOV restriction)
  size_t surface_samples_in_view = 0;  // of those, inside some frame's field of view
  ClassificationMetrics classification;
  ArtefactMetrics artefacts;
  LocalisationMetrics localisation;
  std::vector<VerticalExtent> vertical_extent;  // one per object, in objects() order
  PrCurve pr_curve;
  std::vector<OpenWaterMetrics> open_water;     // one per configured region
  size_t open_water_observed = 0, open_water_occupied = 0;
  double open_water_fraction = 0.0;             // over all regions (NaN if none observed)
};

// The whole evaluation. `frames` are all frames integrated into the map (for recall's field-of-view
// restriction; with none, recall is NaN). Throws std::invalid_argument on a bad config.
EvaluationResult evaluateMap(const map::OccupancyMap& map, const GroundTruthGeometry& truth,
                             const std::vector<FrameView>& frames, const MetricsConfig& config = {});

// A voxel (edge s, centre c) is truly occupied if a surface passes within half its diagonal,
// distanceToSurface(c) ≤ √3·s/2, or c is inside a solid.
bool trulyOccupied(const GroundTruthGeometry& truth, const Vec3& centre, double voxel_size);

// Area under a precision–recall curve: points with undefined (NaN) precision or recall are dropped;
// the rest are sorted by recall (ties: higher precision first); the curve is held at the precision
// of the lowest-recall point from recall 0 up to it, then integrated with the trapezoid rule up to
// the highest recall reached and not beyond. A perfect map (P = R = 1 at every threshold) scores 1;
// a map that never reaches recall R scores at most R. NaN if no point is defined.
double prCurveArea(const std::vector<PrPoint>& points);

}  // namespace sonarmap::eval
