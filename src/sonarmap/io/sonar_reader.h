#pragma once
// A common interface for sonar recordings in any format: a reader yields SonarFrames, each a polar
// image in sonarmap's layout (rows = range bins, row 0 nearest; columns = beams, column 0 = most
// negative azimuth = towards −y, i.e. the right-most beam seen from behind the sonar) together with
// the sonar description that holds for that frame (range window and bearing table may change from
// frame to frame in real recordings) and the frame's acquisition metadata.
//
// Plugging in ROS later (not built here, sonarmap has no ROS dependency):
//   * marine_acoustic_msgs/ProjectedSonarImage: one message → one SonarFrame. `ranges` gives the
//     bin centres (range_min = ranges[0] − Δr/2, range_max = ranges.back() + Δr/2 for uniform bins),
//     `beam_directions` are unit vectors in the sonar frame; azimuth = atan2(y, x) after converting
//     the message's frame convention to sonarmap's x forward / y left / z up, and columns are sorted
//     by that azimuth; `image.beam_count`, `image.dtype` and `image.data` (row-major by range)
//     give the PolarImage; `ping_info.frequency`, `sound_speed` go to `metadata`. A RosBagReader
//     would derive from SonarReader, hold the bag cursor and convert in next().
//   * sensor_msgs/Image of an already-polar image: the image gives PolarImage as is; the sonar
//     description comes from a sidecar YAML (io::loadSonarFile), exactly like the DIDSON reader.
//     Cartesian fan images go through image/fan_resample.h first.
// A live driver (e.g. an Oculus UDP/TCP client) fits the same interface: next() blocks for a ping.
#include <cstddef>
#include <cstdint>
#include <map>
#include <memory>
#include <span>
#include <string>

#include "sonarmap/geometry/sonar.h"
#include "sonarmap/image/polar_image.h"

namespace sonarmap::io {

struct SonarFrame {
  double time = 0.0;        // s; the clock is format-specific (documented by each reader, docs/formats.md)
  std::uint64_t index = 0;  // 0-based position of the frame in its source
  SonarDescription sonar;   // description valid for this frame (image is sonar.range_bins × sonar.beams)
  PolarImage image;         // raw intensities (8- or 16-bit values as float)
  // Numeric acquisition metadata. Keys used by the readers (absent when the format lacks them):
  //   frequency_hz, gain_percent, gain_db, sound_speed_mps, range_resolution_m, ping_id,
  //   temperature_c, pressure_bar, salinity_ppt, ... (see docs/formats.md for each reader)
  std::map<std::string, double> metadata;
  std::string source;  // where the frame came from, e.g. "file.raw@364032" (for messages)
};

class SonarReader {
 public:
  virtual ~SonarReader() = default;
  // Fills `frame` with the next frame; false at the end of the source. A malformed source throws
  // std::runtime_error naming the file and byte offset; it never reads past its buffer.
  virtual bool next(SonarFrame& frame) = 0;
  // "oculus", "aris", "didson", ...
  virtual std::string format() const = 0;
};

enum class SonarFormat { kUnknown, kOculus, kAris, kDidson, kFan };
std::string toString(SonarFormat format);

// By content: Oculus streams start with the 0x4f53 header id, ARIS files with the DDF_05 signature
// 0x05464444; a directory with a fan.yaml (or that fan.yaml itself) is a folder of Cartesian fan
// images (io/fan_image_reader.h); another directory (or a didson.json / per-frame JSON file inside
// one) is a DIDSON PNG+JSON folder. Returns kUnknown if nothing matches.
SonarFormat detectSonarFormat(const std::string& path);
// Opens the right reader; throws std::runtime_error naming the file if the format is unknown.
std::unique_ptr<SonarReader> openSonarReader(const std::string& path);

namespace detail {

// Little-endian, bounds-checked reads from a byte buffer. Errors name the source, the absolute
// byte offset (base + offset) and the field being read.
class ByteView {
 public:
  ByteView(std::span<const std::uint8_t> data, std::string source, std::uint64_t base_offset = 0)
      : data_(data), source_(std::move(source)), base_(base_offset) {}

  std::size_t size() const { return data_.size(); }
  std::span<const std::uint8_t> bytes() const { return data_; }
  // Throws unless [offset, offset + n) lies inside the buffer.
  void require(std::size_t offset, std::size_t n, const std::string& what) const;
  std::uint8_t u8(std::size_t offset, const std::string& what) const;
  std::uint16_t u16(std::size_t offset, const std::string& what) const;
  std::int16_t i16(std::size_t offset, const std::string& what) const;
  std::uint32_t u32(std::size_t offset, const std::string& what) const;
  std::int32_t i32(std::size_t offset, const std::string& what) const;
  std::uint64_t u64(std::size_t offset, const std::string& what) const;
  float f32(std::size_t offset, const std::string& what) const;
  double f64(std::size_t offset, const std::string& what) const;

  [[noreturn]] void fail(std::size_t offset, const std::string& why) const;
  const std::string& source() const { return source_; }
  std::uint64_t base() const { return base_; }

 private:
  std::span<const std::uint8_t> data_;
  std::string source_;
  std::uint64_t base_;
};

// "0x4f53"
std::string hex(unsigned value);
// "file@offset: why"
[[noreturn]] void failAt(const std::string& source, std::uint64_t offset, const std::string& why);

}  // namespace detail
}  // namespace sonarmap::io
