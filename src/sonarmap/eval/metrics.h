#pragma once
// Map-quality metrics of an occupancy map against a ground truth (docs/evaluation.md has the
// precise definitions; this header summarises them next to each field).
//
// Headline figures (issue 9):
//   * every occupied voxel falls in exactly one class by its distance to the truth: surface
//     (≤ 0.3 m from a surface), near (0.3–1 m), phantom (outside every solid, > 1 m from every
//     surface) or buried (inside a solid, > 1 m from every surface);
//   * phantom rate = phantom / (occupied − buried), surface precision = surface / occupied,
//     buried fraction = buried / occupied;
//   * recall over the surface voxels in line of sight of at least one frame;
//   * objects segmented from the map without the truth, then matched to the true objects: misses,
//     false objects and position errors (B, Table 8).
// Also: the old precision that counts every voxel inside a solid as correct (under that name), a
// precision–recall sweep, false occupancy in known open water.
//
// A voxel is *occupied* when it was observed (observations > 0) and either
// OccupancyMap::classify says kOccupied (no threshold given: the map's own λ-scaled threshold) or
// its log-odds l ≥ logit(P) for a caller-given probability threshold P. The comparison is made in
// log-odds, in float, exactly as the map stores and clamps (so P = 0.99 includes clamped voxels).
//
// Memory: the map is read through a VoxelSource in three passes and never held by the evaluation;
// what it keeps is proportional to the visible surface, the map's columns and its object voxels.
#include <cstddef>
#include <optional>
#include <string>
#include <vector>

#include "sonarmap/eval/ground_truth.h"
#include "sonarmap/eval/identifiability.h"
#include "sonarmap/eval/segmentation.h"
#include "sonarmap/eval/visibility.h"
#include "sonarmap/eval/voxel_source.h"
#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::eval {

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
  // m. Occupied voxels whose centre is within this distance of a surface are `surface` (the issue's
  // 0.3 m: three voxels at 0.1 m, the blur a planner can live with).
  double surface_band = 0.3;
  // m. Beyond surface_band and within this: `near`; beyond it: `phantom` outside solids, `buried`
  // inside them. 1 m: well beyond any model's range/elevation blur at the scales we map.
  double near_band = 1.0;
  // Surface sample spacing for recall, as a fraction of the voxel edge. ≤ 0.5 guarantees that every
  // voxel a surface crosses receives a sample; smaller is slower.
  double surface_sample_fraction = 0.5;
  // Recall counts only the surface some frame had in its line of sight (not hidden behind another
  // surface). false: every surface in some field of view counts, as before issue 9.
  bool line_of_sight = true;
  // Voxel edges. A surface met less than this in front of a sample does not hide it.
  double occlusion_tolerance_voxels = 1.0;
  // Object segmentation (truth-free; segmentation.h documents each parameter).
  SegmentationConfig segmentation;
  // m. A segment belongs to the nearest true object within this distance: for vertical-axis objects
  // (piles, pylons) the horizontal distance of the segment's centroid to the axis, for others the
  // distance of the centroid to the object's bounds. 2 m: about B's pylon error spread.
  double match_radius = 2.0;
  // m. Objects whose bounds are wider than this horizontally (a quay wall) are structures: their
  // segments are theirs, not false objects, but a centroid says nothing about where they are, so no
  // position error is reported for them.
  double structure_extent = 10.0;
  // Thresholds of the precision–recall sweep, each in (0.5, 1).
  std::vector<double> sweep_thresholds = defaultSweepThresholds();
  // Boxes of known free water for the open-water false-occupancy metric.
  std::vector<OpenWaterRegion> open_water;
  // If non-empty, only voxels whose centre lies in this box, and only surface samples in it, are
  // evaluated (every metric). Empty (default): everywhere.
  AlignedBox region;
  // If set, every phantom voxel (at the main threshold and at each sweep threshold) is tested for
  // identifiability (identifiability.h): could any frame tell it apart from the surface? Unset
  // (default): not computed (it renders every frame against the truth).
  std::optional<IdentifiabilityConfig> identifiability;

  void validate() const;  // throws std::invalid_argument naming the field
};

// Every occupied voxel in exactly one of surface, near, phantom, buried.
struct VoxelClasses {
  size_t occupied = 0;
  size_t surface = 0;   // distance to the nearest surface ≤ surface_band
  size_t near = 0;      // surface_band < distance ≤ near_band
  size_t phantom = 0;   // distance > near_band, outside every solid
  size_t buried = 0;    // distance > near_band, inside a solid
  double phantom_rate = 0.0;       // phantom / (occupied − buried) (NaN if that is 0)
  double surface_precision = 0.0;  // surface / occupied (NaN if nothing is occupied)
  double buried_fraction = 0.0;    // buried / occupied (NaN if nothing is occupied)
};

