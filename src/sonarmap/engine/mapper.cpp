#include "sonarmap/engine/mapper.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>

#include "sonarmap/model/sensor_model.h"

namespace sonarmap::engine {
namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

std::string timeText(double t) { return std::to_string(t); }

}  // namespace

void LatencyStats::add(double s) {
  ++count;
  last_s = s;
  mean_s += (s - mean_s) / static_cast<double>(count);
  max_s = std::max(max_s, s);
}

struct Mapper::Slot {
  enum class State { kRaw, kPreparing, kPrepared };
  std::uint64_t sequence = 0;
  std::size_t sensor = 0;
  double time = 0.0;
  PolarImage image;
  Clock::time_point pushed, prepared_at;
  State state = State::kRaw;
  bool dropped = false;  // removed from its queue while being prepared: the result is discarded
  bool failed = false;   // preparation threw
  integrate::ChainPreparedFrame prepared;
  double queued_s = 0, prepare_s = 0;
};

Mapper::Mapper(const MappingConfig& config, std::vector<SonarDescription> sensors, BlockStore* store)
    : config_(config), sensors_(std::move(sensors)), store_(store) {
  config_.validate();
  if (sensors_.empty()) throw std::invalid_argument("sensors: at least one sensor is required");
  for (std::size_t i = 0; i < sensors_.size(); ++i) {
    sensors_[i].validate();
    for (std::size_t j = 0; j < i; ++j)
      if (sensors_[j].id == sensors_[i].id)
        throw std::invalid_argument("sensors: duplicate sensor id '" + sensors_[i].id + "'");
    integrators_.emplace_back(config_.integratorFor(sensors_[i].id), config_.chainFor(sensors_[i].id));
    const integrate::SensorChainConfig& chain = config_.chainFor(sensors_[i].id);
    if (chain.kind == integrate::ModelKind::kLearned)
      integrate::checkLearnedModelFits(*chain.learned_model, sensors_[i], chain.learned_model_file);
  }
  for (const auto& [id, c] : config_.sensors) {
    (void)c;
    (void)sensorIndex(id);  // an override for an unknown sensor is an error
  }
  for (const auto& [id, c] : config_.sensor_chains) {
    (void)c;
    (void)sensorIndex(id);
  }
  const std::size_t layers = config_.fusion == integrate::FusionMode::kSharedMap ? 1 : sensors_.size();
  for (std::size_t i = 0; i < layers; ++i) maps_.emplace_back(config_.map);
  stored_.resize(layers);
  queues_.resize(sensors_.size());
  last_frame_time_.assign(sensors_.size(), -std::numeric_limits<double>::infinity());
  stats_.sensors.resize(sensors_.size());
  for (std::size_t i = 0; i < sensors_.size(); ++i) stats_.sensors[i].sensor = sensors_[i].id;
  preparer_ = std::thread([this] { prepareLoop(); });
  applier_ = std::thread([this] { applyLoop(); });
}

Mapper::~Mapper() {
  {
    const std::lock_guard lock(queue_mutex_);
    stopping_ = true;
  }
  work_cv_.notify_all();
  space_cv_.notify_all();
  idle_cv_.notify_all();
  preparer_.join();
  applier_.join();
}

std::size_t Mapper::sensorIndex(const std::string& id) const {
  for (std::size_t i = 0; i < sensors_.size(); ++i)
    if (sensors_[i].id == id) return i;
  throw std::invalid_argument("sensor: unknown sensor id '" + id + "'");
}

std::size_t Mapper::layerOf(std::size_t sensor) const { return maps_.size() == 1 ? 0 : sensor; }

// --- input -----------------------------------------------------------------------------------------

void Mapper::pushPose(double t, const Vec3& position, const Quat& rotation) {
  const double norm = rotation.norm();
  if (!(std::abs(norm - 1.0) <= 1e-3)) {
    {
      const std::lock_guard lock(queue_mutex_);
      ++stats_.poses_rejected;
    }
    throw std::invalid_argument("pose at t = " + timeText(t) + " s: quaternion norm " + std::to_string(norm) +
                                " is not 1 (tolerance 1e-3)");
  }
  pushPose(t, Pose(position, rotation));
}

