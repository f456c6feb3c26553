#pragma once
// The axis of a vertical-axis object (a pile, a pylon) from the horizontal projection of its
// segment's occupied voxels, without the truth (docs/evaluation.md, "Objects", step 6).
//
// A pylon seen from one side is reconstructed as the arc of its face towards the sonar; the centroid
// of a half-circle arc of radius r lies 2r/π in front of the axis (0.57 m for a 0.9 m pylon). A
// circle fitted to the projected voxels removes that bias: its centre is the axis whatever part of
// the circle was seen.
//
// The fit, on the columns (x, y) of the voxels, each weighted by its voxel count:
//  1. Kåsa's algebraic fit (linear least squares of x² + y² + D x + E y + F = 0) on coordinates
//     centred on the weighted centroid and scaled to unit RMS radius, so that the normal matrix is
//     well conditioned whatever the map's origin;
//  2. geometric refinement (Gauss–Newton on Σ w (‖p − c‖ − R)², which removes Kåsa's bias towards
//     small circles on short arcs) with iterative outlier rejection: a column is an inlier while its
//     residual is within `outlier_sigmas` robust sigmas (1.4826 × the weighted median |residual|,
//     never below a voxel's quantisation σ = edge/√12).
// The fit is accepted only if all the checks below pass; otherwise the result is the weighted
// centroid (the estimate before this fit) and says why.
#include <cstddef>
#include <vector>

#include <Eigen/Core>

namespace sonarmap::eval {

struct AxisFitConfig {
  // Fewer columns than this: no fit (a circle has 3 unknowns; 8 leaves some redundancy to reject
  // an outlier).
  size_t min_columns = 8;
  // Degrees. The inliers' angular span around the fitted centre (360° minus the largest gap) must
  // reach this: below 60° the chord is shorter than the radius and a straight face (a wall, a box)
  // fits a large circle as well as a small one.
  double min_arc_deg = 60.0;
  // Voxel edges. The arc's depth (sagitta R·(1 − cos(span/2)); R·(1 − cos(span/2)) ≥ R past 180°)
  // must reach this, so that the curvature is resolved by the voxels at all: a 0.9 m pylon at 1 m
  // voxels never qualifies, at 0.1 m it does once a quarter circle (depth 2.6 voxels) is seen.
  // The depth must also reach `outlier_sigmas` robust sigmas of the inliers (the band an inlier may
  // lie in on either side of the circle): an arc shallower than its own band is held as well by a
  // straight strip, and a large circle through a thick blob (the bridge's 0.1 m pylon segments, 4–9 m
  // of lateral smear: fits of R 3–8 m at less than 3 sigmas of depth) says nothing about an axis.
  double min_depth_voxels = 2.0;
  // The inliers' robust residual sigma must stay below this fraction of the fitted radius: a filled
  // blob or a shapeless cluster is not a circle.
  double max_spread = 0.25;
  // Inlier weight over total weight must reach this (otherwise the "circle" is a minority of the
  // segment).
  double min_inlier_fraction = 0.5;
  // Robust sigmas: residual bound of an inlier.
  double outlier_sigmas = 3.0;

  void validate() const;  // throws std::invalid_argument naming the field
};

enum class AxisFitOutcome {
  kFitted,          // the circle's centre is the axis
  kTooFewColumns,   // fallback: fewer than min_columns
  kIllConditioned,  // fallback: collinear or coincident columns, no circle, or no convergence
  kArcTooShort,     // fallback: span below min_arc_deg
  kArcTooShallow,   // fallback: depth below min_depth_voxels or below outlier_sigmas × spread
  kTooScattered,    // fallback: spread above max_spread or too few inliers
};

const char* toString(AxisFitOutcome outcome);  // "fitted", "too_few_columns", …

struct AxisColumn {
  Eigen::Vector2d xy = Eigen::Vector2d::Zero();  // column centre, m
  double weight = 1.0;                           // its voxel count
};

struct AxisFit {
  AxisFitOutcome outcome = AxisFitOutcome::kTooFewColumns;
  Eigen::Vector2d axis = Eigen::Vector2d::Zero();      // fitted centre, or the weighted centroid
  Eigen::Vector2d centroid = Eigen::Vector2d::Zero();  // weighted centroid (the fallback)
  // The last circle computed (NaN where the fit stopped before it): radius m, inliers' span degrees,
  // robust residual sigma m, inlier columns.
  double radius = 0.0, arc_deg = 0.0, spread = 0.0;
  size_t columns = 0, inliers = 0;
  bool fitted() const { return outcome == AxisFitOutcome::kFitted; }
};

// The axis of the columns of a map of edge `voxel_size` (m). Deterministic: the result does not
// depend on the order of `columns` beyond floating-point rounding.
AxisFit fitVerticalAxis(const std::vector<AxisColumn>& columns, double voxel_size, const AxisFitConfig& config = {});

}  // namespace sonarmap::eval
