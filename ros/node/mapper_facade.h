#pragma once
// The node's view of the streaming Mapper (engine/mapper.h), of the mapping config parser, and of the
// map's uses (the incremental ESDF, esdf/esdf_map.h, and the planner, plan/planner.h), behind a header
// that is valid C++17: ROS 1's message headers compile only as C++17, while the engine and io headers
// use C++20. mapper_facade.cpp is the one node file built as C++20.
#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include "sonarmap/geometry/pose.h"
#include "sonarmap/geometry/sonar.h"
#include "sonarmap/image/polar_image.h"
#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::engine {
class Mapper;
struct MappingConfig;
}
namespace sonarmap::esdf {
class EsdfMap;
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
  // The ESDF (zero without one): its blocks now; frames whose ESDF update waited because plan() (or a
  // slice) held the field, applied later in one update; rebuilds by the memory bound (see plan()).
  std::size_t esdf_blocks = 0;
  std::uint64_t esdf_deferred_frames = 0, esdf_recentres = 0;
};

// One voxel of a horizontal ESDF slice: its centre (world, m) and signed distance (m).
struct SlicePoint {
  float x = 0, y = 0, z = 0, distance = 0;
};

// What plan() found: the planner's report (plan/planner.h). success = false with a message for an
// unusable start, goal or radius, for no path, and when the node keeps no ESDF.
struct PlanReply {
  bool success = false;
  std::string message;
  std::vector<Vec3> path;  // waypoints, start first (world, m)
  double length_m = 0, straight_line_m = 0, clearance_min_m = 0, clearance_mean_m = 0, planning_time_s = 0;
  std::uint64_t expanded = 0;
};

// track.csv (x,y,z per line, as `sonarmap map` writes beside its map; io/esdf_file.h), atomically;
// errors name the file.
void writeTrackFile(const std::vector<Vec3>& track, const std::string& path);
std::vector<Vec3> readTrackFile(const std::string& path);

class MapperFacade {
 public:
  // `config_yaml`: a mapping config document (the names of `sonarmap config --defaults`); `context`
  // names its source in errors. Throws std::invalid_argument for a bad config or sensors.
  // `keep_esdf`: after each applied frame, update an ESDF (the config's esdf section) over the map the
  // frame changed, as `sonarmap map --esdf` does: fusion shared_map only (per-sensor layers have no
  // single live map; hasEsdf() is then false). Under mapper.max_block_distance_from_vehicle_m the ESDF
  // is bounded too: the blocks the Mapper evicts count as unknown at once, and when the vehicle has
  // moved half that distance since the last time the field is rebuilt over the resident map and the
  // track segments within the distance (so it forgets what the Mapper forgot).
  MapperFacade(const std::string& config_yaml, const std::string& context, std::vector<SonarDescription> sensors,
               bool keep_esdf = false);
  // The same from a parsed config (mapper_facade_config.cpp parses; mapper_facade.cpp needs no io).
  MapperFacade(const engine::MappingConfig& config, std::vector<SonarDescription> sensors, bool keep_esdf = false);
  ~MapperFacade();
  MapperFacade(const MapperFacade&) = delete;
  MapperFacade& operator=(const MapperFacade&) = delete;

  std::size_t queueCapacity() const;
  double voxelSize() const;

  // Mapper::pushPose / pushFrame: throw std::invalid_argument when the Mapper rejects the input.
  void pushPose(double t, const Pose& world_from_robot);
  void pushFrame(std::size_t sensor, double t, PolarImage image);
  // Mapper::waitIdle: every frame pushed so far applied, dropped or waiting for a pose.
  void waitIdle();

  EngineStats stats() const;
  std::vector<map::Index3> takeChangedBlocks();
  map::OccupancyMap snapshot(bool include_stored) const;
  map::OccupancyMap snapshotBlocks(const std::vector<map::Index3>& blocks) const;
  // resetMap rebuilds the ESDF over the new map (batch, once) with `track` as the vehicle's track;
  // clearMap empties the ESDF and the track too.
  void resetMap(map::OccupancyMap map, const std::vector<Vec3>& track = {});
  void clearMap();

  // The vehicle's position at every applied frame (consecutive repeats dropped), as `sonarmap map`
  // writes to track.csv.
  std::vector<Vec3> track() const;

  bool hasEsdf() const { return esdf_ != nullptr; }
  // The ESDF's voxels in the layer containing height z (m): every allocated ESDF block crossing it.
  // Empty without an ESDF or before the first frame.
  std::vector<SlicePoint> esdfSlice(double z) const;
  // The planner (A* + shortcut smoothing) from start to goal through the current ESDF for a sphere of
  // `radius` + `margin` (m), after every frame applied so far. Integration goes on while it runs: the
  // planner holds only the ESDF (and reads the occupancy of its two endpoints from a copy), frames
  // applied meanwhile update the map at once and the ESDF right after the plan, in one update.
  PlanReply plan(const Vec3& start, const Vec3& goal, double radius, double margin) const;
  // Calls read(field) with the ESDF up to date with every applied frame and then held still, as plan()
  // does (integration goes on; ESDF updates wait until read returns). False without an ESDF or
  // before the first frame. `read` must not call this facade's functions that take the ESDF.
  bool readEsdf(const std::function<void(const esdf::EsdfMap& field)>& read) const;
  // The track segments (a, b) the current ESDF holds as free (every one, or under the memory bound
  // those kept by its last rebuild and added since), for references in tests.
  std::vector<std::pair<Vec3, Vec3>> esdfTrackSegments() const;

 private:
  struct Esdf;  // the field and its track, defined in the C++20 file
  void onFrame(std::size_t sensor, const Pose& world_from_robot, std::vector<map::Index3> changed);
  // plan() with the field held; it is left held, and frames applied meanwhile wait, until it returns.
  PlanReply planHeld(const Vec3& start, const Vec3& goal, double radius, double margin) const;
  // Brings the field up to date (the updates deferred while it was held) and leaves it held in `hold`.
  void catchUp(std::unique_lock<std::mutex>& hold, const std::function<void(const map::OccupancyMap& live)>& also = {}) const;

  std::unique_ptr<engine::Mapper> mapper_;
  mutable std::mutex track_mutex_;
  std::vector<Vec3> track_;
  // Guarded by esdf_->mutex: taken before the Mapper's map lock when waited for, only tried (onFrame)
  // while holding it; the deferred updates by esdf_->pending_mutex, taken last and briefly.
  std::unique_ptr<Esdf> esdf_;
};

}  // namespace sonarmap::ros1
