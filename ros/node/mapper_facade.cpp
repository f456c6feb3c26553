#include "mapper_facade.h"

#include "sonarmap/engine/mapper.h"
#include "sonarmap/io/config.h"

namespace sonarmap::ros1 {

MapperFacade::MapperFacade(const std::string& config_yaml, const std::string& context, std::vector<SonarDescription> sensors) {
  mapper_ = std::make_unique<engine::Mapper>(io::parseMappingConfig(config_yaml, context), std::move(sensors));
}

MapperFacade::~MapperFacade() = default;

std::size_t MapperFacade::queueCapacity() const { return mapper_->config().mapper.queue_capacity; }
double MapperFacade::voxelSize() const { return mapper_->config().map.voxel_size; }

void MapperFacade::pushPose(double t, const Pose& world_from_robot) { mapper_->pushPose(t, world_from_robot); }
void MapperFacade::pushFrame(std::size_t sensor, double t, PolarImage image) { mapper_->pushFrame(sensor, t, std::move(image)); }

EngineStats MapperFacade::stats() const {
  const engine::MapperStats s = mapper_->stats();
  EngineStats out;
  for (const engine::SensorStats& q : s.sensors)
    out.sensors.push_back({q.sensor, q.queued, q.pushed, q.applied, q.dropped_overload, q.dropped_pose_timeout, q.dropped_no_pose, q.rejected});
  out.poses = s.poses;
  out.poses_rejected = s.poses_rejected;
  out.pose_buffer = s.pose_buffer;
  out.latency_count = s.latency.count;
  out.latency_mean_s = s.latency.mean_s;
  out.latency_max_s = s.latency.max_s;
  out.queued_mean_s = s.queued.mean_s;
  out.prepare_mean_s = s.prepare.mean_s;
  out.wait_mean_s = s.wait.mean_s;
  out.apply_mean_s = s.apply.mean_s;
  out.resident_blocks = s.resident_blocks;
  out.stored_blocks = s.stored_blocks;
  return out;
}

std::vector<map::Index3> MapperFacade::takeChangedBlocks() { return mapper_->takeChangedBlocks(); }
map::OccupancyMap MapperFacade::snapshot(bool include_stored) const { return mapper_->snapshot(include_stored); }
map::OccupancyMap MapperFacade::snapshotBlocks(const std::vector<map::Index3>& blocks) const { return mapper_->snapshotBlocks(blocks); }
void MapperFacade::resetMap(map::OccupancyMap map) { mapper_->resetMap(std::move(map)); }
void MapperFacade::clearMap() { mapper_->clearMap(); }

}  // namespace sonarmap::ros1