struct RecallMetrics {
  size_t surface_voxels = 0;          // voxels holding an exposed surface sample in line of sight of some frame
  size_t surface_voxels_in_fov = 0;   // voxels holding an exposed surface sample in some field of view (occluded or not)
  size_t hits = 0;                    // of surface_voxels, occupied
  double recall = 0.0;                // hits / surface_voxels (NaN if no surface was seen)
};

// The pre-issue-9 figures, kept under names that say what they count: a voxel is "truly occupied"
// if a surface passes within half its diagonal OR ITS CENTRE IS INSIDE A SOLID, so a map that fills
// the inside of the bed scores well. Not a headline figure.
struct SolidInclusiveMetrics {
  size_t true_positive = 0;           // occupied and truly occupied
  size_t false_positive = 0;          // occupied, not truly occupied
  size_t interior_true_positive = 0;  // of true_positive: inside a solid, farther than half a diagonal from a surface
  double precision_solids_correct = 0.0;  // true_positive / occupied
  double f1_solids_correct = 0.0;         // 2PR/(P+R) with the recall above
};

struct ObjectLocalisation {
  std::string name;
  Vec3 reference = Vec3::Zero();
  bool vertical_axis = false;   // localised by its axis, horizontally (B, Table 8)
  bool structure = false;       // wider than structure_extent: no position error
  bool in_view = false;         // some exposed surface sample of it in line of sight of some frame: expected
  bool found = false;           // at least one segment matched to it
  size_t segments = 0;          // segments matched to it
  size_t voxels = 0;            // their voxels
  Vec3 centroid = Vec3::Zero(); // voxel-weighted mean of their centroids
  // Vertical-axis objects: the axis fitted to the columns of all their segments together (axis_fit.h),
  // the centroid's (x, y) when the fit falls back. Others: the centroid's (x, y), outcome too_few_columns.
  AxisFit axis;
  // m: vertical-axis objects ‖axis − reference.xy‖, others ‖(centroid − reference).xy‖ (NaN if not
  // found or a structure).
  double horizontal_error = 0.0;
  double centroid_horizontal_error = 0.0;  // m, ‖(centroid − reference).xy‖ (the estimate before the axis fit)
  double position_error = 0.0;    // m, ‖centroid − reference‖ (NaN if not found or a structure)
  // Vertical extent of the matched segments against the object's visible part (exposed surface
  // samples in its bounds): the lowest bottom / highest top face of their voxels (NaN if not found).
  double true_bottom = 0.0, true_top = 0.0, map_bottom = 0.0, map_top = 0.0;
};

struct FalseObject {
  Vec3 centroid = Vec3::Zero();
  size_t voxels = 0;
  double volume = 0.0;  // m³
  std::string nearest;  // nearest true object (for the reader), and its distance by the match rule
  double nearest_distance = 0.0;
};

struct LocalisationMetrics {
  std::vector<ObjectLocalisation> objects;  // every object, in objects() order
  size_t segments = 0;         // segments of the map (SegmentationConfig)
  size_t object_voxels = 0;    // occupied voxels above the estimated floor
  size_t in_view = 0;          // objects expected (in line of sight of some frame)
  size_t found = 0;            // objects found (expected or not)
  std::vector<std::string> missing;           // objects not found
  std::vector<std::string> missing_in_view;   // of those, the expected ones: the real misses
  std::vector<FalseObject> false_objects;     // segments matched to no object
  // m, over found vertical-axis objects: the horizontal error of the axis (B's pylon figure). NaN if none.
  double mean_error = 0.0, max_error = 0.0;
  // m, the same objects' centroid_horizontal_error (the figure before the axis fit), for comparison.
  double mean_centroid_error = 0.0, max_centroid_error = 0.0;
  size_t axes_fitted = 0;  // found vertical-axis objects whose axis is a fitted circle, not a fallback
  // m, over found objects that are neither vertical-axis nor structures: the 3-D error. NaN if none.
  double mean_position_error = 0.0, max_position_error = 0.0;
};

