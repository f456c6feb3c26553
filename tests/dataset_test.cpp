#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <numbers>

#include "sonarmap/geometry/pose_record.h"
#include "sonarmap/io/dataset.h"
#include "sonarmap/io/sonar_yaml.h"
#include "sonarmap/io/yaml_error.h"

namespace sonarmap::io {
namespace {
namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;

struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("sonarmap-ds-" + std::to_string(::testing::UnitTest::GetInstance()->random_seed()) +
                                        "-" + ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
  void write(const std::string& name, const std::string& text) const { std::ofstream(path / name) << text; }
};

Dataset sampleDataset(const std::string& dir) {
  Dataset d;
  d.directory = dir;
  auto s = SonarDescription::Uniform("horizontal", 64, 90 * kDeg, 200, 0.5, 60.0, 15 * kDeg, 16,
                                     Pose::FromRollPitchYaw({0.5, 0, -0.1}, {0, 15 * kDeg, 0}));
  auto v = SonarDescription::Uniform("vertical", 32, 45 * kDeg, 100, 0.5, 40.0, 15 * kDeg, 8,
                                     Pose::FromRollPitchYaw({0.4, 0, -0.2}, {90 * kDeg, 10 * kDeg, 0}));
  v.bearings[3] += 0.1 * kDeg;  // non-uniform
  d.sensors = {s, v};
  std::vector<TimedPose> poses;
  for (int i = 0; i < 11; ++i) poses.push_back({i * 0.5, Pose::FromRollPitchYaw({i * 0.2, 1.0, -3.0}, {0.01 * i, 0.0, 0.1 * i})});
  d.poses = PoseRecord(poses);
  d.frames = {{0.25, "horizontal", "images/h0.png"}, {0.3, "vertical", "images/v0.png"}};
  return d;
}

TEST(Dataset, WriteReadRoundTrip) {
  TempDir dir;
  const Dataset d = sampleDataset(dir.path.string());
  writeDatasetIndex(d);
  const Dataset r = readDataset(dir.path.string());
  ASSERT_EQ(r.sensors.size(), 2u);
  EXPECT_EQ(r.sensors[1].id, "vertical");
  for (size_t b = 0; b < d.sensors[1].bearings.size(); ++b) EXPECT_NEAR(r.sensors[1].bearings[b], d.sensors[1].bearings[b], 1e-12);
  EXPECT_TRUE(r.sensors[1].mounting.rotation().isApprox(d.sensors[1].mounting.rotation(), 1e-12));
  EXPECT_EQ(r.sensors[0].intensity_bits, 16);
  ASSERT_EQ(r.poses.samples().size(), 11u);
  EXPECT_TRUE(r.poses.at(2.25, 1.0).position().isApprox(d.poses.at(2.25, 1.0).position(), 1e-12));
  ASSERT_EQ(r.frames.size(), 2u);
  EXPECT_EQ(r.frames[1].image, "images/v0.png");
}

TEST(Dataset, RollPitchYawPosesAndErrorsNameTheLine) {
  TempDir dir;
  Dataset d = sampleDataset(dir.path.string());
  writeDatasetIndex(d);
  dir.write("poses.csv", "t,x,y,z,roll,pitch,yaw\n0,0,0,0,0,0.1,0\n1,1,0,0,0,0.1,0\n");
  const Dataset r = readDataset(dir.path.string());
  EXPECT_NEAR(r.poses.at(0.5, 2.0).rollPitchYaw().pitch, 0.1, 1e-12);
  dir.write("poses.csv", "t,x,y,z,roll,pitch,yaw\n0,0,0,0,0,0.1,0\n1,1,zero,0,0,0.1,0\n");
  try {
    readDataset(dir.path.string());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("poses.csv: line 3: column 'y'"), std::string::npos) << e.what();
  }
  dir.write("poses.csv", "t,x,y,z,roll,pitch,yaw\n1,0,0,0,0,0.1,0\n1,1,0,0,0,0.1,0\n");
  EXPECT_THROW(readDataset(dir.path.string()), std::runtime_error);
}

TEST(Dataset, RejectsUnknownKeysSensorsAndFormats) {
  TempDir dir;
  writeDatasetIndex(sampleDataset(dir.path.string()));
  dir.write("frames.csv", "t,sensor,image\n0.2,sideways,images/x.png\n");
  try {
    readDataset(dir.path.string());
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("unknown sensor 'sideways'"), std::string::npos);
  }
  dir.write("dataset.yaml", "format: sonarmap-dataset/1\ncolour: blue\nsensors: []\n");
  try {
    readDataset(dir.path.string());
    FAIL();
  } catch (const YamlError& e) {
    EXPECT_NE(std::string(e.what()).find("colour"), std::string::npos);
  }
  dir.write("dataset.yaml", "format: sonarmap-dataset/9\nsensors: []\n");
  EXPECT_THROW(readDataset(dir.path.string()), std::runtime_error);
}

