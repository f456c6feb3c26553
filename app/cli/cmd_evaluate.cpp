// sonarmap evaluate: map-quality metrics of a map against a dataset's ground truth
// (docs/evaluation.md defines every number).
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <set>
#include <sstream>

#include "command.h"
#include "progress.h"
#include "sonarmap/eval/metrics.h"
#include "sonarmap/eval/report.h"
#include "sonarmap/io/atomic_file.h"
#include "sonarmap/io/csv.h"
#include "sonarmap/io/dataset.h"
#include "sonarmap/io/map_file_stream.h"
#include "sonarmap/sim/scene_yaml.h"

namespace sonarmap::cli {
namespace {

namespace fs = std::filesystem;

struct EvaluateCommand {
  std::string map_or_out, dataset_dir, json_path, region_text;
  std::vector<std::string> open_water_text;
  double threshold = 0.0;  // 0 = the map's own
  eval::MetricsConfig config;
  bool no_line_of_sight = false;
  bool quiet = false;
  bool identifiability = false;
  int identifiability_pooling = 0;  // 0: the map's preprocess.downsample from run.json, else 2
  eval::IdentifiabilityConfig identifiability_config;  // rendering density (the pooling is set above)
};

// "x0,y0,z0,x1,y1,z1" → a box; `what` names the option in errors.
AlignedBox parseBox(const std::string& text, const std::string& what) {
  std::vector<double> v;
  std::stringstream in(text);
  std::string item;
  while (std::getline(in, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument("trailing characters");
    } catch (const std::exception&) {
      throw std::invalid_argument(what + ": '" + item + "' is not a number (expected x0,y0,z0,x1,y1,z1)");
    }
  }
  if (v.size() != 6) throw std::invalid_argument(what + ": expected 6 numbers x0,y0,z0,x1,y1,z1, got '" + text + "'");
  AlignedBox b;
  b.extend(Vec3(v[0], v[1], v[2]));
  b.extend(Vec3(v[3], v[4], v[5]));
  return b;
}

// The map file: OUT_OR_MAP itself, or the one `map.*` inside a directory.
std::string resolveMapPath(const std::string& arg) {
  if (!fs::is_directory(arg)) {
    if (!fs::exists(arg)) throw std::invalid_argument(arg + ": no such map file or output directory");
    return arg;
  }
  std::vector<std::string> found;
  for (const auto& e : fs::directory_iterator(arg))
    if (e.is_regular_file() && e.path().stem() == "map") found.push_back(e.path().string());
  std::sort(found.begin(), found.end());
  if (found.empty()) throw std::invalid_argument(arg + ": directory has no map.* file");
  if (found.size() > 1) {
    std::string list;
    for (const auto& f : found) {
      if (!list.empty()) list += ' ';  // appended, not " " + name: GCC 12's -Wrestrict misfires on the latter here
      list += fs::path(f).filename().string();
    }
    throw std::invalid_argument(arg + ": several map files (" + list + "); name one");
  }
  return found.front();
}

// The frames a run.json lists, as dataset frame indices. `sonarmap map` writes run.json; its frame
// list is read tolerantly: key "frames" (or "frames_used"), an array whose entries are dataset frame
// indices, image paths as in frames.csv, or objects with "index", "image" or "time"/"t" (and
// optionally "sensor"). Without such a list every dataset frame is used, and `source` says so.
std::vector<size_t> selectFramesFromRun(const nlohmann::json& j, const std::string& path, const io::Dataset& dataset,
                                        const std::vector<size_t>& all, std::string& source) {
  const nlohmann::json* list = nullptr;
  for (const char* key : {"frames", "frames_used"})
    if (j.is_object() && j.contains(key) && j[key].is_array()) {
      list = &j[key];
      break;
    }
  if (!list) {
    source = "all " + std::to_string(all.size()) + " frames of the dataset (" + path + " lists no frames)";
    return all;
  }
  auto bad = [&](size_t i, const std::string& why) {
    return std::invalid_argument(path + ": frames[" + std::to_string(i) + "]: " + why);
  };
  auto byImage = [&](size_t i, const std::string& image) {
    for (size_t k = 0; k < dataset.frames.size(); ++k)
      if (dataset.frames[k].image == image) return k;
    throw bad(i, "image '" + image + "' is not in the dataset's frames.csv");
  };
  std::set<size_t> chosen;
  for (size_t i = 0; i < list->size(); ++i) {
    const nlohmann::json& e = (*list)[i];
    if (e.is_number_integer()) {
      const auto k = e.get<long long>();
      if (k < 0 || static_cast<size_t>(k) >= dataset.frames.size()) throw bad(i, "index " + std::to_string(k) + " out of range");
      chosen.insert(static_cast<size_t>(k));
    } else if (e.is_string()) {
      chosen.insert(byImage(i, e.get<std::string>()));
    } else if (e.is_object() && e.contains("index") && e["index"].is_number_integer()) {
      const auto k = e["index"].get<long long>();
      if (k < 0 || static_cast<size_t>(k) >= dataset.frames.size()) throw bad(i, "index " + std::to_string(k) + " out of range");
      chosen.insert(static_cast<size_t>(k));
    } else if (e.is_object() && e.contains("image") && e["image"].is_string()) {
      chosen.insert(byImage(i, e["image"].get<std::string>()));
    } else if (e.is_object() && (e.contains("time") || e.contains("t"))) {
      const double t = (e.contains("time") ? e["time"] : e["t"]).get<double>();
      const std::string sensor = e.contains("sensor") && e["sensor"].is_string() ? e["sensor"].get<std::string>() : "";
      bool found = false;
      for (size_t k = 0; k < dataset.frames.size() && !found; ++k)
        if (std::abs(dataset.frames[k].time - t) <= 1e-9 && (sensor.empty() || dataset.frames[k].sensor == sensor)) {
          chosen.insert(k);
          found = true;
        }
      if (!found) throw bad(i, "no dataset frame at time " + std::to_string(t));
    } else {
      throw bad(i, "expected a frame index, an image path or an object with index/image/time");
    }
  }
  source = std::to_string(chosen.size()) + " frames listed in " + path;
  return {chosen.begin(), chosen.end()};
}

// Frame selection from run.json (written by `sonarmap map`) if present: the frames it used.
// Returns the dataset frame indices to evaluate recall with.
std::vector<size_t> framesUsed(const std::string& map_path, const io::Dataset& dataset, std::string& source,
                               double& clock_offset, int& pooling) {
  std::vector<size_t> all(dataset.frames.size());
  for (size_t i = 0; i < all.size(); ++i) all[i] = i;
  const fs::path run = fs::path(map_path).parent_path() / "run.json";
  if (!fs::exists(run)) {
    source = "all " + std::to_string(all.size()) + " frames of the dataset (no run.json beside the map)";
    return all;
  }
  nlohmann::json j;
  try {
    std::ifstream in(run);
    j = nlohmann::json::parse(in);
  } catch (const std::exception& e) {
    throw std::runtime_error(run.string() + ": not valid JSON: " + e.what());
  }
  // The navigation clock offset the map was built with (parameters.navigation.clock_offset_s).
  if (j.is_object() && j.contains("parameters") && j["parameters"].is_object() && j["parameters"].contains("navigation") &&
      j["parameters"]["navigation"].is_object() && j["parameters"]["navigation"].contains("clock_offset_s") &&
      j["parameters"]["navigation"]["clock_offset_s"].is_number())
    clock_offset = j["parameters"]["navigation"]["clock_offset_s"].get<double>();
  // The pooling the images had before mapping (parameters.preprocess.downsample): the arcs of the
  // identifiability test.
  if (j.is_object() && j.contains("parameters") && j["parameters"].is_object() && j["parameters"].contains("preprocess") &&
      j["parameters"]["preprocess"].is_object() && j["parameters"]["preprocess"].contains("downsample") &&
      j["parameters"]["preprocess"]["downsample"].is_number_integer())
    pooling = j["parameters"]["preprocess"]["downsample"].get<int>();
  return selectFramesFromRun(j, run.string(), dataset, all, source);
}

// Surveyed positions in objects.csv (name,x,y,z) replace the scene's reference points of the same name.
class WithReferences final : public eval::GroundTruthGeometry {
 public:
  WithReferences(const eval::GroundTruthGeometry& base, std::vector<eval::GroundTruthObject> objects)
      : base_(base), objects_(std::move(objects)) {}
  double distanceToSurface(const Vec3& p) const override { return base_.distanceToSurface(p); }
  bool insideSolid(const Vec3& p) const override { return base_.insideSolid(p); }
  std::vector<Vec3> sampleSurfaces(double spacing, const AlignedBox& region) const override {
    return base_.sampleSurfaces(spacing, region);
  }
  std::vector<eval::GroundTruthObject> objects() const override { return objects_; }
  std::optional<double> firstHit(const Vec3& origin, const Vec3& direction, double t_max) const override {
    return base_.firstHit(origin, direction, t_max);
  }

