// sonarmap map: a dataset directory (SPEC §8) in, an occupancy map and its exports out.
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <memory>
#include <stdexcept>

#include "bag_input.h"
#include "command.h"
#include "progress.h"
#include "esdf_options.h"
#include "sonarmap/io/esdf_file.h"
#include "sonarmap/io/atomic_file.h"
#include "sonarmap/io/config.h"
#include "sonarmap/io/dataset.h"
#include "sonarmap/io/map_file.h"
#include "sonarmap/io/mapping_pipeline.h"

namespace sonarmap::cli {
namespace {

struct MapCommand {
  std::string dataset, output, config, format = "vdb", continue_map;
  std::size_t checkpoint_every = 0;
  bool quiet = false, voxels_csv = false, no_voxels_csv = false, esdf = false;
  EsdfOptions esdf_options;
  BagInputOptions bag;
};

// `map --esdf`: the ESDF kept up to date after every frame (shared map), written as OUT/esdf.vdb.
struct IncrementalEsdf {
  esdf::EsdfConfig config;
  std::optional<esdf::EsdfMap> field;
  std::optional<Vec3> last_position;
  std::vector<double> frame_s;
  bool incremental = true;  // false with per-sensor layers: one batch run on the fused map at the end

  void onFrame(const map::OccupancyMap& updated, const io::FrameRecord& frame, const Pose& world_from_robot) {
    if (!incremental) return;
    const auto t0 = std::chrono::steady_clock::now();
    if (!field) field.emplace(updated, config);
    const Vec3 p = world_from_robot.position();
    field->addTrackSegment(last_position.value_or(p), p);
    last_position = p;
    field->update(frame.stats.touched_blocks, p);
    frame_s.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
};

// Exit status after Ctrl-C: the outputs hold the frames integrated until then (128 + SIGINT).
constexpr int kInterruptedExit = 130;

// Set by SIGINT; the run stops before the next frame. The handler is installed once per run with
// SA_RESETHAND, so a second Ctrl-C ends the process the default way.
std::atomic<bool> g_interrupted{false};
static_assert(std::atomic<bool>::is_always_lock_free);
extern "C" void onInterrupt(int) { g_interrupted.store(true); }

struct InterruptScope {
  struct sigaction previous {};
  InterruptScope() {
    g_interrupted.store(false);
    struct sigaction action {};
    action.sa_handler = onInterrupt;
    sigemptyset(&action.sa_mask);
    action.sa_flags = SA_RESETHAND | SA_RESTART;  // a read in progress completes; the run stops after it
    sigaction(SIGINT, &action, &previous);
  }
  ~InterruptScope() { sigaction(SIGINT, &previous, nullptr); }
  InterruptScope(const InterruptScope&) = delete;
  InterruptScope& operator=(const InterruptScope&) = delete;
};

// A bag is read through the same reader as `sonarmap convert`, into a temporary dataset that is
// removed afterwards.
struct BagDataset {
  std::filesystem::path dir;
  explicit BagDataset(const MapCommand& c) {
    std::string tmpl = (std::filesystem::temp_directory_path() / "sonarmap-bag-XXXXXX").string();
    if (!::mkdtemp(tmpl.data())) throw std::runtime_error("cannot create a temporary directory for " + c.dataset);
    dir = tmpl;
    try {
      requireBagInput(c.dataset).convert(c.dataset, dir.string(), c.bag, 0, true);
    } catch (...) {
      std::filesystem::remove_all(dir);
      throw;
    }
  }
  ~BagDataset() {
    std::error_code ignored;
    std::filesystem::remove_all(dir, ignored);
  }
  BagDataset(const BagDataset&) = delete;
  BagDataset& operator=(const BagDataset&) = delete;
};

int run(const MapCommand& c) {
  if (c.format != "vdb") throw std::invalid_argument("--format " + c.format + ": the map file format is vdb (use `sonarmap export` for others)");
  io::checkOutputDirectory(c.output);  // before the mapping, not after it
  const io::MappingConfig config = c.config.empty() ? io::MappingConfig{} : io::loadMappingConfig(c.config);
  std::unique_ptr<BagDataset> bag;
  if (isBagPath(c.dataset)) bag = std::make_unique<BagDataset>(c);
  const io::Dataset dataset = io::readDataset(bag ? bag->dir.string() : c.dataset);
  const Verbosity verbosity = effectiveVerbosity(c.quiet);
  IncrementalEsdf esdf;
  io::MappingRunOptions options;
  if (c.esdf) {
    esdf.config = c.esdf_options.resolved(config.esdf);  // the config file's esdf section, then the flags
    esdf.incremental = config.fusion == integrate::FusionMode::kSharedMap;
  }
  std::size_t frame_number = 0;
  options.on_frame = [&](const map::OccupancyMap& m, const io::FrameRecord& f, const Pose& pose) {
    if (c.esdf) esdf.onFrame(m, f, pose);
    if (verbosity == Verbosity::kVerbose)
      std::fprintf(stderr, "frame %zu %s t=%.3f s: %llu returns, %llu voxels; read %.1f ms, tensor %.1f ms, update %.1f ms\n", ++frame_number,
                   f.sensor.c_str(), f.time, static_cast<unsigned long long>(f.stats.returns),
                   static_cast<unsigned long long>(f.stats.voxels_updated), 1e3 * f.read_s, 1e3 * f.stats.tensor_s, 1e3 * f.stats.update_s);
  };
  // Per-frame lines replace the bar with --verbose (the two would overwrite each other).
  ProgressBar bar("map", "frames", verbosity == Verbosity::kVerbose ? Verbosity::kQuiet : verbosity);
  map::OccupancyMap initial;
  if (!c.continue_map.empty()) {
    initial = io::loadMap(c.continue_map);
    options.initial_map = &initial;
  }
  if (c.checkpoint_every > 0) {
    std::error_code ec;
    std::filesystem::create_directories(c.output, ec);
    if (ec) throw std::runtime_error(c.output + ": cannot create output directory: " + ec.message());
    options.checkpoint_every = c.checkpoint_every;
    options.checkpoint = [path = c.output + "/map.vdb"](const map::OccupancyMap& m, std::size_t) { io::saveMap(m, path); };
  }
  const InterruptScope interrupt_scope;
  options.stop_requested = [] { return g_interrupted.load(); };
  const io::MappingResult result = io::runMapping(
      dataset, config, bar.drawing() ? io::ProgressCallback([&bar](size_t done, size_t total) { bar.update(done, total); }) : io::ProgressCallback(),
      options);
  if (c.esdf) {
    if (!esdf.field) {  // per-sensor layers (or no frames): batch on the fused map
      esdf.field.emplace(result.map, esdf.config);
      addTrack(*esdf.field, result.track);
      esdf.field->rebuild();
    }
    esdf.field->rebind(result.map);  // the live map was the mapper's; the result holds its copy
    esdf.field->flushPending();      // blocks left behind by --local-radius
  }
  const io::MapSummary s = io::writeMappingOutputs(result, dataset, config, c.output, {.voxels_csv = c.voxels_csv});
  if (c.esdf) {
    io::saveEsdf(*esdf.field, c.output + "/esdf.vdb");
    std::vector<double> t = esdf.frame_s;
    std::sort(t.begin(), t.end());
    if (!t.empty())
      std::cout << "ESDF updated after every frame: median " << 1e3 * t[t.size() / 2] << " ms, worst " << 1e3 * t.back()
                << " ms per frame → " << c.output << "/esdf.vdb\n";
    else
      std::cout << "ESDF (batch on the fused map) → " << c.output << "/esdf.vdb\n";
  }
  if (result.interrupted)
    std::cout << "interrupted: " << result.frames.size() << " of " << dataset.frames.size()
              << " frames integrated and saved\n";
  std::cout << result.frames.size() << " frames in " << result.total_s << " s ("
            << (result.frames.empty() ? 0.0 : result.total_s / static_cast<double>(result.frames.size())) << " s/frame): "
            << s.observed << " observed voxels, " << s.occupied << " occupied, " << s.blocks << " blocks → " << c.output
            << (c.voxels_csv ? "/{map.vdb, occupied.ply, track.csv, voxels.csv, run.json}\n" : "/{map.vdb, occupied.ply, track.csv, run.json}\n");
  return result.interrupted ? kInterruptedExit : 0;
}

const bool registered = registerCommand(
    "map",
    "Build an occupancy map from a dataset directory (writes map.vdb, occupied.ply, track.csv, run.json; voxels.csv on "
    "request); Ctrl-C stops after the frames in flight, writes what was integrated and exits 130",
    [](CLI::App& sub) -> std::function<int()> {
      auto c = std::make_shared<MapCommand>();
      sub.add_option("dataset", c->dataset, "Dataset directory (dataset.yaml, poses.csv, frames.csv, images/), or a ROS 1 .bag (see --image-topic)")->required();
      sub.add_option("-o,--output", c->output, "Output directory")->required();
      sub.add_option("-c,--config", c->config, "Mapping config YAML (see `sonarmap config --defaults`)");
      sub.add_option("--format", c->format, "Map file format (vdb)")->check(CLI::IsMember({"vdb"}));
      sub.add_option("--continue", c->continue_map,
                     "Add the frames to this map file (map.vdb of an earlier run; same voxel and block size; fusion shared_map)")
          ->check(CLI::ExistingFile);
      sub.add_option("--checkpoint-every", c->checkpoint_every,
                     "Save OUT/map.vdb (atomically) every N integrated frames; 0 = only at the end")
          ->check(CLI::NonNegativeNumber);
      sub.add_flag("-q,--quiet", c->quiet, "No progress bar (drawn on a terminal only); `sonarmap -v map` prints one line per frame instead");
      sub.add_flag("--voxels-csv", c->voxels_csv,
                   "Also write voxels.csv: every observed voxel as text (~36 B each, GBs for fine maps). Without it, a "
                   "voxels.csv left by an earlier run is removed");
      sub.add_flag("--no-voxels-csv", c->no_voxels_csv, "The default (no voxels.csv); accepted for older scripts")
          ->excludes("--voxels-csv");
      sub.add_flag("--esdf", c->esdf,
                   "Keep the ESDF up to date after every frame (incrementally; with per-sensor layers once at the end) and write OUT/esdf.vdb; parameters from the config's esdf section, a flag below overrides its field when given");
      c->esdf_options.add(sub, false);
      addBagOptions(sub, c->bag);
      return [c] { return run(*c); };
    });

}  // namespace
}  // namespace sonarmap::cli
