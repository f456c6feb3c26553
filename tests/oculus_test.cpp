// Oculus SimplePingResult reader against the real M1200d test files of liboculus, plus truncated,
// corrupted and synthetic (v2, 16-bit, per-row gain) messages.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <numbers>

#include "sonarmap/io/oculus_reader.h"
#include "test_data.h"

namespace sonarmap::io {
namespace {

namespace fs = std::filesystem;
using test::readTestData;
using test::testData;
constexpr double kDeg = std::numbers::pi / 180.0;

std::string tempFile(const std::string& name, const std::vector<std::uint8_t>& bytes) {
  const fs::path dir = fs::temp_directory_path() / ("sonarmap_oculus_test_" + std::to_string(::getpid()));
  fs::create_directories(dir);
  const std::string path = (dir / name).string();
  std::ofstream(path, std::ios::binary).write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
  return path;
}

void put16(std::vector<std::uint8_t>& b, std::size_t at, std::uint16_t v) {
  b[at] = static_cast<std::uint8_t>(v);
  b[at + 1] = static_cast<std::uint8_t>(v >> 8);
}
void put32(std::vector<std::uint8_t>& b, std::size_t at, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(v >> (8 * i));
}
void putd(std::vector<std::uint8_t>& b, std::size_t at, double v) {
  const auto u = std::bit_cast<std::uint64_t>(v);
  for (int i = 0; i < 8; ++i) b[at + static_cast<std::size_t>(i)] = static_cast<std::uint8_t>(u >> (8 * i));
}

std::string errorOf(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::runtime_error& e) {
    return e.what();
  }
  return "";
}

TEST(Oculus, OnePingHeaderValues) {
  const auto bytes = readTestData("oculus_m1200d/one_ping_8bit.raw");
  ASSERT_EQ(bytes.size(), 182016u);
  const OculusPing p = parseOculusPing(detail::ByteView(bytes, "one_ping"));
  EXPECT_EQ(p.src_device_id, 7892);  // 0x1ed4
  EXPECT_EQ(p.dst_device_id, 0);
  EXPECT_EQ(p.msg_id, 0x23);
  EXPECT_EQ(p.msg_version, 0);  // → layout version 1
  EXPECT_EQ(p.layout_version, 1);
  EXPECT_EQ(p.payload_size, 182000u);
  EXPECT_EQ(p.master_mode, 2);  // high frequency
  EXPECT_EQ(p.flags, 0x19);     // range in metres, 8 bit, no gain, simple ping
  EXPECT_FALSE(p.gainSent());
  EXPECT_EQ(p.gamma_correction, 127);
  EXPECT_DOUBLE_EQ(p.range, 2.0);
  EXPECT_DOUBLE_EQ(p.gain_percent, 50.0);
  EXPECT_NEAR(p.speed_of_sound, 1490.6586, 1e-4);
  EXPECT_NEAR(p.speed_of_sound_used, 1490.6586, 1e-4);
  EXPECT_DOUBLE_EQ(p.salinity, 0.0);
  EXPECT_EQ(p.ping_id, 415323u);
  EXPECT_EQ(p.status, 0u);
  EXPECT_NEAR(p.frequency, 2098880.597, 1e-3);  // ≈ 2.1 MHz
  EXPECT_EQ(p.ping_start_time, 3103899264.0);
  EXPECT_EQ(p.data_size, 0);
  EXPECT_NEAR(p.range_resolution, 0.0028421889710794315, 1e-15);  // ≈ 2.84 mm
  EXPECT_EQ(p.n_ranges, 703);
  EXPECT_EQ(p.n_beams, 256);
  EXPECT_EQ(p.image_offset, 2048u);
  EXPECT_EQ(p.image_size, 179968u);  // 703 × 256
  EXPECT_EQ(p.message_size, 182016u);
  ASSERT_EQ(p.bearings.size(), 256u);
  EXPECT_EQ(p.bearings.front(), -3000);  // −30.00°
  EXPECT_EQ(p.bearings.back(), 3000);
  EXPECT_EQ(p.bearings[127], -11);
  EXPECT_EQ(p.bearings[128], 11);
  // Non-uniform: centre spacing 0.22°, edge spacing 0.26°.
  EXPECT_EQ(p.bearings[128] - p.bearings[127], 22);
  EXPECT_EQ(p.bearings[1] - p.bearings[0], 26);
  for (std::size_t b = 0; b < 256; ++b) EXPECT_EQ(p.bearings[b], -p.bearings[255 - b]) << b;
  EXPECT_EQ(p.image.rows(), 703);
  EXPECT_EQ(p.image.cols(), 256);
  double sum = 0, peak = 0;
  for (float v : p.image.data()) sum += v, peak = std::max<double>(peak, v);
  EXPECT_NEAR(sum / static_cast<double>(p.image.data().size()), 55.857, 1e-3);
  EXPECT_EQ(peak, 254.0);
}

TEST(Oculus, FrameInSonarmapConventions) {
  const auto frames = readOculusFile(testData("oculus_m1200d/one_ping_8bit.raw"));
  ASSERT_EQ(frames.size(), 1u);
  const SonarFrame& f = frames[0];
  const SonarDescription& s = f.sonar;
  EXPECT_EQ(s.beams, 256);
  EXPECT_EQ(s.range_bins, 703);
  EXPECT_DOUBLE_EQ(s.range_min, 0.0);
  EXPECT_NEAR(s.range_max, 703 * 0.0028421889710794315, 1e-12);
  EXPECT_NEAR(s.binSize(), 0.0028421889710794315, 1e-15);
  EXPECT_NEAR(s.bearings.front(), -30.0 * kDeg, 1e-12);
  EXPECT_NEAR(s.bearings.back(), 30.0 * kDeg, 1e-12);
  EXPECT_NEAR(s.elevation_aperture, 12.0 * kDeg, 1e-12);  // HF mode
  EXPECT_EQ(s.intensity_bits, 8);
  EXPECT_NO_THROW(s.validate());
  // Columns reversed: sonarmap column c = Oculus beam 255 − c.
  const OculusPing p = parseOculusPing(detail::ByteView(readTestData("oculus_m1200d/one_ping_8bit.raw"), "x"));
  for (int r : {0, 100, 702})
    for (int c : {0, 17, 255}) EXPECT_EQ(f.image.at(r, c), p.image.at(r, 255 - c));
  EXPECT_NEAR(f.metadata.at("frequency_hz"), 2098880.597, 1e-3);
  EXPECT_EQ(f.metadata.at("gain_percent"), 50.0);
  EXPECT_EQ(f.metadata.count("temperature_c"), 0u);  // the file's 2.6e-76 is not reported
  EXPECT_EQ(f.source, testData("oculus_m1200d/one_ping_8bit.raw") + "@0");
}

TEST(Oculus, ThreePings) {
  OculusReader reader(testData("oculus_m1200d/three_pings_8bit.raw"));
  SonarFrame f;
  std::vector<double> times;
  std::vector<std::uint32_t> ids;
  while (reader.next(f)) {
    times.push_back(f.time);
    ids.push_back(reader.lastPing().ping_id);
    EXPECT_EQ(f.sonar.beams, 256);
    EXPECT_EQ(f.sonar.range_bins, 703);
  }
  ASSERT_EQ(ids, (std::vector<std::uint32_t>{415323, 415324, 415325}));
  EXPECT_NEAR(times[1] - times[0], 0.062502130, 1e-9);
  EXPECT_NEAR(times[2] - times[1], 0.062502097, 1e-9);
  // The first ping of the three-ping file is the one-ping file's ping.
  const auto one = readTestData("oculus_m1200d/one_ping_8bit.raw"), three = readTestData("oculus_m1200d/three_pings_8bit.raw");
  EXPECT_TRUE(std::equal(one.begin(), one.end(), three.begin()));
}

TEST(Oculus, FactoryDetectsOculus) {
  EXPECT_EQ(detectSonarFormat(testData("oculus_m1200d/one_ping_8bit.raw")), SonarFormat::kOculus);
  auto reader = openSonarReader(testData("oculus_m1200d/three_pings_8bit.raw"));
  EXPECT_EQ(reader->format(), "oculus");
}

TEST(Oculus, TruncatedFilesAreClearErrors) {
  const auto bytes = readTestData("oculus_m1200d/three_pings_8bit.raw");
  for (std::size_t cut : {std::size_t{10}, std::size_t{100}, std::size_t{600}, std::size_t{182015}, std::size_t{182016 + 8},
                          std::size_t{182016 + 5000}, bytes.size() - 1}) {
    const std::string path = tempFile("cut_" + std::to_string(cut) + ".raw", {bytes.begin(), bytes.begin() + static_cast<std::ptrdiff_t>(cut)});
    const std::string msg = errorOf([&] { readOculusFile(path); });
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_NE(msg.find("truncated"), std::string::npos) << msg;
    const std::string offset = cut < 182016 ? "@0" : cut < 364032 ? "@182016" : "@364032";
    EXPECT_NE(msg.find(offset), std::string::npos) << cut << ": " << msg;
  }
}

TEST(Oculus, CorruptedFieldsAreClearErrors) {
  const auto good = readTestData("oculus_m1200d/three_pings_8bit.raw");
  struct Case {
    std::size_t at;
    std::uint32_t value;
    int width;
    const char* expect;
  };
  const std::size_t second = 182016;
  const std::vector<Case> cases = {
      {second + 0, 0x1234, 2, "oculusId"},
      {second + 10, 0x7fffffff, 4, "payloadSize"},
      {second + 10, 200000, 4, "messageSize"},
      {second + 118, 5, 4, "messageSize"},
      {second + 97, 3, 1, "dataSize"},
      {second + 106, 0, 2, "empty image"},
      {second + 108, 300, 2, "imageSize"},
      {second + 110, 100, 4, "imageOffset"},
      {second + 110, 4000, 4, "image data"},
      {second + 114, 1000, 4, "imageSize"},
      {second + 8, 7, 2, "msgVersion"},
  };
  for (const Case& c : cases) {
    auto bad = good;
    if (c.width == 1) bad[c.at] = static_cast<std::uint8_t>(c.value);
    if (c.width == 2) put16(bad, c.at, static_cast<std::uint16_t>(c.value));
    if (c.width == 4) put32(bad, c.at, c.value);
    const std::string path = tempFile("bad_" + std::to_string(c.at) + "_" + std::to_string(c.value) + ".raw", bad);
    const std::string msg = errorOf([&] { readOculusFile(path); });
    // The error names the file and the absolute offset of the offending field inside the second ping.
    const auto at = msg.find(path + "@");
    ASSERT_NE(at, std::string::npos) << msg;
    const std::size_t offset = std::stoull(msg.substr(at + path.size() + 1));
    EXPECT_GE(offset, second) << msg;
    EXPECT_LT(offset, 2 * second) << msg;
    EXPECT_NE(msg.find(c.expect), std::string::npos) << c.expect << " / " << msg;
  }
  // A non-monotonic bearing table is rejected by the sonar validation.
  auto bad = good;
  put16(bad, second + 122 + 2 * 10, 0);
  const std::string bearings_path = tempFile("bad_bearings.raw", bad);
  const std::string bearings_msg = errorOf([&] { readOculusFile(bearings_path); });
  EXPECT_NE(bearings_msg.find(bearings_path + "@182016"), std::string::npos) << bearings_msg;
  EXPECT_NE(bearings_msg.find("strictly increasing"), std::string::npos) << bearings_msg;
  // A non-finite range resolution.
  bad = good;
  putd(bad, second + 98, std::nan(""));
  EXPECT_NE(errorOf([&] { readOculusFile(tempFile("bad_res.raw", bad)); }).find("rangeResolution"), std::string::npos);
}

// A synthetic version-2 message: 16-bit samples with the per-row gain prefix.
std::vector<std::uint8_t> makeV2(int ranges, int beams, bool gain) {
  const std::size_t header = 202, bearings = 2 * static_cast<std::size_t>(beams);
  const std::size_t stride = (gain ? 4 : 0) + 2 * static_cast<std::size_t>(beams);
  const std::size_t image_offset = header + bearings + 6;  // a little padding, as real pings have
  const std::size_t total = image_offset + stride * static_cast<std::size_t>(ranges);
  std::vector<std::uint8_t> b(total, 0);
  put16(b, 0, 0x4f53);
  put16(b, 2, 42);
  put16(b, 6, 0x23);
  put16(b, 8, 2);
  put32(b, 10, static_cast<std::uint32_t>(total - 16));
  b[16] = 1;                          // LF
  b[20] = 0x01 | 0x02 | (gain ? 0x04 : 0) | 0x08;
  putd(b, 21, 10.0);                  // range
  putd(b, 29, 75.0);                  // gain
  put32(b, 89, 7);                    // pingId
  putd(b, 97, 1.2e6);                 // frequency
  putd(b, 105, 11.5);                 // temperature
  putd(b, 121, 90.0);                 // heading
  putd(b, 145, 1500.0);               // speed of sound used
  putd(b, 153, 123.456);              // pingStartTime (s)
  b[161] = 1;                         // 16 bit
  putd(b, 162, 0.01);                 // range resolution
  put16(b, 170, static_cast<std::uint16_t>(ranges));
  put16(b, 172, static_cast<std::uint16_t>(beams));
  put32(b, 190, static_cast<std::uint32_t>(image_offset));
  put32(b, 194, static_cast<std::uint32_t>(stride * static_cast<std::size_t>(ranges)));
  put32(b, 198, static_cast<std::uint32_t>(total));
  for (int j = 0; j < beams; ++j) put16(b, header + 2 * static_cast<std::size_t>(j), static_cast<std::uint16_t>(-2000 + j * 4000 / (beams - 1)));
  for (int r = 0; r < ranges; ++r) {
    const std::size_t row = image_offset + static_cast<std::size_t>(r) * stride;
    if (gain) put32(b, row, std::bit_cast<std::uint32_t>(1.0f + static_cast<float>(r)));
    for (int j = 0; j < beams; ++j)
      put16(b, row + (gain ? 4 : 0) + 2 * static_cast<std::size_t>(j), static_cast<std::uint16_t>(1000 * r + j));
  }
  return b;
}

TEST(Oculus, Version2SixteenBitWithGain) {
  for (bool gain : {false, true}) {
    const auto msg = makeV2(5, 4, gain);
    OculusReader reader(msg, "synthetic");
    SonarFrame f;
    ASSERT_TRUE(reader.next(f));
    const OculusPing& p = reader.lastPing();
    EXPECT_EQ(p.layout_version, 2);
    EXPECT_EQ(p.src_device_id, 42);
    EXPECT_EQ(p.ping_id, 7u);
    EXPECT_DOUBLE_EQ(p.heading, 90.0);
    EXPECT_DOUBLE_EQ(f.time, 123.456);
    EXPECT_EQ(f.sonar.intensity_bits, 16);
    EXPECT_NEAR(f.sonar.elevation_aperture, 20.0 * kDeg, 1e-12);  // LF
    EXPECT_NEAR(f.sonar.range_max, 0.05, 1e-12);
    EXPECT_NEAR(f.sonar.bearings.front(), -20.0 * kDeg, 1e-12);
    EXPECT_EQ(f.image.at(3, 0), 3000 + 3);  // column 0 = Oculus beam 3
    EXPECT_EQ(f.image.at(4, 3), 4000 + 0);
    EXPECT_EQ(f.metadata.at("temperature_c"), 11.5);
    if (gain) {
      ASSERT_EQ(p.row_gains.size(), 5u);
      EXPECT_EQ(p.row_gains[4], 5.0f);
      EXPECT_EQ(f.metadata.at("row_gain_max"), 5.0);
    } else {
      EXPECT_TRUE(p.row_gains.empty());
    }
    EXPECT_FALSE(reader.next(f));
  }
}

TEST(Oculus, SkipsOtherMessageTypes) {
  std::vector<std::uint8_t> status(16 + 20, 0);
  put16(status, 0, 0x4f53);
  put16(status, 6, 0x01);
  put32(status, 10, 20);
  auto stream = status;
  const auto ping = makeV2(3, 3, false);
  stream.insert(stream.end(), ping.begin(), ping.end());
  OculusReader reader(stream, "mixed");
  SonarFrame f;
  ASSERT_TRUE(reader.next(f));
  EXPECT_EQ(f.source, "mixed@36");
  EXPECT_FALSE(reader.next(f));
}

}  // namespace
}  // namespace sonarmap::io
