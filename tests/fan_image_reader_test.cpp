// Cartesian fan images as a recording (io::FanImageReader): a polar image drawn as a fan and read
// back comes out as the polar image, through the same openSonarReader + convertToDataset calls that
// `sonarmap convert` makes; bad folders fail naming the file, line or field.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <functional>
#include <numbers>
#include <sstream>
#include <string>

#include "sonarmap/image/fan_resample.h"
#include "sonarmap/io/convert_dataset.h"
#include "sonarmap/io/dataset.h"
#include "sonarmap/io/fan_image_reader.h"
#include "sonarmap/io/png_image.h"
#include "sonarmap/io/sonar_yaml.h"

namespace sonarmap {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;

// A non-uniform bearing table (spacing grows towards the edges), so a linear index formula would
// put the beams elsewhere.
SonarDescription fanSonar() {
  SonarDescription s = SonarDescription::Uniform("fan_test", 48, 60 * kDeg, 120, 0.5, 8.0, 12 * kDeg, 8);
  for (int b = 0; b < 48; ++b) {
    const double u = (b + 0.5) / 48.0 * 2.0 - 1.0;
    s.bearings[static_cast<std::size_t>(b)] = 30 * kDeg * (0.5 * u + 0.5 * u * u * u);
  }
  s.validate();
  return s;
}

// Smooth in range and azimuth, 40 … 200: far above the PNG's rounding of ½.
PolarImage smoothPolar(const SonarDescription& s, double phase) {
  PolarImage polar(s.range_bins, s.beams);
  for (int i = 0; i < s.range_bins; ++i)
    for (int b = 0; b < s.beams; ++b)
      polar.at(i, b) = static_cast<float>(120 + 80 * std::sin(0.5 * s.binCentre(i) + phase) *
                                                    std::cos(3 * s.bearings[static_cast<std::size_t>(b)]));
  return polar;
}

struct FanFolder {
  fs::path dir;
  explicit FanFolder(const std::string& name) : dir(fs::temp_directory_path() / (name + "_" + std::to_string(::getpid()))) {
    fs::remove_all(dir);
    fs::create_directories(dir / "png");
  }
  ~FanFolder() { fs::remove_all(dir); }
  void write(const std::string& file, const std::string& text) const { std::ofstream(dir / file) << text; }
  // fan.yaml with the sensor entry indented under `sensor:` and the given `fan:` block.
  void writeFanYaml(const SonarDescription& s, const std::string& fan_block) const {
    std::stringstream sensor(io::sonarToYamlText(s)), yaml;
    yaml << "format: sonarmap-fan-images/1\nsensor:\n";
    for (std::string line; std::getline(sensor, line);) yaml << "  " << line << "\n";
    yaml << fan_block;
    write("fan.yaml", yaml.str());
  }
};

double worstInterior(const PolarImage& a, const PolarImage& b) {
  double worst = 0;
  for (int i = 2; i < a.rows() - 2; ++i)
    for (int j = 2; j < a.cols() - 2; ++j) worst = std::max(worst, std::abs(static_cast<double>(a.at(i, j)) - b.at(i, j)));
  return worst;
}

TEST(FanImageReader, EnclosingFansConvertBackToThePolarImages) {
  const SonarDescription s = fanSonar();
  const FanGeometry g = FanGeometry::enclosing(s, 0.01);  // finer than the 6.25 cm bins and the beams
  FanFolder f("sonarmap_fan_reader");
  f.writeFanYaml(s, "fan: {metres_per_pixel: 0.01}\n");
  std::string frames = "t,image\n";
  for (int k = 0; k < 3; ++k) {
    io::writeGreyPng((f.dir / ("png/" + std::to_string(k) + ".png")).string(), polarToFan(smoothPolar(s, k), s, g), 8);
    frames += std::to_string(10.0 + 0.5 * k) + ",png/" + std::to_string(k) + ".png\n";
  }
  f.write("frames.csv", frames);

  ASSERT_EQ(io::detectSonarFormat(f.dir.string()), io::SonarFormat::kFan);
  ASSERT_EQ(io::detectSonarFormat((f.dir / "fan.yaml").string()), io::SonarFormat::kFan);
  auto reader = io::openSonarReader(f.dir.string());
  EXPECT_EQ(reader->format(), "fan");
  io::SonarFrame frame;
  for (int k = 0; k < 3; ++k) {
    ASSERT_TRUE(reader->next(frame));
    EXPECT_DOUBLE_EQ(frame.time, 10.0 + 0.5 * k);
    EXPECT_EQ(frame.sonar.beams, s.beams);
    ASSERT_EQ(frame.image.rows(), s.range_bins);
    ASSERT_EQ(frame.image.cols(), s.beams);
    // Two bilinear resamplings and an 8-bit rounding: within 1.5 of a signal spanning 160.
    EXPECT_LT(worstInterior(frame.image, smoothPolar(s, k)), 1.5) << "frame " << k;
  }
  EXPECT_FALSE(reader->next(frame));

  // What `sonarmap convert` does with it: a dataset whose images are the polar frames.
  const fs::path out = f.dir / "dataset";
  auto again = io::openSonarReader(f.dir.string());
  const io::ConvertResult r = io::convertToDataset(*again, out.string());
  EXPECT_EQ(r.frames, 3u);
  const io::Dataset d = io::readDataset(out.string());
  ASSERT_EQ(d.frames.size(), 3u);
  const io::GreyPng first = io::readGreyPng((out / d.frames[0].image).string());
  EXPECT_LT(worstInterior(first.image, smoothPolar(s, 0)), 1.5 + 0.5);  // + the dataset PNG's rounding
}

TEST(FanImageReader, AnExplicitApexReadsAFanFramedOtherwise) {
  const SonarDescription s = fanSonar();
  FanGeometry g = FanGeometry::enclosing(s, 0.01);
  g.rows += 40, g.cols += 60, g.apex_row += 25, g.apex_col += 30;  // a margin around the fan
  FanFolder f("sonarmap_fan_reader_apex");
  std::ostringstream fan;
  fan.precision(17);
  fan << "fan: {metres_per_pixel: 0.01, apex_row: " << g.apex_row << ", apex_col: " << g.apex_col << "}\n";
  f.writeFanYaml(s, fan.str());
  io::writeGreyPng((f.dir / "png/a.png").string(), polarToFan(smoothPolar(s, 0), s, g), 8);
  f.write("frames.csv", "t,image\n1.0,png/a.png\n");
  io::FanImageReader reader(f.dir.string());
  io::SonarFrame frame;
  ASSERT_TRUE(reader.next(frame));
  EXPECT_LT(worstInterior(frame.image, smoothPolar(s, 0)), 1.5);
}

void expectError(const std::function<void()>& f, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "no error; expected one containing '" << needle << "'";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
  }
}

