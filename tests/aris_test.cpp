// ARIS reader: round trip through the writer, header fields, conventions, truncated/corrupt files.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>

#include "sonarmap/io/aris_reader.h"
#include "sonarmap/io/aris_writer.h"

namespace sonarmap::io {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;

fs::path tempDir() {
  const fs::path dir = fs::temp_directory_path() / ("sonarmap_aris_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string writeBytes(const std::string& name, const std::vector<std::uint8_t>& bytes) {
  const std::string path = (tempDir() / name).string();
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return path;
}

std::vector<ArisWriteFrame> makeFrames(int beams, int samples, int count) {
  std::vector<ArisWriteFrame> frames;
  for (int i = 0; i < count; ++i) {
    ArisWriteFrame f;
    f.image = PolarImage(samples, beams);
    for (int k = 0; k < samples; ++k)
      for (int b = 0; b < beams; ++b) f.image.at(k, b) = static_cast<float>((k * 7 + b * 3 + i * 11) % 256);
    f.frame_time_us = 1'600'000'000'000'000ULL + static_cast<std::uint64_t>(i) * 66'667;
    f.sample_start_delay_us = 2000;
    f.sample_period_us = 20;
    f.sound_speed = 1500.0f;
    f.receiver_gain_db = 12;
    frames.push_back(std::move(f));
  }
  return frames;
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Aris, BeamCountsFromPingMode) {
  EXPECT_EQ(arisBeamsFromPingMode(1), 48);
  EXPECT_EQ(arisBeamsFromPingMode(3), 96);
  EXPECT_EQ(arisBeamsFromPingMode(6), 64);
  EXPECT_EQ(arisBeamsFromPingMode(9), 128);
  EXPECT_EQ(arisBeamsFromPingMode(12), 128);
  EXPECT_EQ(arisBeamsFromPingMode(0), 0);
  EXPECT_EQ(arisBeamsFromPingMode(13), 0);
}

// A few entries of each table against the SDK files' text (beam-width-metrics/BeamWidths_*.h,
// "center" column), and what the tables say about the lenses.
TEST(Aris, BeamAnglesAreTheSdkTables) {
  const auto at = [](int beams, bool tele, int k) { return arisBeamAnglesDeg(beams, tele)[static_cast<std::size_t>(k)]; };
  EXPECT_EQ(at(64, false, 0), -14.703);   // DEFINE_BEAMWIDTH(0, -14.703, -14.945, -14.484)
  EXPECT_EQ(at(64, false, 29), -1.242);   // (29, -1.242, …)
  EXPECT_EQ(at(64, false, 63), 14.703);
  EXPECT_EQ(at(128, false, 57), -1.600);  // (57, -1.600, …)
  EXPECT_EQ(at(128, false, 127), 14.705);
  EXPECT_EQ(at(48, false, 0), -13.5735);  // DEFINE_BEAMWIDTH3(0, -13.5735, …)
  EXPECT_EQ(at(48, false, 30), 4.3823);
  EXPECT_EQ(at(96, false, 47), -0.1757);  // the 96-beam table is not symmetric: (47, -0.1757), (48, 0.1706)
  EXPECT_EQ(at(96, false, 48), 0.1706);
  EXPECT_EQ(at(96, false, 95), 13.8759);
  EXPECT_EQ(at(48, true, 18), -1.680);    // telephoto 48: (18, -1.680, …)
  EXPECT_EQ(at(96, true, 76), 4.526);     // telephoto 96: (76, 4.526, …)
  EXPECT_TRUE(arisBeamAnglesDeg(64, true).empty());  // the SDK has no ARIS 3000 telephoto table
  for (int beams : {48, 64, 96, 128})
    for (bool tele : {false, true}) {
      const auto t = arisBeamAnglesDeg(beams, tele);
      if (t.empty()) continue;
      EXPECT_EQ(t.size(), static_cast<std::size_t>(beams));
      for (std::size_t k = 1; k < t.size(); ++k) EXPECT_LT(t[k - 1], t[k]) << beams << " beams, beam " << k;
    }
  // Non-uniform: the ARIS 3000 64-beam spacing is 0.438° at the edge and 0.498° at the centre.
  EXPECT_NEAR(at(64, false, 1) - at(64, false, 0), 0.438, 1e-9);
  EXPECT_NEAR(at(64, false, 32) - at(64, false, 31), 0.498, 1e-9);
  // A frame header picks the table; without one (3000 + telephoto) the uniform 15° spread remains.
  ArisFrameHeader h;
  h.ping_mode = 6;  // 64 beams
  h.sample_period_us = 20;
  h.sound_speed = 1500.0f;
  h.samples_per_beam = 100;
  h.sample_start_delay_us = 2000;
  EXPECT_NEAR(arisSonar(h).bearings[29], -1.242 * kDeg, 1e-15);
  h.large_lens = 1;
  EXPECT_NEAR(arisSonar(h).fieldOfView(), 15.0 * kDeg, 1e-12);
  h.ping_mode = 3;  // 96 beams, telephoto
  EXPECT_NEAR(arisSonar(h).bearings[95], 7.419 * kDeg, 1e-15);
}

TEST(Aris, RoundTrip) {
  for (int beams : {48, 64, 96, 128}) {
    const auto frames = makeFrames(beams, 200, 3);
    const std::string path = (tempDir() / ("rt_" + std::to_string(beams) + ".aris")).string();
    writeArisFile(path, frames, 1234);
    EXPECT_EQ(fs::file_size(path), 1024u + 3u * (1024u + static_cast<std::uintmax_t>(beams) * 200u));
    EXPECT_EQ(detectSonarFormat(path), SonarFormat::kAris);
    ArisReader reader(path);
    EXPECT_EQ(reader.fileHeader().frame_count, 3u);
    EXPECT_EQ(reader.fileHeader().num_raw_beams, static_cast<std::uint32_t>(beams));
    EXPECT_EQ(reader.fileHeader().samples_per_channel, 200u);
    EXPECT_EQ(reader.fileHeader().serial_number, 1234u);
    SonarFrame f;
    for (int i = 0; i < 3; ++i) {
      ASSERT_TRUE(reader.next(f));
      EXPECT_EQ(f.image, frames[static_cast<std::size_t>(i)].image) << beams << " frame " << i;
      EXPECT_DOUBLE_EQ(f.time, static_cast<double>(frames[static_cast<std::size_t>(i)].frame_time_us) * 1e-6);
      EXPECT_EQ(reader.lastFrameHeader().frame_index, static_cast<std::uint32_t>(i));
      const SonarDescription& s = f.sonar;
      EXPECT_EQ(s.beams, beams);
      EXPECT_EQ(s.range_bins, 200);
      // Δ = 20 µs · 1500 m/s / 2 = 1.5 cm; window start = 2000 µs · 1500 / 2 = 1.5 m.
      EXPECT_NEAR(s.binSize(), 0.015, 1e-12);
      EXPECT_NEAR(s.binCentre(0), 1.5, 1e-12);  // sample 0 sits at WindowStart
      EXPECT_NEAR(s.binCentre(199), 1.5 + 199 * 0.015, 1e-9);
      // The SDK's measured table (io/detail/aris_beam_tables.h), not a uniform spread.
      const auto table = arisBeamAnglesDeg(beams, false);
      ASSERT_EQ(table.size(), static_cast<std::size_t>(beams));
      for (int k = 0; k < beams; ++k) EXPECT_NEAR(s.bearings[static_cast<std::size_t>(k)], table[static_cast<std::size_t>(k)] * kDeg, 1e-15);
      EXPECT_LT(s.bearings.front(), 0.0);  // column 0 = ARIS beam 0 = right-most = most negative azimuth
      EXPECT_NEAR(s.elevation_aperture, 14.0 * kDeg, 1e-12);
      EXPECT_EQ(f.metadata.at("gain_db"), 12.0);
      EXPECT_EQ(f.metadata.at("sound_speed_mps"), 1500.0);
    }
    EXPECT_FALSE(reader.next(f));
  }
}

TEST(Aris, RawHeaderOffsets) {
  // The writer puts the fields at the public SDK's offsets; check a few bytes directly.
  const auto bytes = encodeArisFile(makeFrames(128, 10, 1));
  auto u32 = [&](std::size_t at) {
    return static_cast<std::uint32_t>(bytes[at] | (bytes[at + 1] << 8) | (bytes[at + 2] << 16) | (bytes[at + 3] << 24));
  };
  EXPECT_EQ(u32(0), 0x05464444u);
  EXPECT_EQ(bytes[0], 'D');
  EXPECT_EQ(bytes[1], 'D');
  EXPECT_EQ(bytes[2], 'F');
  EXPECT_EQ(u32(1024 + 12), 0x05464444u);  // frame Version
  EXPECT_EQ(u32(1024 + 436), 9u);          // PingMode 9 = 128 beams
  EXPECT_EQ(u32(1024 + 452), 20u);         // SamplePeriod
  EXPECT_EQ(u32(1024 + 468), 10u);         // SamplesPerBeam
  EXPECT_EQ(u32(1024 + 476), 2000u);       // SampleStartDelay
  EXPECT_EQ(u32(1024 + 484), 1u);          // ARIS 3000
  EXPECT_EQ(u32(1024 + 516), 1u);          // ReorderedSamples
  // Sample (k = 1, beam 2) lands at frame data offset k·beams + beam.
  EXPECT_EQ(bytes[2048 + 128 + 2], (7 + 6) % 256);
}

TEST(Aris, InMemoryEqualsFile) {
  const auto frames = makeFrames(64, 50, 2);
  const auto bytes = encodeArisFile(frames);
  ArisReader reader(bytes, "memory");
  SonarFrame f;
  ASSERT_TRUE(reader.next(f));
  EXPECT_EQ(f.image, frames[0].image);
  EXPECT_EQ(f.source, "memory@1024");
  ASSERT_TRUE(reader.next(f));
  EXPECT_EQ(f.source, "memory@" + std::to_string(1024 + 1024 + 64 * 50));
}

TEST(Aris, TruncatedFilesAreClearErrors) {
  const auto bytes = encodeArisFile(makeFrames(48, 100, 2));
  const std::size_t frame = 1024 + 48 * 100;
  for (std::size_t cut : {std::size_t{0}, std::size_t{500}, std::size_t{1024 + 100}, std::size_t{1024 + 1024 + 10},
                          1024 + frame + 1023, 1024 + frame + 1024, bytes.size() - 1}) {
    const std::string path = writeBytes("cut_" + std::to_string(cut) + ".aris", {bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(cut)});
    const std::string msg = errorOf([&] { readArisFile(path); });
    EXPECT_NE(msg.find(path), std::string::npos) << cut << ": " << msg;
    if (cut > 0) {
      EXPECT_NE(msg.find("truncated"), std::string::npos) << cut << ": " << msg;
    }
  }
}

TEST(Aris, CorruptFieldsAreClearErrors) {
  const auto good = encodeArisFile(makeFrames(96, 30, 2));
  const std::size_t second = 1024 + 1024 + 96 * 30;
  struct Case {
    std::size_t at;
    std::uint32_t value;
    const char* expect;
  };
  const std::vector<Case> cases = {
      {0, 0x12345678, "not an ARIS file"},
      {second + 12, 0, "frame header Version"},
      {second + 436, 0, "PingMode"},
      {second + 436, 99, "PingMode"},
      {second + 468, 0, "SamplesPerBeam"},
      {second + 468, 0xffffffff, "SamplesPerBeam"},
      {second + 468, 31, "truncated"},
      {second + 452, 0, "SamplePeriod"},
      {second + 464, 0x7fc00000, "SoundSpeed"},  // NaN
      {second + 516, 0, "ReorderedSamples"},
  };
  for (const Case& c : cases) {
    auto bad = good;
    for (int i = 0; i < 4; ++i) bad[c.at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(c.value >> (8 * i));
    const std::string path = writeBytes("bad_" + std::to_string(c.at) + "_" + std::to_string(c.value) + ".aris", bad);
    const std::string msg = errorOf([&] { readArisFile(path); });
    EXPECT_NE(msg.find(path + "@"), std::string::npos) << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.expect << " / " << msg;
  }
}

TEST(Aris, WriterRejectsUnsupportedBeamCounts) {
  EXPECT_THROW(encodeArisFile(makeFrames(50, 10, 1)), std::invalid_argument);
  EXPECT_THROW(encodeArisFile({}), std::invalid_argument);
  auto frames = makeFrames(48, 10, 2);
  frames[1].image = PolarImage(10, 96);
  EXPECT_THROW(encodeArisFile(frames), std::invalid_argument);
}

}  // namespace
}  // namespace sonarmap::io
