#include "sonarmap/engine/mapping_run.h"

#include <algorithm>
#include <chrono>
#include <mutex>
#include <optional>
#include <stdexcept>

#include "sonarmap/engine/mapper.h"
#include "sonarmap/model/probability_tensor.h"

namespace sonarmap::engine {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// Refused before the first frame: an override for an unknown sensor (a typo, or the wrong dataset),
// and a tensor that cannot fit.
void checkSensors(const MappingSource& source, const MappingConfig& config) {
  const std::vector<SonarDescription>& sensors = source.sensors();
  for (const auto& entry : config.sensors) {
    const std::string& id = entry.first;
    if (std::none_of(sensors.begin(), sensors.end(), [&](const SonarDescription& s) { return s.id == id; }))
      throw std::invalid_argument("config sensors." + id + ": " + source.name() + " has no sensor '" + id + "'");
  }
  for (const auto& s : sensors) {
    const integrate::SensorChainConfig& chain = config.chainFor(s.id);
    if (chain.kind == integrate::ModelKind::kLearned) {
      // Source B's chain: the learned model must be loaded and describe this sonar's images.
      const std::string field = config.sensor_chains.count(s.id) ? "config sensors." + s.id + ".model.learned_model_file"
                                                                  : "config model.learned_model_file";
      if (!chain.learned_model)
        throw std::invalid_argument(field + " '" + chain.learned_model_file + "': the model was not loaded");
      try {
        integrate::checkLearnedModelFits(*chain.learned_model, s, chain.learned_model_file);
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument(field + ": " + e.what());
      }
      continue;
    }
    const auto& c = config.integratorFor(s.id);
    const SonarDescription pooled = s.downsampled(c.preprocess.downsample);
    try {
      model::checkTensorShape(c.model.elevation_levels, pooled.range_bins, pooled.beams);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("sensor '" + s.id + "': " + e.what());
    }
  }
}

// The config with every tensor sensor's σ widened by the pose uncertainty (see runMapping's comment).
MappingConfig inflatedForPoseUncertainty(const MappingConfig& config, const MappingSource& source,
                                         std::map<std::string, model::ModelSigmas>& used) {
  const std::optional<model::PoseUncertainty> u = source.poseUncertainty();
  if (!u || !u->any()) return config;
  MappingConfig out = config;
  for (const auto& s : source.sensors()) {
    if (config.chainFor(s.id).kind != integrate::ModelKind::kTensor) continue;
    integrate::TensorIntegratorConfig c = config.integratorFor(s.id);
    const model::ModelSigmas sigmas = model::resolveSigmas(c.model, s.downsampled(c.preprocess.downsample));
    const model::ModelSigmas wide = model::inflateForPoseUncertainty(sigmas, *u, 0.5 * (s.range_min + s.range_max));
    c.model.sigma_range = wide.range;
    c.model.sigma_azimuth = wide.azimuth;
    c.model.sigma_elevation = wide.elevation;
    out.sensors[s.id] = c;
    if (!out.sensor_chains.count(s.id)) out.sensor_chains[s.id] = config.chainFor(s.id);
    used[s.id] = wide;
  }
  return out;
}

}  // namespace

