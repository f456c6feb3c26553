#include "sonarmap/io/sonar_yaml.h"

#include <cmath>
#include <numbers>

#include "sonarmap/io/detail/sonar_yaml_node.h"
#include "sonarmap/io/detail/yaml_fields.h"

namespace sonarmap::io {
namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
}

SonarDescription parseSonar(const YAML::Node& node, const std::string& context) {
  requireKeys(node,
              {"id", "beams", "range_bins", "range_min_m", "range_max_m", "bearings_deg", "fov_deg",
               "elevation_aperture_deg", "intensity_bits", "mounting"},
              context);
  SonarDescription s;
  s.id = readString(node, "id", context, "sonar");
  const std::string ctx = context + " (sensor '" + s.id + "')";
  s.beams = readInt(node, "beams", ctx);
  s.range_bins = readInt(node, "range_bins", ctx);
  s.range_min = readDouble(node, "range_min_m", ctx, 0.0);
  s.range_max = readDouble(node, "range_max_m", ctx);
  s.elevation_aperture = readDouble(node, "elevation_aperture_deg", ctx) * kDeg;
  s.intensity_bits = readInt(node, "intensity_bits", ctx, 8);
  const bool has_table = node["bearings_deg"].IsDefined(), has_fov = node["fov_deg"].IsDefined();
  if (has_table == has_fov) throw YamlError(ctx + ": give exactly one of bearings_deg and fov_deg");
  if (has_table) {
    for (double b : readDoubles(node, "bearings_deg", ctx)) s.bearings.push_back(b * kDeg);
  } else {
    const double fov = readDouble(node, "fov_deg", ctx) * kDeg;
    if (!(fov > 0.0) || fov >= 2 * std::numbers::pi) throw YamlError(ctx + ".fov_deg: must be inside (0°, 360°)");
    // Checked here, before the bearing table is allocated (validate() repeats it for every source).
    if (s.beams <= 0 || s.beams > kMaxSonarBeams)
      throw YamlError(ctx + ".beams: must be in [1, " + std::to_string(kMaxSonarBeams) + "], got " + std::to_string(s.beams));
    s.bearings = SonarDescription::Uniform(s.id, s.beams, fov, 1, 0, 1, 1).bearings;
  }
  if (node["mounting"].IsDefined()) {
    const YAML::Node m = node["mounting"];
    const std::string mctx = ctx + ".mounting";
    requireKeys(m, {"xyz_m", "rpy_deg"}, mctx);
    Vec3 xyz = Vec3::Zero();
    RollPitchYaw rpy;
    if (m["xyz_m"].IsDefined()) {
      const auto v = readDoubles(m, "xyz_m", mctx);
      if (v.size() != 3) throw YamlError(mctx + ".xyz_m: expected 3 numbers");
      xyz = Vec3(v[0], v[1], v[2]);
    }
    if (m["rpy_deg"].IsDefined()) {
      const auto v = readDoubles(m, "rpy_deg", mctx);
      if (v.size() != 3) throw YamlError(mctx + ".rpy_deg: expected 3 numbers");
      rpy = {v[0] * kDeg, v[1] * kDeg, v[2] * kDeg};
    }
    s.mounting = Pose::FromRollPitchYaw(xyz, rpy);
  }
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    throw YamlError(context + ": " + e.what());
  }
  return s;
}

SonarDescription parseSonarYaml(const std::string& yaml_text, const std::string& context) {
  return parseSonar(loadYamlText(yaml_text, context), context);
}

SonarDescription loadSonarFile(const std::string& path) { return parseSonar(loadYamlFile(path), path); }

std::vector<SonarDescription> loadSonarsFile(const std::string& path) {
  const YAML::Node root = loadYamlFile(path);
  if (!root.IsMap() || !root["sensors"]) return {parseSonar(root, path)};
  const YAML::Node sensors = root["sensors"];
  if (!sensors.IsSequence()) throw YamlError(withLine(sensors, path + ": sensors") + ": expected a list of sensor entries");
  std::vector<SonarDescription> all;
  for (std::size_t i = 0; i < sensors.size(); ++i) all.push_back(parseSonar(sensors[i], path + ": sensors[" + std::to_string(i) + "]"));
  return all;
}

std::string sonarToYamlText(const SonarDescription& sonar) {
  YAML::Emitter e;
  e << sonarToYaml(sonar);
  return e.c_str();
}

YAML::Node sonarToYaml(const SonarDescription& s) {
  YAML::Node n;
  n["id"] = s.id;
  n["beams"] = s.beams;
  n["range_bins"] = s.range_bins;
  n["range_min_m"] = s.range_min;
  n["range_max_m"] = s.range_max;
  YAML::Node bearings(YAML::NodeType::Sequence);
  for (double b : s.bearings) bearings.push_back(b / kDeg);
  bearings.SetStyle(YAML::EmitterStyle::Flow);
  n["bearings_deg"] = bearings;
  n["elevation_aperture_deg"] = s.elevation_aperture / kDeg;
  n["intensity_bits"] = s.intensity_bits;
  const RollPitchYaw rpy = s.mounting.rollPitchYaw();
  YAML::Node xyz(YAML::NodeType::Sequence), r(YAML::NodeType::Sequence);
  for (int i = 0; i < 3; ++i) xyz.push_back(s.mounting.position()[i]);
  r.push_back(rpy.roll / kDeg);
  r.push_back(rpy.pitch / kDeg);
  r.push_back(rpy.yaw / kDeg);
  xyz.SetStyle(YAML::EmitterStyle::Flow);
  r.SetStyle(YAML::EmitterStyle::Flow);
  n["mounting"]["xyz_m"] = xyz;
  n["mounting"]["rpy_deg"] = r;
  return n;
}

}  // namespace sonarmap::io
