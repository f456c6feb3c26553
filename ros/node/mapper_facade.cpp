#include "mapper_facade.h"

#include <algorithm>
#include <atomic>
#include <optional>
#include <stdexcept>

#include "sonarmap/engine/mapper.h"
#include "sonarmap/esdf/esdf_map.h"
#include "sonarmap/plan/planner.h"

namespace sonarmap::ros1 {

namespace {

double distanceToSegment(const Vec3& p, const Vec3& a, const Vec3& b) {
  const Vec3 d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 0.0 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

}  // namespace

// The incremental ESDF over the Mapper's live shared map, updated on the integration thread after
// each frame exactly as `sonarmap map --esdf` does (the first frame creates it; each frame adds its
// track segment and updates the blocks it changed), so the node's field equals that command's.
//
// While plan() (or readEsdf) holds the field, a frame does not wait for it: its blocks and vehicle
// position are queued in `pending` and applied by the next frame that finds the field free, or by the
// next reader (plan(), readEsdf(), which catch up first and again when done), in one update. The field depends only on the map and the track (the waves
// end at the exact distances, tests/esdf_test.cpp), so one update of the union equals the updates one
// by one.
struct MapperFacade::Esdf {
  mutable std::mutex mutex;  // the field and everything up to `pending_mutex`
  esdf::EsdfConfig config;
  double bound_m = 0.0;  // mapper.max_block_distance_from_vehicle_m; 0: unbounded
  std::optional<esdf::EsdfMap> field;
  std::optional<Vec3> last_position;
  std::optional<Vec3> centre;  // the vehicle when the field was created or last rebuilt (the bound)
  std::vector<std::pair<Vec3, Vec3>> segments;  // the track segments in the field

  mutable std::mutex pending_mutex;  // the updates waiting for the field (taken last, briefly)
  std::vector<map::Index3> pending_blocks;
  std::vector<Vec3> pending_positions;  // vehicle at each waiting frame, in order

  std::atomic<std::uint64_t> deferred_frames{0}, recentres{0};

  // Under `mutex` and the Mapper's shared lock (`map` is its shared map): applies the waiting updates.
  void applyPending(const map::OccupancyMap& map) {
    std::vector<map::Index3> blocks;
    std::vector<Vec3> positions;
    {
      const std::lock_guard lock(pending_mutex);
      blocks.swap(pending_blocks);
      positions.swap(pending_positions);
    }
    if (positions.empty()) return;
    if (!field) field.emplace(map, config);
    if (!centre) centre = positions.front();
    for (const Vec3& p : positions) {
      const Vec3 a = last_position.value_or(p);
      field->addTrackSegment(a, p);
      segments.emplace_back(a, p);
      last_position = p;
    }
    field->update(blocks, *last_position);
    if (bound_m > 0.0 && (*last_position - *centre).norm() >= 0.5 * bound_m) recentre(map, *last_position);
  }