MappingResult runMapping(MappingSource& source, const MappingConfig& given_config, const ProgressCallback& progress,
                         const MappingRunOptions& options) {
  given_config.validate();
  const auto t_start = Clock::now();
  checkSensors(source, given_config);
  std::map<std::string, model::ModelSigmas> inflated;
  const MappingConfig config = inflatedForPoseUncertainty(given_config, source, inflated);
  // Offline: never drop a frame, keep every pose (they are all pushed before the first frame).
  MappingConfig online = config;
  online.mapper.overload = OverloadPolicy::kBlock;
  online.mapper.pose_history_s = 0.0;
  const std::size_t frame_count = source.frameCount();
  const PoseRecord& poses = source.poses();
  MappingResult result{map::OccupancyMap(config.map), {}, 0.0, {}, false, {}};
  // The records by push order; the integration thread fills in the stats. Declared before the
  // mapper, so that its threads (and their callback) end before these go.
  std::vector<FrameRecord> records;
  records.reserve(frame_count);
  std::mutex records_mutex;
  std::size_t applied = 0;
  // With a memory bound, evicted blocks go to the caller's store (or one in memory) and come back for the result.
  std::optional<MemoryBlockStore> own_store;
  BlockStore* store = options.block_store;
  if (online.mapper.max_block_distance_from_vehicle_m > 0.0 && !store) store = &own_store.emplace();
  Mapper mapper(online, source.sensors(), store);
  if (options.initial_map) mapper.resetMap(std::move(*options.initial_map));
  mapper.setFrameCallback([&](const FrameUpdate& u) {
    std::size_t done;
    const FrameRecord* record;  // reserved above: never reallocated, so the pointer stays valid
    {
      const std::lock_guard lock(records_mutex);
      record = &records[u.sequence];
      records[u.sequence].stats = u.stats;
      done = ++applied;
      const Vec3& p = u.world_from_robot.position();
      if (result.track.empty() || result.track.back() != p) result.track.push_back(p);
    }
    if (options.on_frame) {
      mapper.readLayer(u.sensor, [&](const map::OccupancyMap& m) { options.on_frame(m, *record, u.world_from_robot); });
    }
    if (options.checkpoint_every > 0 && options.checkpoint && done % options.checkpoint_every == 0)
      options.checkpoint(mapper.snapshot(), done);
    if (progress) progress(done, frame_count);
  });
  for (const TimedPose& p : poses.samples()) mapper.pushPose(p.time, p.pose);

  for (std::size_t i = 0; i < frame_count; ++i) {
    if (options.stop_requested && options.stop_requested()) {
      result.interrupted = true;
      break;
    }
    const SourceFrame f = source.frame(i);
    const std::string where = source.where(i);
    const std::size_t sensor = mapper.sensorIndex(f.sensor);
    const double nav_time = f.time + config.navigation.clock_offset_s;
    try {
      (void)poses.at(nav_time, config.navigation.max_pose_gap_s);
    } catch (const PoseLookupError& e) {
      throw std::runtime_error(where + ": no vehicle pose at navigation time " + std::to_string(nav_time) + " s (" +
                               e.what() + "; pose record " + std::to_string(poses.startTime()) + " … " +
                               std::to_string(poses.endTime()) + " s)");
    }
    FrameRecord record{f.time, f.sensor, f.image, 0.0, {}};
    const auto t_read = Clock::now();
    PolarImage image;
    try {
      image = source.readImage(i, mapper.sensors()[sensor]);
    } catch (const std::exception&) {
      // A read cut short by the stop request (Ctrl-C during a blocking read) ends the run cleanly.
      if (options.stop_requested && options.stop_requested()) {
        result.interrupted = true;
        break;
      }
      throw;
    }
    record.read_s = since(t_read);
    {
      const std::lock_guard lock(records_mutex);
      records.push_back(std::move(record));
    }
    try {
      mapper.pushFrame(sensor, f.time, std::move(image));
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(where + ": " + e.what());
    }
  }
  mapper.finish();
  const MapperStats stats = mapper.stats();
  for (const auto& s : stats.sensors)
    if (s.applied != s.pushed)
      throw std::runtime_error(source.framesName() + ": sensor '" + s.sensor + "': " + std::to_string(s.pushed - s.applied) +
                               " frames were not integrated (" + std::to_string(s.rejected) + " failed)");
  result.frames = std::move(records);
  result.pose_inflated_sigmas = std::move(inflated);
  result.map = mapper.takeMap();  // moved, not copied, for a shared map held in memory
  result.total_s = since(t_start);
  return result;
}

}  // namespace sonarmap::engine
