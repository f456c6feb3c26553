#include "sonarmap/sim/scenario.h"

#include <cmath>
#include <filesystem>
#include <iomanip>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "sonarmap/io/atomic_file.h"
#include "sonarmap/io/dataset.h"
#include "sonarmap/io/png_image.h"
#include "sonarmap/io/detail/sonar_yaml_node.h"
#include "sonarmap/io/detail/yaml_fields.h"
#include "sonarmap/sim/detail/scene_yaml_node.h"
#include "sonarmap/sim/random.h"
#include "sonarmap/sim/scene_yaml.h"

namespace sonarmap::sim {
namespace {

namespace fs = std::filesystem;
using io::YamlError;
constexpr double kDeg = std::numbers::pi / 180.0;

std::string num(double v) {
  std::ostringstream o;
  o << std::setprecision(6) << v;
  return o.str();
}
std::string vec(double x, double y, double z) {
  std::ostringstream o;
  o << std::setprecision(6) << '[' << x << ", " << y << ", " << z << ']';
  return o.str();
}

// An Oculus-like bearing table: the centre beams are narrower than the edges. Beam centres follow
// θ(u) = (fov/2)·(a·u + (1 − a)·u³) for u uniform in (−1, 1); the centre spacing is a × the mean.
std::string nonUniformBearings(int beams, double fov_deg, double a) {
  std::ostringstream o;
  o << std::setprecision(8) << '[';
  for (int b = 0; b < beams; ++b) {
    const double u = -1.0 + (2.0 * b + 1.0) / beams;
    o << (b ? ", " : "") << 0.5 * fov_deg * (a * u + (1.0 - a) * u * u * u);
  }
  o << ']';
  return o.str();
}

std::string lakebedYaml() {
  std::ostringstream y;
  y << R"(# Source A's simulator scene (ch. 7): an uneven sandy floor with a cube, a cage of thin bars and a
# folding-chair-like object, seen by an Oculus M1200d-like sonar (512 beams, non-uniform bearing table,
# 130° × 20°, 15 m of its 30 m range to keep images small) tilted 25° down, on a 3-lane lawn-mower survey.
name: lakebed
seed: 1
frames: 0              # 0: from trajectory.frame_rate_hz (89 frames)
scene:
  world_frame: ENU
  floor:
    type: height_field
    z_m: 0.0
    extent_m: [-4, 34, -14, 14]
    resolution_m: 0.1
    reflectivity: 0.25
    dunes: {seed: 7, amplitude_m: 0.05, wavelength_min_m: 1.2, wavelength_max_m: 5.0, components: 10, direction_spread_deg: 35}
    ridges:
      - {from_m: [4, -12], to_m: [30, 10], height_m: 0.3, width_m: 7}
  objects:
    - {name: cube, type: box, centre_m: [12, -2.5, 0.47], size_m: [1, 1, 1], rpy_deg: [0, 0, 25], reflectivity: 1.0}
    - name: cage
      type: group
      reflectivity: 0.8
      parts:
)";
  // Cage: a 1.2 × 1.2 × 1.0 m frame of 2 cm bars (12 edges + 4 mid-side verticals), centred at (15, 2.5).
  const double cx = 15.0, cy = 2.5, hx = 0.6, hy = 0.6, h = 1.0, r = 0.02, z0 = -0.05;
  auto bar = [&](double x0, double y0, double za, double x1, double y1, double zb) {
    y << "        - {type: bar, from_m: " << vec(x0, y0, za) << ", to_m: " << vec(x1, y1, zb) << ", radius_m: " << num(r) << "}\n";
  };
  const double xs[2] = {cx - hx, cx + hx}, ys[2] = {cy - hy, cy + hy};
  for (double zc : {z0 + r, z0 + h}) {
    bar(xs[0], ys[0], zc, xs[1], ys[0], zc);
    bar(xs[0], ys[1], zc, xs[1], ys[1], zc);
    bar(xs[0], ys[0], zc, xs[0], ys[1], zc);
    bar(xs[1], ys[0], zc, xs[1], ys[1], zc);
  }
  for (double xc : xs)
    for (double yc : ys) bar(xc, yc, z0, xc, yc, z0 + h);
  bar(cx, ys[0], z0, cx, ys[0], z0 + h);
  bar(cx, ys[1], z0, cx, ys[1], z0 + h);
  bar(xs[0], cy, z0, xs[0], cy, z0 + h);
  bar(xs[1], cy, z0, xs[1], cy, z0 + h);
  // Folding chair at (18, -1): seat, tilted backrest, two pairs of crossed legs (2.2 cm tubes).
  const double fx = 18.0, fy = -1.0;
  y << R"(    - name: chair
      type: group
      reflectivity: 0.9
      parts:
)";
  y << "        - {type: box, centre_m: " << vec(fx, fy, 0.46) << ", size_m: [0.42, 0.44, 0.03], rpy_deg: [0, 0, 0]}\n";
  y << "        - {type: box, centre_m: " << vec(fx + 0.24, fy, 0.78) << ", size_m: [0.03, 0.44, 0.3], rpy_deg: [0, -10, 0]}\n";
  for (double side : {-0.21, 0.21}) {
    y << "        - {type: bar, from_m: " << vec(fx - 0.25, fy + side, 0.0) << ", to_m: " << vec(fx + 0.2, fy + side, 0.45)
      << ", radius_m: 0.011}\n";
    y << "        - {type: bar, from_m: " << vec(fx + 0.28, fy + side, 0.0) << ", to_m: " << vec(fx + 0.22, fy + side, 0.92)
      << ", radius_m: 0.011}\n";
  }
  y << R"(sensors:
  - id: oculus
    beams: 512
    range_bins: 440
    range_min_m: 0.3
    range_max_m: 15.0
    bearings_deg: )"
    << nonUniformBearings(512, 130.0, 0.75) << R"(
    elevation_aperture_deg: 20
    intensity_bits: 8
    mounting: {xyz_m: [0.4, 0.0, -0.1], rpy_deg: [0.0, 25.0, 0.0]}
