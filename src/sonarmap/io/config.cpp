#include "sonarmap/io/config.h"

#include <yaml-cpp/yaml.h>

#include <cctype>
#include <cmath>
#include <filesystem>
#include <map>
#include <memory>
#include <nlohmann/json.hpp>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <vector>

#include "sonarmap/io/detail/yaml_fields.h"
#include "sonarmap/io/learned_model_file.h"

namespace sonarmap::io {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Field {
  std::string key;
  nlohmann::json value;
  std::string comment;
};

// --- the field tables: one place that names, orders and documents every key ------------------------

std::vector<Field> preprocessFields(const PreprocessConfig& p) {
  return {
      {"downsample", p.downsample, "pooling factor k: k x k blocks of intensities become one, before detection [A 4.2]; 1 = no pooling"},
      {"pooling", toString(p.pooling), "average | percentile | max; average (default) halves the speckle's spread before detection; A prefers percentile"},
      {"percentile", p.percentile, "percentile of percentile pooling, in [0, 100] (A: 80th)"},
      {"detect_before_pooling", p.detect_before_pooling,
       "true: detect at the sonar's resolution, then pool the returns; false: pool the intensities, then detect (docs/detection.md)"},
      {"detector", toString(p.detection.detector),
       "noise_floor: thresholds from each frame's noise statistics (docs/detection.md) | floor: raw flooring [A 4.1]"},
      {"threshold_sigmas", p.detection.threshold_sigmas,
       "noise_floor: threshold in robust noise sigmas above the band's median (4.12 = Pfa 1e-4 for Rayleigh noise)"},
      {"band_rows", p.detection.band_rows, "noise_floor: rows (after pooling) per range band of the noise statistics"},
      {"max_band_ratio", p.detection.max_band_ratio,
       "noise_floor: largest threshold ratio between adjacent bands (lower envelope: returns filling a band are not noise)"},
      {"min_neighbours", p.detection.min_neighbours,
       "noise_floor: of its 8 neighbours, how many must also exceed the threshold (noise spikes are isolated, echoes extended)"},
      {"envelope_from_farther_bands", p.detection.envelope_from_farther_bands,
       "noise_floor: true: farther bands bound a band's threshold too (envelope both ways); false: only nearer ones (a noisier near field keeps its threshold)"},
      {"echo_onset_fraction", p.detection.echo_onset_fraction,
       "noise_floor: an echo along a beam starts where its excess over the noise reaches this fraction of its peak (its rising edge is dropped); 0 = off"},
      {"echo_gap_rows", p.detection.echo_gap_rows, "noise_floor: largest gap (rows after pooling) inside one echo along a beam, for echo_onset_fraction"},
      {"min_echo_pixels", p.detection.min_echo_pixels,
       "noise_floor: smallest 8-connected group of returns kept (pixels after pooling); 0 = off"},
      {"floor_threshold", p.detection.floor_threshold,
       "floor: intensities below it are not returns (raw units: depends on the bit depth and gain)"},
  };
}

std::vector<Field> modelFields(const model::SensorModelConfig& m, const integrate::SensorChainConfig& chain) {
  return {
      {"kind", integrate::toString(chain.kind),
       "tensor (source A: detection + B-spline tensor, the keys below) | learned (source B: learned_model_file + forward_projection)"},
      {"learned_model_file", chain.learned_model_file,
       "kind learned: the model of `sonarmap calibrate -o` (relative: to this file's directory); its image size must be the sonar's"},
      {"mode", model::toString(m.mode), "no_carving | carving; A found no carving better on real data [A 5.4]"},
      {"lambda", m.lambda, "probability scaling in [0, 1] [A 5.26]; 0.5 bounds one return to +-1.1 log-odds"},
      {"sigma_range_m", m.sigma_range, "range sigma, m; <= 0: one range bin of the preprocessed image"},
      {"sigma_azimuth_deg", m.sigma_azimuth / kDeg, "azimuth sigma, degrees; <= 0: the mean beam spacing"},
      {"sigma_elevation_deg", m.sigma_elevation / kDeg, "elevation sigma, degrees; <= 0: aperture / 6 (+-3 sigma = aperture)"},
      {"elevation_levels", m.elevation_levels, "layers of the probability tensor over the aperture (A: 11)"},
      {"combination", model::toString(m.combination), "max | log_odds_sum: overlapping returns in one tensor cell (max: one frame is one observation, B; A: sum)"},
      {"probability_epsilon", m.probability_epsilon, "P is kept in [eps, 1 - eps] before log-odds (unscaled no-carving reaches 1)"},
      {"intensity_weighted", m.intensity_weighted, "true: lambda_i = lambda * min(1, I / intensity_reference) per return"},
      {"intensity_reference", m.intensity_reference, "intensity of full weight; <= 0: full scale of the sonar's bit depth"},
      {"first_return_free_log_odds", m.first_return_free_log_odds,
       "log-odds subtracted in front of each beam's first return (no echo from any elevation there; ours); 0 = source A's model"},
      {"silent_beams", model::toString(m.silent_beams),
       "median_last_return | max_last_return | max_range | none: how far a beam without returns is free (median / max: of the other beams' last returns; max_range: a dropout carves the FOV)"},
  };
}

std::vector<Field> forwardProjectionFields(const integrate::ForwardProjectionConfig& f) {
  return {
      {"unresolved_half_width_deg", f.unresolved_half_width / kDeg,
       "kind learned: spread of each pixel over its unresolved angle, +-degrees; <= 0: half the sonar's aperture (B: 7)"},
      {"unresolved_step_deg", f.unresolved_step / kDeg, "kind learned: spread sample spacing, degrees (B's code: 0.5)"},
      {"unresolved", integrate::toString(f.unresolved),
       "elevation | azimuth: which angle the image does not resolve (azimuth: a vertical sonar described unrolled)"},
      {"selection", integrate::toString(f.selection),
       "separate_maxima (B) | max_likelihood_ratio: the likelihoods a cell keeps when several pixels reach it"},
      {"probability_floor", f.probability_floor, "likelihoods are raised to this before the Elfes update [B 4-4] (B: 1e-4)"},
  };
}

std::vector<Field> integratorFields(const integrate::TensorIntegratorConfig& c) {
  return {
      {"free_space", integrate::toString(c.free_space),
       "none | whole_fov | up_to_last_return: which FOV voxels get the free-space compensation [A 6.4]"},
      {"free_space_log_odds", c.free_space_log_odds,
       "compensation subtracted per frame (log-odds); ~1/4 of one return (+1.1), ~15 empty frames to free"},
      {"max_free_log_odds_per_frame", c.max_free_log_odds_per_frame,
       "an occupied voxel loses at most this per frame (log-odds; 0 = no limit): 4 = one missed echo cannot flip a clamped voxel"},
      {"elevation_attribution", c.elevation_attribution.enabled,
       "true: share each return's evidence along its elevation arc by the map's belief (ours, docs/integration.md; on since docs/detection.md 8)"},
      {"elevation_attribution_exponent", c.elevation_attribution.exponent,
       "gamma of the weights (p / mean p)^gamma; 0 (and detection probability 0) = source A's model"},
      {"elevation_attribution_max_weight", c.elevation_attribution.max_weight,
       "a voxel gets at most this multiple of source A's evidence (>= 1)"},
      {"elevation_attribution_detection_probability", c.elevation_attribution.detection_probability,
       "explaining away (0 = off, P_d in [0, 1]): a voxel whose arc-mates are believed occupied gets less (docs/detection.md 8.5)"},
  };
}

std::vector<Field> mapFields(const map::OccupancyMapConfig& m) {
  return {
      {"voxel_size_m", m.voxel_size, "voxel edge, m"},
      {"block_size", m.block_size, "voxels per block edge, a power of two (memory is allocated per block)"},
      {"clamp_low", m.clamp_low, "lower clamp in probability [A 6.1] (0.01 = log-odds -4.595)"},
      {"clamp_high", m.clamp_high, "upper clamp in probability [A 6.1] (0.99 = log-odds +4.595)"},
      {"occupancy_threshold", m.occupancy_threshold, "tau in occupancy space [A 6.8]; occupied if l >= logit(1/2 + lambda (tau - 1/2))"},
      {"threshold_lambda", m.threshold_lambda, "lambda of that threshold; if absent from a file: model.lambda"},
  };
}

std::vector<Field> navigationFields(const NavigationConfig& n) {
  return {
      {"clock_offset_s", n.clock_offset_s, "s, added to sonar frame times to get navigation time (source B needed one)"},
      {"max_pose_gap_s", n.max_pose_gap_s, "s, a frame between pose samples further apart than this is an error"},
  };
}

std::vector<Field> mapperFields(const engine::MapperConfig& m) {
  return {
      {"queue_capacity", m.queue_capacity, "frames per sensor that may wait for poses or integration; beyond: overload"},
      {"overload", engine::toString(m.overload), "drop_oldest (drop and count the oldest waiting frame) | block (the producer waits; sonarmap map always blocks)"},
      {"max_pose_wait_s", m.max_pose_wait_s, "s of stream time a frame waits for the pose after it before it is dropped and counted"},
      {"pose_history_s", m.pose_history_s, "s of poses kept behind the newest one; 0 keeps all"},
      {"max_block_distance_from_vehicle_m", m.max_block_distance_from_vehicle_m,
       "m, blocks farther from the vehicle are evicted (saved and reloaded with a block store); 0 = no memory bound"},
  };
}

std::vector<Field> esdfFields(const esdf::EsdfConfig& e) {
  return {
      {"max_distance_m", e.max_distance, "m, distances are computed up to this (beyond: +/- this); bounds every wave"},
      {"max_negative_distance_m", e.max_negative_distance,
       "m, inside obstacles and unknown space only this deep (beyond: -this; the sign is exact); the planner needs only the sign there"},
      {"unknown_is_occupied", e.unknown_is_occupied, "unknown (never observed) space counts as an obstacle: no plan through water nobody saw"},
      {"track_radius_m", e.track_radius, "m, voxels this close to the vehicle's track are free (the vehicle was there; frees the blind zone)"},
      {"local_radius_m", e.local_radius, "m, > 0: each frame updates only changed blocks this close to the vehicle (the rest before writing); 0 = everywhere"},
  };
}

std::vector<Field> fusionFields(integrate::FusionMode f) {
  return {{"mode", integrate::toString(f),
           "shared_map (every sensor updates one map) | per_sensor_layers (one map per sensor, fused by the opinion pool [B 4-6])"}};
}

std::vector<std::string> keysOf(const std::vector<Field>& fields) {
  std::vector<std::string> keys;
  for (const auto& f : fields) keys.push_back(f.key);
  return keys;
}

// --- YAML rendering -------------------------------------------------------------------------------

// Strings are written bare when YAML reads them back unchanged (the enum names), else quoted (paths, "").
std::string scalarText(const nlohmann::json& v) {
  if (!v.is_string()) return v.dump();
  const std::string text = v.get<std::string>();
  bool bare = !text.empty();
  for (char ch : text) bare = bare && (std::isalnum(static_cast<unsigned char>(ch)) || ch == '_');
  return bare ? text : v.dump();
}

void renderSection(std::ostringstream& out, const std::string& name, const std::vector<Field>& fields, int indent,
                   const std::string& comment, bool comments) {
  const std::string pad(static_cast<size_t>(indent), ' ');
  std::string head = pad + name + ":";
  if (comments && !comment.empty()) head += std::string(head.size() < 40 ? 40 - head.size() : 1, ' ') + "# " + comment;
  out << head << "\n";
  for (const auto& f : fields) {
    std::string line = pad + "  " + f.key + ": " + scalarText(f.value);
    if (comments) line += std::string(line.size() < 40 ? 40 - line.size() : 1, ' ') + "# " + f.comment;
    out << line << "\n";
  }
}

nlohmann::json sectionJson(const std::vector<Field>& fields) {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& f : fields) j[f.key] = f.value;
  return j;
}