void Mapper::pushPose(double t, const Pose& world_from_robot) {
  std::unique_lock lock(queue_mutex_);
  const auto reject = [&](const std::string& why) {
    ++stats_.poses_rejected;
    throw std::invalid_argument("pose at t = " + timeText(t) + " s: " + why);
  };
  if (!std::isfinite(t)) reject("time is not finite");
  if (!world_from_robot.position().allFinite()) reject("position is not finite");
  if (!world_from_robot.rotation().coeffs().allFinite()) reject("rotation is not finite");
  if (!poses_.empty() && !(t > poses_.endTime()))
    reject("time is not after the previous pose (" + timeText(poses_.endTime()) + " s); times must increase");
  poses_.append({t, world_from_robot});
  ++stats_.poses;
  stream_time_ = std::max(stream_time_, t - config_.navigation.clock_offset_s);
  if (config_.mapper.pose_history_s > 0.0) poses_.eraseBefore(t - config_.mapper.pose_history_s);
  lock.unlock();
  work_cv_.notify_all();
}

std::uint64_t Mapper::pushFrame(const std::string& sensor_id, double t, PolarImage image) {
  return pushFrame(sensorIndex(sensor_id), t, std::move(image));
}

std::uint64_t Mapper::pushFrame(std::size_t sensor, double t, PolarImage image) {
  if (sensor >= sensors_.size())
    throw std::invalid_argument("sensor index " + std::to_string(sensor) + " out of range (" +
                                std::to_string(sensors_.size()) + " sensors)");
  const SonarDescription& sonar = sensors_[sensor];
  std::unique_lock lock(queue_mutex_);
  const auto reject = [&](const std::string& why) {
    ++stats_.sensors[sensor].rejected;
    throw std::invalid_argument("frame of sensor '" + sonar.id + "' at t = " + timeText(t) + " s: " + why);
  };
  if (image.rows() != sonar.range_bins || image.cols() != sonar.beams)
    reject("image is " + std::to_string(image.cols()) + " × " + std::to_string(image.rows()) +
           " (beams × range bins) but the sensor has " + std::to_string(sonar.beams) + " × " +
           std::to_string(sonar.range_bins));
  if (!std::isfinite(t)) reject("time is not finite");
  if (!(t > last_frame_time_[sensor]))
    reject("time is not after the sensor's previous frame (" + timeText(last_frame_time_[sensor]) + " s)");
  last_frame_time_[sensor] = t;
  stream_time_ = std::max(stream_time_, t);
  auto& queue = queues_[sensor];
  if (queue.size() >= config_.mapper.queue_capacity) {
    if (config_.mapper.overload == OverloadPolicy::kBlock) {
      space_cv_.wait(lock, [&] { return stopping_ || queue.size() < config_.mapper.queue_capacity; });
      if (stopping_) throw std::runtime_error("mapper: stopped while a frame waited for room in the queue");
    } else {
      dropSlot(sensor, 0, &SensorStats::dropped_overload);
    }
  }
  auto slot = std::make_shared<Slot>();
  slot->sequence = next_sequence_++;
  slot->sensor = sensor;
  slot->time = t;
  slot->image = std::move(image);
  slot->pushed = Clock::now();
  queue.push_back(slot);
  ++stats_.sensors[sensor].pushed;
  const std::uint64_t sequence = slot->sequence;
  lock.unlock();
  work_cv_.notify_all();
  return sequence;
}

void Mapper::dropSlot(std::size_t sensor, std::size_t position, std::uint64_t SensorStats::*counter) {
  auto& queue = queues_[sensor];
  queue[position]->dropped = true;
  queue.erase(queue.begin() + static_cast<std::ptrdiff_t>(position));
  ++(stats_.sensors[sensor].*counter);
  space_cv_.notify_all();
  idle_cv_.notify_all();
}

Mapper::PoseState Mapper::poseState(double t_nav, Pose* pose) const {
  if (poses_.empty() || t_nav > poses_.endTime()) return PoseState::kWait;
  if (t_nav < poses_.startTime()) return PoseState::kNever;
  try {
    const Pose p = poses_.at(t_nav, config_.navigation.max_pose_gap_s);
    if (pose) *pose = p;
    return PoseState::kReady;
  } catch (const PoseLookupError&) {
    return PoseState::kNever;  // inside a gap longer than max_pose_gap_s
  }
}

