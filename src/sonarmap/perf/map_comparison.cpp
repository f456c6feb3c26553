#include "sonarmap/perf/map_comparison.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sonarmap/perf/frame_runners.h"

namespace sonarmap::perf {

namespace {
// Visits the observed voxels of `a`, passing the matching voxel of `b` (or an unobserved one).
template <class Fn>
void forObserved(const map::OccupancyMap& a, const map::OccupancyMap& b, Fn&& fn) {
  static const map::OccupancyVoxel kUnobserved{};
  a.layer().forEachVoxel([&](const map::Index3& index, const map::OccupancyVoxel& va) {
    if (va.observations == 0) return;
    const map::OccupancyVoxel* vb = b.layer().findVoxel(index);
    fn(va, vb ? *vb : kUnobserved);
  });
}
}  // namespace

MapDifference compareMaps(const map::OccupancyMap& a, const map::OccupancyMap& b) {
  if (a.layer().voxelSize() != b.layer().voxelSize() || a.layer().blockSize() != b.layer().blockSize())
    throw std::invalid_argument("compareMaps: the maps have different grids");
  MapDifference d;
  // x: the voxel of a, y: the voxel of b at the same index.
  auto visit = [&](const map::OccupancyVoxel& x, const map::OccupancyVoxel& y) {
    ++d.compared;
    d.max_abs_log_odds = std::max(d.max_abs_log_odds, static_cast<double>(std::abs(x.log_odds - y.log_odds)));
    d.observed_mismatches += x.observations != y.observations;
    d.class_mismatches += a.classify(x) != b.classify(y);
  };
  forObserved(a, b, [&](const map::OccupancyVoxel& x, const map::OccupancyVoxel& y) { visit(x, y); });
  forObserved(b, a, [&](const map::OccupancyVoxel& y, const map::OccupancyVoxel& x) {
    if (x.observations == 0) visit(x, y);  // observed in b only (the rest was visited from a)
  });
  return d;
}

MapDifference compareWithReference(const BenchFrame& frame, const integrate::TensorIntegratorConfig& config) {
  map::OccupancyMap fast(benchMapConfig(frame.bench)), reference(benchMapConfig(frame.bench));
  const integrate::TensorIntegrator integrator(config);
  for (size_t i = 0; i < frame.images.size(); ++i) {
    const Pose pose = frame.bench.vehicle * frame.bench.sonars[i].mounting;
    integrator.integrate(fast, frame.bench.sonars[i], pose, frame.images[i]);
    integrate::integrateReference(config, reference, frame.bench.sonars[i], pose, frame.images[i]);
  }
  return compareMaps(fast, reference);
}

}  // namespace sonarmap::perf