trajectory:
  type: lawn_mower
  start_m: [0, -5, 2.5]
  heading_deg: 0
  lane_length_m: 26
  lane_spacing_m: 5
  lanes: 3
  speed_mps: 0.5
  frame_rate_hz: 0.5
navigation_drift: {fraction_of_distance: 0.0}
simulator:
  rays_azimuth: 2
  rays_elevation: 0
  absorption_db_per_m: 0.3
  saturation: 0.0012
  gamma: 0.5
  noise_floor: 0.03
  side_lobe_fraction: 0.02
)";
  return y.str();
}

std::string bridgeYaml() {
  std::ostringstream y;
  y << R"(# Source B's scene: a row of 7 bridge pylons (1.8 m diameter, 12.5 m apart) on a river bed, a berm
# (a raised ridge of the bed) in front of them, and a REMUS-like vehicle approaching and passing under
# the bridge between two pylons with a horizontal (90° × 15°) and a vertical (45° × 15°, rolled 90°)
# BlueView P450-15E-like sonar, 60 m of its 90 m range. Navigation drifts by 0.5 % of distance travelled.
name: bridge
seed: 1
frames: 0              # 0: from trajectory.frame_rate_hz (62 frames, 124 images)
scene:
  world_frame: ENU
  floor:
    type: height_field
    z_m: -9.0
    extent_m: [-10, 130, -55, 55]
    resolution_m: 0.5
    reflectivity: 0.3
    dunes: {seed: 11, amplitude_m: 0.15, wavelength_min_m: 4, wavelength_max_m: 15, components: 8, direction_spread_deg: 40}
    ridges:
      - {from_m: [53, -55], to_m: [53, 55], height_m: 4.0, width_m: 14}
  objects:
)";
  for (int i = 0; i < 7; ++i) {
    const double py = -37.5 + 12.5 * i;
    y << "    - {name: pylon_" << (i + 1) << ", type: cylinder, base_m: " << vec(62.0, py, -10.0)
      << ", height_m: 11.0, radius_m: 0.9, reflectivity: 1.0}\n";
  }
  y << R"(sensors:
  - id: horizontal
    beams: 256
    range_bins: 400
    range_min_m: 1.0
    range_max_m: 60.0
    fov_deg: 90
    elevation_aperture_deg: 15
    intensity_bits: 16
    mounting: {xyz_m: [0.5, 0.0, 0.1], rpy_deg: [0.0, 2.0, 0.0]}
  - id: vertical
    beams: 128
    range_bins: 400
    range_min_m: 1.0
    range_max_m: 60.0
    fov_deg: 45
    elevation_aperture_deg: 15
    intensity_bits: 16
    mounting: {xyz_m: [0.6, 0.0, 0.2], rpy_deg: [90.0, 0.0, 0.0]}
