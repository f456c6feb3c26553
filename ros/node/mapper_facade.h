#pragma once
// The node's view of the streaming Mapper (engine/mapper.h) and of the mapping config parser, behind
// a header that is valid C++17: ROS 1's message headers compile only as C++17, while the engine and
// io headers use C++20. mapper_facade.cpp is the one node file built as C++20.
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "sonarmap/geometry/pose.h"
#include "sonarmap/geometry/sonar.h"
#include "sonarmap/image/polar_image.h"
#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::engine {
class Mapper;
}

namespace sonarmap::ros1 {

struct SensorQueueStats {
  std::string sensor;
  std::size_t queued = 0;
  std::uint64_t pushed = 0, applied = 0, dropped_overload = 0, dropped_pose_timeout = 0, dropped_no_pose = 0, rejected = 0;
};

struct EngineStats {
  std::vector<SensorQueueStats> sensors;
  std::uint64_t poses = 0, poses_rejected = 0;
  std::size_t pose_buffer = 0;
  std::uint64_t latency_count = 0;
  // push → applied, and its stages (engine::FrameUpdate): queued, prepare, wait (for poses or the
  // previous frame), apply.
  double latency_mean_s = 0, latency_max_s = 0, queued_mean_s = 0, prepare_mean_s = 0, wait_mean_s = 0, apply_mean_s = 0;
  std::size_t resident_blocks = 0, stored_blocks = 0;
};

class MapperFacade {
 public:
  // `config_yaml`: a mapping config document (the names of `sonarmap config --defaults`); `context`
  // names its source in errors. Throws std::invalid_argument for a bad config or sensors.
  MapperFacade(const std::string& config_yaml, const std::string& context, std::vector<SonarDescription> sensors);
  ~MapperFacade();
  MapperFacade(const MapperFacade&) = delete;
  MapperFacade& operator=(const MapperFacade&) = delete;

  std::size_t queueCapacity() const;
  double voxelSize() const;

  // Mapper::pushPose / pushFrame: throw std::invalid_argument when the Mapper rejects the input.
  void pushPose(double t, const Pose& world_from_robot);
  void pushFrame(std::size_t sensor, double t, PolarImage image);

  EngineStats stats() const;
  std::vector<map::Index3> takeChangedBlocks();
  map::OccupancyMap snapshot(bool include_stored) const;
  map::OccupancyMap snapshotBlocks(const std::vector<map::Index3>& blocks) const;
  void resetMap(map::OccupancyMap map);
  void clearMap();

 private:
  std::unique_ptr<engine::Mapper> mapper_;
};

}  // namespace sonarmap::ros1