void Mapper::setFrameCallback(FrameCallback callback) {
  const std::lock_guard lock(queue_mutex_);
  callback_ = std::move(callback);
}

// --- the two threads -------------------------------------------------------------------------------

void Mapper::prepareLoop() {
  std::unique_lock lock(queue_mutex_);
  const auto next_raw = [&]() -> SlotPtr {
    SlotPtr best;
    for (const auto& queue : queues_)
      for (const auto& slot : queue)
        if (slot->state == Slot::State::kRaw) {
          if (!best || slot->sequence < best->sequence) best = slot;
          break;  // a queue's raw frames follow its prepared ones: the first is its oldest
        }
    return best;
  };
  while (true) {
    SlotPtr slot;
    work_cv_.wait(lock, [&] { return stopping_ || (slot = next_raw()) != nullptr; });
    if (stopping_) return;
    slot->state = Slot::State::kPreparing;
    ++preparing_;
    const auto t0 = Clock::now();
    slot->queued_s = seconds(slot->pushed, t0);
    lock.unlock();
    integrate::ChainPreparedFrame prepared;
    bool failed = false;
    try {
      prepared = integrators_[slot->sensor].prepare(sensors_[slot->sensor], slot->image);
    } catch (const std::exception&) {
      failed = true;  // pushFrame checked the image; only a library bug or bad_alloc gets here
    }
    const auto t1 = Clock::now();
    lock.lock();
    --preparing_;
    slot->prepared = std::move(prepared);
    slot->failed = failed;
    slot->prepare_s = seconds(t0, t1);
    slot->prepared_at = t1;
    slot->image = PolarImage();  // the raw image is no longer needed
    slot->state = Slot::State::kPrepared;
    work_cv_.notify_all();
    idle_cv_.notify_all();
  }
}

Mapper::SlotPtr Mapper::takeApplicable(Pose& world_from_robot) {
  const double offset = config_.navigation.clock_offset_s;
  std::size_t best = queues_.size();
  Pose best_pose;
  for (std::size_t s = 0; s < queues_.size(); ++s) {
    auto& queue = queues_[s];
    while (!queue.empty()) {
      const Slot& head = *queue.front();
      Pose pose;
      const PoseState state = poseState(head.time + offset, &pose);
      if (state == PoseState::kNever) {
        dropSlot(s, 0, &SensorStats::dropped_no_pose);
      } else if (state == PoseState::kWait && stream_time_ - head.time > config_.mapper.max_pose_wait_s) {
        dropSlot(s, 0, &SensorStats::dropped_pose_timeout);
      } else {
        if (state == PoseState::kReady && (best == queues_.size() || head.sequence < queues_[best].front()->sequence)) {
          best = s;
          best_pose = pose;
        }
        break;
      }
    }
  }
  if (best == queues_.size()) return nullptr;
  auto& queue = queues_[best];
  if (queue.front()->state != Slot::State::kPrepared) return nullptr;  // the preparer is on it
  SlotPtr slot = queue.front();
  queue.pop_front();
  space_cv_.notify_all();
  world_from_robot = best_pose;
  return slot;
}

void Mapper::applyLoop() {
  std::unique_lock lock(queue_mutex_);
  while (true) {
    SlotPtr slot;
    Pose pose;
    work_cv_.wait(lock, [&] { return stopping_ || (slot = takeApplicable(pose)) != nullptr; });
    if (stopping_) return;
    ++applying_;
    lock.unlock();
    applySlot(*slot, pose);
    lock.lock();
    --applying_;
    idle_cv_.notify_all();
  }
}

