#include "sonarmap/io/dataset.h"

#include <GeographicLib/LocalCartesian.hpp>

#include <filesystem>
#include <iomanip>
#include <map>
#include <set>
#include <sstream>

#include "sonarmap/io/atomic_file.h"
#include "sonarmap/io/csv.h"
#include "sonarmap/io/detail/sonar_yaml_node.h"
#include "sonarmap/io/detail/yaml_fields.h"

namespace sonarmap::io {
namespace fs = std::filesystem;

const SonarDescription& Dataset::sensor(const std::string& id) const {
  for (const auto& s : sensors)
    if (s.id == id) return s;
  throw std::invalid_argument("dataset '" + directory + "': no sensor with id '" + id + "'");
}

Vec3 geodeticToLocal(const GeodeticOrigin& origin, WorldFrame frame, double latitude_deg, double longitude_deg,
                     double depth_m) {
  const GeographicLib::LocalCartesian ltp(origin.latitude_deg, origin.longitude_deg, origin.altitude_m);
  double east, north, up;
  ltp.Forward(latitude_deg, longitude_deg, -depth_m, east, north, up);
  return frame == WorldFrame::kENU ? Vec3(east, north, up) : Vec3(north, east, -up);
}

namespace {

// `uncertainty`: filled per sample when the file has any of the std columns, else left empty.
PoseRecord readPoses(const std::string& path, WorldFrame frame, const std::optional<GeodeticOrigin>& origin,
                     std::vector<model::PoseUncertainty>& uncertainty) {
  const CsvTable t = readCsv(path);
  const int ct = t.column("t");
  if (ct < 0) throw std::runtime_error(path + ": header must have a 't' column");
  const bool geodetic = t.column("lat") >= 0;
  const char* const position_cols[3] = {geodetic ? "lat" : "x", geodetic ? "lon" : "y", geodetic ? "depth" : "z"};
  int cp[3];
  for (int i = 0; i < 3; ++i) {
    cp[i] = t.column(position_cols[i]);
    if (cp[i] < 0)
      throw std::runtime_error(path + ": header must name columns t,x,y,z (or t,lat,lon,depth) and then qw,qx,qy,qz or roll,pitch,yaw; missing '" +
                               position_cols[i] + "'");
  }
  if (geodetic && !origin) throw std::runtime_error(path + ": lat,lon,depth poses need an 'origin' in dataset.yaml");
  const bool quaternion = t.column("qw") >= 0;
  const char* const att_names[4] = {"qw", "qx", "qy", "qz"};
  const char* const rpy_names[3] = {"roll", "pitch", "yaw"};
  int ca[4] = {-1, -1, -1, -1};
  for (int i = 0; i < (quaternion ? 4 : 3); ++i) {
    ca[i] = t.column(quaternion ? att_names[i] : rpy_names[i]);
    if (ca[i] < 0)
      throw std::runtime_error(path + ": missing attitude column '" + (quaternion ? att_names[i] : rpy_names[i]) + "'");
  }
  // Optional navigation standard deviations (docs/formats.md): they widen the sensor model.
  const int cu[3] = {t.column("pos_std_m"), t.column("yaw_std_rad"), t.column("pitch_roll_std_rad")};
  const char* const std_names[3] = {"pos_std_m", "yaw_std_rad", "pitch_roll_std_rad"};
  const bool has_std = cu[0] >= 0 || cu[1] >= 0 || cu[2] >= 0;
  uncertainty.clear();
  std::vector<TimedPose> samples;
  samples.reserve(t.rows.size());
  for (size_t r = 0; r < t.rows.size(); ++r) {
    TimedPose s;
    s.time = t.number(r, ct);
    if (!samples.empty() && !(s.time > samples.back().time))
      throw std::runtime_error(path + ": line " + std::to_string(t.lines[r]) + ": column 't': times must be strictly increasing (" +
                               std::to_string(s.time) + " s after " + std::to_string(samples.back().time) + " s)");
    const Vec3 p(t.number(r, cp[0]), t.number(r, cp[1]), t.number(r, cp[2]));
    const Vec3 position = geodetic ? geodeticToLocal(*origin, frame, p.x(), p.y(), p.z()) : p;
    Quat q;
    if (quaternion) {
      q = Quat(t.number(r, ca[0]), t.number(r, ca[1]), t.number(r, ca[2]), t.number(r, ca[3]));
      if (std::abs(q.norm() - 1.0) > 1e-3)
        throw std::runtime_error(path + ": line " + std::to_string(t.lines[r]) + ": quaternion is not unit length (norm " +
                                 std::to_string(q.norm()) + ")");
    } else {
      q = quaternionFromRollPitchYaw({t.number(r, ca[0]), t.number(r, ca[1]), t.number(r, ca[2])});
    }
    s.pose = Pose(position, q);
    samples.push_back(s);
    if (has_std) {
      double v[3] = {0.0, 0.0, 0.0};
      for (int i = 0; i < 3; ++i) {
        if (cu[i] < 0) continue;
        v[i] = t.number(r, cu[i]);
        if (!(v[i] >= 0.0) || !std::isfinite(v[i]))
          throw std::runtime_error(path + ": line " + std::to_string(t.lines[r]) + ": column '" + std_names[i] +
                                   "': a standard deviation must be finite and >= 0, got " + std::to_string(v[i]));
      }
      uncertainty.push_back({v[0], v[1], v[2]});
    }
  }
  if (samples.empty()) throw std::runtime_error(path + ": no poses");
  return PoseRecord(std::move(samples));
}

std::vector<FrameEntry> readFrames(const std::string& path, const Dataset& d) {
  const CsvTable t = readCsv(path);
  const int ct = t.column("t"), cs = t.column("sensor"), ci = t.column("image");
  if (ct < 0 || cs < 0 || ci < 0) throw std::runtime_error(path + ": header must be t,sensor,image");
  std::set<std::string> ids;
  for (const auto& s : d.sensors) ids.insert(s.id);
  std::vector<FrameEntry> frames;
  std::map<std::string, std::pair<double, int>> last;  // per sensor: time and line of its previous frame
  for (size_t r = 0; r < t.rows.size(); ++r) {
    FrameEntry f{t.number(r, ct), t.rows[r][static_cast<size_t>(cs)], t.rows[r][static_cast<size_t>(ci)]};
    const std::string where = path + ": line " + std::to_string(t.lines[r]);
    if (!ids.count(f.sensor)) throw std::runtime_error(where + ": unknown sensor '" + f.sensor + "'");
    if (f.image.empty()) throw std::runtime_error(where + ": empty image path");
    // Each sensor's frames in time order: a repeated or backwards time is a logging or merge error.
    // Different sensors may share a time (sonars triggered together).
    if (const auto it = last.find(f.sensor); it != last.end() && !(f.time > it->second.first))
      throw std::runtime_error(where + ": column 't': frames of sensor '" + f.sensor + "' must have strictly increasing times (" +
                               std::to_string(f.time) + " s after " + std::to_string(it->second.first) + " s on line " +
                               std::to_string(it->second.second) + ")");
    last[f.sensor] = {f.time, t.lines[r]};
    frames.push_back(std::move(f));
  }
  return frames;
}

}  // namespace

Dataset readDataset(const std::string& directory) {
  Dataset d;
  d.directory = directory;
  const std::string yaml_path = directory + "/dataset.yaml";
  if (!fs::is_directory(directory)) throw std::runtime_error(directory + ": not a dataset directory");
  const YAML::Node y = loadYamlFile(yaml_path);
  requireKeys(y, {"format", "world_frame", "poses", "frames", "sensors", "origin", "description"}, yaml_path);
  const std::string format = readString(y, "format", yaml_path);
  if (format != kDatasetFormat)
    throw std::runtime_error(yaml_path + ": format: expected '" + std::string(kDatasetFormat) + "', got '" + format + "'");
  const std::string wf = readString(y, "world_frame", yaml_path, "ENU");
  if (wf == "ENU")
    d.world_frame = WorldFrame::kENU;
  else if (wf == "NED")
    d.world_frame = WorldFrame::kNED;
  else
    throw std::runtime_error(yaml_path + ": world_frame: expected ENU or NED, got '" + wf + "'");
  d.poses_file = readString(y, "poses", yaml_path, "poses.csv");
  d.frames_file = readString(y, "frames", yaml_path, "frames.csv");
  if (y["origin"].IsDefined()) {
    const std::string ctx = yaml_path + ": origin";
    requireKeys(y["origin"], {"lat_deg", "lon_deg", "alt_m"}, ctx);
    d.origin = GeodeticOrigin{readDouble(y["origin"], "lat_deg", ctx), readDouble(y["origin"], "lon_deg", ctx),
                              readDouble(y["origin"], "alt_m", ctx, 0.0)};
  }
  const YAML::Node sensors = y["sensors"];
  if (!sensors.IsSequence() || sensors.size() == 0) throw std::runtime_error(yaml_path + ": sensors: expected a non-empty list");
  std::set<std::string> ids;
  for (size_t i = 0; i < sensors.size(); ++i) {
    d.sensors.push_back(parseSonar(sensors[i], yaml_path + ": sensors[" + std::to_string(i) + "]"));
    if (!ids.insert(d.sensors.back().id).second)
      throw std::runtime_error(yaml_path + ": sensors[" + std::to_string(i) + "]: duplicate id '" + d.sensors.back().id + "'");
  }
  d.poses = readPoses(directory + "/" + d.poses_file, d.world_frame, d.origin, d.pose_uncertainty);
  d.frames = readFrames(directory + "/" + d.frames_file, d);
  return d;
}

void writeDatasetIndex(const Dataset& d) {
  fs::create_directories(d.directory);
  YAML::Emitter e;
  e << YAML::BeginMap;
  e << YAML::Key << "format" << YAML::Value << kDatasetFormat;
  e << YAML::Key << "world_frame" << YAML::Value << (d.world_frame == WorldFrame::kENU ? "ENU" : "NED");
  e << YAML::Key << "poses" << YAML::Value << d.poses_file;
  e << YAML::Key << "frames" << YAML::Value << d.frames_file;
  if (d.origin) {
    e << YAML::Key << "origin" << YAML::Value << YAML::Flow << YAML::BeginMap;
    e << YAML::Key << "lat_deg" << YAML::Value << d.origin->latitude_deg;
    e << YAML::Key << "lon_deg" << YAML::Value << d.origin->longitude_deg;
    e << YAML::Key << "alt_m" << YAML::Value << d.origin->altitude_m;
    e << YAML::EndMap;
  }
  e << YAML::Key << "sensors" << YAML::Value << YAML::BeginSeq;
  for (const auto& s : d.sensors) e << sonarToYaml(s);
  e << YAML::EndSeq << YAML::EndMap;
  writeFileAtomically(d.directory + "/dataset.yaml", [&](std::ostream& o) { o << e.c_str() << "\n"; });
  writeFileAtomically(d.directory + "/" + d.poses_file, [&](std::ostream& o) {
    const bool with_std = d.pose_uncertainty.size() == d.poses.samples().size() && !d.pose_uncertainty.empty();
    o << "t,x,y,z,qw,qx,qy,qz" << (with_std ? ",pos_std_m,yaw_std_rad,pitch_roll_std_rad" : "") << "\n" << std::setprecision(17);
    for (size_t i = 0; i < d.poses.samples().size(); ++i) {
      const TimedPose& p = d.poses.samples()[i];
      const Vec3& x = p.pose.position();
      const Quat& q = p.pose.rotation();
      o << p.time << ',' << x.x() << ',' << x.y() << ',' << x.z() << ',' << q.w() << ',' << q.x() << ',' << q.y() << ','
        << q.z();
      if (with_std) {
        const model::PoseUncertainty& u = d.pose_uncertainty[i];
        o << ',' << u.position << ',' << u.yaw << ',' << u.pitch_roll;
      }
      o << '\n';
    }
  });
  writeFileAtomically(d.directory + "/" + d.frames_file, [&](std::ostream& o) {
    o << "t,sensor,image\n" << std::setprecision(17);
    for (const auto& f : d.frames) o << f.time << ',' << f.sensor << ',' << f.image << '\n';
  });
}

}  // namespace sonarmap::io