struct PrPoint {
  double threshold = 0.0;  // P
  size_t occupied = 0;     // occupied voxels at P
  size_t surface = 0, phantom = 0, buried = 0;  // classes at P
  double precision = 0.0;     // surface precision at P (NaN if occupied == 0)
  double phantom_rate = 0.0;  // NaN if occupied == buried
  double recall = 0.0;        // NaN if no surface voxel
};

struct PrCurve {
  std::vector<PrPoint> points;  // in sweep_thresholds order
  // Trapezoid-rule area under surface precision(recall), see prCurveArea(). NaN if no point is defined.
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

// Phantom voxels by what the frames could say about them (identifiability.h), and the best phantom
// rate a map could reach at the same recall if every identifiable phantom were removed.
struct IdentifiabilityCounts {
  size_t free_space = 0;  // identifiable: in front of some frame's first return of its beam
  size_t silent_arc = 0;  // identifiable only by a silent arc behind the first return, before the last surface
  size_t silent_beyond = 0;  // identifiable only by a silent arc beyond its beam's last surface
  size_t shared = 0;      // unidentifiable: every frame that sees it has a surface on its arc
  size_t hidden = 0;      // unidentifiable: in some field of view, in no line of sight
  size_t unseen = 0;      // in no frame's field of view
  size_t identifiable() const { return free_space + silent_arc + silent_beyond; }
  size_t unidentifiable() const { return shared + hidden + unseen; }
  // unidentifiable / (occupied − buried − identifiable): the phantom rate with every identifiable
  // phantom removed and everything else kept (NaN if the denominator is 0).
  double best_phantom_rate = 0.0;
};

struct IdentifiabilityMetrics {
  IdentifiabilityConfig config;
  int elevation_rays = 0;  // evenly spaced rays per render column, before refinement
  size_t rays_cast = 0;    // over all frames
  IdentifiabilityCounts at_threshold;         // the phantoms at the main threshold
  std::vector<IdentifiabilityCounts> sweep;   // per sweep threshold, in pr_curve.points order
};

struct EvaluationResult {
  double voxel_size = 0.0;             // m
  std::string threshold_rule;          // "map classify (l >= ...)" or "P >= ..."
  double threshold_log_odds = 0.0;     // the log-odds an occupied voxel reaches
  size_t observed_voxels = 0;          // observed voxels in the region
  size_t frames = 0;                   // frames given for recall and expected objects
  size_t surface_samples = 0;          // surface samples drawn in the frames' view box
  size_t surface_samples_in_view = 0;  // of those, exposed and in some field of view
  VoxelClasses classes;
  RecallMetrics recall;
  SolidInclusiveMetrics solid_inclusive;
  LocalisationMetrics localisation;
  PrCurve pr_curve;
  std::vector<OpenWaterMetrics> open_water;     // one per configured region
  size_t open_water_observed = 0, open_water_occupied = 0;
  double open_water_fraction = 0.0;             // over all regions (NaN if none observed)
  std::optional<IdentifiabilityMetrics> identifiability;  // if MetricsConfig::identifiability is set
};

// The whole evaluation. `frames` are all frames integrated into the map (with none, recall is NaN
// and every object counts as expected). Throws std::invalid_argument on a bad config.
EvaluationResult evaluateMap(const VoxelSource& map, const GroundTruthGeometry& truth, const std::vector<FrameView>& frames,
                             const MetricsConfig& config = {});
inline EvaluationResult evaluateMap(const map::OccupancyMap& map, const GroundTruthGeometry& truth,
                                    const std::vector<FrameView>& frames, const MetricsConfig& config = {}) {
  return evaluateMap(MapVoxels(map), truth, frames, config);
}

enum class VoxelClass { kSurface, kNear, kPhantom, kBuried };
// The class of a voxel centred at c.
VoxelClass classifyVoxel(const GroundTruthGeometry& truth, const Vec3& centre, const MetricsConfig& config = {});

// The solid-inclusive truth: a surface passes within half the diagonal, √3·s/2, or c is inside a solid.
bool trulyOccupied(const GroundTruthGeometry& truth, const Vec3& centre, double voxel_size);

// Area under a precision–recall curve: points with undefined (NaN) precision or recall are dropped;
// the rest are sorted by recall (ties: higher precision first); the curve is held at the precision
// of the lowest-recall point from recall 0 up to it, then integrated with the trapezoid rule up to
// the highest recall reached and not beyond. A perfect map (P = R = 1 at every threshold) scores 1;
// a map that never reaches recall R scores at most R. NaN if no point is defined.
double prCurveArea(const std::vector<PrPoint>& points);

}  // namespace sonarmap::eval