  // The memory bound: a new field over the resident map (the Mapper evicted the rest) and the track
  // segments within bound_m of the vehicle, built in one batch. Proportional to what is resident,
  // once per half bound of travel.
  void recentre(const map::OccupancyMap& map, const Vec3& vehicle) {
    std::vector<std::pair<Vec3, Vec3>> kept;
    for (const auto& [a, b] : segments)
      if (distanceToSegment(vehicle, a, b) <= bound_m) kept.emplace_back(a, b);
    segments = std::move(kept);
    field.emplace(map, config);
    for (const auto& [a, b] : segments) field->addTrackSegment(a, b);
    field->rebuild();
    centre = vehicle;
    ++recentres;
  }
};

MapperFacade::MapperFacade(const engine::MappingConfig& config, std::vector<SonarDescription> sensors, bool keep_esdf) {
  mapper_ = std::make_unique<engine::Mapper>(config, std::move(sensors));
  if (keep_esdf && config.fusion == integrate::FusionMode::kSharedMap) {
    esdf_ = std::make_unique<Esdf>();
    esdf_->config = config.esdf;
    esdf_->bound_m = config.mapper.max_block_distance_from_vehicle_m;
  }
  mapper_->setFrameCallback([this](const engine::FrameUpdate& u) {
    // Evicted and reloaded blocks changed class too (to unknown and back).
    std::vector<map::Index3> changed = u.changed_blocks;
    changed.insert(changed.end(), u.evicted_blocks.begin(), u.evicted_blocks.end());
    changed.insert(changed.end(), u.reloaded_blocks.begin(), u.reloaded_blocks.end());
    onFrame(u.sensor, u.world_from_robot, std::move(changed));
  });
}

// The Mapper's threads call onFrame: stop them before the ESDF and the track go.
MapperFacade::~MapperFacade() { mapper_.reset(); }

void MapperFacade::onFrame(std::size_t sensor, const Pose& world_from_robot, std::vector<map::Index3> changed) {
  const Vec3 p = world_from_robot.position();
  {
    const std::lock_guard lock(track_mutex_);
    if (track_.empty() || track_.back() != p) track_.push_back(p);
  }
  if (!esdf_) return;
  mapper_->readLayer(sensor, [&](const map::OccupancyMap& live) {
    {
      const std::lock_guard lock(esdf_->pending_mutex);
      esdf_->pending_blocks.insert(esdf_->pending_blocks.end(), changed.begin(), changed.end());
      esdf_->pending_positions.push_back(p);
    }
    // Never wait for a plan: a held field is brought up to date by its holder or the next frame.
    std::unique_lock hold(esdf_->mutex, std::try_to_lock);
    if (!hold.owns_lock()) {
      ++esdf_->deferred_frames;
      return;
    }
    esdf_->applyPending(live);
  });
}

// The field first, then the map's shared lock: waiting for a plan never holds the map (a writer
// waiting behind a held shared lock would stop integration). onFrame, which holds the shared lock,
// only tries the field.
void MapperFacade::catchUp(std::unique_lock<std::mutex>& hold, const std::function<void(const map::OccupancyMap&)>& also) const {
  hold = std::unique_lock(esdf_->mutex);
  mapper_->readLayer(0, [&](const map::OccupancyMap& live) {
    esdf_->applyPending(live);
    if (also) also(live);
  });
}

std::size_t MapperFacade::queueCapacity() const { return mapper_->config().mapper.queue_capacity; }
double MapperFacade::voxelSize() const { return mapper_->config().map.voxel_size; }

void MapperFacade::pushPose(double t, const Pose& world_from_robot) { mapper_->pushPose(t, world_from_robot); }
void MapperFacade::pushFrame(std::size_t sensor, double t, PolarImage image) { mapper_->pushFrame(sensor, t, std::move(image)); }
void MapperFacade::waitIdle() { mapper_->waitIdle(); }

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
  if (esdf_) {
    out.esdf_deferred_frames = esdf_->deferred_frames.load();
    out.esdf_recentres = esdf_->recentres.load();
    // The block count only when the field is free: stats never wait for a plan.
    const std::unique_lock hold(esdf_->mutex, std::try_to_lock);
    if (hold.owns_lock() && esdf_->field) out.esdf_blocks = esdf_->field->layer().blockCount();
  }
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
  const std::lock_guard lock(esdf_->mutex);  // before the map's lock, as in catchUp
  mapper_->readLayer(0, [&](const map::OccupancyMap& live) {
    {
      const std::lock_guard pending(esdf_->pending_mutex);  // frames of the old map: the rebuild covers them
      esdf_->pending_blocks.clear();
      esdf_->pending_positions.clear();
    }
    esdf_->field.emplace(live, esdf_->config);
    esdf_->segments.clear();
    if (track.size() == 1) esdf_->segments.emplace_back(track[0], track[0]);
    for (std::size_t i = 1; i < track.size(); ++i) esdf_->segments.emplace_back(track[i - 1], track[i]);
    for (const auto& [a, b] : esdf_->segments) esdf_->field->addTrackSegment(a, b);
    esdf_->last_position = track.empty() ? std::nullopt : std::optional<Vec3>(track.back());
    esdf_->centre = esdf_->last_position;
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
  {
    const std::lock_guard pending(esdf_->pending_mutex);
    esdf_->pending_blocks.clear();
    esdf_->pending_positions.clear();
  }
  esdf_->field.reset();
  esdf_->last_position.reset();
  esdf_->centre.reset();
  esdf_->segments.clear();
}

std::vector<Vec3> MapperFacade::track() const {
  const std::lock_guard lock(track_mutex_);
  return track_;
}

bool MapperFacade::readEsdf(const std::function<void(const esdf::EsdfMap&)>& read) const {
  if (!esdf_) return false;
  std::unique_lock<std::mutex> hold;
  catchUp(hold);
  if (!esdf_->field) return false;
  read(*esdf_->field);
  hold.unlock();
  // Frames applied meanwhile waited for the field: bring it up to date now rather than at the next frame.
  std::unique_lock<std::mutex> again;
  catchUp(again);
  return true;
}

std::vector<std::pair<Vec3, Vec3>> MapperFacade::esdfTrackSegments() const {
  if (!esdf_) return {};
  std::unique_lock<std::mutex> hold;
  catchUp(hold);
  return esdf_->segments;
}

std::vector<SlicePoint> MapperFacade::esdfSlice(double z) const {
  std::vector<SlicePoint> out;
  readEsdf([&](const esdf::EsdfMap& field) {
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
  });
  return out;
}

PlanReply MapperFacade::plan(const Vec3& start, const Vec3& goal, double radius, double margin) const {
  PlanReply reply = planHeld(start, goal, radius, margin);
  if (esdf_) {
    std::unique_lock<std::mutex> again;  // the frames applied while planning
    catchUp(again);
  }
  return reply;
}

PlanReply MapperFacade::planHeld(const Vec3& start, const Vec3& goal, double radius, double margin) const {
  PlanReply reply;
  if (!esdf_) {
    reply.message = "no ESDF: start the node with ~esdf_enabled true (fusion.mode shared_map)";
    return reply;
  }
  // The planner reads the field and, for its two endpoints, the occupancy map: the field is held and
  // its endpoint blocks are copied in the same moment, so the two agree and the live map is free.
  std::optional<map::OccupancyMap> endpoints;
  std::unique_lock<std::mutex> hold;
  catchUp(hold, [&](const map::OccupancyMap& live) {
    endpoints.emplace(live.config());
    for (const Vec3& p : {start, goal}) {
      if (!p.allFinite()) continue;
      const map::Index3 b = live.layer().pointToBlock(p);
      if (const auto* block = live.layer().findBlock(b)) endpoints->layer().allocateBlock(b).voxels() = block->voxels();
    }
  });
  if (!esdf_->field) {
    reply.message = "no ESDF yet: no frame has been applied";
    return reply;
  }
  // The field reads the endpoint copy while it plans, and the live map again afterwards: rebinding
  // reads the live map's voxel size, so under its shared lock (resetMap may be replacing it).
  struct Rebound {
    esdf::EsdfMap& field;
    const engine::Mapper& mapper;
    ~Rebound() {
      mapper.readLayer(0, [&](const map::OccupancyMap& live) { field.rebind(live); });
    }
  } rebound{*esdf_->field, *mapper_};
  const esdf::EsdfMap& field = rebound.field;
  rebound.field.rebind(*endpoints);
  plan::PlannerConfig config;
  config.radius = radius;
  config.margin = margin;
  try {
    const plan::PlanResult r = plan::planPath(field, start, goal, config);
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
  return reply;
}

}  // namespace sonarmap::ros1
