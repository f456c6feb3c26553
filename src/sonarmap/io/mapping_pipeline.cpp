#include "sonarmap/io/mapping_pipeline.h"

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <mutex>
#include <stdexcept>

#include <unistd.h>

#include <optional>

#include "sonarmap/engine/mapper.h"
#include "sonarmap/io/block_store_directory.h"
#include "sonarmap/io/atomic_file.h"
#include "sonarmap/io/csv.h"
#include "sonarmap/io/esdf_file.h"
#include "sonarmap/io/map_export.h"
#include "sonarmap/io/map_file.h"
#include "sonarmap/io/png_image.h"
#include "sonarmap/model/probability_tensor.h"

namespace sonarmap::io {
namespace {

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// frames.csv line of every frame (readDataset keeps file order), for error messages.
std::vector<int> frameLines(const Dataset& dataset) {
  try {
    const CsvTable t = readCsv(dataset.directory + "/" + dataset.frames_file);
    if (t.lines.size() == dataset.frames.size()) return t.lines;
  } catch (const std::exception&) {
  }
  return {};
}

struct TemporaryBlockDirectory {
  std::string path = (std::filesystem::temp_directory_path() /
                      ("sonarmap-blocks-" + std::to_string(::getpid()) + "-" +
                       std::to_string(Clock::now().time_since_epoch().count())))
                         .string();
  TemporaryBlockDirectory() = default;
  TemporaryBlockDirectory(const TemporaryBlockDirectory&) = delete;
  TemporaryBlockDirectory& operator=(const TemporaryBlockDirectory&) = delete;
  ~TemporaryBlockDirectory() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

}  // namespace

MappingResult runMapping(const Dataset& dataset, const MappingConfig& config, const ProgressCallback& progress,
                         const MappingRunOptions& options) {
  config.validate();
  const auto t_start = Clock::now();
  for (const auto& entry : config.sensors) {  // an override for an unknown sensor is an error (a typo, or the wrong dataset)
    const std::string& id = entry.first;
    if (std::none_of(dataset.sensors.begin(), dataset.sensors.end(), [&](const SonarDescription& s) { return s.id == id; }))
      throw std::invalid_argument("config sensors." + id + ": the dataset '" + dataset.directory + "' has no sensor '" + id + "'");
  }
  for (const auto& s : dataset.sensors) {  // a tensor that cannot fit is refused before the first frame
    const auto& c = config.integratorFor(s.id);
    const SonarDescription pooled = s.downsampled(c.preprocess.downsample);
    try {
      model::checkTensorShape(c.model.elevation_levels, pooled.range_bins, pooled.beams);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument("sensor '" + s.id + "': " + e.what());
    }
  }
  // Offline: never drop a frame, keep every pose (they are all pushed before the first frame).
  MappingConfig online = config;
  online.mapper.overload = engine::OverloadPolicy::kBlock;
  online.mapper.pose_history_s = 0.0;
  const std::vector<int> lines = frameLines(dataset);
  const std::string frames_path = dataset.directory + "/" + dataset.frames_file;
  MappingResult result{map::OccupancyMap(config.map), {}, 0.0, {}, false};
  // The records by push order; the integration thread fills in the stats. Declared before the
  // mapper, so that its threads (and their callback) end before these go.
  std::vector<FrameRecord> records;
  records.reserve(dataset.frames.size());
  std::mutex records_mutex;
  std::size_t applied = 0;
  // With a memory bound, evicted blocks go to a temporary directory and come back for the result.
  std::optional<TemporaryBlockDirectory> block_dir;
  std::optional<DirectoryBlockStore> store;
  if (online.mapper.max_block_distance_from_vehicle_m > 0.0) {
    block_dir.emplace();
    store.emplace(block_dir->path);
  }
  engine::Mapper mapper(online, dataset.sensors, store ? &*store : nullptr);
  if (options.initial_map) mapper.resetMap(std::move(*options.initial_map));
  mapper.setFrameCallback([&](const engine::FrameUpdate& u) {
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
    if (progress) progress(done, dataset.frames.size());
  });
  for (const TimedPose& p : dataset.poses.samples()) mapper.pushPose(p.time, p.pose);

  for (size_t i = 0; i < dataset.frames.size(); ++i) {
    if (options.stop_requested && options.stop_requested()) {
      result.interrupted = true;
      break;
    }
    const FrameEntry& f = dataset.frames[i];
    const std::string where = frames_path + ": " + (lines.empty() ? "frame " + std::to_string(i + 1) : "line " + std::to_string(lines[i])) +
                              " (t = " + std::to_string(f.time) + " s, sensor '" + f.sensor + "', " + f.image + ")";
    const size_t sensor = mapper.sensorIndex(f.sensor);
    const double nav_time = f.time + config.navigation.clock_offset_s;
    try {
      (void)dataset.poses.at(nav_time, config.navigation.max_pose_gap_s);
    } catch (const PoseLookupError& e) {
      throw std::runtime_error(where + ": no vehicle pose at navigation time " + std::to_string(nav_time) + " s (" +
                               e.what() + "; pose record " + std::to_string(dataset.poses.startTime()) + " … " +
                               std::to_string(dataset.poses.endTime()) + " s)");
    }
    FrameRecord record{f.time, f.sensor, f.image, 0.0, {}};
    const auto t_read = Clock::now();
    const std::string image_path = dataset.imagePath(f);
    GreyPng png;
    try {
      png = readGreyPng(image_path);
    } catch (const std::exception&) {
      // A read cut short by the stop request (Ctrl-C during a blocking read) ends the run cleanly.
      if (options.stop_requested && options.stop_requested()) {
        result.interrupted = true;
        break;
      }
      throw;
    }
    record.read_s = since(t_read);
    const SonarDescription& sonar = mapper.sensors()[sensor];
    if (png.image.rows() != sonar.range_bins || png.image.cols() != sonar.beams)
      throw std::runtime_error(image_path + ": image is " + std::to_string(png.image.cols()) + " × " +
                               std::to_string(png.image.rows()) + " (beams × range bins) but sensor '" + sonar.id +
                               "' has " + std::to_string(sonar.beams) + " × " + std::to_string(sonar.range_bins) +
                               " (" + where + ")");
    try {
      requireSensorBitDepth(png, image_path, sonar);
    } catch (const std::runtime_error& e) {
      throw std::runtime_error(std::string(e.what()) + " (" + where + ")");
    }
    {
      const std::lock_guard lock(records_mutex);
      records.push_back(std::move(record));
    }
    try {
      mapper.pushFrame(sensor, f.time, std::move(png.image));
    } catch (const std::invalid_argument& e) {
      throw std::runtime_error(where + ": " + e.what());
    }
  }
  mapper.finish();
  const engine::MapperStats stats = mapper.stats();
  for (const auto& s : stats.sensors)
    if (s.applied != s.pushed)
      throw std::runtime_error(frames_path + ": sensor '" + s.sensor + "': " + std::to_string(s.pushed - s.applied) +
                               " frames were not integrated (" + std::to_string(s.rejected) + " failed)");
  result.frames = std::move(records);
  result.map = mapper.snapshot();
  result.total_s = since(t_start);
  return result;
}

nlohmann::json mappingReport(const MappingResult& result, const Dataset& dataset, const MappingConfig& config) {
  nlohmann::json j;
  j["software"] = {{"name", "sonarmap"}, {"version", kSoftwareVersion}};
  j["dataset"] = {{"directory", dataset.directory}, {"sensors", dataset.sensors.size()}, {"frames", dataset.frames.size()}};
  j["parameters"] = nlohmann::json::parse(mappingConfigToJson(config));
  nlohmann::json sigmas = nlohmann::json::object();
  for (const auto& s : dataset.sensors) {
    const auto& c = config.integratorFor(s.id);
    const auto sg = model::resolveSigmas(c.model, s.downsampled(c.preprocess.downsample));
    sigmas[s.id] = {{"sigma_range_m", sg.range}, {"sigma_azimuth_deg", sg.azimuth * 180.0 / M_PI},
                    {"sigma_elevation_deg", sg.elevation * 180.0 / M_PI}};
  }
  j["resolved_sigmas"] = sigmas;
  nlohmann::json frames = nlohmann::json::array();
  double read = 0, pre = 0, tensor = 0, alloc = 0, update = 0;
  std::uint64_t returns = 0, voxels = 0;
  for (const auto& f : result.frames) {
    const auto& s = f.stats;
    frames.push_back({{"t", f.time}, {"sensor", f.sensor}, {"image", f.image}, {"read_s", f.read_s},
                      {"preprocess_s", s.preprocess_s}, {"tensor_s", s.tensor_s}, {"allocate_s", s.allocate_s},
                      {"update_s", s.update_s}, {"returns", s.returns}, {"blocks_touched", s.blocks_touched},
                      {"voxels_updated", s.voxels_updated}});
    read += f.read_s;
    pre += s.preprocess_s;
    tensor += s.tensor_s;
    alloc += s.allocate_s;
    update += s.update_s;
    returns += s.returns;
    voxels += s.voxels_updated;
  }
  const double n = std::max<double>(1.0, static_cast<double>(result.frames.size()));
  j["timing"] = {{"total_s", result.total_s},
                 {"per_frame_mean_s", result.total_s / n},
                 {"mean_s_by_stage", {{"read", read / n}, {"preprocess", pre / n}, {"tensor", tensor / n}, {"allocate", alloc / n}, {"update", update / n}}}};
  j["totals"] = {{"returns", returns}, {"voxel_updates", voxels}};
  const MapSummary m = summarizeMap(result.map);
  j["map"] = {{"blocks", m.blocks}, {"allocated_voxels", m.allocated_voxels}, {"observed_voxels", m.observed},
              {"occupied_voxels", m.occupied}, {"free_voxels", m.free}, {"memory_bytes", m.memory_bytes},
              {"occupied_log_odds", result.map.occupiedLogOdds()}};
  if (!m.observed_box.empty())
    j["map"]["observed_box_m"] = {{"min", {m.observed_box.min.x(), m.observed_box.min.y(), m.observed_box.min.z()}},
                                  {"max", {m.observed_box.max.x(), m.observed_box.max.y(), m.observed_box.max.z()}}};
  j["frames"] = frames;
  j["interrupted"] = result.interrupted;  // Ctrl-C: `frames` holds the frames integrated before it
  return j;
}

void writeMappingOutputs(const MappingResult& result, const Dataset& dataset, const MappingConfig& config,
                         const std::string& out_dir, const MappingOutputOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw std::runtime_error(out_dir + ": cannot create output directory: " + ec.message());
  const nlohmann::json report = mappingReport(result, dataset, config);  // before any file is written
  saveMap(result.map, out_dir + "/map.vdb");
  exportPly(result.map, out_dir + "/occupied.ply");
  writeTrackCsv(result.track, out_dir + "/track.csv");
  const std::string csv = out_dir + "/voxels.csv";
  if (options.voxels_csv) {
    exportCsv(result.map, csv);
  } else if (std::filesystem::remove(csv, ec); ec) {
    throw std::runtime_error(csv + ": cannot remove the previous run's file: " + ec.message());
  }
  writeFileAtomically(out_dir + "/run.json", [&](std::ostream& o) { o << report.dump(2) << "\n"; });
}

}  // namespace sonarmap::io