void Mapper::applySlot(Slot& slot, const Pose& world_from_robot) {
  FrameUpdate update;
  update.sequence = slot.sequence;
  update.sensor = slot.sensor;
  update.time = slot.time;
  update.world_from_robot = world_from_robot;
  update.queued_s = slot.queued_s;
  update.prepare_s = slot.prepare_s;
  const auto t0 = Clock::now();
  update.wait_s = seconds(slot.prepared_at, t0);
  bool ok = !slot.failed;
  if (ok) {
    const SonarDescription& sonar = sensors_[slot.sensor];
    const bool bounded = config_.mapper.max_block_distance_from_vehicle_m > 0.0;
    const std::unique_lock map_lock(map_mutex_);
    try {
      if (bounded) reloadNear(world_from_robot.position(), sonar.fieldOfViewBox(world_from_robot * sonar.mounting), update);
      update.stats = integrators_[slot.sensor].apply(maps_[layerOf(slot.sensor)], sonar, world_from_robot * sonar.mounting,
                                                     std::move(slot.prepared));
      update.changed_blocks = update.stats.touched_blocks;
      if (bounded) evictFar(world_from_robot.position(), update);
    } catch (const std::exception&) {
      ok = false;  // the integrator validated everything at construction; only bad_alloc gets here
    }
  }
  const auto t1 = Clock::now();
  update.apply_s = seconds(t0, t1);
  update.latency_s = seconds(slot.pushed, t1);
  FrameCallback callback;
  {
    const std::lock_guard lock(queue_mutex_);
    auto& s = stats_.sensors[slot.sensor];
    if (!ok) {
      ++s.rejected;
      return;
    }
    ++s.applied;
    stats_.queued.add(update.queued_s);
    stats_.prepare.add(update.prepare_s);
    stats_.wait.add(update.wait_s);
    stats_.apply.add(update.apply_s);
    stats_.latency.add(update.latency_s);
    changed_.insert(update.changed_blocks.begin(), update.changed_blocks.end());
    callback = callback_;
  }
  if (callback) callback(update);
}

// --- memory bound ----------------------------------------------------------------------------------

namespace {
Vec3 blockCentre(const map::BlockLayer<map::OccupancyVoxel>& layer, const map::Index3& b) {
  return (layer.blockOrigin(b).cast<double>().array() + 0.5 * layer.blockSize()).matrix() * layer.voxelSize();
}
}  // namespace

void Mapper::reloadNear(const Vec3& vehicle, const AlignedBox& fov, FrameUpdate& update) {
  if (!store_) return;
  const double limit = config_.mapper.max_block_distance_from_vehicle_m;
  const double half_block = 0.5 * maps_[0].layer().blockSizeMetres();
  const bool full = !bound_checked_ || (vehicle - last_bound_check_).norm() >= half_block;
  std::unordered_set<map::Index3, map::Index3Hash> reloaded;
  std::vector<map::OccupancyVoxel> voxels;
  for (std::size_t l = 0; l < maps_.size(); ++l) {
    auto& layer = maps_[l].layer();
    const std::size_t per_block = static_cast<std::size_t>(layer.blockSize()) * layer.blockSize() * layer.blockSize();
    std::vector<map::Index3> wanted;
    // Stored blocks the frame's field of view reaches must come back first, or the update would start
    // a fresh block over the stored one. Proportional to the field of view.
    const map::Index3 lo = layer.pointToBlock(fov.min), hi = layer.pointToBlock(fov.max);
    if (!stored_[l].empty() && !fov.empty())
      for (std::int64_t z = lo.z(); z <= hi.z(); ++z)
        for (std::int64_t y = lo.y(); y <= hi.y(); ++y)
          for (std::int64_t x = lo.x(); x <= hi.x(); ++x)
            if (stored_[l].count(map::Index3(x, y, z))) wanted.emplace_back(x, y, z);
    // Blocks back within the distance: a pass over the stored blocks when the vehicle has moved half
    // a block since the last pass.
    if (full)
      for (const auto& b : stored_[l])
        if ((blockCentre(layer, b) - vehicle).norm() <= limit) wanted.push_back(b);
    for (const auto& b : wanted) {
      if (!stored_[l].count(b)) continue;  // listed twice
      bool loaded = false;
      try {
        loaded = store_->load(l, b, voxels) && voxels.size() == per_block;
      } catch (const std::exception&) {
        loaded = false;
      }
      if (!loaded) {
        ++store_errors_;  // unreadable: forget it rather than retry every frame
        stored_[l].erase(b);
        continue;
      }
      layer.allocateBlock(b).voxels() = voxels;
      store_->erase(l, b);
      stored_[l].erase(b);
      ++reloaded_total_;
      reloaded.insert(b);
    }
  }
  update.reloaded_blocks.assign(reloaded.begin(), reloaded.end());
}

