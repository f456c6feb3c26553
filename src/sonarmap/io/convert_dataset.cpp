#include "sonarmap/io/convert_dataset.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "sonarmap/io/atomic_file.h"
#include "sonarmap/io/png_image.h"
#include "sonarmap/io/detail/sonar_yaml_node.h"

namespace sonarmap::io {
namespace {
namespace fs = std::filesystem;

bool sameSonar(const SonarDescription& a, const SonarDescription& b) {
  return a.beams == b.beams && a.range_bins == b.range_bins && a.range_min == b.range_min && a.range_max == b.range_max &&
         a.bearings == b.bearings && a.elevation_aperture == b.elevation_aperture && a.intensity_bits == b.intensity_bits;
}

std::string fmt(double v) {
  char b[40];
  std::snprintf(b, sizeof b, "%.9f", v);
  return b;
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::stringstream ss(line);
  std::string cell;
  while (std::getline(ss, cell, ',')) {
    while (!cell.empty() && (cell.back() == '\r' || cell.back() == ' ')) cell.pop_back();
    while (!cell.empty() && cell.front() == ' ') cell.erase(cell.begin());
    out.push_back(cell);
  }
  return out;
}

// Validates a poses file; returns its text and the time span.
std::string checkPoses(const std::string& path, double& t0, double& t1) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error(path + ": cannot open poses file");
  std::string line, text;
  if (!std::getline(in, line)) throw std::runtime_error(path + ": empty poses file");
  const auto header = splitCsv(line);
  const std::vector<std::string> quat = {"t", "x", "y", "z", "qw", "qx", "qy", "qz"};
  const std::vector<std::string> rpy = {"t", "x", "y", "z", "roll", "pitch", "yaw"};
  // Either attitude form, optionally followed by the std columns of docs/formats.md (each once).
  const auto& base = header.size() >= quat.size() && std::equal(quat.begin(), quat.end(), header.begin()) ? quat : rpy;
  bool ok = header.size() >= base.size() && std::equal(base.begin(), base.end(), header.begin());
  for (std::size_t i = base.size(); ok && i < header.size(); ++i)
    ok = (header[i] == "pos_std_m" || header[i] == "yaw_std_rad" || header[i] == "pitch_roll_std_rad") &&
         std::find(header.begin() + static_cast<std::ptrdiff_t>(base.size()), header.begin() + static_cast<std::ptrdiff_t>(i), header[i]) ==
             header.begin() + static_cast<std::ptrdiff_t>(i);
  if (!ok)
    throw std::runtime_error(path + ":1: header must be 't,x,y,z,qw,qx,qy,qz' or 't,x,y,z,roll,pitch,yaw', optionally followed by "
                             "pos_std_m, yaw_std_rad, pitch_roll_std_rad; got '" + line + "'");
  text = line + "\n";
  std::size_t n = 0, lineno = 1;
  double last = -INFINITY;
  while (std::getline(in, line)) {
    ++lineno;
    if (line.empty() || line == "\r") continue;
    const auto cells = splitCsv(line);
    if (cells.size() != header.size())
      throw std::runtime_error(path + ":" + std::to_string(lineno) + ": expected " + std::to_string(header.size()) + " columns");
    double t = 0.0;
    for (std::size_t col = 0; col < cells.size(); ++col) {
      const std::string& c = cells[col];
      std::size_t used = 0;
      double d = 0;
      try {
        d = std::stod(c, &used);
      } catch (const std::exception&) {
        used = 0;
      }
      if (used != c.size() || c.empty() || !std::isfinite(d))
        throw std::runtime_error(path + ":" + std::to_string(lineno) + ": '" + c + "' is not a finite number");
      if (col == 0) t = d;
    }
    if (!(t > last)) throw std::runtime_error(path + ":" + std::to_string(lineno) + ": times must increase strictly");
    if (n == 0) t0 = t;
    last = t1 = t;
    ++n;
    text += line + "\n";
  }
  if (n < 1) throw std::runtime_error(path + ": no pose rows");
  return text;
}

}  // namespace

