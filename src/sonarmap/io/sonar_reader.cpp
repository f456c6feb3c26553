#include "sonarmap/io/sonar_reader.h"

#include <bit>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "sonarmap/io/aris_reader.h"
#include "sonarmap/io/didson_reader.h"
#include "sonarmap/io/fan_image_reader.h"
#include "sonarmap/io/oculus_reader.h"

namespace sonarmap::io {

std::string toString(SonarFormat format) {
  switch (format) {
    case SonarFormat::kOculus: return "oculus";
    case SonarFormat::kAris: return "aris";
    case SonarFormat::kDidson: return "didson";
    case SonarFormat::kFan: return "fan";
    case SonarFormat::kUnknown: break;
  }
  return "unknown";
}

SonarFormat detectSonarFormat(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (isFanImageDirectory(path)) return SonarFormat::kFan;
  if (fs::path(path).filename() == "fan.yaml" && isFanImageDirectory(fs::path(path).parent_path().string())) return SonarFormat::kFan;
  if (fs::is_directory(path, ec)) return isDidsonDirectory(path) ? SonarFormat::kDidson : SonarFormat::kUnknown;
  if (fs::path(path).extension() == ".json" && isDidsonDirectory(fs::path(path).parent_path().string()))
    return SonarFormat::kDidson;
  std::ifstream in(path, std::ios::binary);
  if (!in) return SonarFormat::kUnknown;
  unsigned char b[4] = {0, 0, 0, 0};
  in.read(reinterpret_cast<char*>(b), 4);
  if (in.gcount() < 2) return SonarFormat::kUnknown;
  if ((b[0] | (b[1] << 8)) == kOculusId) return SonarFormat::kOculus;
  if (in.gcount() == 4) {
    const std::uint32_t sig = static_cast<std::uint32_t>(b[0]) | (static_cast<std::uint32_t>(b[1]) << 8) |
                              (static_cast<std::uint32_t>(b[2]) << 16) | (static_cast<std::uint32_t>(b[3]) << 24);
    if (sig == kArisSignature) return SonarFormat::kAris;
  }
  return SonarFormat::kUnknown;
}

std::unique_ptr<SonarReader> openSonarReader(const std::string& path) {
  switch (detectSonarFormat(path)) {
    case SonarFormat::kOculus: return std::make_unique<OculusReader>(path);
    case SonarFormat::kAris: return std::make_unique<ArisReader>(path);
    case SonarFormat::kDidson: {
      namespace fs = std::filesystem;
      std::error_code ec;
      return std::make_unique<DidsonReader>(fs::is_directory(path, ec) ? path : fs::path(path).parent_path().string());
    }
    case SonarFormat::kFan: {
      namespace fs = std::filesystem;
      std::error_code ec;
      return std::make_unique<FanImageReader>(fs::is_directory(path, ec) ? path : fs::path(path).parent_path().string());
    }
    case SonarFormat::kUnknown: break;
  }
  throw std::runtime_error(path + ": unknown sonar format (expected an Oculus .raw stream starting with 0x4f53, an "
                                  "ARIS .aris file with signature DDF_05, a DIDSON PNG+JSON directory, or a directory of Cartesian fan images "
                                  "with a fan.yaml)");
}

namespace detail {

std::string hex(unsigned value) {
  char b[16];
  std::snprintf(b, sizeof b, "0x%04x", value);
  return b;
}

void failAt(const std::string& source, std::uint64_t offset, const std::string& why) {
  throw std::runtime_error(source + "@" + std::to_string(offset) + ": " + why);
}

void ByteView::fail(std::size_t offset, const std::string& why) const { failAt(source_, base_ + offset, why); }

void ByteView::require(std::size_t offset, std::size_t n, const std::string& what) const {
  if (offset > data_.size() || n > data_.size() - offset)
    fail(offset, "truncated: " + what + " needs " + std::to_string(n) + " bytes, only " +
                     std::to_string(offset > data_.size() ? 0 : data_.size() - offset) + " left");
}

std::uint8_t ByteView::u8(std::size_t offset, const std::string& what) const {
  require(offset, 1, what);
  return data_[offset];
}

std::uint16_t ByteView::u16(std::size_t offset, const std::string& what) const {
  require(offset, 2, what);
  return static_cast<std::uint16_t>(data_[offset] | (data_[offset + 1] << 8));
}

std::int16_t ByteView::i16(std::size_t offset, const std::string& what) const {
  return static_cast<std::int16_t>(u16(offset, what));
}

std::uint32_t ByteView::u32(std::size_t offset, const std::string& what) const {
  require(offset, 4, what);
  std::uint32_t v = 0;
  for (int i = 3; i >= 0; --i) v = (v << 8) | data_[offset + static_cast<std::size_t>(i)];
  return v;
}

std::int32_t ByteView::i32(std::size_t offset, const std::string& what) const {
  return static_cast<std::int32_t>(u32(offset, what));
}

std::uint64_t ByteView::u64(std::size_t offset, const std::string& what) const {
  require(offset, 8, what);
  std::uint64_t v = 0;
  for (int i = 7; i >= 0; --i) v = (v << 8) | data_[offset + static_cast<std::size_t>(i)];
  return v;
}

float ByteView::f32(std::size_t offset, const std::string& what) const { return std::bit_cast<float>(u32(offset, what)); }
double ByteView::f64(std::size_t offset, const std::string& what) const { return std::bit_cast<double>(u64(offset, what)); }

}  // namespace detail
}  // namespace sonarmap::io