// --- parsing --------------------------------------------------------------------------------------

void requireKeysOf(const YAML::Node& node, const std::vector<Field>& fields, const std::string& context) {
  const std::vector<std::string> keys = keysOf(fields);
  if (!node.IsMap()) {
    requireKeys(node, {}, context);  // throws "expected a mapping" with the line
    return;
  }
  for (const auto& kv : node) {
    const std::string key = kv.first.as<std::string>();
    bool ok = false;
    for (const auto& k : keys) ok = ok || k == key;
    if (!ok) {
      std::string list;
      for (const auto& k : keys) list += (list.empty() ? "" : ", ") + k;
      throw YamlError(context + "." + key + " (line " + std::to_string(kv.first.Mark().line + 1) +
                      "): unknown key (allowed: " + list + ")");
    }
  }
}


// Converts a library's std::invalid_argument (which names the field) into an error naming the file.
template <class Fn>
void checked(const YAML::Node& node, const std::string& context, Fn&& fn) {
  try {
    fn();
  } catch (const std::invalid_argument& e) {
    throw YamlError(withLine(node, context) + ": " + e.what());
  }
}

PreprocessConfig parsePreprocess(const YAML::Node& n, const std::string& ctx, PreprocessConfig p) {
  if (!n.IsDefined()) return p;
  requireKeysOf(n, preprocessFields(p), ctx);
  p.downsample = readInt(n, "downsample", ctx, p.downsample);
  checked(n["pooling"], ctx + ".pooling", [&] { p.pooling = poolingModeFromString(readString(n, "pooling", ctx, toString(p.pooling))); });
  p.percentile = readDouble(n, "percentile", ctx, p.percentile);
  p.detect_before_pooling = readBool(n, "detect_before_pooling", ctx, p.detect_before_pooling);
  checked(n["detector"], ctx + ".detector",
          [&] { p.detection.detector = detectorKindFromString(readString(n, "detector", ctx, toString(p.detection.detector))); });
  p.detection.threshold_sigmas = readDouble(n, "threshold_sigmas", ctx, p.detection.threshold_sigmas);
  p.detection.band_rows = readInt(n, "band_rows", ctx, p.detection.band_rows);
  p.detection.max_band_ratio = readDouble(n, "max_band_ratio", ctx, p.detection.max_band_ratio);
  p.detection.min_neighbours = readInt(n, "min_neighbours", ctx, p.detection.min_neighbours);
  p.detection.envelope_from_farther_bands = readBool(n, "envelope_from_farther_bands", ctx, p.detection.envelope_from_farther_bands);
  p.detection.echo_onset_fraction = readDouble(n, "echo_onset_fraction", ctx, p.detection.echo_onset_fraction);
  p.detection.echo_gap_rows = readInt(n, "echo_gap_rows", ctx, p.detection.echo_gap_rows);
  p.detection.min_echo_pixels = readInt(n, "min_echo_pixels", ctx, p.detection.min_echo_pixels);
  p.detection.floor_threshold = readDouble(n, "floor_threshold", ctx, p.detection.floor_threshold);
  return p;
}

