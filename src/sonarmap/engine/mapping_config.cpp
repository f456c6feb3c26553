#include "sonarmap/engine/mapping_config.h"

#include <cmath>
#include <stdexcept>

namespace sonarmap::engine {

void NavigationConfig::validate() const {
  if (!std::isfinite(clock_offset_s)) throw std::invalid_argument("navigation.clock_offset_s: must be finite");
  if (!(max_pose_gap_s > 0.0) || !std::isfinite(max_pose_gap_s))
    throw std::invalid_argument("navigation.max_pose_gap_s: must be positive and finite");
}

std::string toString(OverloadPolicy policy) { return policy == OverloadPolicy::kBlock ? "block" : "drop_oldest"; }

OverloadPolicy overloadPolicyFromString(const std::string& s) {
  if (s == "drop_oldest") return OverloadPolicy::kDropOldest;
  if (s == "block") return OverloadPolicy::kBlock;
  throw std::invalid_argument("mapper.overload: unknown policy '" + s + "' (expected drop_oldest or block)");
}

void MapperConfig::validate() const {
  if (queue_capacity < 1) throw std::invalid_argument("mapper.queue_capacity: must be at least 1");
  if (!(max_pose_wait_s >= 0.0) || !std::isfinite(max_pose_wait_s))
    throw std::invalid_argument("mapper.max_pose_wait_s: must be finite and >= 0");
  if (!(pose_history_s >= 0.0) || !std::isfinite(pose_history_s))
    throw std::invalid_argument("mapper.pose_history_s: must be finite and >= 0 (0 keeps every pose)");
  if (!(max_block_distance_from_vehicle_m >= 0.0) || !std::isfinite(max_block_distance_from_vehicle_m))
    throw std::invalid_argument("mapper.max_block_distance_from_vehicle_m: must be finite and >= 0 (0 = no bound)");
}

const integrate::TensorIntegratorConfig& MappingConfig::integratorFor(const std::string& id) const {
  const auto it = sensors.find(id);
  return it == sensors.end() ? integrator : it->second;
}

const integrate::SensorChainConfig& MappingConfig::chainFor(const std::string& id) const {
  const auto it = sensor_chains.find(id);
  return it == sensor_chains.end() ? chain : it->second;
}

void MappingConfig::validate() const {
  integrator.validate();
  map.validate();
  if (map.block_size < 1 || map.block_size > 256 || (map.block_size & (map.block_size - 1)) != 0)
    throw std::invalid_argument("map.block_size: must be a power of two in [1, 256], got " + std::to_string(map.block_size));
  navigation.validate();
  mapper.validate();
  esdf.validate();
  chain.validate();
  for (const auto& [id, c] : sensors) {
    try {
      c.validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("sensors." + id + "." + e.what());
    }
  }
  for (const auto& [id, c] : sensor_chains) {
    try {
      c.validate();
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("sensors." + id + "." + e.what());
    }
  }
}

}  // namespace sonarmap::engine
