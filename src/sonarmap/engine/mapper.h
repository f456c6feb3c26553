#pragma once
// The streaming mapper: source A's occupancy server (A ch. 7.2) as a library. Poses and sonar frames
// arrive timestamped, in any interleaving; frames wait in one bounded FIFO per sensor until the poses
// around them have arrived, are prepared (preprocessing, probability tensor) on one background thread
// and applied to the map on another, so the two overlap. The map can be queried from any thread at any
// time. See docs/engine.md.
//
// Semantics, all on the sonar clock (t_nav = t + navigation.clock_offset_s, as in `sonarmap map`):
//   * A frame is applied once the pose record brackets t_nav, with world_from_robot =
//     poses.at(t_nav, navigation.max_pose_gap_s) exactly as the batch path computes it.
//   * It is dropped and counted (never applied) when
//       - the stream (newest frame time, or newest pose time − offset) has moved more than
//         mapper.max_pose_wait_s past it without a pose after it        → dropped_pose_timeout;
//       - no pose can ever bracket it: before the oldest kept pose, or inside a gap longer than
//         max_pose_gap_s                                                 → dropped_no_pose;
//       - its sensor's queue is full under OverloadPolicy::kDropOldest (the oldest goes) → dropped_overload;
//       - finish() is called while it still waits for a pose            → dropped_pose_timeout.
//   * Frames are applied in push order, except that a frame still waiting for a pose lets later
//     frames of other sensors (whose poses are there) pass. With every pose pushed first and a
//     blocking queue, the map is bit-identical to MultiSensorIntegrator fed in the same order.
//   * Under OverloadPolicy::kBlock, pushFrame waits for room in the queue: push poses ahead of their
//     frames (or from another thread), since a full queue of frames waiting for poses never drains.
//
// Thread safety: every member function may be called from any thread, concurrently. Queries take a
// shared lock on the map and wait at most for the frame being applied; their cost is proportional to
// what they read (a point, a ray, a region), not to the map, except the whole-map snapshot().
#include <atomic>
#include <condition_variable>
#include <cstdint>
#include <deque>
#include <functional>
#include <limits>
#include <memory>
#include <mutex>
#include <shared_mutex>
#include <string>
#include <thread>
#include <unordered_set>
#include <vector>

#include "sonarmap/engine/block_store.h"
#include "sonarmap/engine/mapping_config.h"
#include "sonarmap/geometry/aabb.h"
#include "sonarmap/geometry/pose_record.h"
#include "sonarmap/geometry/sonar.h"
#include "sonarmap/image/polar_image.h"
#include "sonarmap/integrate/sensor_chain.h"
#include "sonarmap/integrate/tensor_integrator.h"
#include "sonarmap/map/occupancy_map.h"
#include "sonarmap/map/raycast.h"

namespace sonarmap::engine {

// One applied frame: the change notification.
struct FrameUpdate {
  std::uint64_t sequence = 0;  // push order of the frame over all sensors, from 0
  std::size_t sensor = 0;      // index into Mapper::sensors()
  double time = 0.0;           // sonar clock, s
  Pose world_from_robot;       // the interpolated vehicle pose it was applied at
  integrate::FrameStats stats;
  std::vector<map::Index3> changed_blocks;   // blocks whose voxels this frame updated (= stats.touched_blocks)
  std::vector<map::Index3> evicted_blocks;   // blocks the memory bound removed after this frame
  std::vector<map::Index3> reloaded_blocks;  // blocks brought back from the store before it
  // Latency by stage, wall clock, s: push → preparation start, preparation, prepared → apply start
  // (waiting for poses or for the previous frame), apply (map update + memory bound), push → applied.
  double queued_s = 0, prepare_s = 0, wait_s = 0, apply_s = 0, latency_s = 0;
};

struct SensorStats {
  std::string sensor;
  std::size_t queued = 0;  // frames waiting now (for poses, preparation or application)
  std::uint64_t pushed = 0, applied = 0;
  std::uint64_t dropped_overload = 0, dropped_pose_timeout = 0, dropped_no_pose = 0;
  std::uint64_t rejected = 0;  // pushFrame threw (unknown-size image, time not increasing, …)
};

// Running figures of one latency stage (s).
struct LatencyStats {
  std::uint64_t count = 0;
  double last_s = 0, mean_s = 0, max_s = 0;
  void add(double s);
};

struct MapperStats {
  std::vector<SensorStats> sensors;  // in Mapper::sensors() order
  std::uint64_t poses = 0, poses_rejected = 0;
  std::size_t pose_buffer = 0;  // poses held now
  LatencyStats queued, prepare, wait, apply, latency;  // see FrameUpdate
  std::size_t resident_blocks = 0;  // in memory (all layers)
  std::size_t stored_blocks = 0;    // evicted to the block store (all layers)
  std::uint64_t evicted_blocks = 0, reloaded_blocks = 0;  // totals
  std::uint64_t store_errors = 0;  // evictions the store refused (the block stayed in memory)
};

class Mapper {
 public:
  using FrameCallback = std::function<void(const FrameUpdate&)>;