model::SensorModelConfig parseModel(const YAML::Node& n, const std::string& ctx, model::SensorModelConfig m,
                                    integrate::SensorChainConfig& chain) {
  if (!n.IsDefined()) return m;
  requireKeysOf(n, modelFields(m, chain), ctx);
  checked(n["kind"], ctx + ".kind", [&] { chain.kind = integrate::modelKindFromString(readString(n, "kind", ctx, integrate::toString(chain.kind))); });
  chain.learned_model_file = readString(n, "learned_model_file", ctx, chain.learned_model_file);
  checked(n["mode"], ctx + ".mode", [&] { m.mode = model::carvingModeFromString(readString(n, "mode", ctx, model::toString(m.mode))); });
  m.lambda = readDouble(n, "lambda", ctx, m.lambda);
  m.sigma_range = readDouble(n, "sigma_range_m", ctx, m.sigma_range);
  if (n["sigma_azimuth_deg"].IsDefined()) m.sigma_azimuth = readDouble(n, "sigma_azimuth_deg", ctx) * kDeg;
  if (n["sigma_elevation_deg"].IsDefined()) m.sigma_elevation = readDouble(n, "sigma_elevation_deg", ctx) * kDeg;
  m.elevation_levels = readInt(n, "elevation_levels", ctx, m.elevation_levels);
  checked(n["combination"], ctx + ".combination", [&] {
    m.combination = model::tensorCombinationFromString(readString(n, "combination", ctx, model::toString(m.combination)));
  });
  m.probability_epsilon = readDouble(n, "probability_epsilon", ctx, m.probability_epsilon);
  m.intensity_weighted = readBool(n, "intensity_weighted", ctx, m.intensity_weighted);
  m.intensity_reference = readDouble(n, "intensity_reference", ctx, m.intensity_reference);
  m.first_return_free_log_odds = readDouble(n, "first_return_free_log_odds", ctx, m.first_return_free_log_odds);
  checked(n["silent_beams"], ctx + ".silent_beams", [&] {
    m.silent_beams = model::silentBeamsFromString(readString(n, "silent_beams", ctx, model::toString(m.silent_beams)));
  });
  return m;
}

