#include "sonarmap/io/fan_image_reader.h"

#include <cmath>
#include <filesystem>

#include "sonarmap/io/csv.h"
#include "sonarmap/io/detail/sonar_yaml_node.h"
#include "sonarmap/io/detail/yaml_fields.h"
#include "sonarmap/io/png_image.h"

namespace sonarmap::io {
namespace {
namespace fs = std::filesystem;
constexpr const char* kFormat = "sonarmap-fan-images/1";
}  // namespace

bool isFanImageDirectory(const std::string& dir) {
  std::error_code ec;
  return fs::is_directory(dir, ec) && fs::is_regular_file(fs::path(dir) / "fan.yaml", ec);
}

FanImageReader::FanImageReader(const std::string& dir) : yaml_path_((fs::path(dir) / "fan.yaml").string()) {
  const YAML::Node root = loadYamlFile(yaml_path_);
  requireKeys(root, {"format", "sensor", "fan", "frames"}, yaml_path_);
  const std::string format = readString(root, "format", yaml_path_);
  if (format != kFormat)
    throw YamlError(withLine(root["format"], yaml_path_ + ": format") + ": '" + format + "', expected '" + kFormat + "'");
  if (!root["sensor"]) throw YamlError(yaml_path_ + ": sensor: missing (a dataset.yaml sensor entry)");
  sonar_ = parseSonar(root["sensor"], yaml_path_ + ": sensor");

  const YAML::Node fan = root["fan"];
  const std::string fan_ctx = yaml_path_ + ": fan";
  if (!fan) throw YamlError(fan_ctx + ": missing (metres_per_pixel, and apex_row with apex_col or neither)");
  requireKeys(fan, {"metres_per_pixel", "apex_row", "apex_col"}, fan_ctx);
  metres_per_pixel_ = readDouble(fan, "metres_per_pixel", fan_ctx);
  if (!(metres_per_pixel_ > 0.0) || !std::isfinite(metres_per_pixel_))
    throw YamlError(withLine(fan["metres_per_pixel"], fan_ctx + ".metres_per_pixel") + ": must be positive and finite");
  if (static_cast<bool>(fan["apex_row"]) != static_cast<bool>(fan["apex_col"]))
    throw YamlError(withLine(fan, fan_ctx) + ": give apex_row and apex_col together, or neither (the enclosing image)");
  has_apex_ = static_cast<bool>(fan["apex_row"]);
  if (has_apex_) {
    geometry_.apex_row = readDouble(fan, "apex_row", fan_ctx);
    geometry_.apex_col = readDouble(fan, "apex_col", fan_ctx);
    geometry_.metres_per_pixel = metres_per_pixel_;
  } else {
    geometry_ = FanGeometry::enclosing(sonar_, metres_per_pixel_);  // once: it depends on no frame
  }

  frames_path_ = (fs::path(dir) / readString(root, "frames", yaml_path_, "frames.csv")).string();
  const CsvTable table = readCsv(frames_path_);
  const int t_col = table.column("t"), image_col = table.column("image");
  if (t_col < 0 || image_col < 0) throw std::runtime_error(frames_path_ + ": needs columns t and image");
  for (std::size_t i = 0; i < table.rows.size(); ++i) {
    const std::string& name = table.rows[i][static_cast<std::size_t>(image_col)];
    if (name.empty()) throw std::runtime_error(frames_path_ + ":" + std::to_string(table.lines[i]) + ": image is empty");
    frames_.push_back({table.number(i, t_col), (fs::path(dir) / name).string(), table.lines[i]});
  }
  if (frames_.empty()) throw std::runtime_error(frames_path_ + ": no frames");
}

FanGeometry FanImageReader::geometryFor(int rows, int cols, const std::string& png) const {
  FanGeometry g = geometry_;
  if (has_apex_) {
    g.rows = rows, g.cols = cols;
  } else if (g.rows != rows || g.cols != cols) {
    throw std::runtime_error(png + ": " + std::to_string(cols) + " × " + std::to_string(rows) +
                             " pixels, but the fan of the sensor at fan.metres_per_pixel " + std::to_string(metres_per_pixel_) +
                             " m needs exactly " + std::to_string(g.cols) + " × " + std::to_string(g.rows) + " (" +
                             yaml_path_ + ": give fan.apex_row and fan.apex_col for another framing)");
  }
  try {
    g.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(yaml_path_ + ": fan: " + e.what());
  }
  return g;
}

bool FanImageReader::next(SonarFrame& frame) {
  if (next_ >= frames_.size()) return false;
  const Entry& e = frames_[next_];
  const GreyPng png = [&] {
    try {
      return readGreyPng(e.png);
    } catch (const std::runtime_error& err) {
      throw std::runtime_error(frames_path_ + ":" + std::to_string(e.line) + ": " + err.what());
    }
  }();
  requireSensorBitDepth(png, e.png, sonar_);
  const FanGeometry g = geometryFor(png.image.rows(), png.image.cols(), e.png);
  frame = SonarFrame{};
  frame.time = e.time;
  frame.index = next_;
  frame.sonar = sonar_;
  frame.image = fanToPolar(png.image, g, sonar_, 0.0f);
  frame.source = e.png;
  ++next_;
  return true;
}

}  // namespace sonarmap::io