void Mapper::evictFar(const Vec3& vehicle, FrameUpdate& update) {
  const double limit = config_.mapper.max_block_distance_from_vehicle_m;
  const double half_block = 0.5 * maps_[0].layer().blockSizeMetres();
  const bool full = !bound_checked_ || (vehicle - last_bound_check_).norm() >= half_block;
  if (full) {
    bound_checked_ = true;
    last_bound_check_ = vehicle;
  }
  std::unordered_set<map::Index3, map::Index3Hash> evicted;
  for (std::size_t l = 0; l < maps_.size(); ++l) {
    auto& layer = maps_[l].layer();
    std::vector<map::Index3> far;
    const auto consider = [&](const map::Index3& b) {
      if ((blockCentre(layer, b) - vehicle).norm() > limit) far.push_back(b);
    };
    if (full) {
      for (const auto& [b, block] : layer.blocks()) consider(b);
    } else {
      for (const auto& b : update.changed_blocks) consider(b);  // only this frame can have added far blocks
    }
    for (const auto& b : far) {
      const auto* block = layer.findBlock(b);
      if (!block) continue;
      if (store_) {
        try {
          store_->save(l, b, block->voxels());
        } catch (const std::exception&) {
          ++store_errors_;  // keep it in memory rather than lose it
          continue;
        }
        stored_[l].insert(b);
      }
      layer.removeBlock(b);
      ++evicted_total_;
      evicted.insert(b);
    }
  }
  update.evicted_blocks.assign(evicted.begin(), evicted.end());
}

// --- waiting ---------------------------------------------------------------------------------------

bool Mapper::idleLocked() const {
  if (preparing_ > 0 || applying_ > 0) return false;
  const double offset = config_.navigation.clock_offset_s;
  for (const auto& queue : queues_) {
    if (queue.empty()) continue;
    for (const auto& slot : queue)
      if (slot->state != Slot::State::kPrepared) return false;
    const Slot& head = *queue.front();
    if (poseState(head.time + offset, nullptr) != PoseState::kWait) return false;
    if (stream_time_ - head.time > config_.mapper.max_pose_wait_s) return false;  // about to be dropped
  }
  return true;
}

void Mapper::waitIdle() {
  std::unique_lock lock(queue_mutex_);
  work_cv_.notify_all();
  idle_cv_.wait(lock, [&] { return stopping_ || idleLocked(); });
}

void Mapper::finish() {
  waitIdle();
  std::unique_lock lock(queue_mutex_);
  for (std::size_t s = 0; s < queues_.size(); ++s)
    while (!queues_[s].empty()) dropSlot(s, 0, &SensorStats::dropped_pose_timeout);
}

// --- queries ---------------------------------------------------------------------------------------

void Mapper::fusedVoxelLocked(const map::Index3& voxel, double& log_odds, std::uint64_t& observations) const {
  log_odds = 0.0;
  observations = 0;
  for (const auto& m : maps_) {
    const map::OccupancyVoxel* v = m.layer().findVoxel(voxel);
    if (v && v->observations > 0) {
      log_odds += v->log_odds;
      observations += v->observations;
    }
  }
  if (maps_.size() > 1)  // as fuseLayers(): clamped once, stored as float
    log_odds = static_cast<float>(
        std::clamp(log_odds, static_cast<double>(maps_[0].clampLow()), static_cast<double>(maps_[0].clampHigh())));
}

double Mapper::logOdds(const Vec3& point) const {
  const std::shared_lock lock(map_mutex_);
  double l;
  std::uint64_t n;
  fusedVoxelLocked(maps_[0].layer().pointToVoxel(point), l, n);
  return l;
}

double Mapper::probability(const Vec3& point) const { return model::logistic(logOdds(point)); }

map::Occupancy Mapper::classify(const Vec3& point) const {
  const std::shared_lock lock(map_mutex_);
  double l;
  std::uint64_t n;
  fusedVoxelLocked(maps_[0].layer().pointToVoxel(point), l, n);
  if (n == 0) return map::Occupancy::kUnknown;
  const double occupied = maps_[0].occupiedLogOdds();
  if (l >= occupied) return map::Occupancy::kOccupied;
  if (l <= -occupied) return map::Occupancy::kFree;
  return map::Occupancy::kUnknown;
}

