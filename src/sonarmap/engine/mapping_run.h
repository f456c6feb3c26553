#pragma once
// The orchestration behind `sonarmap map`: a recorded sequence (sensors, the whole pose record, frames
// in order) in, an occupancy map out, through the streaming Mapper (engine/mapper.h) in its blocking
// mode: every pose is pushed first, then every frame in the source's order, so the map is
// bit-identical to feeding MultiSensorIntegrator in that order.
//
// For every frame: vehicle pose H_IR = poses.at(t + navigation.clock_offset_s,
// navigation.max_pose_gap_s); world_from_sonar = H_IR · H_RS (the sensor's mounting); the image goes
// through the sensor's TensorIntegrator. Sensors share one map (fusion.mode shared_map) or each has its
// layer, fused by the independent opinion pool for output (per_sensor_layers). Any bad frame stops the
// run with an error naming the frame (MappingSource::where); nothing is returned before every frame is
// integrated (checkpoints aside).
//
// No I/O here: images come through MappingSource (io::DatasetSource reads a SPEC §8 dataset
// directory), evicted blocks go to a BlockStore (io::DirectoryBlockStore keeps them on disk).
#include <cstddef>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sonarmap/engine/block_store.h"
#include "sonarmap/engine/mapping_config.h"
#include "sonarmap/geometry/pose_record.h"
#include "sonarmap/geometry/sonar.h"
#include "sonarmap/image/polar_image.h"
#include "sonarmap/integrate/tensor_integrator.h"
#include "sonarmap/map/occupancy_map.h"
#include "sonarmap/model/sensor_model.h"

namespace sonarmap::engine {

// One frame of a recorded sequence, before its image is read.
struct SourceFrame {
  double time = 0.0;   // s, sonar clock
  std::string sensor;  // a sensor id of MappingSource::sensors()
  std::string image;   // the image's name (relative path in a dataset), for records and messages
};

// A recorded sequence to map: what a dataset directory holds, behind an interface so the engine reads
// no files itself.
class MappingSource {
 public:
  virtual ~MappingSource() = default;
  virtual const std::vector<SonarDescription>& sensors() const = 0;
  virtual const PoseRecord& poses() const = 0;  // H_IR, navigation clock, known up front
  virtual std::size_t frameCount() const = 0;
  virtual SourceFrame frame(std::size_t i) const = 0;  // in mapping order; no I/O
  // For messages: the source as a phrase ("the dataset 'DIR'"), the frame index it came from
  // ("DIR/frames.csv"), and where frame i is ("DIR/frames.csv: line 5 (t = …, sensor 's', image)").
  virtual std::string name() const = 0;
  virtual std::string framesName() const = 0;
  virtual std::string where(std::size_t i) const = 0;
  // Frame i's raw polar image (rows = range bins, cols = beams of `sonar`, its sensor), checked against
  // the sensor (size, bit depth). Throws std::runtime_error naming the image and where(i).
  virtual PolarImage readImage(std::size_t i, const SonarDescription& sonar) = 0;
  // The navigation's uncertainty for the whole run, if the source knows it (a dataset's poses.csv std
  // columns: their root mean square over the pose samples). None by default.
  virtual std::optional<model::PoseUncertainty> poseUncertainty() const { return std::nullopt; }
};

struct FrameRecord {
  double time = 0.0;  // sonar clock, s
  std::string sensor, image;
  double read_s = 0.0;  // MappingSource::readImage (PNG decoding for a dataset)
  integrate::FrameStats stats;
};

struct MappingResult {
  map::OccupancyMap map;  // the shared map, or the fused layers
  std::vector<FrameRecord> frames;  // the frames integrated, in order
  double total_s = 0.0;
  std::vector<Vec3> track;  // vehicle position at every frame time (consecutive repeats dropped), world m
  bool interrupted = false;  // MappingRunOptions::stop_requested stopped the run early
  // Tensor sensors whose model σ the source's pose uncertainty widened: the σ used (see runMapping).
  std::map<std::string, model::ModelSigmas> pose_inflated_sigmas;
};

// done = frames integrated so far, total = frames in the source. Called on the integration thread.
using ProgressCallback = std::function<void(std::size_t done, std::size_t total)>;
// After each integrated frame: the map that frame updated (the shared map, or the sensor's layer
// with per_sensor_layers), the frame's stats and the vehicle pose. For incremental consumers (ESDF).
using FrameCallback = std::function<void(const map::OccupancyMap& updated, const FrameRecord& frame, const Pose& world_from_robot)>;

struct MappingRunOptions {
  // Continue this map (fusion shared_map only; same voxel and block size as the config). It is moved
  // into the mapper (left empty).
  map::OccupancyMap* initial_map = nullptr;
  // Every `checkpoint_every` integrated frames (0 = never), `checkpoint` gets the map as it is after
  // exactly that many frames (called on the integration thread, which waits for it).
  std::size_t checkpoint_every = 0;
  std::function<void(const map::OccupancyMap& map, std::size_t frames)> checkpoint;
  // Polled before each frame is read; true stops the run: the frames already pushed are integrated
  // and the result (interrupted = true) holds them. A frame whose image cannot be read once a stop
  // is requested (a read interrupted by Ctrl-C) also ends the run cleanly instead of as an error.
  std::function<bool()> stop_requested;
  // After each integrated frame, on the integration thread (see FrameCallback).
  FrameCallback on_frame;
  // Where the blocks evicted by mapper.max_block_distance_from_vehicle_m go, to come back for the
  // result (must outlive the run; io::DirectoryBlockStore for a bound on the process's memory).
  // Without one, a MemoryBlockStore of the run's own keeps them (the bound then limits the map's
  // working set, not the memory).
  BlockStore* block_store = nullptr;
};

// Pose uncertainty (MappingSource::poseUncertainty): the σ of every tensor sensor's model — the
// config's, or derived from the sonar (model::resolveSigmas) — are widened by
// model::inflateForPoseUncertainty at the sonar's mid-range ((range_min + range_max) / 2), once for
// the run: a position error σ_p adds σ_p² to σ_r² and (σ_p / r)² to both angular variances, yaw adds to
// azimuth, pitch/roll to elevation. Once per run rather than per frame because the streaming mapper
// prepares a frame's tensor before its pose is known, and a σ per frame would rebuild the model's
// stencils every frame. Learned sensors (no σ) are not widened.
// Throws std::invalid_argument for a bad config, a per-sensor override naming no sensor of the source,
// or a sensor whose tensor cannot fit (all before the first frame); std::runtime_error naming the frame
// for a frame without a vehicle pose or whose image is bad.
MappingResult runMapping(MappingSource& source, const MappingConfig& config, const ProgressCallback& progress = {},
                         const MappingRunOptions& options = {});

}  // namespace sonarmap::engine
