#include "sonarmap/io/oculus_reader.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "sonarmap/io/detail/read_file.h"

namespace sonarmap::io {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr std::size_t kHeaderSize = 16;
constexpr std::size_t kPingHeaderV1 = 122;
constexpr std::size_t kPingHeaderV2 = 202;
// A single ping of the largest Oculus configuration is a few MB; anything beyond this is corrupt.
constexpr std::uint32_t kMaxPayload = 64u << 20;

void requireFinite(const detail::ByteView& v, std::size_t offset, double value, const char* field) {
  if (!std::isfinite(value)) v.fail(offset, std::string(field) + " is not a finite number");
}

}  // namespace

OculusPing parseOculusPing(const detail::ByteView& v) {
  OculusPing p;
  v.require(0, kHeaderSize, "OculusMessageHeader");
  const std::uint16_t id = v.u16(0, "oculusId");
  if (id != kOculusId) v.fail(0, "oculusId is " + detail::hex(id) + ", expected 0x4f53 (not an Oculus message, or the stream lost sync)");
  p.src_device_id = v.u16(2, "srcDeviceId");
  p.dst_device_id = v.u16(4, "dstDeviceId");
  p.msg_id = v.u16(6, "msgId");
  p.msg_version = v.u16(8, "msgVersion");
  p.payload_size = v.u32(10, "payloadSize");
  if (p.msg_id != kOculusSimplePingResult)
    v.fail(6, "msgId " + detail::hex(p.msg_id) + " is not a SimplePingResult (0x23)");
  if (p.payload_size > kMaxPayload) v.fail(10, "payloadSize " + std::to_string(p.payload_size) + " is implausibly large");
  const std::size_t total = p.totalSize();
  if (v.size() < total)
    v.fail(0, "truncated message: header announces " + std::to_string(total) + " bytes, only " +
                  std::to_string(v.size()) + " present");
  // From here on only the message's own bytes are read.
  const detail::ByteView m(v.bytes().subspan(0, total), v.source(), v.base());
  p.layout_version = p.msg_version == 2 ? 2 : 1;
  if (p.msg_version > 2) m.fail(8, "msgVersion " + std::to_string(p.msg_version) + " is not supported (1 or 2)");
  const bool v2 = p.layout_version == 2;
  const std::size_t header_size = v2 ? kPingHeaderV2 : kPingHeaderV1;
  m.require(0, header_size, v2 ? "OculusSimplePingResult2" : "OculusSimplePingResult");

  p.master_mode = m.u8(16, "masterMode");
  p.ping_rate = m.u8(17, "pingRate");
  p.network_speed = m.u8(18, "networkSpeed");
  p.gamma_correction = m.u8(19, "gammaCorrection");
  p.flags = m.u8(20, "flags");
  p.range = m.f64(21, "range");
  p.gain_percent = m.f64(29, "gainPercent");
  p.speed_of_sound = m.f64(37, "speedOfSound");
  p.salinity = m.f64(45, "salinity");
  std::size_t o = 53;
  if (v2) {
    p.ext_flags = m.u32(53, "extFlags");
    o = 89;
  }
  p.ping_id = m.u32(o, "pingId");
  p.status = m.u32(o + 4, "status");
  p.frequency = m.f64(o + 8, "frequency");
  p.temperature = m.f64(o + 16, "temperature");
  p.pressure = m.f64(o + 24, "pressure");
  o += 32;
  if (v2) {
    p.heading = m.f64(o, "heading");
    p.pitch = m.f64(o + 8, "pitch");
    p.roll = m.f64(o + 16, "roll");
    o += 24;
  }
  p.speed_of_sound_used = m.f64(o, "speedOfSoundUsed");
  o += 8;
  if (v2) {
    p.ping_start_time = m.f64(o, "pingStartTime");
    o += 8;
  } else {
    p.ping_start_time = m.u32(o, "pingStartTime");
    o += 4;
  }
  const std::size_t data_size_at = o;
  p.data_size = m.u8(o, "dataSize");
  const std::size_t res_at = o + 1;
  p.range_resolution = m.f64(o + 1, "rangeResolution");
  const std::size_t dims_at = o + 9;
  p.n_ranges = m.u16(o + 9, "nRanges");
  p.n_beams = m.u16(o + 11, "nBeams");
  o += 13;
  if (v2) o += 16;  // spare0..3
  const std::size_t offset_at = o;
  p.image_offset = m.u32(o, "imageOffset");
  p.image_size = m.u32(o + 4, "imageSize");
  p.message_size = m.u32(o + 8, "messageSize");
  o += 12;  // == header_size

  requireFinite(m, 21, p.range, "range");
  requireFinite(m, 29, p.gain_percent, "gainPercent");
  requireFinite(m, res_at, p.range_resolution, "rangeResolution");
  requireFinite(m, 61, p.frequency, "frequency");
  if (!(p.range_resolution > 0.0) || p.range_resolution > 1.0)
    m.fail(res_at, "rangeResolution " + std::to_string(p.range_resolution) + " m is not in (0, 1]");
  if (p.message_size != total)
    m.fail(offset_at + 8, "messageSize " + std::to_string(p.message_size) + " disagrees with the header's 16 + payloadSize = " +
                              std::to_string(total));
  if (p.data_size > 1)
    m.fail(data_size_at, "dataSize " + std::to_string(p.data_size) + " (24/32-bit samples) is not supported; only 8 and 16 bit");
  if (p.n_ranges == 0 || p.n_beams == 0)
    m.fail(dims_at, "empty image: nRanges = " + std::to_string(p.n_ranges) + ", nBeams = " + std::to_string(p.n_beams));
  if (p.n_beams < 2) m.fail(dims_at + 2, "nBeams must be at least 2 for a bearing table");

  // Bearing table right after the fixed header, and it must end before the image starts.
  const std::size_t bearings_bytes = 2 * static_cast<std::size_t>(p.n_beams);
  m.require(header_size, bearings_bytes, "bearing table (" + std::to_string(p.n_beams) + " int16)");
  if (p.image_offset < header_size + bearings_bytes)
    m.fail(offset_at, "imageOffset " + std::to_string(p.image_offset) + " overlaps the header/bearing table (ends at " +
                          std::to_string(header_size + bearings_bytes) + ")");
  p.bearings.resize(p.n_beams);
  for (std::size_t b = 0; b < p.n_beams; ++b) p.bearings[b] = m.i16(header_size + 2 * b, "bearing");

  const std::size_t bps = static_cast<std::size_t>(p.bytesPerSample());
  const std::size_t prefix = p.gainSent() ? 4 : 0;
  const std::size_t stride = prefix + bps * p.n_beams;
  const std::size_t expected = stride * p.n_ranges;
  if (p.image_size != expected)
    m.fail(offset_at + 4, "imageSize " + std::to_string(p.image_size) + " does not match nRanges × (" +
                              (prefix ? "4-byte gain + " : "") + "nBeams × " + std::to_string(bps) + " bytes) = " +
                              std::to_string(expected));
  m.require(p.image_offset, expected, "image data (imageOffset + imageSize)");

  p.image = PolarImage(p.n_ranges, p.n_beams);
  if (prefix) p.row_gains.resize(p.n_ranges);
  const std::uint8_t* base = m.bytes().data() + p.image_offset;  // range checked above
  for (int r = 0; r < p.n_ranges; ++r) {
    const std::uint8_t* row = base + static_cast<std::size_t>(r) * stride;
    if (prefix) p.row_gains[static_cast<std::size_t>(r)] = m.f32(p.image_offset + static_cast<std::size_t>(r) * stride, "row gain");
    const std::uint8_t* s = row + prefix;
    float* out = p.image.rowData(r);
    if (bps == 1)
      for (int b = 0; b < p.n_beams; ++b) out[b] = s[b];
    else
      for (int b = 0; b < p.n_beams; ++b)
        out[b] = static_cast<float>(static_cast<unsigned>(s[2 * b]) | (static_cast<unsigned>(s[2 * b + 1]) << 8));
  }
  return p;
}

