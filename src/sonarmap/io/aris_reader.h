#pragma once
// Sound Metrics ARIS recordings (.aris, file format DDF_05), after the public aris-file-sdk type
// definitions (FileHeader.h / FrameHeader.h) and "Understanding ARIS Data":
//
//   file:  1024-byte ArisFileHeader, then per frame a 1024-byte ArisFrameHeader followed by
//          beams × samples bytes (one unsigned byte per sample, 0–255 ≈ 0–80 dB).
//   file header fields used (offsets): Version u32 @0 (0x05464444 "DDF\x05"), FrameCount u32 @4
//          (informative only: the SDK says to count frames from the file size), NumRawBeams u32 @16,
//          SamplesPerChannel u32 @24, SN u32 @44.
//   frame header fields used: FrameIndex u32 @0, FrameTime u64 @4 (µs since 1970, PC clock),
//          Version u32 @12, sonarTimeStamp u64 @20, ReceiverGain u32 @68 (dB), WaterTemp f32 @224,
//          PingMode u32 @436 (1–12 → 48/96/64/128 beams), FrequencyHiLow u32 @440 (1 = HF),
//          SamplePeriod u32 @452 (µs), SoundSpeed f32 @464 (m/s), SamplesPerBeam u32 @468,
//          SampleStartDelay u32 @476 (µs), LargeLens u32 @480, TheSystemType u32 @484
//          (0 = ARIS 1800, 1 = ARIS 3000, 2 = ARIS 1200), ReorderedSamples u32 @516, Salinity u32 @520.
//   samples: SamplesPerBeam rows of BeamCount bytes (row 0 = nearest sample).
//
// Conventions (docs/formats.md): ARIS beam 0 is the right-most beam, beams count right to left.
// sonarmap's column 0 is the most negative azimuth = towards −y = right: so column c = ARIS beam c,
// no flip, and azimuth increases with the beam index (the SDK's beam-width tables agree: beam 0 of
// the ARIS 3000 64-beam lens is at −14.7°). Bearing table: the instrument's measured, non-uniform
// beam angles from the SDK (arisBeamAnglesDeg, io/detail/aris_beam_tables.h); a configuration the
// SDK has no table for (an ARIS 3000 with the telephoto lens) falls back to a uniform spread over
// arisFieldOfView.
// Range: sample k is at WindowStart + k·Δ with WindowStart = SampleStartDelay·1e-6·c/2 and
// Δ = SamplePeriod·1e-6·c/2; sonarmap bin k is centred at range_min + (k + ½)Δ, so
// range_min = WindowStart − Δ/2 and range_max = range_min + SamplesPerBeam·Δ.
#include <cstdint>
#include <fstream>
#include <span>
#include <string>
#include <vector>

#include "sonarmap/io/sonar_reader.h"

namespace sonarmap::io {

constexpr std::uint32_t kArisSignature = 0x05464444;
constexpr std::size_t kArisFileHeaderSize = 1024;
constexpr std::size_t kArisFrameHeaderSize = 1024;

struct ArisFileHeader {
  std::uint32_t version = kArisSignature;
  std::uint32_t frame_count = 0;
  std::uint32_t num_raw_beams = 0;
  std::uint32_t samples_per_channel = 0;
  std::uint32_t serial_number = 0;
};

struct ArisFrameHeader {
  std::uint32_t frame_index = 0;
  std::uint64_t frame_time_us = 0;  // PC time, µs since 1970
  std::uint32_t version = kArisSignature;
  std::uint64_t sonar_time_us = 0;
  std::uint32_t receiver_gain_db = 0;
  float water_temp_c = 0.0f;
  std::uint32_t ping_mode = 0;
  std::uint32_t frequency_hi_low = 0;
  std::uint32_t sample_period_us = 0;
  float sound_speed = 0.0f;
  std::uint32_t samples_per_beam = 0;
  std::uint32_t sample_start_delay_us = 0;
  std::uint32_t large_lens = 0;
  std::uint32_t system_type = 0;
  std::uint32_t reordered_samples = 1;
  std::uint32_t salinity = 0;
};

// 48, 96, 64 or 128 (aris-file-sdk PingModeConfiguration); 0 for an invalid ping mode.
int arisBeamsFromPingMode(std::uint32_t ping_mode);
// The SDK's centre angle of every beam, degrees, beam 0 first (strictly increasing), for a lens of
// `beams` beams (48/96: ARIS 1800/1200, 64/128: ARIS 3000) with or without the telephoto lens;
// empty when the SDK has no table (64/128 beams with the telephoto lens).
std::span<const double> arisBeamAnglesDeg(int beams, bool large_lens);
// Horizontal field of view (rad) of the uniform fallback: ARIS 3000 (64/128 beams)
// 30°, ARIS 1800/1200 (48/96 beams) 28°, telephoto lens 15°.
double arisFieldOfView(int beams, bool large_lens);
// Vertical opening (rad): 14° for all ARIS models with the standard lens (Sound Metrics data sheets).
double arisElevationAperture();

ArisFileHeader parseArisFileHeader(const detail::ByteView& header);
ArisFrameHeader parseArisFrameHeader(const detail::ByteView& header);
// The sonar description a frame header implies (validated; throws naming the field otherwise).
SonarDescription arisSonar(const ArisFrameHeader& h, const std::string& sensor_id = "aris");

// Streams frames from a file (read frame by frame) or from an in-memory buffer (fuzzing).
// Frame time = FrameTime (PC clock) in seconds since 1970.
class ArisReader : public SonarReader {
 public:
  explicit ArisReader(const std::string& path, std::string sensor_id = "aris");
  ArisReader(std::span<const std::uint8_t> bytes, std::string source, std::string sensor_id = "aris");

  bool next(SonarFrame& frame) override;
  std::string format() const override { return "aris"; }
  const ArisFileHeader& fileHeader() const { return file_header_; }
  const ArisFrameHeader& lastFrameHeader() const { return last_; }

 private:
  void open();
  // Reads [offset, offset + n) into `out`; false if nothing is left at `offset`, throws if partial.
  bool readAt(std::uint64_t offset, std::size_t n, std::vector<std::uint8_t>& out, const std::string& what);

  std::string source_, sensor_id_;
  std::ifstream file_;
  std::vector<std::uint8_t> memory_;
  bool in_memory_ = false;
  std::uint64_t size_ = 0;
  std::uint64_t offset_ = 0;
  std::uint64_t index_ = 0;
  ArisFileHeader file_header_;
  ArisFrameHeader last_;
};

std::vector<SonarFrame> readArisFile(const std::string& path);

}  // namespace sonarmap::io
