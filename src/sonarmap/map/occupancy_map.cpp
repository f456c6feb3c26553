#include "sonarmap/map/occupancy_map.h"

#include <cmath>
#include <stdexcept>

#include "sonarmap/map/log_odds.h"

namespace sonarmap::map {

void OccupancyMapConfig::validate() const {
  auto bad = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument("map." + field + ": " + why);
  };
  if (!(voxel_size > 0.0) || !std::isfinite(voxel_size)) bad("voxel_size_m", "must be positive and finite");
  if (!(clamp_low > 0.0 && clamp_low < 0.5)) bad("clamp_low", "must be in (0, 0.5)");
  if (!(clamp_high > 0.5 && clamp_high < 1.0)) bad("clamp_high", "must be in (0.5, 1)");
  if (!(occupancy_threshold > 0.5 && occupancy_threshold < 1.0)) bad("occupancy_threshold", "must be in (0.5, 1)");
  if (!(threshold_lambda > 0.0 && threshold_lambda <= 1.0)) bad("threshold_lambda", "must be in (0, 1]");
}

OccupancyMap::OccupancyMap(const OccupancyMapConfig& config)
    : config_((config.validate(), config)),
      layer_(config.voxel_size, config.block_size),
      clamp_low_(static_cast<float>(logit(config.clamp_low))),
      clamp_high_(static_cast<float>(logit(config.clamp_high))),
      occupied_log_odds_(static_cast<float>(scaledThresholdLogOdds(config.occupancy_threshold, config.threshold_lambda))) {}

Occupancy OccupancyMap::classify(const Vec3& point) const {
  const OccupancyVoxel* v = layer_.findVoxel(point);
  return v ? classify(*v) : Occupancy::kUnknown;
}

double OccupancyMap::probability(const Vec3& point) const {
  const OccupancyVoxel* v = layer_.findVoxel(point);
  return v && v->observations > 0 ? logistic(v->log_odds) : 0.5;
}

size_t OccupancyMap::countObserved() const {
  size_t n = 0;
  layer_.forEachVoxel([&](const Index3&, const OccupancyVoxel& v) { n += v.observations > 0; });
  return n;
}

size_t OccupancyMap::countOccupied() const {
  size_t n = 0;
  layer_.forEachVoxel([&](const Index3&, const OccupancyVoxel& v) { n += classify(v) == Occupancy::kOccupied; });
  return n;
}

}  // namespace sonarmap::map
