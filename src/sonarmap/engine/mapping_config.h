#pragma once
// The configuration of a mapping run, as plain structs (no parser types): preprocessing, sensor model,
// integrator, map, navigation, fusion, the streaming mapper, the ESDF, and optional per-sensor overrides. The
// YAML and JSON forms live in sonarmap/io/config.h; `sonarmap config --defaults` documents every field.
//
// Angles are radians in the structs (degrees in the YAML).
#include <cstddef>
#include <map>
#include <string>

#include "sonarmap/esdf/esdf_map.h"
#include "sonarmap/integrate/multi_sensor.h"
#include "sonarmap/integrate/sensor_chain.h"
#include "sonarmap/integrate/tensor_integrator.h"
#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::engine {

struct NavigationConfig {
  // Added to every sonar frame time to get the navigation (poses.csv) time: t_nav = t_sonar + offset.
  // Source B logged sonar and vehicle state on different clocks and needed one fixed offset.
  double clock_offset_s = 0.0;
  // Largest allowed interval between the two pose samples around a frame; a frame in a longer gap is
  // an error (interpolating across lost navigation would misplace the whole image). 1 s suits
  // navigation logged at ≥ 2 Hz.
  double max_pose_gap_s = 1.0;

  void validate() const;  // throws std::invalid_argument("navigation.…")
};

// What a full per-sensor queue does with one more frame.
enum class OverloadPolicy {
  kDropOldest,  // drop the sensor's oldest waiting frame and count it: bounded latency and memory (online)
  kBlock,       // pushFrame waits for room: never drops (offline, `sonarmap map`)
};
std::string toString(OverloadPolicy policy);                     // "drop_oldest" | "block"
OverloadPolicy overloadPolicyFromString(const std::string& s);  // throws std::invalid_argument

// The streaming mapper (engine/mapper.h). Times are on the sonar clock.
struct MapperConfig {
  // Frames per sensor that may wait (for their poses, preparation or integration). 8 frames hold
  // about a second of a 10 Hz sonar: enough to ride out a slow frame, small enough to keep latency.
  std::size_t queue_capacity = 8;
  OverloadPolicy overload = OverloadPolicy::kDropOldest;
  // A frame waits for the pose after it until the newest input (pose or frame) is this much later
  // than the frame; then it is dropped and counted. Measured in stream time, not wall time, so a bag
  // played at any speed gives the same map. 2 s covers navigation that lags the sonar by ~1 s.
  double max_pose_wait_s = 2.0;
  // Poses older than (newest pose − this) are forgotten; 0 keeps every pose. 60 s bounds the buffer
  // of an online mission (~1200 poses at 20 Hz) while covering any frame that can still be waiting.
  double pose_history_s = 60.0;
  // Memory bound in the spirit of Voxblox's max_block_distance_from_body: blocks whose centre is
  // farther than this from the vehicle are evicted (to the block store, if one is given, and
  // reloaded when the vehicle returns). 0 = no bound. Keep it above the sonar's range.
  double max_block_distance_from_vehicle_m = 0.0;

  void validate() const;  // throws std::invalid_argument("mapper.…")
};

struct MappingConfig {
  // Model, preprocessing and free-space settings used for every sensor without an override.
  integrate::TensorIntegratorConfig integrator;
  map::OccupancyMapConfig map;
  NavigationConfig navigation;
  integrate::FusionMode fusion = integrate::FusionMode::kSharedMap;
  MapperConfig mapper;
  // The ESDF of `sonarmap map --esdf` (its flags override these); documented in esdf/esdf_map.h.
  esdf::EsdfConfig esdf;
  // Per-sensor integrator configs (complete: the global one with the sensor's overrides applied).
  std::map<std::string, integrate::TensorIntegratorConfig> sensors;
  // Which chain turns images into map updates (model.kind): source A's tensor, or source B's learned
  // model with forward projection (integrate/sensor_chain.h), for every sensor without an override.
  integrate::SensorChainConfig chain;
  // Per-sensor chains (complete, like `sensors`; a sensor with an override in `sensors` has one here).
  std::map<std::string, integrate::SensorChainConfig> sensor_chains;

  // The config of sensor `id`: its override, or the global integrator config.
  const integrate::TensorIntegratorConfig& integratorFor(const std::string& id) const;
  const integrate::SensorChainConfig& chainFor(const std::string& id) const;
  void validate() const;  // every part; throws std::invalid_argument naming the field
};

}  // namespace sonarmap::engine