integrate::ForwardProjectionConfig parseForwardProjection(const YAML::Node& n, const std::string& ctx,
                                                          integrate::ForwardProjectionConfig f) {
  if (!n.IsDefined()) return f;
  requireKeysOf(n, forwardProjectionFields(f), ctx);
  if (n["unresolved_half_width_deg"].IsDefined()) f.unresolved_half_width = readDouble(n, "unresolved_half_width_deg", ctx) * kDeg;
  if (n["unresolved_step_deg"].IsDefined()) f.unresolved_step = readDouble(n, "unresolved_step_deg", ctx) * kDeg;
  checked(n["unresolved"], ctx + ".unresolved",
          [&] { f.unresolved = integrate::unresolvedAngleFromString(readString(n, "unresolved", ctx, integrate::toString(f.unresolved))); });
  checked(n["selection"], ctx + ".selection",
          [&] { f.selection = integrate::cellSelectionFromString(readString(n, "selection", ctx, integrate::toString(f.selection))); });
  f.probability_floor = readDouble(n, "probability_floor", ctx, f.probability_floor);
  return f;
}

integrate::TensorIntegratorConfig parseIntegratorSection(const YAML::Node& n, const std::string& ctx,
                                                          integrate::TensorIntegratorConfig c) {
  if (!n.IsDefined()) return c;
  requireKeysOf(n, integratorFields(c), ctx);
  checked(n["free_space"], ctx + ".free_space", [&] {
    c.free_space = integrate::freeSpaceModeFromString(readString(n, "free_space", ctx, integrate::toString(c.free_space)));
  });
  c.free_space_log_odds = readDouble(n, "free_space_log_odds", ctx, c.free_space_log_odds);
  c.max_free_log_odds_per_frame = readDouble(n, "max_free_log_odds_per_frame", ctx, c.max_free_log_odds_per_frame);
  auto& a = c.elevation_attribution;
  a.enabled = readBool(n, "elevation_attribution", ctx, a.enabled);
  a.exponent = readDouble(n, "elevation_attribution_exponent", ctx, a.exponent);
  a.max_weight = readDouble(n, "elevation_attribution_max_weight", ctx, a.max_weight);
  a.detection_probability = readDouble(n, "elevation_attribution_detection_probability", ctx, a.detection_probability);
  return c;
}

