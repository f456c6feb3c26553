#include "sonarmap/integrate/multi_sensor.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <unordered_map>

#include "sonarmap/model/sensor_model.h"

namespace sonarmap::integrate {

std::string toString(FusionMode mode) { return mode == FusionMode::kSharedMap ? "shared_map" : "per_sensor_layers"; }

FusionMode fusionModeFromString(const std::string& s) {
  if (s == "shared_map") return FusionMode::kSharedMap;
  if (s == "per_sensor_layers") return FusionMode::kPerSensorLayers;
  throw std::invalid_argument("fusion.mode: unknown mode '" + s + "' (expected shared_map or per_sensor_layers)");
}

double independentOpinionPool(std::span<const double> probabilities) {
  if (probabilities.empty()) return 0.5;
  bool certain_occupied = false, certain_empty = false;
  for (double p : probabilities) {
    if (!(p >= 0.0 && p <= 1.0)) throw std::invalid_argument("independentOpinionPool: probability outside [0, 1]");
    certain_occupied |= p == 1.0;
    certain_empty |= p == 0.0;
  }
  if (certain_occupied && certain_empty)
    throw std::invalid_argument("independentOpinionPool: a certainly occupied and a certainly empty opinion");
  if (certain_occupied) return 1.0;
  if (certain_empty) return 0.0;
  // Π P / (Π P + Π (1 − P)) = logistic(Σ logit P): the same value without the products' underflow.
  double l = 0.0;
  for (double p : probabilities) l += model::logit(p);
  return model::logistic(l);
}

map::OccupancyMap fuseLayers(std::span<const map::OccupancyMap* const> layers, const map::OccupancyMapConfig& config) {
  map::OccupancyMap fused(config);
  auto& out = fused.layer();
  for (const map::OccupancyMap* layer : layers) {
    if (!layer) throw std::invalid_argument("fuseLayers: null layer");
    if (layer->layer().voxelSize() != out.voxelSize() || layer->layer().blockSize() != out.blockSize())
      throw std::invalid_argument("fuseLayers: every layer must use the fused map's voxel_size and block_size");
  }
  // Sum first (unclamped, in double), clamp once at the end: the pool of the layers' final values.
  std::unordered_map<map::Index3, std::vector<double>, map::Index3Hash> sums;
  const size_t per_block = static_cast<size_t>(out.blockSize()) * out.blockSize() * out.blockSize();
  for (const map::OccupancyMap* layer : layers)
    for (const auto& [index, block] : layer->layer().blocks()) {
      bool any = false;
      for (const auto& v : block->voxels()) any |= v.observations > 0;
      if (!any) continue;
      auto& sum = sums[index];
      if (sum.empty()) sum.assign(per_block, 0.0);
      auto& target = out.allocateBlock(index);
      for (size_t i = 0; i < per_block; ++i) {
        const auto& v = block->voxels()[i];
        if (v.observations == 0) continue;
        sum[i] += v.log_odds;
        target.voxels()[i].observations += v.observations;
      }
    }
  for (auto& [index, sum] : sums) {
    auto& target = *out.findBlock(index);
    for (size_t i = 0; i < per_block; ++i)
      target.voxels()[i].log_odds = static_cast<float>(std::clamp(sum[i], static_cast<double>(fused.clampLow()),
                                                                  static_cast<double>(fused.clampHigh())));
  }
  return fused;
}

MultiSensorIntegrator::MultiSensorIntegrator(const MultiSensorConfig& config, std::vector<SensorSetup> sensors)
    : config_(config), sensors_(std::move(sensors)) {
  config_.map.validate();
  if (sensors_.empty()) throw std::invalid_argument("sensors: at least one sensor is required");
  for (size_t i = 0; i < sensors_.size(); ++i) {
    sensors_[i].sonar.validate();
    for (size_t j = 0; j < i; ++j)
      if (sensors_[j].sonar.id == sensors_[i].sonar.id)
        throw std::invalid_argument("sensors: duplicate sensor id '" + sensors_[i].sonar.id + "'");
    integrators_.emplace_back(sensors_[i].integrator, sensors_[i].chain);
    if (sensors_[i].chain.kind == ModelKind::kLearned)
      checkLearnedModelFits(*sensors_[i].chain.learned_model, sensors_[i].sonar, sensors_[i].chain.learned_model_file);
  }
  const size_t maps = config_.fusion == FusionMode::kSharedMap ? 1 : sensors_.size();
  for (size_t i = 0; i < maps; ++i) maps_.emplace_back(config_.map);
}

size_t MultiSensorIntegrator::sensorIndex(const std::string& id) const {
  for (size_t i = 0; i < sensors_.size(); ++i)
    if (sensors_[i].sonar.id == id) return i;
  throw std::invalid_argument("sensor: unknown sensor id '" + id + "'");
}

FrameStats MultiSensorIntegrator::integrate(size_t index, const Pose& world_from_robot, const PolarImage& raw_image) {
  if (index >= sensors_.size()) throw std::invalid_argument("sensor index " + std::to_string(index) + " out of range");
  const SonarDescription& sonar = sensors_[index].sonar;
  map::OccupancyMap& target = maps_[config_.fusion == FusionMode::kSharedMap ? 0 : index];
  return integrators_[index].integrate(target, sonar, world_from_robot * sonar.mounting, raw_image);
}

const map::OccupancyMap& MultiSensorIntegrator::sharedMap() const {
  if (config_.fusion != FusionMode::kSharedMap) throw std::logic_error("sharedMap(): the integrator keeps per-sensor layers");
  return maps_[0];
}

const map::OccupancyMap& MultiSensorIntegrator::layer(size_t index) const {
  if (config_.fusion != FusionMode::kPerSensorLayers) throw std::logic_error("layer(): the integrator keeps one shared map");
  return maps_.at(index);
}

double MultiSensorIntegrator::fusedLogOdds(const Vec3& point) const {
  if (config_.fusion == FusionMode::kSharedMap) {
    const map::OccupancyVoxel* v = maps_[0].layer().findVoxel(point);
    return v && v->observations > 0 ? v->log_odds : 0.0;
  }
  double sum = 0.0;
  for (const auto& m : maps_) {
    const map::OccupancyVoxel* v = m.layer().findVoxel(point);
    if (v && v->observations > 0) sum += v->log_odds;
  }
  return std::clamp(sum, static_cast<double>(maps_[0].clampLow()), static_cast<double>(maps_[0].clampHigh()));
}

double MultiSensorIntegrator::fusedProbability(const Vec3& point) const { return model::logistic(fusedLogOdds(point)); }

map::OccupancyMap MultiSensorIntegrator::fusedMap() const {
  std::vector<const map::OccupancyMap*> layers;
  for (const auto& m : maps_) layers.push_back(&m);
  return fuseLayers(layers, config_.map);
}

}  // namespace sonarmap::integrate