map::RaycastHit Mapper::raycast(const Vec3& origin, const Vec3& direction, double max_range) const {
  const std::shared_lock lock(map_mutex_);
  const double occupied = maps_[0].occupiedLogOdds();
  return map::raycastVoxels(maps_[0].layer().voxelSize(), origin, direction, max_range, [&](const map::Index3& v) {
    double l;
    std::uint64_t n;
    fusedVoxelLocked(v, l, n);
    return n > 0 && l >= occupied;
  });
}

bool Mapper::fusedBlockLocked(const map::Index3& b, bool include_stored, std::vector<map::OccupancyVoxel>& out) const {
  const std::size_t per_block = static_cast<std::size_t>(config_.map.block_size) * config_.map.block_size * config_.map.block_size;
  std::vector<map::OccupancyVoxel> stored;
  const auto source = [&](std::size_t l) -> const std::vector<map::OccupancyVoxel>* {
    if (const auto* block = maps_[l].layer().findBlock(b)) return &block->voxels();
    if (include_stored && store_ && stored_[l].count(b) && store_->load(l, b, stored) && stored.size() == per_block)
      return &stored;
    return nullptr;
  };
  if (maps_.size() == 1) {
    const auto* v = source(0);
    if (!v) return false;
    out = *v;
    return true;
  }
  // Per-sensor layers: fuseLayers() of this block (sum in double, clamp once).
  std::vector<double> sum(per_block, 0.0);
  out.assign(per_block, {});
  bool any = false;
  for (std::size_t l = 0; l < maps_.size(); ++l) {
    const auto* v = source(l);
    if (!v) continue;
    any = true;
    for (std::size_t i = 0; i < per_block; ++i) {
      if ((*v)[i].observations == 0) continue;
      sum[i] += (*v)[i].log_odds;
      out[i].observations += (*v)[i].observations;
    }
  }
  const double lo = maps_[0].clampLow(), hi = maps_[0].clampHigh();
  for (std::size_t i = 0; i < per_block; ++i) out[i].log_odds = static_cast<float>(std::clamp(sum[i], lo, hi));
  return any;
}

map::OccupancyMap Mapper::fuseLocked(const std::vector<map::Index3>& blocks, bool include_stored) const {
  map::OccupancyMap result(config_.map);
  std::vector<map::OccupancyVoxel> voxels;
  for (const auto& b : blocks) {
    if (result.layer().findBlock(b)) continue;  // listed twice
    if (!fusedBlockLocked(b, include_stored, voxels)) continue;
    bool observed = false;
    for (const auto& v : voxels) observed |= v.observations > 0;
    if (!observed && maps_.size() > 1) continue;  // as fuseLayers()
    result.layer().allocateBlock(b).voxels() = voxels;
  }
  return result;
}

map::OccupancyMap Mapper::snapshot(bool include_stored) const {
  const std::shared_lock lock(map_mutex_);
  std::vector<map::Index3> blocks;
  for (std::size_t l = 0; l < maps_.size(); ++l) {
    for (const auto& [b, block] : maps_[l].layer().blocks()) blocks.push_back(b);
    if (include_stored) blocks.insert(blocks.end(), stored_[l].begin(), stored_[l].end());
  }
  return fuseLocked(blocks, include_stored);
}

map::OccupancyMap Mapper::snapshot(const AlignedBox& region) const {
  const std::shared_lock lock(map_mutex_);
  std::vector<map::Index3> blocks;
  if (region.empty()) return map::OccupancyMap(config_.map);
  const auto& layer0 = maps_[0].layer();
  const map::Index3 lo = layer0.pointToBlock(region.min), hi = layer0.pointToBlock(region.max);
  const map::Index3 extent = hi - lo + map::Index3::Ones();
  const double cube = static_cast<double>(extent.x()) * static_cast<double>(extent.y()) * static_cast<double>(extent.z());
  std::size_t held = 0;
  for (std::size_t l = 0; l < maps_.size(); ++l) held += maps_[l].layer().blockCount() + stored_[l].size();
  if (cube <= static_cast<double>(held)) {  // a small region: look its blocks up
    for (std::int64_t z = lo.z(); z <= hi.z(); ++z)
      for (std::int64_t y = lo.y(); y <= hi.y(); ++y)
        for (std::int64_t x = lo.x(); x <= hi.x(); ++x) blocks.emplace_back(x, y, z);
  } else {  // a region larger than the map: filter the blocks held
    const auto inside = [&](const map::Index3& b) { return (b.array() >= lo.array()).all() && (b.array() <= hi.array()).all(); };
    for (std::size_t l = 0; l < maps_.size(); ++l) {
      for (const auto& [b, block] : maps_[l].layer().blocks())
        if (inside(b)) blocks.push_back(b);
      for (const auto& b : stored_[l])
        if (inside(b)) blocks.push_back(b);
    }
  }
  return fuseLocked(blocks, true);
}

