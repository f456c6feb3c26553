#include "sonarmap/io/aris_reader.h"

#include <cmath>
#include <numbers>
#include <stdexcept>

#include "sonarmap/io/detail/aris_beam_tables.h"

namespace sonarmap::io {
namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
// Longest ARIS window: SamplesPerBeam is at most a few thousand; anything past this is corrupt.
constexpr std::uint32_t kMaxSamplesPerBeam = 1u << 16;
}  // namespace

int arisBeamsFromPingMode(std::uint32_t ping_mode) {
  if (ping_mode >= 1 && ping_mode <= 2) return 48;
  if (ping_mode >= 3 && ping_mode <= 5) return 96;
  if (ping_mode >= 6 && ping_mode <= 8) return 64;
  if (ping_mode >= 9 && ping_mode <= 12) return 128;
  return 0;
}

std::span<const double> arisBeamAnglesDeg(int beams, bool large_lens) {
  // The SDK's lookup (BeamWidths Metrics.cs): the beam count names the sonar (ping modes 1–5: 1800/1200,
  // 6–12: 3000), the lens picks the file.
  switch (beams) {
    case 48: return large_lens ? std::span<const double>(detail::kArisTelephoto_48) : std::span<const double>(detail::kAris1800_1200_48);
    case 96: return large_lens ? std::span<const double>(detail::kArisTelephoto_96) : std::span<const double>(detail::kAris1800_96);
    case 64: return large_lens ? std::span<const double>() : std::span<const double>(detail::kAris3000_64);
    case 128: return large_lens ? std::span<const double>() : std::span<const double>(detail::kAris3000_128);
    default: return {};
  }
}

double arisFieldOfView(int beams, bool large_lens) {
  if (large_lens) return 15.0 * kDeg;
  return (beams == 64 || beams == 128 ? 30.0 : 28.0) * kDeg;
}

double arisElevationAperture() { return 14.0 * kDeg; }

ArisFileHeader parseArisFileHeader(const detail::ByteView& v) {
  v.require(0, kArisFileHeaderSize, "ArisFileHeader (1024 bytes)");
  ArisFileHeader h;
  h.version = v.u32(0, "Version");
  if (h.version != kArisSignature)
    v.fail(0, "file header Version is " + detail::hex(h.version) + ", expected 0x05464444 (DDF_05): not an ARIS file");
  h.frame_count = v.u32(4, "FrameCount");
  h.num_raw_beams = v.u32(16, "NumRawBeams");
  h.samples_per_channel = v.u32(24, "SamplesPerChannel");
  h.serial_number = v.u32(44, "SN");
  return h;
}

ArisFrameHeader parseArisFrameHeader(const detail::ByteView& v) {
  v.require(0, kArisFrameHeaderSize, "ArisFrameHeader (1024 bytes)");
  ArisFrameHeader h;
  h.frame_index = v.u32(0, "FrameIndex");
  h.frame_time_us = v.u64(4, "FrameTime");
  h.version = v.u32(12, "Version");
  if (h.version != kArisSignature)
    v.fail(12, "frame header Version is " + detail::hex(h.version) + ", expected 0x05464444 (corrupt frame or lost frame boundary)");
  h.sonar_time_us = v.u64(20, "sonarTimeStamp");
  h.receiver_gain_db = v.u32(68, "ReceiverGain");
  h.water_temp_c = v.f32(224, "WaterTemp");
  h.ping_mode = v.u32(436, "PingMode");
  h.frequency_hi_low = v.u32(440, "FrequencyHiLow");
  h.sample_period_us = v.u32(452, "SamplePeriod");
  h.sound_speed = v.f32(464, "SoundSpeed");
  h.samples_per_beam = v.u32(468, "SamplesPerBeam");
  h.sample_start_delay_us = v.u32(476, "SampleStartDelay");
  h.large_lens = v.u32(480, "LargeLens");
  h.system_type = v.u32(484, "TheSystemType");
  h.reordered_samples = v.u32(516, "ReorderedSamples");
  h.salinity = v.u32(520, "Salinity");
  if (arisBeamsFromPingMode(h.ping_mode) == 0) v.fail(436, "PingMode " + std::to_string(h.ping_mode) + " is not in 1..12");
  if (h.samples_per_beam == 0 || h.samples_per_beam > kMaxSamplesPerBeam)
    v.fail(468, "SamplesPerBeam " + std::to_string(h.samples_per_beam) + " is not in 1.." + std::to_string(kMaxSamplesPerBeam));
  if (h.sample_period_us == 0) v.fail(452, "SamplePeriod is 0 µs");
  if (!std::isfinite(h.sound_speed) || h.sound_speed < 1000.0f || h.sound_speed > 2000.0f)
    v.fail(464, "SoundSpeed " + std::to_string(h.sound_speed) + " m/s is not in [1000, 2000]");
  if (h.reordered_samples == 0)
    v.fail(516, "ReorderedSamples is 0: raw (un-reordered) sonar sample order is not supported; recordings made by "
                "Sound Metrics tools are always reordered");
  return h;
}