ConvertResult convertToDataset(SonarReader& reader, const std::string& out_dir, const ConvertOptions& options) {
  const fs::path dir(out_dir);
  if (fs::exists(dir / "dataset.yaml") && !options.overwrite)
    throw std::runtime_error(out_dir + ": already holds a dataset.yaml (use --overwrite to replace it)");
  fs::create_directories(dir / "images");

  ConvertResult result;
  std::vector<SonarDescription> sensors;
  std::string frames_csv = "t,sensor,image\n";
  SonarFrame f;
  double last_t = -INFINITY;
  while ((options.max_frames == 0 || result.frames < options.max_frames) && reader.next(f)) {
    if (!(f.time > last_t))
      throw std::runtime_error(f.source + ": frame time " + fmt(f.time) + " s does not increase (previous " + fmt(last_t) +
                               " s); the dataset format needs strictly increasing times");
    last_t = f.time;
    std::size_t k = 0;
    while (k < sensors.size() && !sameSonar(sensors[k], f.sonar)) ++k;
    if (k == sensors.size()) {
      SonarDescription s = f.sonar;
      const std::string base = options.sensor_id.empty() ? s.id : options.sensor_id;
      s.id = k == 0 ? base : base + "_" + std::to_string(k + 1);
      sensors.push_back(s);
      result.sensor_ids.push_back(s.id);
    }
    char name[32];
    std::snprintf(name, sizeof name, "images/%06zu.png", result.frames);
    writeGreyPng((dir / name).string(), f.image, f.sonar.intensity_bits);
    frames_csv += fmt(f.time) + "," + sensors[k].id + "," + name + "\n";
    if (result.frames == 0) result.t_first = f.time;
    result.t_last = f.time;
    ++result.frames;
  }
  if (result.frames == 0) throw std::runtime_error(out_dir + ": the input holds no frames");

  std::string poses_text;
  if (!options.poses_path.empty()) {
    double p0 = 0, p1 = 0;
    poses_text = checkPoses(options.poses_path, p0, p1);
    if (result.t_first < p0 || result.t_last > p1)
      throw std::runtime_error(options.poses_path + ": the pose record covers [" + fmt(p0) + ", " + fmt(p1) + "] s but the frames span [" +
                               fmt(result.t_first) + ", " + fmt(result.t_last) + "] s");
  } else {
    result.static_pose = true;
    poses_text = "t,x,y,z,qw,qx,qy,qz\n" + fmt(result.t_first - 1.0) + ",0,0,0,1,0,0,0\n" + fmt(result.t_last + 1.0) + ",0,0,0,1,0,0,0\n";
  }

  YAML::Node root;
  root["format"] = "sonarmap-dataset/1";
  root["world_frame"] = "ENU";
  root["poses"] = "poses.csv";
  root["frames"] = "frames.csv";
  for (const auto& s : sensors) root["sensors"].push_back(sonarToYaml(s));
  YAML::Emitter emitter;
  emitter << root;
  std::string header = "# Written by `sonarmap convert` (" + reader.format() + " input, " + std::to_string(result.frames) + " frames).\n";
  if (result.static_pose)
    header += "# poses.csv: the input has no navigation and no --poses file was given, so a STATIC IDENTITY\n"
              "# pose covering all frame times was written. Maps built from it assume a motionless sonar.\n";
  else
    header += "# poses.csv: copied from " + options.poses_path + "\n";
  header += "# Sensor mounting is the identity (unknown to the recording): set it before mapping.\n";
  writeFileAtomically((dir / "frames.csv").string(), [&](std::ostream& o) { o << frames_csv; });
  writeFileAtomically((dir / "poses.csv").string(), [&](std::ostream& o) { o << poses_text; });
  writeFileAtomically((dir / "dataset.yaml").string(), [&](std::ostream& o) { o << header << emitter.c_str() << "\n"; });
  return result;
}

}  // namespace sonarmap::io