 private:
  const eval::GroundTruthGeometry& base_;
  std::vector<eval::GroundTruthObject> objects_;
};

// The observed voxels of a map file, read slab by slab on every pass, with a progress bar per pass
// (the metrics make several passes; reading and classifying the voxels is the long part).
class MapFileVoxels final : public eval::VoxelSource {
 public:
  MapFileVoxels(const io::MapFileStream& file, Verbosity verbosity) : file_(file), verbosity_(verbosity) {}
  const map::OccupancyMapConfig& config() const override { return file_.config(); }
  void forEachObserved(const eval::VoxelVisitor& visit) const override {
    ProgressBar bar("evaluate, pass " + std::to_string(++passes_), "voxels", verbosity_);
    const std::size_t total = file_.storedVoxels();
    std::size_t done = 0;
    file_.forEachStoredVoxel([&](const map::Index3& i, const map::OccupancyVoxel& v) {
      if ((++done & 0xFFFFu) == 0 || done == total) bar.update(done, total);
      if (v.observations > 0) visit(i, v);
    });
  }

 private:
  const io::MapFileStream& file_;
  Verbosity verbosity_;
  mutable int passes_ = 0;
};

std::vector<eval::GroundTruthObject> applyObjectsCsv(std::vector<eval::GroundTruthObject> objects, const std::string& path) {
  if (!fs::exists(path)) return objects;
  const io::CsvTable t = io::readCsv(path);
  const int name = t.column("name"), x = t.column("x"), y = t.column("y"), z = t.column("z");
  if (name < 0 || x < 0 || y < 0 || z < 0) throw std::invalid_argument(path + ": header must name columns name,x,y,z");
  for (size_t r = 0; r < t.rows.size(); ++r) {
    const std::string& n = t.rows[r][static_cast<size_t>(name)];
    auto it = std::find_if(objects.begin(), objects.end(), [&](const auto& o) { return o.name == n; });
    if (it == objects.end()) {
      std::cerr << "sonarmap: warning: " << path << ":" << t.lines[r] << ": object '" << n
                << "' is not in the scene; ignored\n";
      continue;
    }
    it->reference = Vec3(t.number(r, x), t.number(r, y), t.number(r, z));
  }
  return objects;
}

int run(EvaluateCommand& c) {
  if (c.threshold != 0.0) c.config.probability_threshold = c.threshold;
  c.config.line_of_sight = !c.no_line_of_sight;
  if (!c.region_text.empty()) c.config.region = parseBox(c.region_text, "--region");
  for (const auto& w : c.open_water_text) {
    const auto colon = w.find(':');
    const std::string name = colon == std::string::npos ? "region_" + std::to_string(c.config.open_water.size() + 1) : w.substr(0, colon);
    c.config.open_water.push_back({name, parseBox(colon == std::string::npos ? w : w.substr(colon + 1), "--open-water")});
  }
  c.config.validate();

  const std::string map_path = resolveMapPath(c.map_or_out);
  const io::Dataset dataset = io::readDataset(c.dataset_dir);
  const std::string gt_dir = c.dataset_dir + "/ground_truth";
  const std::string scene_path = gt_dir + "/scene.yaml";
  if (!fs::exists(scene_path))
    throw std::invalid_argument(scene_path + ": missing; the dataset has no ground truth to evaluate against");
  const sim::Scene scene = sim::loadScene(scene_path);
  const WithReferences truth(scene, applyObjectsCsv(scene.objects(), gt_dir + "/objects.csv"));
  // Streamed slab by slab, never loaded whole: bounded memory on maps of hundreds of millions of voxels.
  const io::MapFileStream map_file(map_path);
  const MapFileVoxels map(map_file, effectiveVerbosity(c.quiet));

  std::string frame_source;
  double clock_offset = 0.0;  // s, sonar time + offset = navigation time, as `sonarmap map` used it
  int run_pooling = 0;  // 0: not recorded
  const std::vector<size_t> used = framesUsed(map_path, dataset, frame_source, clock_offset, run_pooling);
  if (c.identifiability) {
    eval::IdentifiabilityConfig ic = c.identifiability_config;
    ic.pooling = c.identifiability_pooling > 0 ? c.identifiability_pooling : run_pooling > 0 ? run_pooling : ic.pooling;
    c.config.identifiability = ic;
    c.config.validate();
  }
  std::vector<eval::FrameView> frames;
  size_t skipped = 0;
  for (size_t i : used) {
    const auto& f = dataset.frames[i];
    const SonarDescription& sonar = dataset.sensor(f.sensor);
    try {
      frames.push_back({sonar, dataset.poses.at(f.time + clock_offset, std::numeric_limits<double>::infinity()) * sonar.mounting});
    } catch (const PoseLookupError&) {
      ++skipped;  // outside the pose record: `sonarmap map` cannot have used it either
    }
  }
  if (skipped)
    std::cerr << "sonarmap: warning: " << skipped << " frame(s) outside the pose record left out of the field-of-view set\n";

  const eval::EvaluationResult result = eval::evaluateMap(map, truth, frames, c.config);
  std::cout << "map " << map_path << "\nground truth " << scene_path << "\nframes: " << frame_source << "\n"
            << eval::formatReport(result);
  if (!c.json_path.empty()) {
    nlohmann::json j = nlohmann::json::parse(eval::toJsonText(result));  // the same numbers: dumps round-trip
    j["input"] = {{"map", map_path}, {"dataset", c.dataset_dir}, {"scene", scene_path}, {"frames", frame_source}};
    const fs::path out(c.json_path);
    if (out.has_parent_path()) fs::create_directories(out.parent_path());
    io::writeFileAtomically(c.json_path, [&](std::ostream& o) { o << j.dump(2) << "\n"; });
    std::cout << "→ " << c.json_path << "\n";
  }
  return 0;
}

const bool registered = registerCommand(
    "evaluate", "Map-quality metrics of a map against a dataset's ground truth (docs/evaluation.md)",
    [](CLI::App& sub) -> std::function<int()> {
      auto c = std::make_shared<EvaluateCommand>();
      sub.add_option("OUT_OR_MAP", c->map_or_out, "Map file, or the output directory of `sonarmap map` (uses its map.*)")->required();
      sub.add_option("--ground-truth", c->dataset_dir, "Dataset directory with ground_truth/scene.yaml (and objects.csv)")->required();
      sub.add_option("--threshold", c->threshold, "Occupancy probability threshold P in (0.5, 1); default: the map's own");
      sub.add_option("--json", c->json_path, "Write every metric to this JSON file");
      sub.add_option("--open-water", c->open_water_text, "Known free-water box NAME:x0,y0,z0,x1,y1,z1 (repeatable)")
          ->allow_extra_args(false);
      sub.add_option("--region", c->region_text, "Evaluate only inside the box x0,y0,z0,x1,y1,z1");
      sub.add_flag("-q,--quiet", c->quiet, "No progress bars (drawn on a terminal only)");
      sub.add_flag("--identifiability", c->identifiability,
                   "Also test every phantom for identifiability: could any frame tell it from the surface "
                   "(docs/detection.md section 10)? Renders every frame against the truth");
      sub.add_option("--identifiability-pooling", c->identifiability_pooling,
                     "Pooling factor k of the images the map was built from (default: run.json's preprocess.downsample, else 2)")
          ->check(CLI::Range(1, 64));
      sub.add_option("--identifiability-azimuth-rays", c->identifiability_config.azimuth_rays_per_beam,
                     "Rays per beam across its width when rendering the truth (default 1)")
          ->check(CLI::Range(1, 64));
      sub.add_option("--identifiability-elevation-rays", c->identifiability_config.elevation_rays,
                     "Elevation rays per column before refinement (default 0: half a voxel apart at range_max)")
          ->check(CLI::Range(0, 2048));
      sub.add_flag("--no-line-of-sight", c->no_line_of_sight,
                   "Recall over every surface in some field of view, occluded or not (the pre-issue-9 definition)");
      return [c] { return run(*c); };
    });

}  // namespace
}  // namespace sonarmap::cli