trajectory:
  type: approach_and_pass
  start_m: [0, 6.25, -3.5]
  target_m: [62, 6.25, -3.5]
  beyond_m: 30
  speed_mps: 1.5
  frame_rate_hz: 1.0
navigation_drift: {fraction_of_distance: 0.005, direction_walk_rad_per_sqrt_m: 0.02}
simulator:
  rays_azimuth: 2
  absorption_db_per_m: 0.12
  tvg_exponent: 1.0
  saturation: 0.0015
  gamma: 0.5
  noise_floor: 0.03
  side_lobe_fraction: 0.02
)";
  return y.str();
}

// The validation scenario: nothing in it was used to choose a default. It differs from lakebed and
// bridge in every respect the defaults could be tuned to: geometry (a vertical quay wall, a row of
// thin piles, a block on a bed that slopes up towards the wall), noise (a floor ~3× theirs: median
// ≈ 20, p90 ≈ 60 of 255), gain (range-compensating TVG, a different compression), bit depth (two
// 8-bit sonars of 256 beams × 400 bins, neither horizontal nor vertical like the bridge's) and
// trajectory (a pass parallel to the wall, sonars looking sideways).
std::string harbourYaml() {
  std::ostringstream y;
  y << R"(# Validation scenario (docs/simulator.md): a harbour. A quay wall (vertical face at x = 40 m), a row of
# 6 piles (0.7 m diameter, 4 m apart) 6 m in front of it, a mooring block on a bed that slopes up
# from 10 m depth to 5.5 m at the wall; a vehicle at 2.5 m depth passing parallel to the wall with two
# 8-bit sonars looking to starboard. Noisier than lakebed and bridge. Do not tune defaults on it.
name: harbour
seed: 1
frames: 0              # 0: from trajectory.frame_rate_hz (41 frames, 82 images)
scene:
  world_frame: ENU
  floor:
    type: height_field
    z_m: -10.0
    extent_m: [-5, 45, -25, 25]
    resolution_m: 0.25
    reflectivity: 0.35
    grid_m: [[0, 5], [0, 5]]   # a plane rising 5 m from x = -5 to x = 45 (slope 1:10)
    dunes: {seed: 23, amplitude_m: 0.08, wavelength_min_m: 2, wavelength_max_m: 8, components: 8, direction_spread_deg: 60}
  objects:
    - {name: quay_wall, type: box, centre_m: [42, 0, -5], size_m: [4, 50, 12], rpy_deg: [0, 0, 0], reflectivity: 0.9}
    - {name: mooring_block, type: box, centre_m: [28, -5, -6.3], size_m: [1.5, 1.5, 1.0], rpy_deg: [0, 0, 30], reflectivity: 1.0}
)";
  for (int i = 0; i < 6; ++i) {
    y << "    - {name: pile_" << (i + 1) << ", type: cylinder, base_m: " << vec(34.0, -10.0 + 4.0 * i, -11.0)
      << ", height_m: 12.0, radius_m: 0.35, reflectivity: 1.0}\n";
  }
  y << R"(sensors:
  - id: starboard
    beams: 256
    range_bins: 400
    range_min_m: 0.5
    range_max_m: 25.0
    fov_deg: 100
    elevation_aperture_deg: 20
    intensity_bits: 8
    mounting: {xyz_m: [0.3, -0.2, 0.0], rpy_deg: [0.0, 10.0, -70.0]}
  - id: forward_down
    beams: 256
    range_bins: 400
    range_min_m: 0.5
    range_max_m: 20.0
    fov_deg: 60
    elevation_aperture_deg: 12
    intensity_bits: 8
    mounting: {xyz_m: [0.5, 0.0, -0.1], rpy_deg: [0.0, 25.0, -30.0]}
trajectory:
  type: waypoints
  waypoints_m: [[20, -16, -2.5], [20, 16, -2.5]]
  speed_mps: 0.8
  frame_rate_hz: 1.0
  yaw_deg: follow