TEST(SonarYaml, ValidationErrorsNameFieldAndLine) {
  TempDir dir;
  dir.write("s.yaml", "id: h\nbeams: 3\nrange_bins: 10\nrange_max_m: 5\nbearings_deg: [-10, 0, 0]\nelevation_aperture_deg: 12\n");
  try {
    loadSonarFile((dir.path / "s.yaml").string());
    FAIL();
  } catch (const YamlError& e) {
    EXPECT_NE(std::string(e.what()).find("bearings_deg[2]"), std::string::npos) << e.what();
  }
  dir.write("s.yaml", "id: h\nbeams: 3\nrange_bins: 10\nrange_max_m: 5\nfov_deg: 60\nelevation_aperture_deg: 12\nbeam_width: 1\n");
  try {
    loadSonarFile((dir.path / "s.yaml").string());
    FAIL();
  } catch (const YamlError& e) {
    EXPECT_NE(std::string(e.what()).find("beam_width"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("line 7"), std::string::npos) << e.what();
  }
  dir.write("s.yaml", "id: h\nbeams: 3\nrange_bins: 10\nrange_max_m: .nan\nfov_deg: 60\nelevation_aperture_deg: 12\n");
  EXPECT_THROW(loadSonarFile((dir.path / "s.yaml").string()), YamlError);
  dir.write("s.yaml", "id: h\nbeams: [3\n");
  EXPECT_THROW(loadSonarFile((dir.path / "s.yaml").string()), YamlError);
}

// The text and file interface (sonar_yaml.h exposes no parser types): an entry printed as text reads
// back to the same sensor; a dataset.yaml gives its sensors list; errors name the context and line.
TEST(SonarYaml, TextRoundTripAndSensorLists) {
  TempDir dir;
  const Dataset d = sampleDataset(dir.path.string());
  for (const SonarDescription& s : d.sensors) {
    const SonarDescription back = parseSonarYaml(sonarToYamlText(s), "<text>");
    EXPECT_EQ(back.id, s.id);
    EXPECT_EQ(back.beams, s.beams);
    EXPECT_EQ(back.range_bins, s.range_bins);
    ASSERT_EQ(back.bearings.size(), s.bearings.size());
    for (std::size_t i = 0; i < s.bearings.size(); ++i) EXPECT_NEAR(back.bearings[i], s.bearings[i], 1e-12);
    EXPECT_TRUE(back.mounting.position().isApprox(s.mounting.position(), 1e-12));
    EXPECT_LT(back.mounting.rotation().angularDistance(s.mounting.rotation()), 1e-12);  // through degrees: not bit for bit
  }
  writeDatasetIndex(d);
  const std::vector<SonarDescription> listed = loadSonarsFile((dir.path / "dataset.yaml").string());
  ASSERT_EQ(listed.size(), 2u);
  EXPECT_EQ(listed[1].id, "vertical");
  EXPECT_EQ(sonarToYamlText(listed[1]), sonarToYamlText(parseSonarYaml(sonarToYamlText(d.sensors[1]), "<text>")));  // same reader
  dir.write("one.yaml", sonarToYamlText(d.sensors[0]));
  ASSERT_EQ(loadSonarsFile((dir.path / "one.yaml").string()).size(), 1u);
  try {
    parseSonarYaml("id: h\nbeams: [3\n", "my sonar");
    FAIL() << "no error for a YAML syntax error";
  } catch (const YamlError& e) {
    EXPECT_NE(std::string(e.what()).find("my sonar: line "), std::string::npos) << e.what();
  }
  dir.write("list.yaml", "sensors:\n  - {id: a, beams: 2}\n");
  try {
    loadSonarsFile((dir.path / "list.yaml").string());
    FAIL() << "an incomplete entry was accepted";
  } catch (const YamlError& e) {
    EXPECT_NE(std::string(e.what()).find("sensors[0]"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(".range_bins (line 2): missing"), std::string::npos) << e.what();  // a required key
  }
}

TEST(PoseRecord, InterpolatesAndRejectsGapsAndOutside) {
  PoseRecord r({{0.0, Pose::FromRollPitchYaw({0, 0, 0}, {0, 0, 0})},
                {1.0, Pose::FromRollPitchYaw({1, 0, 0}, {0, 0, 0.5})},
                {5.0, Pose::FromRollPitchYaw({2, 0, 0}, {0, 0, 0.5})}});
  EXPECT_NEAR(r.at(0.5, 1.0).position().x(), 0.5, 1e-12);
  EXPECT_NEAR(r.at(0.5, 1.0).rollPitchYaw().yaw, 0.25, 1e-12);
  EXPECT_THROW(r.at(2.0, 1.0), PoseLookupError);  // gap of 4 s
  EXPECT_NO_THROW(r.at(2.0, 5.0));
  EXPECT_THROW(r.at(-0.1, 1.0), PoseLookupError);
  EXPECT_THROW(r.at(5.1, 10.0), PoseLookupError);
}

TEST(Geodetic, LocalTangentPlaneAgreesWithSmallDistances) {
  const GeodeticOrigin o{45.0, 7.0, 0.0};
  // 0.001° of latitude ≈ 111.1 m north at 45°; depth 10 m → 10 m below.
  const Vec3 enu = geodeticToLocal(o, WorldFrame::kENU, 45.001, 7.0, 10.0);
  EXPECT_NEAR(enu.y(), 111.13, 0.05);
  EXPECT_NEAR(enu.x(), 0.0, 1e-6);
  EXPECT_NEAR(enu.z(), -10.0, 1e-3);
  const Vec3 ned = geodeticToLocal(o, WorldFrame::kNED, 45.001, 7.0, 10.0);
  EXPECT_NEAR(ned.x(), enu.y(), 1e-9);
  EXPECT_NEAR(ned.z(), 10.0, 1e-3);
}

}  // namespace
}  // namespace sonarmap::io