double oculusElevationAperture(const OculusPing& ping, const OculusOptions& options) {
  if (options.elevation_aperture > 0.0) return options.elevation_aperture;
  return (ping.master_mode == 2 ? 12.0 : 20.0) * kDeg;
}

SonarFrame oculusPingToFrame(const OculusPing& p, const OculusOptions& options) {
  SonarFrame f;
  SonarDescription& s = f.sonar;
  s.id = options.sensor_id;
  s.beams = p.n_beams;
  s.range_bins = p.n_ranges;
  s.range_min = 0.0;
  s.range_max = p.n_ranges * p.range_resolution;
  s.elevation_aperture = oculusElevationAperture(p, options);
  s.intensity_bits = p.data_size == 0 ? 8 : 16;
  const int nb = p.n_beams;
  s.bearings.resize(static_cast<std::size_t>(nb));
  for (int c = 0; c < nb; ++c) s.bearings[static_cast<std::size_t>(c)] = -0.01 * p.bearings[static_cast<std::size_t>(nb - 1 - c)] * kDeg;
  s.validate();
  f.image = PolarImage(p.n_ranges, nb);
  for (int r = 0; r < p.n_ranges; ++r)
    for (int c = 0; c < nb; ++c) f.image.at(r, c) = p.image.at(r, nb - 1 - c);
  auto& md = f.metadata;
  md["frequency_hz"] = p.frequency;
  md["gain_percent"] = p.gain_percent;
  md["range_demand_m"] = p.range;
  md["range_resolution_m"] = p.range_resolution;
  md["sound_speed_mps"] = p.speed_of_sound_used;
  md["salinity_ppt"] = p.salinity;
  md["ping_id"] = p.ping_id;
  md["master_mode"] = p.master_mode;
  md["flags"] = p.flags;
  md["msg_version"] = p.msg_version;
  md["src_device_id"] = p.src_device_id;
  md["ping_start_time_raw"] = p.ping_start_time;
  // v1 firmware leaves temperature/pressure unset on some units (the test files hold 2.6e-76 and
  // −1.4e194): only physically plausible values are reported (a magnitude below 1e-3 °C other than
  // 0 is an uninitialised bit pattern, not a temperature).
  const bool temp_ok = std::isfinite(p.temperature) && p.temperature > -5.0 && p.temperature < 60.0 &&
                       (p.temperature == 0.0 || std::abs(p.temperature) >= 1e-3);
  if (temp_ok) md["temperature_c"] = p.temperature;
  if (std::isfinite(p.pressure) && p.pressure >= 0.0 && p.pressure < 1100.0) md["pressure_bar"] = p.pressure;
  if (p.layout_version == 2) {
    md["heading_deg"] = p.heading;
    md["pitch_deg"] = p.pitch;
    md["roll_deg"] = p.roll;
  }
  if (!p.row_gains.empty()) {
    float lo = p.row_gains[0], hi = p.row_gains[0];
    for (float g : p.row_gains) lo = std::min(lo, g), hi = std::max(hi, g);
    md["row_gain_min"] = lo;
    md["row_gain_max"] = hi;
  }
  return f;
}