navigation_drift: {fraction_of_distance: 0.003, direction_walk_rad_per_sqrt_m: 0.02}
simulator:
  rays_azimuth: 2
  absorption_db_per_m: 0.2
  gain_db: -1
  tvg_exponent: 1.5
  saturation: 0.005
  gamma: 0.4
  noise_floor: 0.068
  side_lobe_fraction: 0.03
)";
  return y.str();
}

void parseSimulatorKeys(const YAML::Node& n, const std::string& ctx, SimulatorConfig& c) {
  io::requireKeys(n, {"rays_azimuth", "rays_elevation", "beam_width_scale", "elevation_pattern", "elevation_edge_gain",
                      "footprint_spread", "max_footprint_bins", "lambert_exponent", "spreading_exponent", "reference_range_m",
                      "absorption_db_per_m", "side_lobe_fraction", "side_lobe_beams", "side_lobe_decay", "gain_db",
                      "tvg_exponent", "tvg_absorption", "saturation", "gamma", "speckle", "noise_floor"},
                  ctx);
  c.rays_azimuth = io::readInt(n, "rays_azimuth", ctx, c.rays_azimuth);
  c.rays_elevation = io::readInt(n, "rays_elevation", ctx, c.rays_elevation);
  c.beam_width_scale = io::readDouble(n, "beam_width_scale", ctx, c.beam_width_scale);
  if (n["elevation_pattern"].IsDefined()) {
    const std::string p = io::readString(n, "elevation_pattern", ctx);
    if (p == "uniform") c.elevation_pattern = ElevationPattern::kUniform;
    else if (p == "gaussian") c.elevation_pattern = ElevationPattern::kGaussian;
    else throw YamlError(io::withLine(n["elevation_pattern"], ctx + ".elevation_pattern") + ": expected uniform or gaussian, got '" + p + "'");
  }
  c.elevation_edge_gain = io::readDouble(n, "elevation_edge_gain", ctx, c.elevation_edge_gain);
  c.footprint_spread = io::readBool(n, "footprint_spread", ctx, c.footprint_spread);
  c.max_footprint_bins = io::readInt(n, "max_footprint_bins", ctx, c.max_footprint_bins);
  c.lambert_exponent = io::readDouble(n, "lambert_exponent", ctx, c.lambert_exponent);
  c.spreading_exponent = io::readDouble(n, "spreading_exponent", ctx, c.spreading_exponent);
  c.reference_range = io::readDouble(n, "reference_range_m", ctx, c.reference_range);
  c.absorption_db_per_m = io::readDouble(n, "absorption_db_per_m", ctx, c.absorption_db_per_m);
  c.side_lobe_fraction = io::readDouble(n, "side_lobe_fraction", ctx, c.side_lobe_fraction);
  c.side_lobe_beams = io::readInt(n, "side_lobe_beams", ctx, c.side_lobe_beams);
  c.side_lobe_decay = io::readDouble(n, "side_lobe_decay", ctx, c.side_lobe_decay);
  c.gain_db = io::readDouble(n, "gain_db", ctx, c.gain_db);
  c.tvg_exponent = io::readDouble(n, "tvg_exponent", ctx, c.tvg_exponent);
  c.tvg_absorption = io::readBool(n, "tvg_absorption", ctx, c.tvg_absorption);
  c.saturation = io::readDouble(n, "saturation", ctx, c.saturation);
  c.gamma = io::readDouble(n, "gamma", ctx, c.gamma);
  c.speckle = io::readBool(n, "speckle", ctx, c.speckle);
  c.noise_floor = io::readDouble(n, "noise_floor", ctx, c.noise_floor);
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    throw YamlError(io::withLine(n, ctx) + ": " + e.what());
  }
}

Vec3 readVec3(const YAML::Node& node, const std::string& key, const std::string& ctx) {
  const auto v = io::readDoubles(node, key, ctx);
  if (v.size() != 3) throw YamlError(io::withLine(node[key], ctx + "." + key) + ": expected 3 numbers");
  return {v[0], v[1], v[2]};
}