TEST(FanImageReader, BadFoldersNameTheFileLineOrField) {
  const SonarDescription s = fanSonar();
  FanFolder f("sonarmap_fan_reader_bad");
  const std::string dir = f.dir.string();
  f.write("frames.csv", "t,image\n1.0,png/missing.png\n");
  f.writeFanYaml(s, "fan: {metres_per_pixel: 0.01, apex_row: 3}\n");
  expectError([&] { io::FanImageReader r(dir); }, "apex_row and apex_col together");
  f.writeFanYaml(s, "fan: {metres_per_pixel: -1}\n");
  expectError([&] { io::FanImageReader r(dir); }, "fan.metres_per_pixel");
  f.writeFanYaml(s, "fan: {metres_per_pixel: 0.01, pixel_size: 2}\n");
  expectError([&] { io::FanImageReader r(dir); }, "pixel_size");
  f.writeFanYaml(s, "");
  expectError([&] { io::FanImageReader r(dir); }, "fan: missing");
  f.write("fan.yaml", "format: sonarmap-fan-images/2\n");
  expectError([&] { io::FanImageReader r(dir); }, "format");

  f.writeFanYaml(s, "fan: {metres_per_pixel: 0.01}\n");
  {
    io::FanImageReader r(dir);
    io::SonarFrame frame;
    expectError([&] { r.next(frame); }, "frames.csv:2");  // the PNG is missing: names the line
  }
  // An image of the wrong size for the enclosing fan names the PNG and both sizes.
  io::writeGreyPng((f.dir / "png/small.png").string(), PolarImage(10, 12), 8);
  f.write("frames.csv", "t,image\n1.0,png/small.png\n");
  {
    io::FanImageReader r(dir);
    io::SonarFrame frame;
    expectError([&] { r.next(frame); }, "small.png: 12 × 10 pixels");
  }
  f.write("frames.csv", "t,picture\n1.0,png/small.png\n");
  expectError([&] { io::FanImageReader r(dir); }, "frames.csv: needs columns t and image");
}

}  // namespace
}  // namespace sonarmap
