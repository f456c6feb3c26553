#include "mapper_facade.h"

#include <optional>
#include <stdexcept>

#include "sonarmap/engine/mapper.h"
#include "sonarmap/esdf/esdf_map.h"
#include "sonarmap/io/config.h"
#include "sonarmap/io/esdf_file.h"
#include "sonarmap/plan/planner.h"

namespace sonarmap::ros1 {

void writeTrackFile(const std::vector<Vec3>& track, const std::string& path) { io::writeTrackCsv(track, path); }
std::vector<Vec3> readTrackFile(const std::string& path) { return io::readTrackCsv(path); }

// The incremental ESDF over the Mapper's live shared map, updated on the integration thread after
// each frame exactly as `sonarmap map --esdf` does (the first frame creates it; each frame adds its
// track segment and updates the blocks it changed), so the node's field equals that command's.
struct MapperFacade::Esdf {
  mutable std::mutex mutex;
  esdf::EsdfConfig config;
  std::optional<esdf::EsdfMap> field;
  std::optional<Vec3> last_position;
};

MapperFacade::MapperFacade(const std::string& config_yaml, const std::string& context, std::vector<SonarDescription> sensors,
                           bool keep_esdf) {
  const engine::MappingConfig config = io::parseMappingConfig(config_yaml, context);
  mapper_ = std::make_unique<engine::Mapper>(config, std::move(sensors));
  if (keep_esdf && config.fusion == integrate::FusionMode::kSharedMap) {
    esdf_ = std::make_unique<Esdf>();
    esdf_->config = config.esdf;
  }
  mapper_->setFrameCallback([this](const engine::FrameUpdate& u) { onFrame(u.sensor, u.world_from_robot, u.changed_blocks); });
}

// The Mapper's threads call onFrame: stop them before the ESDF and the track go.
MapperFacade::~MapperFacade() { mapper_.reset(); }

void MapperFacade::onFrame(std::size_t sensor, const Pose& world_from_robot, const std::vector<map::Index3>& changed) {
  const Vec3 p = world_from_robot.position();
  {
    const std::lock_guard lock(track_mutex_);
    if (track_.empty() || track_.back() != p) track_.push_back(p);
  }
  if (!esdf_) return;
  mapper_->readLayer(sensor, [&](const map::OccupancyMap& live) {
    const std::lock_guard lock(esdf_->mutex);
    if (!esdf_->field) esdf_->field.emplace(live, esdf_->config);
    esdf_->field->addTrackSegment(esdf_->last_position.value_or(p), p);
    esdf_->last_position = p;
    esdf_->field->update(changed, p);
  });
}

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

void MapperFacade::resetMap(map::OccupancyMap map, const std::vector<Vec3>& track) {
  mapper_->resetMap(std::move(map));
  {
    const std::lock_guard lock(track_mutex_);
    track_ = track;
  }
  if (!esdf_) return;
  mapper_->readLayer(0, [&](const map::OccupancyMap& live) {
    const std::lock_guard lock(esdf_->mutex);
    esdf_->field.emplace(live, esdf_->config);
    if (track.size() == 1) esdf_->field->addTrackSegment(track[0], track[0]);
    for (std::size_t i = 1; i < track.size(); ++i) esdf_->field->addTrackSegment(track[i - 1], track[i]);
    esdf_->last_position = track.empty() ? std::nullopt : std::optional<Vec3>(track.back());
    esdf_->field->rebuild();
  });
}

void MapperFacade::clearMap() {
  mapper_->clearMap();
  {
    const std::lock_guard lock(track_mutex_);
    track_.clear();
  }
  if (!esdf_) return;
  const std::lock_guard lock(esdf_->mutex);
  esdf_->field.reset();
  esdf_->last_position.reset();
}

std::vector<Vec3> MapperFacade::track() const {
  const std::lock_guard lock(track_mutex_);
  return track_;
}

std::vector<SlicePoint> MapperFacade::esdfSlice(double z) const {
  std::vector<SlicePoint> out;
  if (!esdf_) return out;
  const std::lock_guard lock(esdf_->mutex);
  if (!esdf_->field) return out;
  const esdf::EsdfMap& field = *esdf_->field;
  const auto& layer = field.layer();
  const std::int64_t vz = layer.pointToVoxel(Vec3(0, 0, z)).z();
  const int n = layer.blockSize();
  for (const auto& entry : layer.blocks()) {
    const map::Index3& block = entry.first;
    const map::Index3 origin = layer.blockOrigin(block);
    if (vz < origin.z() || vz >= origin.z() + n) continue;
    for (int j = 0; j < n; ++j)
      for (int i = 0; i < n; ++i) {
        const map::Index3 v(origin.x() + i, origin.y() + j, vz);
        const Vec3 c = layer.voxelCentre(v);
        out.push_back({static_cast<float>(c.x()), static_cast<float>(c.y()), static_cast<float>(c.z()), static_cast<float>(field.distance(v))});
      }
  }
  return out;
}

PlanReply MapperFacade::plan(const Vec3& start, const Vec3& goal, double radius, double margin) const {
  PlanReply reply;
  if (!esdf_) {
    reply.message = "no ESDF: start the node with ~esdf_enabled true (fusion.mode shared_map)";
    return reply;
  }
  // The planner reads the ESDF and, for its endpoints, the occupancy map: both held still meanwhile.
  mapper_->readLayer(0, [&](const map::OccupancyMap&) {
    const std::lock_guard lock(esdf_->mutex);
    if (!esdf_->field) {
      reply.message = "no ESDF yet: no frame has been applied";
      return;
    }
    plan::PlannerConfig config;
    config.radius = radius;
    config.margin = margin;
    try {
      const plan::PlanResult r = plan::planPath(*esdf_->field, start, goal, config);
      reply.success = r.success();
      reply.message = r.success() ? "path found" : r.message;
      reply.path = r.path;
      reply.length_m = r.length;
      reply.straight_line_m = r.straight_line_length;
      reply.clearance_min_m = r.clearance.min;
      reply.clearance_mean_m = r.clearance.mean;
      reply.planning_time_s = r.planning_time_s;
      reply.expanded = r.expanded;
    } catch (const std::invalid_argument& e) {
      reply.message = e.what();
    }
  });
  return reply;
}

}  // namespace sonarmap::ros1