  // `sensors`: each with its mounting H_RS. `store` (optional, must outlive the Mapper) receives the
  // blocks evicted by mapper.max_block_distance_from_vehicle_m; without one they are discarded.
  // Throws std::invalid_argument for a bad config, no sensors or duplicate ids.
  Mapper(const MappingConfig& config, std::vector<SonarDescription> sensors, BlockStore* store = nullptr);
  ~Mapper();  // stops the threads; frames not yet applied are discarded (call finish() to apply them)
  Mapper(const Mapper&) = delete;
  Mapper& operator=(const Mapper&) = delete;

  const MappingConfig& config() const { return config_; }
  const std::vector<SonarDescription>& sensors() const { return sensors_; }
  std::size_t sensorIndex(const std::string& id) const;  // throws std::invalid_argument for an unknown id

  // --- input ---------------------------------------------------------------------------------------
  // H_IR at navigation time t. Throws std::invalid_argument (counted in poses_rejected) for a
  // non-finite time, position or rotation, or a time not after the previous pose's.
  void pushPose(double t, const Pose& world_from_robot);
  // The same from a message's fields; also rejects a quaternion whose norm is not 1 ± 1e-3 (Pose
  // normalises, so only the raw quaternion can show it).
  void pushPose(double t, const Vec3& position, const Quat& rotation);
  // A raw polar image (rows = range bins, cols = beams, before preprocessing) of sensor `sensor_id` at
  // sonar time t. Throws std::invalid_argument (counted in that sensor's `rejected`, or nowhere for an
  // unknown id) for an unknown sensor, an image whose size does not match the sensor, a non-finite
  // time or a time not after that sensor's previous frame. Returns the frame's sequence number.
  std::uint64_t pushFrame(const std::string& sensor_id, double t, PolarImage image);
  std::uint64_t pushFrame(std::size_t sensor, double t, PolarImage image);

  // Waits until every frame pushed so far is applied, dropped, or waiting for a pose.
  void waitIdle();
  // End of stream: waitIdle(), then drops (as pose timeouts) the frames still waiting for a pose.
  void finish();

  // Called on the integration thread after each applied frame, with no lock held: it may query the
  // Mapper, but should return quickly (the next frame waits for it). Set it before pushing frames.
  void setFrameCallback(FrameCallback callback);