// model / preprocess / integrator / forward_projection of a sensor override, on top of the global ones.
integrate::TensorIntegratorConfig parseSensor(const YAML::Node& n, const std::string& ctx, integrate::TensorIntegratorConfig c,
                                              integrate::SensorChainConfig& chain) {
  requireKeys(n, {"model", "preprocess", "integrator", "forward_projection"}, ctx);
  c.model = parseModel(n["model"], ctx + ".model", c.model, chain);
  c.preprocess = parsePreprocess(n["preprocess"], ctx + ".preprocess", c.preprocess);
  c = parseIntegratorSection(n["integrator"], ctx + ".integrator", c);
  chain.forward_projection = parseForwardProjection(n["forward_projection"], ctx + ".forward_projection", chain.forward_projection);
  return c;
}

// The learned models a config names, each file read once. `where(id)` names the field for messages
// (id empty = the global model section). A relative path is taken from `base_dir`.
template <class Where>
void loadModels(MappingConfig& c, const std::string& base_dir, Where&& where) {
  std::map<std::string, std::shared_ptr<const model::LearnedModel>> cache;
  const auto load = [&](integrate::SensorChainConfig& chain, const std::string& id) {
    if (chain.kind != integrate::ModelKind::kLearned) return;
    std::filesystem::path path(chain.learned_model_file);
    if (path.is_relative() && !base_dir.empty()) path = std::filesystem::path(base_dir) / path;
    auto& slot = cache[path.lexically_normal().string()];
    if (!slot) {
      try {
        slot = std::make_shared<const model::LearnedModel>(readLearnedModel(path.string()).model);
      } catch (const std::runtime_error& e) {
        throw YamlError(where(id) + ": cannot use the learned model: " + e.what());
      }
    }
    chain.learned_model = slot;
  };
  load(c.chain, "");
  for (auto& [id, chain] : c.sensor_chains) load(chain, id);
}