TrajectorySpec parseTrajectory(const YAML::Node& n, const std::string& ctx) {
  io::requireKeys(n, {"type", "waypoints_m", "start_m", "heading_deg", "lane_length_m", "lane_spacing_m", "lanes", "target_m",
                      "beyond_m", "speed_mps", "frame_rate_hz", "yaw_deg", "pitch_deg", "roll_deg", "start_time_s"},
                  ctx);
  TrajectorySpec t;
  const std::string type = io::readString(n, "type", ctx);
  auto forbid = [&](std::initializer_list<const char*> keys) {
    for (const char* k : keys)
      if (n[k].IsDefined()) throw YamlError(io::withLine(n[k], ctx + "." + k) + ": not used by type '" + type + "'");
  };
  try {
    if (type == "waypoints") {
      forbid({"start_m", "heading_deg", "lane_length_m", "lane_spacing_m", "lanes", "target_m", "beyond_m"});
      const YAML::Node w = n["waypoints_m"];
      if (!w.IsSequence()) throw YamlError(io::withLine(w.IsDefined() ? w : n, ctx + ".waypoints_m") + ": expected a list of [x, y, z]");
      for (size_t i = 0; i < w.size(); ++i) {
        YAML::Node holder;
        holder["p"] = w[i];
        t.waypoints.push_back(readVec3(holder, "p", ctx + ".waypoints_m[" + std::to_string(i) + "]"));
      }
    } else if (type == "lawn_mower") {
      forbid({"waypoints_m", "target_m", "beyond_m"});
      t.waypoints = lawnMowerWaypoints(readVec3(n, "start_m", ctx), io::readDouble(n, "heading_deg", ctx, 0.0) * kDeg,
                                       io::readDouble(n, "lane_length_m", ctx), io::readDouble(n, "lane_spacing_m", ctx),
                                       io::readInt(n, "lanes", ctx));
    } else if (type == "approach_and_pass") {
      forbid({"waypoints_m", "heading_deg", "lane_length_m", "lane_spacing_m", "lanes"});
      t.waypoints = approachAndPassWaypoints(readVec3(n, "start_m", ctx), readVec3(n, "target_m", ctx), io::readDouble(n, "beyond_m", ctx, 0.0));
    } else {
      throw YamlError(io::withLine(n["type"], ctx + ".type") + ": unknown trajectory type '" + type + "' (waypoints, lawn_mower, approach_and_pass)");
    }
    t.speed = io::readDouble(n, "speed_mps", ctx, t.speed);
    t.frame_rate = io::readDouble(n, "frame_rate_hz", ctx, t.frame_rate);
    if (n["yaw_deg"].IsDefined()) {
      if (n["yaw_deg"].IsScalar() && n["yaw_deg"].Scalar() == "follow") {
        t.yaw_follows_path = true;
      } else {
        t.yaw_follows_path = false;
        t.yaw = io::readDouble(n, "yaw_deg", ctx) * kDeg;
      }
    }
    t.pitch = io::readDouble(n, "pitch_deg", ctx, 0.0) * kDeg;
    t.roll = io::readDouble(n, "roll_deg", ctx, 0.0) * kDeg;
    t.start_time = io::readDouble(n, "start_time_s", ctx, 0.0);
    t.validate();
  } catch (const std::invalid_argument& e) {
    throw YamlError(io::withLine(n, ctx) + ": " + e.what());
  }
  return t;
}

void writeTruePoses(const std::string& path, const std::vector<TrajectorySample>& truth) {
  io::writeFileAtomically(path, [&](std::ostream& o) {
    o << "t,x,y,z,qw,qx,qy,qz\n" << std::setprecision(17);
    for (const auto& s : truth) {
      const Vec3& x = s.pose.position();
      const Quat& q = s.pose.rotation();
      o << s.time << ',' << x.x() << ',' << x.y() << ',' << x.z() << ',' << q.w() << ',' << q.x() << ',' << q.y() << ',' << q.z() << '\n';
    }
  });
}

}  // namespace

const SimulatorConfig& Scenario::simulatorFor(const std::string& sensor_id) const {
  const auto it = sensor_simulator.find(sensor_id);
  return it == sensor_simulator.end() ? simulator : it->second;
}

std::vector<std::string> builtinScenarioNames() { return {"bridge", "harbour", "lakebed"}; }

std::string builtinScenarioYaml(const std::string& name) {
  if (name == "lakebed") return lakebedYaml();
  if (name == "bridge") return bridgeYaml();
  if (name == "harbour") return harbourYaml();
  throw std::invalid_argument("unknown built-in scenario '" + name + "' (bridge, harbour, lakebed)");
}

