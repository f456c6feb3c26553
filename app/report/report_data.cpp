#include "report_data.h"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <optional>
#include <set>

#include "base64.h"
#include "map_slices.h"
#include "sonarmap/image/preprocess.h"
#include "sonarmap/io/colormap.h"
#include "sonarmap/io/config.h"
#include "sonarmap/io/dataset.h"
#include "sonarmap/io/learned_model_file.h"
#include "sonarmap/io/map_file.h"
#include "sonarmap/io/png_image.h"
#include "sonarmap/model/probability_tensor.h"
#include "sonarmap/sim/scene_yaml.h"
#include "voxel_cells.h"

namespace sonarmap::report {
namespace fs = std::filesystem;
using nlohmann::json;

namespace {

json readJsonFile(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open");
  try {
    return json::parse(in);
  } catch (const json::exception& e) {
    throw std::runtime_error(path + ": not valid JSON: " + e.what());
  }
}

json pngEntry(const std::string& label, int rows, int cols, const std::vector<std::uint8_t>& rgb) {
  return {{"label", label}, {"png_b64", base64(io::encodeRgbPng(rows, cols, rgb))}};
}

// Per-frame stage times: every numeric "<stage>_s" field of run.json's frame records, in order.
json stageSeries(const json& frames) {
  std::vector<std::string> names;
  for (const auto& f : frames)
    for (const auto& [k, v] : f.items())
      if (v.is_number() && k.size() > 2 && k.compare(k.size() - 2, 2, "_s") == 0 &&
          std::find(names.begin(), names.end(), k) == names.end())
        names.push_back(k);
  json stages = json::array();
  for (const auto& n : names) {
    json values = json::array();
    for (const auto& f : frames) values.push_back(f.value(n, 0.0));
    stages.push_back({{"name", n.substr(0, n.size() - 2)}, {"values", values}});
  }
  return stages;
}

json summary(const json& run) {
  json s;
  s["frames"] = run.contains("frames") ? run["frames"].size() : 0;
  s["dataset"] = run.value("/dataset/directory"_json_pointer, std::string());
  s["per_frame_mean_s"] = run.value("/timing/per_frame_mean_s"_json_pointer, 0.0);
  s["map"] = run.value("map", json::object());
  s["parameters"] = run.value("parameters", json::object());
  s["stages"] = run.contains("frames") ? stageSeries(run["frames"]) : json::array();
  return s;
}

// The first value stored under `key` anywhere in the document (depth-first), or null.
const json* findKey(const json& j, const std::string& key) {
  if (j.is_object()) {
    if (auto it = j.find(key); it != j.end()) return &*it;
    for (const auto& [k, v] : j.items())
      if (const json* r = findKey(v, key)) return r;
  } else if (j.is_array()) {
    for (const auto& v : j)
      if (const json* r = findKey(v, key)) return r;
  }
  return nullptr;
}

// evaluation.json of `sonarmap evaluate` (src/sonarmap/eval/report.cpp): its "headline" block in the
// order docs/evaluation.md defines, the PR curve and the truth-free object localisation.
json quality(const json& evaluation) {
  static const std::vector<std::pair<std::string, std::string>> kHeadline = {
      {"phantom rate (phantom ÷ (occupied − buried))", "phantom_rate"},
      {"surface precision (surface ÷ occupied)", "surface_precision"},
      {"buried fraction", "buried_fraction"},
      {"recall (surface in line of sight)", "recall"},
      {"objects expected (in line of sight)", "objects_expected"},
      {"objects missed", "objects_missed"},
      {"false objects", "false_objects"},
      {"pylon mean horizontal error (m)", "pylon_mean_error_m"}};
  json q;
  q["evaluation"] = evaluation;
  json headline = json::array();
  const json head = evaluation.value("headline", json::object());
  for (const auto& [label, key] : kHeadline)
    if (head.contains(key)) headline.push_back({{"label", label}, {"value", head[key]}});
  if (evaluation.contains("frames")) headline.push_back({{"label", "frames evaluated"}, {"value", evaluation["frames"]}});
  if (evaluation.contains("voxel_size_m")) headline.push_back({{"label", "voxel size (m)"}, {"value", evaluation["voxel_size_m"]}});
  q["headline"] = headline;
  json curve = json::array();
  for (const auto& p : evaluation.value("/pr_curve/points"_json_pointer, json::array()))
    if (p.value("precision", json()).is_number() && p.value("recall", json()).is_number())
      curve.push_back({{"precision", p["precision"]}, {"recall", p["recall"]}});
  q["precision_recall"] = curve;
  json objects = json::array();
  for (const auto& o : evaluation.value("/localisation/objects"_json_pointer, json::array())) {
    if (!o.value("in_view", true)) continue;  // only objects some frame saw are expected
    objects.push_back({{"name", o.value("name", std::string("?"))}, {"found", o.value("found", false)},
                       {"error_m", o.value("horizontal_error_m", json())}});
  }
  q["objects"] = objects;
  return q;
}

json voxelsJson(const map::OccupancyMap& map, std::size_t max_cells) {
  const VoxelCells cells = occupiedCells(map, max_cells);
  json classes = json::array();
  for (const auto& c : probabilityClasses()) classes.push_back({{"name", c.name}, {"colour", c.colour}});
  return {{"voxel_size_m", cells.voxel_size_m}, {"cell_size_m", cells.cell_size_m},
          {"coarsening", cells.coarsening},     {"total_occupied", cells.total_occupied},
          {"shown", cells.size()},              {"classes", classes},
          {"positions_b64", base64(cells.centres.data(), cells.centres.size() * sizeof(float))},
          {"classes_b64", base64(cells.classes)}};
}

json slicesJson(const map::OccupancyMap& map, const std::vector<double>& heights, const std::string& run_dir) {
  json slices = json::array();
  for (double z : heights) {
    const SliceImage s = horizontalSlice(map, z);
    if (s.rows == 0) continue;
    char label[160];
    std::snprintf(label, sizeof label, "occupancy at z = %.2f m (x %.1f…%.1f m, y %.1f…%.1f m, %.2f m pixels)", z,
                  s.x_min, s.x_min + s.cols * s.pixel_m, s.y_min, s.y_min + s.rows * s.pixel_m, s.pixel_m);
    slices.push_back(pngEntry(label, s.rows, s.cols, s.rgb));
  }
  const std::string esdf_png = run_dir + "/esdf_slice.png";
  if (fs::exists(esdf_png)) {
    std::ifstream in(esdf_png, std::ios::binary);
    const std::vector<std::uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    slices.push_back({{"label", "ESDF slice (esdf_slice.png)"}, {"png_b64", base64(bytes)}});
  }
  return slices;
}

json trackJson(const io::Dataset& dataset) {
  json track = json::array();
  const auto& samples = dataset.poses.samples();
  const std::size_t step = std::max<std::size_t>(1, samples.size() / 2000);
  for (std::size_t i = 0; i < samples.size(); i += step) {
    const Vec3 p = samples[i].pose.position();
    track.push_back({p.x(), p.y(), p.z()});
  }
  return track;
}

// path.json of `sonarmap plan`: the figures of the plan (its waypoints go to the 3-D view).
json planJson(const std::string& run_dir) {
  const std::string path = run_dir + "/path.json";
  if (!fs::exists(path)) return nullptr;
  json j = readJsonFile(path);
  j.erase("waypoints");
  j.erase("raw_waypoints");
  return j;
}

json pathJson(const std::string& run_dir) {
  const std::string path = run_dir + "/path.json";
  if (!fs::exists(path)) return json::array();
  const json j = readJsonFile(path);
  json out = json::array();
  for (const char* key : {"waypoints", "path"})
    if (const json* w = findKey(j, key); w && w->is_array()) {
      for (const auto& p : *w) {
        if (p.is_array() && p.size() >= 3) out.push_back({p[0], p[1], p[2]});
        else if (p.is_object() && p.contains("x")) out.push_back({p["x"], p["y"], p["z"]});
      }
      break;
    }
  return out;
}

// Ground-truth objects (not the floor) as wireframes: the unique edges of their triangulation.
json objectsJson(const std::string& dataset_dir) {
  const std::string scene_file = dataset_dir + "/ground_truth/scene.yaml";
  json objects = json::array();
  if (!fs::exists(scene_file)) return objects;
  const sim::Scene scene = sim::loadScene(scene_file);
  constexpr std::size_t kMaxSegments = 200000;
  std::size_t segments = 0;
  for (const auto& object : scene.items()) {
    std::vector<float> xyz;
    for (const auto& part : object.parts) {
      const sim::TriangleMesh mesh = part.type == sim::Primitive::Type::kMesh ? part.mesh : part.triangulate();
      std::set<std::pair<std::uint32_t, std::uint32_t>> edges;
      for (const auto& t : mesh.triangles)
        for (int e = 0; e < 3; ++e) edges.insert(std::minmax(t[static_cast<std::size_t>(e)], t[static_cast<std::size_t>((e + 1) % 3)]));
      for (const auto& [a, b] : edges) {
        if (segments++ >= kMaxSegments) break;
        for (const Vec3* v : {&mesh.vertices[a], &mesh.vertices[b]})
          for (int k = 0; k < 3; ++k) xyz.push_back(static_cast<float>((*v)[k]));
      }
    }
    objects.push_back({{"name", object.name}, {"segments_b64", base64(xyz.data(), xyz.size() * sizeof(float))}});
  }
  return objects;
}

// A polar image as grey RGB for display, rows = range bins with the nearest at the bottom (as
// sonar displays show it); `grey` maps a pixel value to 0…255.
template <typename Grey>
std::vector<std::uint8_t> polarRgb(const PolarImage& image, Grey grey) {
  std::vector<std::uint8_t> rgb(static_cast<std::size_t>(image.rows()) * static_cast<std::size_t>(image.cols()) * 3);
  for (int i = 0; i < image.rows(); ++i)
    for (int j = 0; j < image.cols(); ++j) {
      const std::size_t px = (static_cast<std::size_t>(image.rows() - 1 - i) * static_cast<std::size_t>(image.cols()) + static_cast<std::size_t>(j)) * 3;
      std::fill_n(rgb.begin() + static_cast<std::ptrdiff_t>(px), 3, grey(image.at(i, j)));
    }
  return rgb;
}

// Raw intensities scaled to the image's 99.5th percentile, so speckle does not wash out the picture;
// `binary`: a detection mask (non-zero = white).
std::vector<std::uint8_t> polarGrey(const PolarImage& image, bool binary) {
  if (binary) return polarRgb(image, [](float v) { return static_cast<std::uint8_t>(v > 0 ? 255 : 0); });
  std::vector<float> sorted(image.data().begin(), image.data().end());
  float scale = 1.0f;
  if (!sorted.empty()) {
    const auto k = static_cast<std::ptrdiff_t>(0.995 * static_cast<double>(sorted.size() - 1));
    std::nth_element(sorted.begin(), sorted.begin() + k, sorted.end());
    scale = std::max(sorted[static_cast<std::size_t>(k)], 1e-6f);
  }
  return polarRgb(image, [scale](float v) { return static_cast<std::uint8_t>(std::lround(255.0f * std::min(1.0f, v / scale))); });
}

json tensorJson(const model::ProbabilityTensor& t, const std::string& frame_label) {
  json out = json::array();
  const double limit = io::tensorColourLimit(t);
  const int shown = std::min(t.levels(), 4);
  for (int s = 0; s < shown; ++s) {
    const int l = shown == 1 ? 0 : s * (t.levels() - 1) / (shown - 1);
    char label[160];
    std::snprintf(label, sizeof label, "%s: elevation level %d of %d (%.1f°)", frame_label.c_str(), l + 1, t.levels(),
                  t.levelElevations()[static_cast<std::size_t>(l)] * 180.0 / M_PI);
    out.push_back(pngEntry(label, t.rangeBins(), t.beams(), io::tensorLevelRgb(t, l, limit)));
  }
  return out;
}

// The Bayesian image P(I|det) / (P(I|det) + P(I|noise)) of a frame, 0…1 shown as black…white.
std::vector<std::uint8_t> bayesGrey(const PolarImage& bayes) {
  return polarRgb(bayes, [](float v) { return static_cast<std::uint8_t>(std::lround(255.0f * std::clamp(v, 0.0f, 1.0f))); });
}

void addFrames(json& data, const io::Dataset& dataset, const io::MappingConfig& config, int count,
               const std::string& learned_model_path) {
  std::optional<io::LearnedModelFile> learned;
  if (!learned_model_path.empty()) learned = io::readLearnedModel(learned_model_path);
  json frames = json::array();
  json tensor = json::array();
  const std::size_t n = dataset.frames.size();
  std::set<std::size_t> picks;
  for (int k = 0; k < count && n; ++k)
    picks.insert(count == 1 ? n / 2 : static_cast<std::size_t>(k) * (n - 1) / static_cast<std::size_t>(count - 1));
  for (std::size_t idx : picks) {
    const io::FrameEntry& f = dataset.frames[idx];
    const io::GreyPng png = io::readGreyPng(dataset.imagePath(f));
    const auto& cfg = config.integratorFor(f.sensor);
    const PolarImage detected = preprocessImage(png.image, cfg.preprocess);
    char label[200];
    std::snprintf(label, sizeof label, "%s t = %.2f s", f.sensor.c_str(), f.time);
    frames.push_back(pngEntry(std::string(label) + ": raw", png.image.rows(), png.image.cols(), polarGrey(png.image, false)));
    frames.push_back(pngEntry(std::string(label) + ": detected returns", detected.rows(), detected.cols(), polarGrey(detected, true)));
    if (learned) {
      const auto& g = learned->model.grid();
      if (png.image.rows() != g.image_rows || png.image.cols() != g.image_cols)
        throw std::runtime_error(learned_model_path + ": model is for " + std::to_string(g.image_cols) + " × " +
                                 std::to_string(g.image_rows) + " images but " + dataset.imagePath(f) + " is " +
                                 std::to_string(png.image.cols()) + " × " + std::to_string(png.image.rows()));
      const PolarImage bayes = learned->model.bayesianImage(png.image);
      frames.push_back(pngEntry(std::string(label) + ": Bayesian image", bayes.rows(), bayes.cols(), bayesGrey(bayes)));
    }
    if (tensor.empty() && idx == *std::next(picks.begin(), static_cast<std::ptrdiff_t>(picks.size() / 2))) {
      const SonarDescription sonar = dataset.sensor(f.sensor).downsampled(cfg.preprocess.downsample);
      tensor = tensorJson(model::buildProbabilityTensor(sonar, detected, cfg.model), label);
    }
  }
  data["frames"] = frames;
  data["tensor"] = tensor;
}

}  // namespace

json gatherReportData(const ReportOptions& o) {
  const std::string map_file = o.run_dir + "/map.vdb", run_file = o.run_dir + "/run.json";
  if (!fs::exists(map_file)) throw std::runtime_error(map_file + ": missing (is " + o.run_dir + " the output folder of `sonarmap map`?)");
  if (!fs::exists(run_file)) throw std::runtime_error(run_file + ": missing (is " + o.run_dir + " the output folder of `sonarmap map`?)");
  const json run = readJsonFile(run_file);
  const map::OccupancyMap map = io::loadMap(map_file);
  json d;
  d["title"] = o.title.empty() ? "sonarmap report: " + fs::path(o.run_dir).filename().string() : o.title;
  d["summary"] = summary(run);
  const std::string eval_file = o.run_dir + "/evaluation.json";
  d["quality"] = fs::exists(eval_file) ? quality(readJsonFile(eval_file)) : json(nullptr);
  d["voxels"] = voxelsJson(map, o.max_cells);
  d["slices"] = slicesJson(map, o.slice_z.empty() ? defaultSliceHeights(map) : o.slice_z, o.run_dir);
  d["path"] = pathJson(o.run_dir);
  d["plan"] = planJson(o.run_dir);
  d["world_frame"] = "ENU";
  std::string dataset_dir = o.dataset_dir;
  if (dataset_dir.empty()) {
    const std::string recorded = d["summary"]["dataset"].get<std::string>();
    if (!recorded.empty() && fs::exists(recorded + "/dataset.yaml")) dataset_dir = recorded;
  }
  d["track"] = json::array();
  d["objects"] = json::array();
  d["frames"] = json::array();
  d["tensor"] = json::array();
  if (!dataset_dir.empty()) {
    const io::Dataset dataset = io::readDataset(dataset_dir);
    d["world_frame"] = dataset.world_frame == WorldFrame::kNED ? "NED" : "ENU";
    d["track"] = trackJson(dataset);
    d["objects"] = objectsJson(dataset_dir);
    const io::MappingConfig config = io::parseMappingConfig(d["summary"]["parameters"].dump(), run_file + " parameters");
    addFrames(d, dataset, config, o.sample_frames, o.learned_model);
  }
  return d;
}

}  // namespace sonarmap::report