// `base_dir`: where relative learned-model paths start; null = do not load the models.
MappingConfig parseMappingConfigNode(const YAML::Node& root, const std::string& context, const std::string* base_dir) {
  MappingConfig c;
  if (!root.IsDefined() || root.IsNull()) return c;  // an empty file: all defaults
  requireKeys(root, {"preprocess", "model", "integrator", "forward_projection", "map", "navigation", "fusion", "mapper", "esdf", "sensors"},
              context);
  c.integrator.preprocess = parsePreprocess(root["preprocess"], context + ": preprocess", c.integrator.preprocess);
  c.integrator.model = parseModel(root["model"], context + ": model", c.integrator.model, c.chain);
  c.integrator = parseIntegratorSection(root["integrator"], context + ": integrator", c.integrator);
  c.chain.forward_projection = parseForwardProjection(root["forward_projection"], context + ": forward_projection", c.chain.forward_projection);
  if (const YAML::Node n = root["map"]; n.IsDefined()) {
    const std::string ctx = context + ": map";
    requireKeysOf(n, mapFields(c.map), ctx);
    c.map.voxel_size = readDouble(n, "voxel_size_m", ctx, c.map.voxel_size);
    c.map.block_size = readInt(n, "block_size", ctx, c.map.block_size);
    c.map.clamp_low = readDouble(n, "clamp_low", ctx, c.map.clamp_low);
    c.map.clamp_high = readDouble(n, "clamp_high", ctx, c.map.clamp_high);
    c.map.occupancy_threshold = readDouble(n, "occupancy_threshold", ctx, c.map.occupancy_threshold);
    c.map.threshold_lambda = readDouble(n, "threshold_lambda", ctx, c.integrator.model.lambda);
  } else {
    c.map.threshold_lambda = c.integrator.model.lambda;
  }
  if (const YAML::Node n = root["navigation"]; n.IsDefined()) {
    const std::string ctx = context + ": navigation";
    requireKeysOf(n, navigationFields(c.navigation), ctx);
    c.navigation.clock_offset_s = readDouble(n, "clock_offset_s", ctx, c.navigation.clock_offset_s);
    c.navigation.max_pose_gap_s = readDouble(n, "max_pose_gap_s", ctx, c.navigation.max_pose_gap_s);
  }
  if (const YAML::Node n = root["mapper"]; n.IsDefined()) {
    const std::string ctx = context + ": mapper";
    requireKeysOf(n, mapperFields(c.mapper), ctx);
    const int capacity = readInt(n, "queue_capacity", ctx, static_cast<int>(c.mapper.queue_capacity));
    if (capacity < 1) throw YamlError(withLine(n["queue_capacity"], ctx + ".queue_capacity") + ": must be at least 1");
    c.mapper.queue_capacity = static_cast<std::size_t>(capacity);
    checked(n["overload"], ctx + ".overload", [&] {
      c.mapper.overload = engine::overloadPolicyFromString(readString(n, "overload", ctx, engine::toString(c.mapper.overload)));
    });
    c.mapper.max_pose_wait_s = readDouble(n, "max_pose_wait_s", ctx, c.mapper.max_pose_wait_s);
    c.mapper.pose_history_s = readDouble(n, "pose_history_s", ctx, c.mapper.pose_history_s);
    c.mapper.max_block_distance_from_vehicle_m =
        readDouble(n, "max_block_distance_from_vehicle_m", ctx, c.mapper.max_block_distance_from_vehicle_m);
  }
  if (const YAML::Node n = root["esdf"]; n.IsDefined()) {
    const std::string ctx = context + ": esdf";
    requireKeysOf(n, esdfFields(c.esdf), ctx);
    c.esdf.max_distance = readDouble(n, "max_distance_m", ctx, c.esdf.max_distance);
    c.esdf.max_negative_distance = readDouble(n, "max_negative_distance_m", ctx, c.esdf.max_negative_distance);
    c.esdf.unknown_is_occupied = readBool(n, "unknown_is_occupied", ctx, c.esdf.unknown_is_occupied);
    c.esdf.track_radius = readDouble(n, "track_radius_m", ctx, c.esdf.track_radius);
    c.esdf.local_radius = readDouble(n, "local_radius_m", ctx, c.esdf.local_radius);
  }
  if (const YAML::Node n = root["fusion"]; n.IsDefined()) {
    const std::string ctx = context + ": fusion";
    requireKeys(n, {"mode"}, ctx);
    checked(n["mode"], ctx, [&] { c.fusion = integrate::fusionModeFromString(readString(n, "mode", ctx, integrate::toString(c.fusion))); });
  }
  if (const YAML::Node n = root["sensors"]; n.IsDefined() && !n.IsNull()) {
    const std::string ctx = context + ": sensors";
    if (!n.IsMap()) throw YamlError(withLine(n, ctx) + ": expected a mapping from sensor id to overrides");
    for (const auto& kv : n) {
      const std::string id = kv.first.as<std::string>();
      integrate::SensorChainConfig chain = c.chain;
      c.sensors[id] = parseSensor(kv.second, ctx + "." + id, c.integrator, chain);
      c.sensor_chains[id] = chain;
    }
  }
  checked(root, context, [&] { c.validate(); });
  if (base_dir)
    loadModels(c, *base_dir, [&](const std::string& id) {
      const YAML::Node model = id.empty() ? root["model"] : root["sensors"][id]["model"];
      const YAML::Node file = model.IsDefined() ? model["learned_model_file"] : YAML::Node();
      if (!id.empty() && !file.IsDefined())  // inherited from the global model section
        return withLine(root["model"]["learned_model_file"], context + ": model.learned_model_file") + " (for sensors." + id + ")";
      return withLine(file, context + ": " + (id.empty() ? std::string() : "sensors." + id + ".") + "model.learned_model_file");
    });
  return c;
}

}  // namespace