OculusReader::OculusReader(const std::string& path, OculusOptions options)
    : data_(detail::readWholeFile<std::vector<std::uint8_t>>(path)), source_(path), options_(std::move(options)) {}

OculusReader::OculusReader(std::span<const std::uint8_t> bytes, std::string source, OculusOptions options)
    : data_(bytes.begin(), bytes.end()), source_(std::move(source)), options_(std::move(options)) {}

bool OculusReader::next(SonarFrame& frame) {
  while (offset_ < data_.size()) {
    const detail::ByteView v(std::span<const std::uint8_t>(data_).subspan(offset_), source_, offset_);
    if (v.size() < kHeaderSize)
      v.fail(0, "truncated message header: " + std::to_string(v.size()) + " trailing bytes, a header needs 16");
    if (v.u16(0, "oculusId") != kOculusId) v.fail(0, "oculusId is not 0x4f53 (not an Oculus message, or the stream lost sync)");
    const std::uint16_t msg_id = v.u16(6, "msgId");
    const std::uint32_t payload = v.u32(10, "payloadSize");
    if (payload > kMaxPayload) v.fail(10, "payloadSize " + std::to_string(payload) + " is implausibly large");
    if (msg_id != kOculusSimplePingResult) {
      if (v.size() < kHeaderSize + payload) v.fail(0, "truncated message (msgId " + detail::hex(msg_id) + ")");
      offset_ += kHeaderSize + payload;  // another message type: skip
      continue;
    }
    last_ = parseOculusPing(v);
    const std::size_t at = offset_;
    offset_ += last_.totalSize();
    try {
      frame = oculusPingToFrame(last_, options_);
    } catch (const std::invalid_argument& e) {
      detail::failAt(source_, at, std::string("ping describes an invalid sonar: ") + e.what());
    }
    frame.index = index_++;
    frame.source = source_ + "@" + std::to_string(at);
    if (last_.layout_version == 2) {
      frame.time = last_.ping_start_time;
    } else {
      const auto raw = static_cast<std::uint32_t>(last_.ping_start_time);
      if (have_time_ && raw < last_raw_time_) ++time_wraps_;
      have_time_ = true;
      last_raw_time_ = raw;
      frame.time = (static_cast<double>(time_wraps_) * 4294967296.0 + raw) * 1e-9;
    }
    return true;
  }
  return false;
}

std::vector<SonarFrame> readOculusFile(const std::string& path, const OculusOptions& options) {
  OculusReader reader(path, options);
  std::vector<SonarFrame> frames;
  SonarFrame f;
  while (reader.next(f)) frames.push_back(std::move(f));
  return frames;
}

}  // namespace sonarmap::io