  // --- queries (any thread, during integration) ------------------------------------------------------
  // The fused log-odds (shared map: its value; per-sensor layers: their sum, clamped), 0 if unobserved.
  double logOdds(const Vec3& point) const;
  double probability(const Vec3& point) const;  // ½ where nothing is known
  map::Occupancy classify(const Vec3& point) const;
  // The first occupied voxel along the ray within max_range (m).
  map::RaycastHit raycast(const Vec3& origin, const Vec3& direction, double max_range) const;
  // A copy of the fused map: every block (with `include_stored`, also those evicted to the block
  // store), or only the blocks that intersect `region`.
  map::OccupancyMap snapshot(bool include_stored = true) const;
  map::OccupancyMap snapshot(const AlignedBox& region) const;
  // The fused copies of the given blocks (those not in memory are skipped), e.g. the changed blocks.
  map::OccupancyMap snapshotBlocks(const std::vector<map::Index3>& blocks) const;
  // For the end of a run (after finish()): the map snapshot() would return, moved out rather than
  // copied when it is one shared layer with no block in the store (the lakebed's copy was 2.7 % of
  // `sonarmap map`); the mapper's map is then empty. Otherwise a snapshot(), the mapper unchanged.
  map::OccupancyMap takeMap();
  // Calls read(map) under the shared lock with the map sensor `sensor` updates (the shared map, or its
  // layer). For consumers that need the live map itself, e.g. an incremental ESDF in the frame
  // callback; `read` must not call the Mapper's functions that write the map (resetMap, clearMap).
  void readLayer(std::size_t sensor, const std::function<void(const map::OccupancyMap&)>& read) const;
  // Every block index changed since the last call (for incremental publishing); clears the set.
  std::vector<map::Index3> takeChangedBlocks();
  MapperStats stats() const;

  // --- the map itself --------------------------------------------------------------------------------
  // Replaces the map (fusion shared_map only; `map` must have the config's voxel and block size), e.g.
  // to continue a saved map. Waits for the frame being applied. Throws std::invalid_argument otherwise.
  void resetMap(map::OccupancyMap map);
  void clearMap();  // every layer emptied, the block store's blocks forgotten

 private:
  struct Slot;
  using SlotPtr = std::shared_ptr<Slot>;
  enum class PoseState { kReady, kWait, kNever };

  void prepareLoop();
  void applyLoop();
  // Under queue_mutex_: the next frame to apply (popped), or null; drops expired heads on the way.
  SlotPtr takeApplicable(Pose& world_from_robot);
  PoseState poseState(double t_nav, Pose* pose) const;
  void dropSlot(std::size_t sensor, std::size_t position, std::uint64_t SensorStats::*counter);
  void applySlot(Slot& slot, const Pose& world_from_robot);
  void reloadNear(const Vec3& vehicle, const AlignedBox& fov, FrameUpdate& update);
  void evictFar(const Vec3& vehicle, FrameUpdate& update);
  bool fusedBlockLocked(const map::Index3& block, bool include_stored, std::vector<map::OccupancyVoxel>& out) const;
  std::size_t layerOf(std::size_t sensor) const;
  void fusedVoxelLocked(const map::Index3& voxel, double& log_odds, std::uint64_t& observations) const;
  map::OccupancyMap fuseLocked(const std::vector<map::Index3>& blocks, bool include_stored) const;
  bool idleLocked() const;

  MappingConfig config_;
  std::vector<SonarDescription> sensors_;
  std::vector<integrate::SensorChain> integrators_;  // per sensor: source A's tensor or B's learned chain
  BlockStore* store_;

  // The map: one shared layer or one per sensor. map_mutex_ guards maps_ and stored_.
  mutable std::shared_mutex map_mutex_;
  std::vector<map::OccupancyMap> maps_;
  std::vector<std::unordered_set<map::Index3, map::Index3Hash>> stored_;  // per layer: blocks in the store
  std::uint64_t evicted_total_ = 0, reloaded_total_ = 0, store_errors_ = 0;
  bool bound_checked_ = false;  // a full eviction / reload pass has run at last_bound_check_
  Vec3 last_bound_check_ = Vec3::Zero();

  // Queues, poses and counters. queue_mutex_ guards everything below.
  mutable std::mutex queue_mutex_;
  std::condition_variable work_cv_;   // preparer / applier: something to do
  std::condition_variable space_cv_;  // blocked pushers: room in a queue
  std::condition_variable idle_cv_;   // waitIdle(): a frame finished
  std::vector<std::deque<SlotPtr>> queues_;
  std::vector<double> last_frame_time_;
  PoseRecord poses_;
  double stream_time_ = -std::numeric_limits<double>::infinity();
  std::uint64_t next_sequence_ = 0;
  std::size_t preparing_ = 0, applying_ = 0;
  bool stopping_ = false;
  MapperStats stats_;
  std::unordered_set<map::Index3, map::Index3Hash> changed_;
  FrameCallback callback_;

  std::thread preparer_, applier_;
};

}  // namespace sonarmap::engine
