#pragma once
// Map-quality check of the benchmark: an optimised integrator's map against the plain reference
// integrator's (integrate::integrateReference) on the same frame.
#include <cstdint>

#include "sonarmap/integrate/tensor_integrator.h"
#include "sonarmap/map/occupancy_map.h"
#include "sonarmap/perf/bench_cases.h"

namespace sonarmap::perf {

struct MapDifference {
  double max_abs_log_odds = 0;            // over voxels observed in either map (unobserved = 0)
  std::uint64_t observed_mismatches = 0;  // observed in one map only, or with different counts
  std::uint64_t class_mismatches = 0;     // classify() differs
  std::uint64_t compared = 0;             // voxels observed in either map
};

// Voxel by voxel over the union of both maps' observed voxels (same grid required: throws
// std::invalid_argument otherwise).
MapDifference compareMaps(const map::OccupancyMap& a, const map::OccupancyMap& b);

// One frame into two empty maps: TensorIntegrator::integrate and integrateReference with `config`.
MapDifference compareWithReference(const BenchFrame& frame, const integrate::TensorIntegratorConfig& config);

}  // namespace sonarmap::perf
