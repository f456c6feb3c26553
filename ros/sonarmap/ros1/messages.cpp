#include "sonarmap/ros1/messages.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <numeric>
#include <stdexcept>

namespace sonarmap::ros1 {
namespace {

std::string sizeText(std::size_t rows, std::size_t cols) { return std::to_string(rows) + " × " + std::to_string(cols); }

// Reads the little- or big-endian unsigned integer of `bytes` bytes at p.
std::uint64_t readUnsigned(const std::uint8_t* p, std::size_t bytes, bool big_endian) {
  std::uint64_t v = 0;
  for (std::size_t i = 0; i < bytes; ++i) {
    const std::size_t k = big_endian ? i : bytes - 1 - i;
    v = (v << 8) | p[k];
  }
  return v;
}

template <typename Float>
Float readFloat(const std::uint8_t* p, bool big_endian) {
  std::uint8_t b[sizeof(Float)];
  for (std::size_t i = 0; i < sizeof(Float); ++i) b[i] = big_endian ? p[sizeof(Float) - 1 - i] : p[i];
  Float f;
  std::memcpy(&f, b, sizeof f);
  return f;
}

void requireFinite(double v, const char* field) {
  if (!std::isfinite(v)) throw std::invalid_argument(std::string(field) + " is not finite");
}

Pose checkedPose(double x, double y, double z, double qw, double qx, double qy, double qz, const char* what) {
  for (double v : {x, y, z, qw, qx, qy, qz}) requireFinite(v, what);
  const double norm = std::sqrt(qw * qw + qx * qx + qy * qy + qz * qz);
  if (std::abs(norm - 1.0) > 1e-3)
    throw std::invalid_argument(std::string(what) + ": quaternion norm " + std::to_string(norm) + " is not 1 (± 1e-3)");
  return Pose(Vec3(x, y, z), Quat(qw, qx, qy, qz));
}

}  // namespace

::ros::Time toRosTime(double seconds) {
  if (!std::isfinite(seconds) || seconds < 0.0)
    throw std::invalid_argument("time " + std::to_string(seconds) + " s cannot be a ROS time (must be finite and ≥ 0)");
  ::ros::Time t;
  t.fromSec(seconds);
  return t;
}

PolarImage polarImageFromMsg(const sensor_msgs::Image& msg, const SonarDescription& sonar) {
  if (static_cast<int>(msg.height) != sonar.range_bins || static_cast<int>(msg.width) != sonar.beams)
    throw std::invalid_argument("image is " + sizeText(msg.height, msg.width) + " (height × width) but sensor '" + sonar.id +
                                "' has " + sizeText(static_cast<std::size_t>(sonar.range_bins), static_cast<std::size_t>(sonar.beams)) +
                                " (range bins × beams)");
  std::size_t bytes = 0;
  bool is_float = false;
  if (msg.encoding == "mono8" || msg.encoding == "8UC1") bytes = 1;
  else if (msg.encoding == "mono16" || msg.encoding == "16UC1") bytes = 2;
  else if (msg.encoding == "32FC1") bytes = 4, is_float = true;
  else throw std::invalid_argument("image encoding '" + msg.encoding + "' is not supported (mono8, 8UC1, mono16, 16UC1, 32FC1)");
  if (msg.step < msg.width * bytes)
    throw std::invalid_argument("image step " + std::to_string(msg.step) + " is smaller than width × " + std::to_string(bytes) + " bytes");
  if (msg.data.size() < static_cast<std::size_t>(msg.step) * msg.height)
    throw std::invalid_argument("image data holds " + std::to_string(msg.data.size()) + " bytes, step × height needs " +
                                std::to_string(static_cast<std::size_t>(msg.step) * msg.height));
  PolarImage image(sonar.range_bins, sonar.beams);
  const bool big = msg.is_bigendian != 0;
  for (int r = 0; r < image.rows(); ++r) {
    const std::uint8_t* row = msg.data.data() + static_cast<std::size_t>(r) * msg.step;
    float* out = image.rowData(r);
    for (int c = 0; c < image.cols(); ++c) {
      const std::uint8_t* p = row + static_cast<std::size_t>(c) * bytes;
      out[c] = is_float ? readFloat<float>(p, big) : static_cast<float>(readUnsigned(p, bytes, big));
    }
  }
  return image;
}

sensor_msgs::Image polarImageToMsg(const PolarImage& image, int intensity_bits) {
  sensor_msgs::Image msg;
  const std::size_t bytes = intensity_bits <= 8 ? 1 : 2;
  const float max_value = bytes == 1 ? 255.0f : 65535.0f;
  msg.height = static_cast<std::uint32_t>(image.rows());
  msg.width = static_cast<std::uint32_t>(image.cols());
  msg.encoding = bytes == 1 ? "mono8" : "mono16";
  msg.is_bigendian = 0;
  msg.step = static_cast<std::uint32_t>(static_cast<std::size_t>(image.cols()) * bytes);
  msg.data.resize(static_cast<std::size_t>(msg.step) * msg.height);
  std::size_t k = 0;
  for (float v : image.data()) {
    const auto q = static_cast<std::uint32_t>(std::lround(std::clamp(v, 0.0f, max_value)));
    msg.data[k++] = static_cast<std::uint8_t>(q & 0xff);
    if (bytes == 2) msg.data[k++] = static_cast<std::uint8_t>(q >> 8);
  }
  return msg;
}

ProjectedFrame projectedSonarImageFromMsg(const marine_acoustic_msgs::ProjectedSonarImage& msg, const SonarDescription& base) {
  using Data = marine_acoustic_msgs::SonarImageData;
  const std::size_t beams = msg.beam_directions.size();
  const std::size_t bins = msg.ranges.size();
  if (beams == 0 || bins < 2) throw std::invalid_argument("ProjectedSonarImage needs ≥ 1 beam_directions and ≥ 2 ranges");
  if (msg.image.beam_count != beams)
    throw std::invalid_argument("image.beam_count " + std::to_string(msg.image.beam_count) + " differs from " +
                                std::to_string(beams) + " beam_directions");
  std::size_t bytes = 0;
  bool is_float = false, is_signed = false;
  switch (msg.image.dtype) {
    case Data::DTYPE_UINT8: bytes = 1; break;
    case Data::DTYPE_INT8: bytes = 1, is_signed = true; break;
    case Data::DTYPE_UINT16: bytes = 2; break;
    case Data::DTYPE_INT16: bytes = 2, is_signed = true; break;
    case Data::DTYPE_UINT32: bytes = 4; break;
    case Data::DTYPE_INT32: bytes = 4, is_signed = true; break;
    case Data::DTYPE_FLOAT32: bytes = 4, is_float = true; break;
    case Data::DTYPE_FLOAT64: bytes = 8, is_float = true; break;
    default: throw std::invalid_argument("image.dtype " + std::to_string(msg.image.dtype) + " is not supported");
  }
  if (msg.image.data.size() != beams * bins * bytes)
    throw std::invalid_argument("image.data holds " + std::to_string(msg.image.data.size()) + " bytes, " + std::to_string(bins) +
                                " ranges × " + std::to_string(beams) + " beams × " + std::to_string(bytes) + " needs " +
                                std::to_string(beams * bins * bytes));
  // Range bins: uniformly spaced centres.
  const double dr = (static_cast<double>(msg.ranges.back()) - msg.ranges.front()) / static_cast<double>(bins - 1);
  if (!(dr > 0.0)) throw std::invalid_argument("ranges must increase");
  for (std::size_t i = 0; i < bins; ++i) {
    const double expected = msg.ranges.front() + dr * static_cast<double>(i);
    if (std::abs(msg.ranges[i] - expected) > 1e-3 * dr + 1e-6)
      throw std::invalid_argument("ranges[" + std::to_string(i) + "] = " + std::to_string(msg.ranges[i]) +
                                  ": range bins must be uniformly spaced");
  }
  // Beams: azimuth in sonarmap's frame, sorted.
  std::vector<double> azimuth(beams);
  for (std::size_t b = 0; b < beams; ++b) {
    const auto& d = msg.beam_directions[b];
    requireFinite(d.x, "beam_directions.x");
    requireFinite(d.y, "beam_directions.y");
    azimuth[b] = std::atan2(-d.y, d.x);
  }
  std::vector<std::size_t> order(beams);
  std::iota(order.begin(), order.end(), std::size_t{0});
  std::stable_sort(order.begin(), order.end(), [&](std::size_t a, std::size_t b) { return azimuth[a] < azimuth[b]; });

  ProjectedFrame out;
  SonarDescription& s = out.sonar;
  s = base;
  s.beams = static_cast<int>(beams);
  s.range_bins = static_cast<int>(bins);
  s.range_min = msg.ranges.front() - 0.5 * dr;
  s.range_max = msg.ranges.back() + 0.5 * dr;
  s.bearings.resize(beams);
  for (std::size_t b = 0; b < beams; ++b) s.bearings[b] = azimuth[order[b]];
  if (!msg.ping_info.tx_beamwidths.empty()) s.elevation_aperture = msg.ping_info.tx_beamwidths.front();
  if (!is_float && bytes <= 2) s.intensity_bits = static_cast<int>(8 * bytes);
  s.validate();

  out.image = PolarImage(s.range_bins, s.beams);
  const bool big = msg.image.is_bigendian;
  const std::uint8_t* data = msg.image.data.data();
  for (std::size_t r = 0; r < bins; ++r) {
    float* row = out.image.rowData(static_cast<int>(r));
    for (std::size_t c = 0; c < beams; ++c) {
      const std::uint8_t* p = data + (r * beams + order[c]) * bytes;
      double v = 0;
      if (is_float) v = bytes == 4 ? readFloat<float>(p, big) : readFloat<double>(p, big);
      else {
        const std::uint64_t u = readUnsigned(p, bytes, big);
        v = is_signed ? static_cast<double>(static_cast<std::int64_t>(u << (64 - 8 * bytes)) >> (64 - 8 * bytes)) : static_cast<double>(u);
      }
      row[c] = static_cast<float>(v);
    }
  }
  return out;
}

marine_acoustic_msgs::ProjectedSonarImage projectedSonarImageToMsg(const SonarDescription& sonar, const PolarImage& image) {
  marine_acoustic_msgs::ProjectedSonarImage msg;
  msg.beam_directions.resize(static_cast<std::size_t>(sonar.beams));
  for (int b = 0; b < sonar.beams; ++b) {
    const double a = sonar.bearings[static_cast<std::size_t>(b)];
    msg.beam_directions[static_cast<std::size_t>(b)].x = std::cos(a);
    msg.beam_directions[static_cast<std::size_t>(b)].y = -std::sin(a);
    msg.beam_directions[static_cast<std::size_t>(b)].z = 0.0;
  }
  msg.ranges.resize(static_cast<std::size_t>(sonar.range_bins));
  for (int i = 0; i < sonar.range_bins; ++i) msg.ranges[static_cast<std::size_t>(i)] = static_cast<float>(sonar.binCentre(i));
  msg.ping_info.tx_beamwidths = {static_cast<float>(sonar.elevation_aperture)};
  const sensor_msgs::Image raw = polarImageToMsg(image, sonar.intensity_bits);
  msg.image.is_bigendian = false;
  msg.image.dtype = sonar.intensity_bits <= 8 ? marine_acoustic_msgs::SonarImageData::DTYPE_UINT8
                                              : marine_acoustic_msgs::SonarImageData::DTYPE_UINT16;
  msg.image.beam_count = static_cast<std::uint32_t>(sonar.beams);
  msg.image.data = raw.data;
  return msg;
}

Pose poseFromMsg(const geometry_msgs::Pose& m) {
  return checkedPose(m.position.x, m.position.y, m.position.z, m.orientation.w, m.orientation.x, m.orientation.y,
                     m.orientation.z, "pose");
}

Pose poseFromMsg(const geometry_msgs::Transform& m) {
  return checkedPose(m.translation.x, m.translation.y, m.translation.z, m.rotation.w, m.rotation.x, m.rotation.y,
                     m.rotation.z, "transform");
}

geometry_msgs::Pose poseToMsg(const Pose& pose) {
  geometry_msgs::Pose m;
  m.position.x = pose.position().x();
  m.position.y = pose.position().y();
  m.position.z = pose.position().z();
  m.orientation.w = pose.rotation().w();
  m.orientation.x = pose.rotation().x();
  m.orientation.y = pose.rotation().y();
  m.orientation.z = pose.rotation().z();
  return m;
}

geometry_msgs::Transform transformToMsg(const Pose& pose) {
  geometry_msgs::Transform t;
  const geometry_msgs::Pose p = poseToMsg(pose);
  t.translation.x = p.position.x;
  t.translation.y = p.position.y;
  t.translation.z = p.position.z;
  t.rotation = p.orientation;
  return t;
}

std::string normalizeFrameId(const std::string& frame) {
  std::size_t i = 0;
  while (i < frame.size() && frame[i] == '/') ++i;
  return frame.substr(i);
}

}  // namespace sonarmap::ros1
