#include "sonarmap/io/mapping_pipeline.h"

#include <chrono>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>

#include <unistd.h>

#include "sonarmap/io/atomic_file.h"
#include "sonarmap/io/block_store_directory.h"
#include "sonarmap/io/dataset_source.h"
#include "sonarmap/io/esdf_file.h"
#include "sonarmap/io/map_export.h"
#include "sonarmap/io/map_file.h"
#include "sonarmap/model/probability_tensor.h"

namespace sonarmap::io {
namespace {

struct TemporaryBlockDirectory {
  std::string path = (std::filesystem::temp_directory_path() /
                      ("sonarmap-blocks-" + std::to_string(::getpid()) + "-" +
                       std::to_string(std::chrono::steady_clock::now().time_since_epoch().count())))
                         .string();
  TemporaryBlockDirectory() = default;
  TemporaryBlockDirectory(const TemporaryBlockDirectory&) = delete;
  TemporaryBlockDirectory& operator=(const TemporaryBlockDirectory&) = delete;
  ~TemporaryBlockDirectory() {
    std::error_code ec;
    std::filesystem::remove_all(path, ec);
  }
};

nlohmann::json mappingReport(const MappingResult& result, const Dataset& dataset, const MappingConfig& config,
                              const MapSummary& m) {
  nlohmann::json j;
  j["software"] = {{"name", "sonarmap"}, {"version", kSoftwareVersion}};
  j["dataset"] = {{"directory", dataset.directory}, {"sensors", dataset.sensors.size()}, {"frames", dataset.frames.size()}};
  j["parameters"] = nlohmann::json::parse(mappingConfigToJson(config));
  nlohmann::json sigmas = nlohmann::json::object();
  for (const auto& s : dataset.sensors) {
    const auto& c = config.integratorFor(s.id);
    const auto inflated = result.pose_inflated_sigmas.find(s.id);  // widened by poses.csv's std columns
    const auto sg = inflated != result.pose_inflated_sigmas.end() ? inflated->second
                                                                  : model::resolveSigmas(c.model, s.downsampled(c.preprocess.downsample));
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

}  // namespace

MappingResult runMapping(const Dataset& dataset, const MappingConfig& config, const ProgressCallback& progress,
                         const MappingRunOptions& options) {
  DatasetSource source(dataset);
  // With a memory bound, evicted blocks go to a temporary directory and come back for the result.
  std::optional<TemporaryBlockDirectory> block_dir;
  std::optional<DirectoryBlockStore> store;
  MappingRunOptions with_store = options;
  if (config.mapper.max_block_distance_from_vehicle_m > 0.0 && !options.block_store) {
    block_dir.emplace();
    with_store.block_store = &store.emplace(block_dir->path);
  }
  return engine::runMapping(source, config, progress, with_store);
}

std::string mappingReportJson(const MappingResult& result, const Dataset& dataset, const MappingConfig& config) {
  return mappingReport(result, dataset, config, summarizeMap(result.map)).dump(2);
}

MapSummary writeMappingOutputs(const MappingResult& result, const Dataset& dataset, const MappingConfig& config,
                               const std::string& out_dir, const MappingOutputOptions& options) {
  std::error_code ec;
  std::filesystem::create_directories(out_dir, ec);
  if (ec) throw std::runtime_error(out_dir + ": cannot create output directory: " + ec.message());
  const MapSummary summary = summarizeMap(result.map);
  const nlohmann::json report = mappingReport(result, dataset, config, summary);  // before any file is written
  saveMap(result.map, out_dir + "/map.vdb");
  exportPly(result.map, out_dir + "/occupied.ply", summary.occupied);  // the summary counted them
  writeTrackCsv(result.track, out_dir + "/track.csv");
  const std::string csv = out_dir + "/voxels.csv";
  if (options.voxels_csv) {
    exportCsv(result.map, csv);
  } else if (std::filesystem::remove(csv, ec); ec) {
    throw std::runtime_error(csv + ": cannot remove the previous run's file: " + ec.message());
  }
  writeFileAtomically(out_dir + "/run.json", [&](std::ostream& o) { o << report.dump(2) << "\n"; });
  return summary;
}

}  // namespace sonarmap::io
