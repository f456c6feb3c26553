#include "sonarmap/integrate/elevation_attribution.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "sonarmap/geometry/spherical.h"
#include "sonarmap/model/sensor_model.h"

namespace sonarmap::integrate {

void ElevationAttributionConfig::validate() const {
  if (!std::isfinite(exponent) || exponent < 0.0)
    throw std::invalid_argument("integrator.elevation_attribution_exponent: must be finite and >= 0, got " + std::to_string(exponent));
  if (!std::isfinite(max_weight) || max_weight < 1.0)
    throw std::invalid_argument("integrator.elevation_attribution_max_weight: must be finite and >= 1, got " + std::to_string(max_weight));
}

size_t attributeElevationToMap(model::ProbabilityTensor& tensor, const SonarDescription& sonar,
                               const map::OccupancyMap& map, const Pose& world_from_sonar,
                               const ElevationAttributionConfig& config) {
  if (!config.enabled) return 0;
  config.validate();
  const int levels = tensor.levels(), bins = tensor.rangeBins(), beams = tensor.beams();
  if (levels < 2) return 0;  // one level: nothing to share out
  const auto& elevations = tensor.levelElevations();
  const Mat3 rot = world_from_sonar.rotationMatrix();
  const Vec3 origin = world_from_sonar.position();
  std::vector<double> cos_el(static_cast<size_t>(levels)), sin_el(static_cast<size_t>(levels));
  for (int l = 0; l < levels; ++l) {
    cos_el[static_cast<size_t>(l)] = std::cos(elevations[static_cast<size_t>(l)]);
    sin_el[static_cast<size_t>(l)] = std::sin(elevations[static_cast<size_t>(l)]);
  }
  const auto& layer = map.layer();
  std::atomic<size_t> arcs{0};
  tbb::parallel_for(tbb::blocked_range<int>(0, bins), [&](const tbb::blocked_range<int>& rows) {
    std::vector<double> prob(static_cast<size_t>(levels));
    size_t local = 0;
    for (int i = rows.begin(); i != rows.end(); ++i) {
      const double r = sonar.binCentre(i);
      for (int j = 0; j < beams; ++j) {
        double mass = 0.0, weighted = 0.0;
        const double az = sonar.bearings[static_cast<size_t>(j)];
        const double ca = std::cos(az), sa = std::sin(az);
        for (int l = 0; l < levels; ++l) {
          const float t = tensor.at(l, i, j);
          if (!(t > 0.0f)) continue;
          const double c = cos_el[static_cast<size_t>(l)];
          const Vec3 p = origin + rot * Vec3(r * ca * c, r * sa * c, r * sin_el[static_cast<size_t>(l)]);
          const map::OccupancyVoxel* v = layer.findVoxel(p);
          const double pi = v && v->observations > 0 ? model::logistic(v->log_odds) : 0.5;
          prob[static_cast<size_t>(l)] = pi;
          mass += t;
          weighted += t * pi;
        }
        if (!(mass > 0.0)) continue;
        const double mean = weighted / mass;
        for (int l = 0; l < levels; ++l) {
          float& t = tensor.at(l, i, j);
          if (!(t > 0.0f)) continue;
          const double w = std::min(config.max_weight, std::pow(prob[static_cast<size_t>(l)] / mean, config.exponent));
          t = static_cast<float>(t * w);
        }
        ++local;
      }
    }
    arcs += local;
  });
  return arcs.load();
}

}  // namespace sonarmap::integrate
