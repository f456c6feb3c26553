#pragma once
// The same planning problem as plan::planPath, solved by OMPL's sampling-based planners: the state
// space is R³ bounded by the ESDF's allocated blocks, a state is valid by plan::isValidPoint (ESDF ≥
// R + margin) and a motion by plan::isValidSegment (every half voxel). It exists to choose the
// planner by measurement (docs/esdf_planning.md, `sonarmap_plan_compare`); OMPL (libompl-dev, Boost)
// stays out of the core: this is the optional component sonarmap::plan_ompl.
#include <cstdint>
#include <string>

#include "sonarmap/plan/planner.h"

namespace sonarmap::plan {

enum class OmplAlgorithm { kRrtConnect, kRrtStar, kInformedRrtStar, kBitStar };
std::string toString(OmplAlgorithm algorithm);                 // "rrt_connect" | "rrt_star" | "informed_rrt_star" | "bit_star"
OmplAlgorithm omplAlgorithmFromString(const std::string& name);  // throws std::invalid_argument

struct OmplPlannerConfig {
  OmplAlgorithm algorithm = OmplAlgorithm::kBitStar;
  // Wall-clock budget (s). Asymptotically optimal planners use all of it to improve the path;
  // RRT-Connect stops at its first solution.
  double time_limit_s = 1.0;
  // OMPL's path simplification (shortcuts + B-spline smoothing, re-checked for validity) afterwards.
  bool simplify = true;

  void validate() const;  // throws std::invalid_argument naming the field
};

// Seeds OMPL's process-wide random generator. OMPL accepts this only before its first random number in
// the process (later calls are ignored with an OMPL error message), so call it once, before planning.
void setOmplSeed(std::uint32_t seed);

// Throws std::invalid_argument for an unusable start or goal (plan::checkEndpoint's message).
// The result is reported as planPath's: success (an exact solution only), length, clearance sampled
// every half voxel, planning time (setup + solve + simplification).
PlanResult planPathOmpl(const esdf::EsdfMap& esdf, const Vec3& start, const Vec3& goal, const PlannerConfig& config,
                        const OmplPlannerConfig& ompl = {});

}  // namespace sonarmap::plan