MappingConfig parseMappingConfig(const std::string& yaml_text, const std::string& context) {
  return parseMappingConfigNode(loadYamlText(yaml_text, context), context, nullptr);
}

MappingConfig loadMappingConfig(const std::string& path) {
  const std::string dir = std::filesystem::path(path).parent_path().string();
  return parseMappingConfigNode(loadYamlFile(path), path, &dir);
}

void loadLearnedModels(MappingConfig& config, const std::string& base_dir) {
  loadModels(config, base_dir, [](const std::string& id) {
    return (id.empty() ? std::string() : "sensors." + id + ".") + "model.learned_model_file";
  });
}

std::string mappingConfigToYaml(const MappingConfig& c, bool comments) {
  std::ostringstream out;
  if (comments)
    out << "# sonarmap mapping configuration (`sonarmap map DATASET -o OUT -c THIS.yaml`).\n"
           "# Every section and key is optional; an absent key keeps the default shown here. Unknown keys\n"
           "# are errors. Units: lengths in metres (_m), angles in degrees (_deg), times in seconds (_s).\n"
           "# [A x.y] / [B x-y] cite the equations of the two source documents (see the project SPEC).\n";
  renderSection(out, "preprocess", preprocessFields(c.integrator.preprocess), 0, "image preprocessing [A ch. 4]", comments);
  renderSection(out, "model", modelFields(c.integrator.model, c.chain), 0, "inverse sensor model, 3-D B-spline [A ch. 5] or learned [B III.D]",
                comments);
  renderSection(out, "integrator", integratorFields(c.integrator), 0, "voxel update [A Algorithm 1]", comments);
  renderSection(out, "forward_projection", forwardProjectionFields(c.chain.forward_projection), 0,
                "model.kind learned: pixels spread over the unresolved angle, Elfes update [B 4-4]", comments);
  renderSection(out, "map", mapFields(c.map), 0, "occupancy map [A 6.1, 6.8]", comments);
  renderSection(out, "navigation", navigationFields(c.navigation), 0, "pose lookup per frame (SPEC §6)", comments);
  renderSection(out, "fusion", fusionFields(c.fusion), 0, "several sonars (SPEC §5)", comments);
  renderSection(out, "mapper", mapperFields(c.mapper), 0, "streaming mapper: queues, pose wait, memory bound (docs/engine.md)", comments);
  renderSection(out, "esdf", esdfFields(c.esdf), 0, "distance field of `sonarmap map --esdf`; its flags override (docs/esdf_planning.md)", comments);
  if (c.sensors.empty()) {
    out << "sensors: {}";
    if (comments)
      out << "                             # per-sensor overrides, e.g.\n"
             "#   sensors:\n"
             "#     vertical:                       # a sensors[].id of dataset.yaml\n"
             "#       model: {sigma_elevation_deg: 2}   # any keys of model, preprocess, integrator, forward_projection\n";
    else
      out << "\n";
  } else {
    out << "sensors:" << (comments ? "                                # per-sensor overrides (complete sections)" : "") << "\n";
    for (const auto& [id, s] : c.sensors) {
      const integrate::SensorChainConfig& chain = c.chainFor(id);
      out << "  " << id << ":\n";
      renderSection(out, "model", modelFields(s.model, chain), 4, "", comments);
      renderSection(out, "preprocess", preprocessFields(s.preprocess), 4, "", comments);
      renderSection(out, "integrator", integratorFields(s), 4, "", comments);
      renderSection(out, "forward_projection", forwardProjectionFields(chain.forward_projection), 4, "", comments);
    }
  }
  return out.str();
}

std::string mappingConfigToJson(const MappingConfig& c) {
  nlohmann::json j;
  j["preprocess"] = sectionJson(preprocessFields(c.integrator.preprocess));
  j["model"] = sectionJson(modelFields(c.integrator.model, c.chain));
  j["integrator"] = sectionJson(integratorFields(c.integrator));
  j["forward_projection"] = sectionJson(forwardProjectionFields(c.chain.forward_projection));
  j["map"] = sectionJson(mapFields(c.map));
  j["navigation"] = sectionJson(navigationFields(c.navigation));
  j["fusion"] = sectionJson(fusionFields(c.fusion));
  j["mapper"] = sectionJson(mapperFields(c.mapper));
  j["esdf"] = sectionJson(esdfFields(c.esdf));
  j["sensors"] = nlohmann::json::object();
  for (const auto& [id, s] : c.sensors)
    j["sensors"][id] = {{"model", sectionJson(modelFields(s.model, c.chainFor(id)))},
                        {"preprocess", sectionJson(preprocessFields(s.preprocess))},
                        {"integrator", sectionJson(integratorFields(s))},
                        {"forward_projection", sectionJson(forwardProjectionFields(c.chainFor(id).forward_projection))}};
  return j.dump();
}

}  // namespace sonarmap::io
