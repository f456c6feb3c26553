#include "sonarmap/io/didson_reader.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <stdexcept>

#include "sonarmap/io/png_image.h"
#include "sonarmap/io/detail/read_file.h"

namespace sonarmap::io {
namespace {
namespace fs = std::filesystem;

nlohmann::json parseJson(const std::string& text, const std::string& context) {
  try {
    return nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {
    throw std::runtime_error(context + ": invalid JSON: " + e.what());
  }
}

double number(const nlohmann::json& j, const char* key, const std::string& context) {
  if (!j.contains(key) || !j[key].is_number()) throw std::runtime_error(context + ": '" + key + "' missing or not a number");
  const double v = j[key].get<double>();
  if (!std::isfinite(v)) throw std::runtime_error(context + ": '" + key + "' is not finite");
  return v;
}

std::vector<double> readAzimuths(const nlohmann::json& j, const std::string& context) {
  std::vector<double> az;
  if (!j.contains("azimuths")) return az;
  if (!j["azimuths"].is_array()) throw std::runtime_error(context + ": 'azimuths' is not an array");
  for (const auto& v : j["azimuths"]) {
    if (!v.is_number()) throw std::runtime_error(context + ": 'azimuths' holds a non-number");
    az.push_back(v.get<double>());
  }
  return az;
}

// "<digits>.png" or "<digits>_raw.png" → digits (no std::regex: GCC 12 + sanitizers warns inside it)
bool frameStem(const fs::path& p, std::string& stem) {
  std::string name = p.filename().string();
  if (name.size() < 5 || name.compare(name.size() - 4, 4, ".png") != 0) return false;
  name.resize(name.size() - 4);
  if (name.size() > 4 && name.compare(name.size() - 4, 4, "_raw") == 0) name.resize(name.size() - 4);
  if (name.empty() || !std::all_of(name.begin(), name.end(), [](char ch) { return ch >= '0' && ch <= '9'; })) return false;
  stem = name;
  return true;
}

SonarDescription sensorFrom(const nlohmann::json& j, const std::string& context, const std::vector<double>& table,
                            const DidsonOptions& options) {
  const double fov = number(j, "fov", context);
  const double beams = number(j, "num_beams", context), bins = number(j, "num_bins", context);
  if (beams < 2 || beams > 4096 || beams != std::floor(beams)) throw std::runtime_error(context + ": 'num_beams' must be an integer in [2, 4096]");
  if (bins < 1 || bins > 65536 || bins != std::floor(bins)) throw std::runtime_error(context + ": 'num_bins' must be an integer in [1, 65536]");
  SonarDescription s = SonarDescription::Uniform(options.sensor_id, static_cast<int>(beams), fov, static_cast<int>(bins),
                                                 number(j, "min_range", context), number(j, "max_range", context),
                                                 options.elevation_aperture, 8);
  if (table.size() == static_cast<std::size_t>(s.beams)) s.bearings = table;
  try {
    s.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(context + ": " + e.what());
  }
  return s;
}

}  // namespace

bool isDidsonDirectory(const std::string& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return false;
  for (const auto& e : fs::directory_iterator(dir, ec)) {
    std::string stem;
    if (frameStem(e.path(), stem) && fs::exists(fs::path(dir) / (stem + ".json"), ec)) return true;
  }
  return false;
}

SonarDescription parseDidsonSensor(const std::string& json_text, const std::string& context, const DidsonOptions& options) {
  const nlohmann::json j = parseJson(json_text, context);
  return sensorFrom(j, context, readAzimuths(j, context), options);
}

DidsonReader::DidsonReader(const std::string& dir, DidsonOptions options) : options_(std::move(options)) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw std::runtime_error(dir + ": not a directory");
  for (const fs::path& sensor : {fs::path(dir) / "didson.json", fs::path(dir).parent_path() / "didson.json"}) {
    if (fs::exists(sensor, ec)) {
      azimuths_ = readAzimuths(parseJson(detail::readWholeFile(sensor.string()), sensor.string()), sensor.string());
      break;
    }
  }
  for (const auto& e : fs::directory_iterator(dir)) {
    std::string stem;
    if (!frameStem(e.path(), stem)) continue;
    const fs::path json = fs::path(dir) / (stem + ".json");
    if (!fs::exists(json, ec)) throw std::runtime_error(e.path().string() + ": no per-frame JSON " + json.string());
    double t_us = 0.0;
    try {
      t_us = std::stod(stem);
    } catch (const std::exception&) {
      throw std::runtime_error(e.path().string() + ": file name is not a time in microseconds");
    }
    frames_.push_back({e.path().string(), json.string(), t_us * 1e-6});
  }
  if (frames_.empty()) throw std::runtime_error(dir + ": no DIDSON frames (<time_us>.png + <time_us>.json)");
  std::sort(frames_.begin(), frames_.end(), [](const Entry& a, const Entry& b) { return a.time < b.time; });
}

bool DidsonReader::next(SonarFrame& frame) {
  if (next_ >= frames_.size()) return false;
  const Entry& e = frames_[next_];
  const nlohmann::json j = parseJson(detail::readWholeFile(e.json), e.json);
  frame = SonarFrame();
  frame.sonar = sensorFrom(j, e.json, azimuths_, options_);
  GreyPng png = readGreyPng(e.png);
  if (png.image.rows() != frame.sonar.range_bins || png.image.cols() != frame.sonar.beams)
    throw std::runtime_error(e.png + ": image is " + std::to_string(png.image.cols()) + " × " + std::to_string(png.image.rows()) +
                             " (beams × bins) but " + e.json + " says " + std::to_string(frame.sonar.beams) + " × " +
                             std::to_string(frame.sonar.range_bins));
  frame.sonar.intensity_bits = png.bit_depth == 16 ? 16 : 8;
  frame.image = std::move(png.image);
  frame.time = e.time;
  frame.index = next_;
  frame.source = e.png;
  if (j.contains("rx_gain") && j["rx_gain"].is_number()) frame.metadata["gain_db"] = j["rx_gain"].get<double>();
  if (j.contains("noise") && j["noise"].is_number()) frame.metadata["noise"] = j["noise"].get<double>();
  ++next_;
  return true;
}

}  // namespace sonarmap::io
