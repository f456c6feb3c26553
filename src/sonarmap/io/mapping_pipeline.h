#pragma once
// The mapping pipeline behind `sonarmap map`: a SPEC §8 dataset in, an occupancy map out, through the
// streaming Mapper (engine/mapper.h) in its blocking mode: every pose is pushed first, then every frame
// in frames.csv order, so the map is bit-identical to feeding MultiSensorIntegrator in that order.
//
// For every frame: vehicle pose H_IR = poses.at(t + navigation.clock_offset_s,
// navigation.max_pose_gap_s); world_from_sonar = H_IR · H_RS (the sensor's mounting); the PNG image
// (its size must match the sensor) goes through the sensor's TensorIntegrator. Sensors share one map
// (fusion.mode shared_map) or each has its layer, fused by the independent opinion pool for output
// (per_sensor_layers). Any bad frame stops the run with an error naming frames.csv's line, the time
// and the image; nothing is written before every frame is integrated (except checkpoints).
#include <functional>
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

#include "sonarmap/integrate/tensor_integrator.h"
#include "sonarmap/io/config.h"
#include "sonarmap/io/dataset.h"
#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::io {

inline constexpr const char* kSoftwareVersion = "0.1.0";

struct FrameRecord {
  double time = 0.0;  // sonar clock, s
  std::string sensor, image;
  double read_s = 0.0;  // PNG decoding
  integrate::FrameStats stats;
};

struct MappingResult {
  map::OccupancyMap map;  // the shared map, or the fused layers
  std::vector<FrameRecord> frames;  // the frames integrated, in order
  double total_s = 0.0;
  std::vector<Vec3> track;  // vehicle position at every frame time (consecutive repeats dropped), world m
  bool interrupted = false;  // MappingRunOptions::stop_requested stopped the run early
};

// done = frames integrated so far, total = frames in the dataset. Called on the integration thread.
using ProgressCallback = std::function<void(size_t done, size_t total)>;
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
};

MappingResult runMapping(const Dataset& dataset, const MappingConfig& config, const ProgressCallback& progress = {},
                         const MappingRunOptions& options = {});

// run.json: dataset, frame count, per-frame times by stage, totals and means, map counts, every
// parameter used (the config, and the σ each sensor's model resolved to), software version.
nlohmann::json mappingReport(const MappingResult& result, const Dataset& dataset, const MappingConfig& config);

struct MappingOutputOptions {
  // OUT/voxels.csv holds every observed voxel as text (~36 B each): 720 MB for the lakebed, 11.8 GB
  // for the 0.1 m bridge, so it is opt-in (`sonarmap map --voxels-csv`). When false it is not written,
  // and a voxels.csv left in OUT by an earlier run is removed so that the directory never mixes two runs.
  bool voxels_csv = false;
};

// Writes OUT/map.vdb, OUT/occupied.ply, OUT/track.csv (the vehicle track, for `sonarmap esdf` and
// `sonarmap plan`), OUT/voxels.csv (when options ask for it) and OUT/run.json
// (directory created if needed), each atomically.
void writeMappingOutputs(const MappingResult& result, const Dataset& dataset, const MappingConfig& config,
                         const std::string& out_dir, const MappingOutputOptions& options = {});

}  // namespace sonarmap::io