SonarDescription arisSonar(const ArisFrameHeader& h, const std::string& sensor_id) {
  const int beams = arisBeamsFromPingMode(h.ping_mode);
  const double c = h.sound_speed;
  const double delta = h.sample_period_us * 1e-6 * c / 2.0;
  const double window_start = h.sample_start_delay_us * 1e-6 * c / 2.0;
  const double range_min = window_start - 0.5 * delta;
  SonarDescription s = SonarDescription::Uniform(sensor_id, beams, arisFieldOfView(beams, h.large_lens != 0),
                                                 static_cast<int>(h.samples_per_beam), range_min,
                                                 range_min + h.samples_per_beam * delta, arisElevationAperture(), 8);
  const std::span<const double> table = arisBeamAnglesDeg(beams, h.large_lens != 0);
  if (static_cast<int>(table.size()) == beams) {
    s.bearings.clear();
    for (double deg : table) s.bearings.push_back(deg * kDeg);  // the measured, non-uniform centres
  }
  s.validate();
  return s;
}

ArisReader::ArisReader(const std::string& path, std::string sensor_id)
    : source_(path), sensor_id_(std::move(sensor_id)), file_(path, std::ios::binary) {
  if (!file_) throw std::runtime_error(path + ": cannot open");
  file_.seekg(0, std::ios::end);
  size_ = static_cast<std::uint64_t>(file_.tellg());
  file_.seekg(0);
  open();
}

ArisReader::ArisReader(std::span<const std::uint8_t> bytes, std::string source, std::string sensor_id)
    : source_(std::move(source)), sensor_id_(std::move(sensor_id)), memory_(bytes.begin(), bytes.end()), in_memory_(true),
      size_(bytes.size()) {
  open();
}

bool ArisReader::readAt(std::uint64_t offset, std::size_t n, std::vector<std::uint8_t>& out, const std::string& what) {
  if (offset >= size_) return false;
  if (n > size_ - offset)
    detail::failAt(source_, offset, "truncated " + what + ": needs " + std::to_string(n) + " bytes, only " +
                                        std::to_string(size_ - offset) + " left in the file");
  out.resize(n);
  if (in_memory_) {
    std::copy_n(memory_.begin() + static_cast<std::ptrdiff_t>(offset), n, out.begin());
  } else {
    file_.seekg(static_cast<std::streamoff>(offset));
    file_.read(reinterpret_cast<char*>(out.data()), static_cast<std::streamsize>(n));
    if (static_cast<std::size_t>(file_.gcount()) != n) detail::failAt(source_, offset, "read error in " + what);
  }
  return true;
}

void ArisReader::open() {
  std::vector<std::uint8_t> buf;
  if (!readAt(0, kArisFileHeaderSize, buf, "ArisFileHeader (1024 bytes)"))
    throw std::runtime_error(source_ + ": empty file, not an ARIS recording");
  file_header_ = parseArisFileHeader(detail::ByteView(buf, source_, 0));
  offset_ = kArisFileHeaderSize;
}

bool ArisReader::next(SonarFrame& frame) {
  std::vector<std::uint8_t> buf;
  const std::uint64_t at = offset_;
  if (!readAt(at, kArisFrameHeaderSize, buf, "ArisFrameHeader (1024 bytes) of frame " + std::to_string(index_)))
    return false;
  last_ = parseArisFrameHeader(detail::ByteView(buf, source_, at));
  const int beams = arisBeamsFromPingMode(last_.ping_mode);
  const std::size_t samples = last_.samples_per_beam;
  const std::size_t data_size = static_cast<std::size_t>(beams) * samples;
  SonarDescription sonar;
  try {
    sonar = arisSonar(last_, sensor_id_);
  } catch (const std::invalid_argument& e) {
    detail::failAt(source_, at, std::string("frame header describes an invalid sonar: ") + e.what());
  }
  if (!readAt(at + kArisFrameHeaderSize, data_size, buf, "sample data of frame " + std::to_string(index_) + " (" +
                                                             std::to_string(beams) + " beams × " + std::to_string(samples) + " samples)"))
    detail::failAt(source_, at + kArisFrameHeaderSize, "truncated: frame " + std::to_string(index_) + " has a header but no sample data");
  frame = SonarFrame();
  frame.sonar = std::move(sonar);
  frame.image = PolarImage(static_cast<int>(samples), beams);
  for (std::size_t k = 0; k < samples; ++k)
    for (int b = 0; b < beams; ++b)
      frame.image.at(static_cast<int>(k), b) = buf[k * static_cast<std::size_t>(beams) + static_cast<std::size_t>(b)];
  frame.time = static_cast<double>(last_.frame_time_us) * 1e-6;
  frame.index = index_++;
  frame.source = source_ + "@" + std::to_string(at);
  auto& md = frame.metadata;
  md["frame_index"] = last_.frame_index;
  md["sonar_time_s"] = static_cast<double>(last_.sonar_time_us) * 1e-6;
  md["sound_speed_mps"] = last_.sound_speed;
  md["gain_db"] = last_.receiver_gain_db;
  md["ping_mode"] = last_.ping_mode;
  md["frequency_hi_low"] = last_.frequency_hi_low;
  md["sample_period_us"] = last_.sample_period_us;
  md["sample_start_delay_us"] = last_.sample_start_delay_us;
  md["system_type"] = last_.system_type;
  md["large_lens"] = last_.large_lens;
  md["salinity_ppt"] = last_.salinity;
  md["range_resolution_m"] = frame.sonar.binSize();
  if (std::isfinite(last_.water_temp_c)) md["temperature_c"] = last_.water_temp_c;
  offset_ = at + kArisFrameHeaderSize + data_size;
  return true;
}

std::vector<SonarFrame> readArisFile(const std::string& path) {
  ArisReader reader(path);
  std::vector<SonarFrame> frames;
  SonarFrame f;
  while (reader.next(f)) frames.push_back(std::move(f));
  return frames;
}

}  // namespace sonarmap::io