map::OccupancyMap Mapper::takeMap() {
  {
    const std::unique_lock lock(map_mutex_);
    // One layer's snapshot is a copy of every block of it (maps_[0] has config_.map, see resetMap).
    if (maps_.size() == 1 && stored_[0].empty()) {
      map::OccupancyMap taken = std::move(maps_[0]);
      maps_[0] = map::OccupancyMap(config_.map);
      return taken;
    }
  }
  return snapshot();
}

map::OccupancyMap Mapper::snapshotBlocks(const std::vector<map::Index3>& blocks) const {
  const std::shared_lock lock(map_mutex_);
  return fuseLocked(blocks, false);
}

void Mapper::readLayer(std::size_t sensor, const std::function<void(const map::OccupancyMap&)>& read) const {
  if (sensor >= sensors_.size()) throw std::invalid_argument("sensor index " + std::to_string(sensor) + " out of range");
  const std::shared_lock lock(map_mutex_);
  read(maps_[layerOf(sensor)]);
}

std::vector<map::Index3> Mapper::takeChangedBlocks() {
  const std::lock_guard lock(queue_mutex_);
  std::vector<map::Index3> out(changed_.begin(), changed_.end());
  changed_.clear();
  return out;
}

MapperStats Mapper::stats() const {
  std::size_t resident = 0, stored = 0;
  std::uint64_t evicted = 0, reloaded = 0, errors = 0;
  {
    const std::shared_lock lock(map_mutex_);
    for (std::size_t l = 0; l < maps_.size(); ++l) {
      resident += maps_[l].layer().blockCount();
      stored += stored_[l].size();
    }
    evicted = evicted_total_;
    reloaded = reloaded_total_;
    errors = store_errors_;
  }
  const std::lock_guard lock(queue_mutex_);
  MapperStats s = stats_;
  for (std::size_t i = 0; i < queues_.size(); ++i) s.sensors[i].queued = queues_[i].size();
  s.pose_buffer = poses_.samples().size();
  s.resident_blocks = resident;
  s.stored_blocks = stored;
  s.evicted_blocks = evicted;
  s.reloaded_blocks = reloaded;
  s.store_errors = errors;
  return s;
}

// --- the map itself --------------------------------------------------------------------------------

void Mapper::resetMap(map::OccupancyMap map) {
  if (maps_.size() != 1)
    throw std::invalid_argument("resetMap: the mapper keeps per-sensor layers (fusion.mode per_sensor_layers); "
                                "a fused map cannot be split back into them");
  if (map.layer().voxelSize() != config_.map.voxel_size || map.layer().blockSize() != config_.map.block_size)
    throw std::invalid_argument("resetMap: the map's voxel size " + std::to_string(map.layer().voxelSize()) +
                                " m and block size " + std::to_string(map.layer().blockSize()) +
                                " differ from the configuration's (map.voxel_size_m " +
                                std::to_string(config_.map.voxel_size) + ", map.block_size " +
                                std::to_string(config_.map.block_size) + ")");
  map::OccupancyMap fresh(config_.map);  // the configuration's clamps and threshold apply from now on
  fresh.layer().blocks() = std::move(map.layer().blocks());
  const std::unique_lock lock(map_mutex_);
  maps_[0] = std::move(fresh);
  for (const auto& b : stored_[0]) store_->erase(0, b);
  stored_[0].clear();
  bound_checked_ = false;
}

void Mapper::clearMap() {
  const std::unique_lock lock(map_mutex_);
  for (std::size_t l = 0; l < maps_.size(); ++l) {
    maps_[l].layer().clear();
    for (const auto& b : stored_[l]) store_->erase(l, b);
    stored_[l].clear();
  }
  bound_checked_ = false;
}

}  // namespace sonarmap::engine
