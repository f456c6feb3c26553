// Links sonarmap::eval alone: scores a hand-built map against an analytic ground truth. The install
// test checks that this binary loads neither Embree nor assimp (the metrics need no simulator).
#include <cstdio>

#include "sonarmap/eval/analytic_ground_truth.h"
#include "sonarmap/eval/metrics.h"

int main() {
  using namespace sonarmap;
  eval::AnalyticGroundTruth truth;
  truth.addPlane(Vec3::Zero(), Vec3::UnitZ());
  map::OccupancyMapConfig config;
  config.voxel_size = 0.5;
  map::OccupancyMap m(config);
  for (int x = 0; x < 4; ++x) {
    auto& v = m.layer().allocateVoxel(m.layer().pointToVoxel(Vec3(0.25 + 0.5 * x, 0.25, 0.25)));
    v.log_odds = 2.0f;
    v.observations = 1;
  }
  const eval::EvaluationResult r = eval::evaluateMap(m, truth, {});
  std::printf("eval consumer: %zu occupied, %zu surface\n", r.classes.occupied, r.classes.surface);
  return r.classes.occupied == 4 && r.classes.surface == 4 ? 0 : 1;
}
