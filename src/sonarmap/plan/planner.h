#pragma once
// Shortest collision-free path for a spherical vehicle of radius R through an ESDF.
//
// Validity: a point is valid where the ESDF value of its voxel is ≥ R + margin. The ESDF counts
// unknown space as an obstacle by default (esdf.unknown_is_occupied), so the planner never routes
// through water nobody saw; the vehicle's own track is free (EsdfMap::addTrackSegment).
// The margin covers the discretisation: ESDF values are between voxel centres, so the true
// clearance of a point can be up to one voxel diagonal below its voxel's value (half a diagonal from
// the point to its voxel centre, half a diagonal from an obstacle voxel's centre to the surface).
//
// Algorithm (docs/esdf_planning.md says why this and not OMPL): the straight line where it is
// valid at every sample (no path is shorter; smoothing would end there too); otherwise A* over the valid voxels, 26-connected (a diagonal step only where every voxel
// of the box it spans is valid, so that the path is valid at every half-voxel sample, not only at
// voxel centres), Euclidean step costs, the free grid's own distance as heuristic; then
// clearance-keeping shortcut smoothing:
// each waypoint is joined to the farthest later one whose straight segment is valid at every
// sample (every half voxel). The result is no longer than the A* path and keeps R + margin.
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include "sonarmap/esdf/esdf_map.h"

namespace sonarmap::plan {

struct PlannerConfig {
  double radius = 0.5;  // m, the vehicle's radius R (a REMUS-class vehicle)
  // m, added to R for validity; 0.2 ≥ one voxel diagonal (0.17 m) at 0.1 m voxels, see above.
  double margin = 0.2;
  // A* gives up after this many expanded voxels (a bound on time and memory, ~100 B each).
  std::uint64_t max_expansions = 20'000'000;
  bool smooth = true;  // shortcut smoothing after A*

  void validate() const;  // throws std::invalid_argument naming the field ("plan.radius_m: …")
};

enum class PlanStatus {
  kSuccess,
  kNoPath,         // start and goal are valid but no valid path joins them (or max_expansions hit)
};

struct Clearance {
  double min = 0, mean = 0;  // m, ESDF values sampled along the path
  std::size_t samples = 0;
};

struct PlanResult {
  PlanStatus status = PlanStatus::kNoPath;
  std::string message;
  std::vector<Vec3> path;  // waypoints, start first (the exact start and goal points)
  double length = 0;                // m, along the path
  double straight_line_length = 0;  // m, start to goal
  Clearance clearance;              // sampled every half voxel
  double planning_time_s = 0;       // wall clock, A* and smoothing
  std::uint64_t expanded = 0;       // voxels expanded by A* (0: the straight line was valid, no A*)
  std::size_t raw_waypoints = 0;    // A* path before smoothing

  bool success() const { return status == PlanStatus::kSuccess; }
};

// Why a start or goal cannot be used, or "" when it can. Names the point ("start"/"goal").
std::string checkEndpoint(const esdf::EsdfMap& esdf, const Vec3& p, const PlannerConfig& config, const std::string& what);

// Throws std::invalid_argument (message from checkEndpoint) for an unusable start or goal.
PlanResult planPath(const esdf::EsdfMap& esdf, const Vec3& start, const Vec3& goal, const PlannerConfig& config = {});

// Samples a polyline every `step` metres (and at every vertex), calling fn(point).
template <class Fn>
void samplePolyline(const std::vector<Vec3>& path, double step, Fn&& fn);

// The planner's validity rule, for other planners over the same field (plan/ompl): the point's voxel
// lies in an allocated block and its ESDF value is >= `required` (R + margin); a segment is valid
// when every point sampled on it every half voxel is.
bool isValidPoint(const esdf::EsdfMap& esdf, const Vec3& p, double required);
bool isValidSegment(const esdf::EsdfMap& esdf, const Vec3& a, const Vec3& b, double required);

// The ESDF clearance along a polyline, sampled every `step` metres.
Clearance pathClearance(const esdf::EsdfMap& esdf, const std::vector<Vec3>& path, double step);
double pathLength(const std::vector<Vec3>& path);

// --- implementation of the template -------------------------------------------------------------
template <class Fn>
void samplePolyline(const std::vector<Vec3>& path, double step, Fn&& fn) {
  if (path.empty()) return;
  fn(path.front());
  for (size_t i = 1; i < path.size(); ++i) {
    const Vec3 d = path[i] - path[i - 1];
    const double len = d.norm();
    const int n = std::max(1, static_cast<int>(std::ceil(len / step)));
    for (int k = 1; k <= n; ++k) fn(path[i - 1] + d * (static_cast<double>(k) / n));
  }
}

}  // namespace sonarmap::plan
