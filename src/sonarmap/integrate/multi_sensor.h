#pragma once
// Several sonars on one vehicle (SPEC §1, §5; B IV.C). Each sensor has its own mounting H_RS
// (SonarDescription::mounting) and its own integrator config; a frame of sensor s taken at vehicle pose
// H_IR is integrated at world_from_sonar = H_IR · H_RS.
//
// Fusion modes:
//   * kSharedMap: one OccupancyMap updated by every sensor (log-odds of all frames add up, then clamp).
//   * kPerSensorLayers: one OccupancyMap per sensor; queries and exports combine the layers with the
//     independent opinion pool [B 4-6], generalised to N sensors:
//         P = Π P_i / (Π P_i + Π (1 − P_i))
//     which, with the ½ prior of every layer, is exactly the sum of the layers' log-odds. An
//     unobserved voxel of a layer contributes P = ½ (log-odds 0). The fused value is clamped to the
//     map's limits (as a single map would be).
// With no clamping reached, both modes give the same log-odds (up to float rounding); once a layer
// saturates they differ: per-sensor clamping keeps one sensor's certainty from being cancelled by
// another's, which is B's argument for independent grids.
#include <span>
#include <string>
#include <vector>

#include "sonarmap/integrate/sensor_chain.h"
#include "sonarmap/integrate/tensor_integrator.h"

namespace sonarmap::integrate {

enum class FusionMode { kSharedMap, kPerSensorLayers };
std::string toString(FusionMode mode);                   // "shared_map" | "per_sensor_layers"
FusionMode fusionModeFromString(const std::string& s);  // throws std::invalid_argument

struct SensorSetup {
  SonarDescription sonar;             // including its mounting H_RS on the vehicle
  TensorIntegratorConfig integrator;  // this sensor's model, preprocessing and free-space settings
  SensorChainConfig chain = {};       // source A's tensor (default) or source B's learned chain
};

struct MultiSensorConfig {
  FusionMode fusion = FusionMode::kSharedMap;  // simplest; per-sensor layers cost one map per sensor
  map::OccupancyMapConfig map;                 // the shared map, or every layer (same grid for all)
};

// Independent opinion pool [B 4-6] of N probabilities (N = 0 → ½).
double independentOpinionPool(std::span<const double> probabilities);

// The fused map of per-sensor layers (all on the same grid): every voxel observed by any layer gets
// the sum of the layers' log-odds, clamped to `config`'s limits, and the sum of their observation
// counts. Throws std::invalid_argument if the layers' voxel or block sizes differ from `config`.
map::OccupancyMap fuseLayers(std::span<const map::OccupancyMap* const> layers, const map::OccupancyMapConfig& config);

class MultiSensorIntegrator {
 public:
  MultiSensorIntegrator(const MultiSensorConfig& config, std::vector<SensorSetup> sensors);

  const MultiSensorConfig& config() const { return config_; }
  size_t sensorCount() const { return sensors_.size(); }
  const SensorSetup& sensor(size_t index) const { return sensors_.at(index); }
  size_t sensorIndex(const std::string& id) const;  // throws std::invalid_argument for an unknown id

  // One raw image of sensor `index` taken at vehicle pose H_IR.
  FrameStats integrate(size_t index, const Pose& world_from_robot, const PolarImage& raw_image);

  // kSharedMap: the map. kPerSensorLayers: throws std::logic_error (use layer() or fusedMap()).
  const map::OccupancyMap& sharedMap() const;
  // kPerSensorLayers: sensor `index`'s layer. kSharedMap: throws std::logic_error.
  const map::OccupancyMap& layer(size_t index) const;

  // Fused log-odds at a point (shared map: its value; layers: the pool, clamped); 0 if unobserved.
  double fusedLogOdds(const Vec3& point) const;
  double fusedProbability(const Vec3& point) const;  // ½ where nothing is known
  // The map to export: a copy of the shared map, or fuseLayers() of the layers.
  map::OccupancyMap fusedMap() const;

 private:
  MultiSensorConfig config_;
  std::vector<SensorSetup> sensors_;
  std::vector<SensorChain> integrators_;
  std::vector<map::OccupancyMap> maps_;  // one (shared) or one per sensor
};

}  // namespace sonarmap::integrate