namespace {

Scenario parseScenario(const YAML::Node& node, const std::string& context, const std::string& base_dir) {
  io::requireKeys(node, {"name", "seed", "frames", "scene", "sensors", "trajectory", "navigation_drift", "simulator", "sensor_simulator"},
                  context);
  Scenario s;
  s.source_yaml = YAML::Dump(node);  // the scalars as written (YAML keeps them as text)
  s.name = io::readString(node, "name", context, "scenario");
  const int seed = io::readInt(node, "seed", context, 1);
  if (seed < 0) throw YamlError(io::withLine(node["seed"], context + ".seed") + ": must not be negative");
  s.seed = static_cast<std::uint64_t>(seed);
  s.frames = io::readInt(node, "frames", context, 0);
  if (s.frames < 0) throw YamlError(io::withLine(node["frames"], context + ".frames") + ": must not be negative");
  // Scene: inline mapping or a file name relative to the scenario.
  const YAML::Node sn = node["scene"];
  if (!sn.IsDefined()) throw YamlError(io::withLine(node, context) + ": missing scene");
  if (sn.IsScalar()) {
    const fs::path p = fs::path(base_dir) / sn.Scalar();
    s.scene = parseScene(io::loadYamlFile(p.string()), p.string(), p.parent_path().string());
  } else {
    s.scene = parseScene(sn, context + ".scene", base_dir);
  }
  const YAML::Node sensors = node["sensors"];
  if (!sensors.IsSequence() || sensors.size() == 0) throw YamlError(io::withLine(sensors.IsDefined() ? sensors : node, context + ".sensors") + ": expected a non-empty list");
  for (size_t i = 0; i < sensors.size(); ++i) {
    const std::string sctx = io::withLine(sensors[i], context + ".sensors[" + std::to_string(i) + "]");
    s.sensors.push_back(io::parseSonar(sensors[i], sctx));
    for (size_t k = 0; k + 1 < s.sensors.size(); ++k)
      if (s.sensors[k].id == s.sensors.back().id) throw YamlError(sctx + ": duplicate sensor id '" + s.sensors.back().id + "'");
  }
  if (!node["trajectory"].IsDefined()) throw YamlError(io::withLine(node, context) + ": missing trajectory");
  s.trajectory = parseTrajectory(node["trajectory"], context + ".trajectory");
  if (node["navigation_drift"].IsDefined()) {
    const YAML::Node d = node["navigation_drift"];
    const std::string dctx = context + ".navigation_drift";
    io::requireKeys(d, {"fraction_of_distance", "direction_walk_rad_per_sqrt_m"}, dctx);
    s.drift.fraction_of_distance = io::readDouble(d, "fraction_of_distance", dctx, 0.0);
    s.drift.direction_walk = io::readDouble(d, "direction_walk_rad_per_sqrt_m", dctx, s.drift.direction_walk);
    if (s.drift.fraction_of_distance < 0 || s.drift.direction_walk < 0) throw YamlError(io::withLine(d, dctx) + ": values must not be negative");
  }
  if (node["simulator"].IsDefined()) parseSimulatorKeys(node["simulator"], context + ".simulator", s.simulator);
  if (node["sensor_simulator"].IsDefined()) {
    const YAML::Node o = node["sensor_simulator"];
    if (!o.IsMap()) throw YamlError(io::withLine(o, context + ".sensor_simulator") + ": expected a mapping from sensor id to simulator keys");
    for (const auto& kv : o) {
      const std::string id = kv.first.as<std::string>();
      bool known = false;
      for (const auto& sonar : s.sensors) known = known || sonar.id == id;
      if (!known) throw YamlError(io::withLine(kv.first, context + ".sensor_simulator." + id) + ": no sensor with this id");
      SimulatorConfig c = s.simulator;
      parseSimulatorKeys(kv.second, context + ".sensor_simulator." + id, c);
      s.sensor_simulator[id] = c;
    }
  }
  s.scene.commit();
  return s;
}

}  // namespace

Scenario parseScenarioYaml(const std::string& yaml_text, const std::string& context, const std::string& base_dir) {
  return parseScenario(io::loadYamlText(yaml_text, context), context, base_dir);
}

Scenario loadScenario(const std::string& name_or_path) {
  for (const auto& n : builtinScenarioNames())
    if (n == name_or_path) {
      return parseScenarioYaml(builtinScenarioYaml(n), "built-in scenario " + n, fs::current_path().string());
    }
  if (!fs::exists(name_or_path))
    throw std::invalid_argument("'" + name_or_path + "' is neither a built-in scenario (bridge, harbour, lakebed) nor a file");
  return parseScenario(io::loadYamlFile(name_or_path), name_or_path, fs::path(name_or_path).parent_path().string());
}

SimulationSummary simulateDataset(Scenario& scenario, const std::string& directory, const SimulationOptions& options) {
  const std::uint64_t seed = options.seed.value_or(scenario.seed);
  const int frames = options.frames > 0 ? options.frames : scenario.frames;
  const std::vector<TrajectorySample> truth = sampleTrajectory(scenario.trajectory, frames);
  DriftConfig drift = scenario.drift;
  drift.seed = deriveSeed(seed, 0x6E4156);
  const std::vector<TimedPose> measured = applyDrift(truth, drift);

  fs::create_directories(fs::path(directory) / "ground_truth");
  io::Dataset d;
  d.directory = directory;
  d.world_frame = scenario.scene.world_frame;
  d.sensors = scenario.sensors;
  d.poses = PoseRecord(measured);

  std::vector<SonarSimulator> sims;
  sims.reserve(scenario.sensors.size());
  for (size_t k = 0; k < scenario.sensors.size(); ++k) {
    SimulatorConfig c = scenario.simulatorFor(scenario.sensors[k].id);
    c.seed = deriveSeed(seed, 0x51A + k);
    sims.emplace_back(scenario.scene, c);
    fs::create_directories(fs::path(directory) / "images" / scenario.sensors[k].id);
  }
  SimulationSummary summary;
  const int total = static_cast<int>(truth.size() * scenario.sensors.size());
  for (size_t f = 0; f < truth.size(); ++f) {
    for (size_t k = 0; k < scenario.sensors.size(); ++k) {
      const SonarDescription& sonar = scenario.sensors[k];
      const PolarImage image = sims[k].render(sonar, truth[f].pose * sonar.mounting, static_cast<std::uint64_t>(f));
      char name[32];
      std::snprintf(name, sizeof name, "%06zu.png", f);
      const std::string rel = "images/" + sonar.id + "/" + name;
      io::writeGreyPng(directory + "/" + rel, image, sonar.intensity_bits);
      d.frames.push_back({truth[f].time, sonar.id, rel});
      ++summary.images;
      if (options.progress) options.progress(summary.images, total);
    }
    summary.max_drift = std::max(summary.max_drift, (measured[f].pose.position() - truth[f].pose.position()).norm());
  }
  io::writeDatasetIndex(d);

  const std::string gt = directory + "/ground_truth";
  writeScene(scenario.scene, gt + "/scene.yaml");
  writeTruePoses(gt + "/true_poses.csv", truth);
  io::writeFileAtomically(gt + "/objects.csv", [&](std::ostream& o) {
    o << "name,x,y,z\n" << std::setprecision(10);
    for (const auto& obj : scenario.scene.objects())
      o << obj.name << ',' << obj.reference.x() << ',' << obj.reference.y() << ',' << obj.reference.z() << '\n';
  });
  YAML::Node src = scenario.source_yaml.empty() ? YAML::Node(YAML::NodeType::Map) : YAML::Load(scenario.source_yaml);
  src["seed"] = static_cast<long long>(seed);
  src["frames"] = static_cast<int>(truth.size());
  src["scene"] = "scene.yaml";
  YAML::Emitter e;
  e.SetDoublePrecision(10);
  e << src;
  io::writeFileAtomically(gt + "/scenario.yaml", [&](std::ostream& o) {
    o << "# The scenario this dataset was simulated from (re-run: sonarmap simulate ground_truth/scenario.yaml -o DIR)\n"
      << e.c_str() << "\n";
  });
  summary.frames = static_cast<int>(truth.size());
  summary.path_length = scenario.trajectory.length();
  summary.duration = truth.empty() ? 0.0 : truth.back().time - truth.front().time;
  return summary;
}

}  // namespace sonarmap::sim
