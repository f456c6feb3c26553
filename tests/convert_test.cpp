// Recording → SPEC §8 dataset directory (io/convert_dataset.h).
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "sonarmap/io/aris_writer.h"
#include "sonarmap/io/convert_dataset.h"
#include "sonarmap/io/oculus_reader.h"
#include "sonarmap/io/png_image.h"
#include "sonarmap/io/sonar_yaml.h"
#include "test_data.h"

namespace sonarmap::io {
namespace {
namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sonarmap_convert_test_" + std::to_string(::getpid())) / name;
  fs::remove_all(d);
  fs::create_directories(d.parent_path());
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

const std::string kOculus = std::string(SONARMAP_TEST_DATA_DIR) + "/oculus_m1200d/three_pings_8bit.raw";

TEST(Convert, OculusToDatasetWithStaticPose) {
  const fs::path out = freshDir("oculus");
  OculusReader reader(kOculus);
  const ConvertResult r = convertToDataset(reader, out.string());
  EXPECT_EQ(r.frames, 3u);
  EXPECT_TRUE(r.static_pose);
  ASSERT_EQ(r.sensor_ids, std::vector<std::string>{"oculus"});
  const YAML::Node root = YAML::LoadFile((out / "dataset.yaml").string());
  EXPECT_EQ(root["format"].as<std::string>(), "sonarmap-dataset/1");
  EXPECT_EQ(root["world_frame"].as<std::string>(), "ENU");
  EXPECT_NE(slurp(out / "dataset.yaml").find("STATIC IDENTITY"), std::string::npos);
  const SonarDescription s = loadSonarsFile((out / "dataset.yaml").string()).at(0);
  const auto frames = readOculusFile(kOculus);
  EXPECT_EQ(s.beams, 256);
  EXPECT_EQ(s.range_bins, 703);
  EXPECT_NEAR(s.range_max, frames[0].sonar.range_max, 1e-12);
  for (std::size_t b = 0; b < 256; ++b) EXPECT_NEAR(s.bearings[b], frames[0].sonar.bearings[b], 1e-12);
  EXPECT_NEAR(s.elevation_aperture, frames[0].sonar.elevation_aperture, 1e-12);
  // Images come back bit-exact.
  for (int i = 0; i < 3; ++i) {
    char name[32];
    std::snprintf(name, sizeof name, "images/%06d.png", i);
    const GreyPng png = readGreyPng((out / name).string());
    EXPECT_EQ(png.bit_depth, 8);
    EXPECT_EQ(png.image, frames[static_cast<std::size_t>(i)].image);
  }
  // frames.csv rows in order, poses.csv covers them with an identity pose.
  std::istringstream fr(slurp(out / "frames.csv"));
  std::string line;
  std::getline(fr, line);
  EXPECT_EQ(line, "t,sensor,image");
  std::getline(fr, line);
  EXPECT_EQ(line.substr(line.find(',')), ",oculus,images/000000.png");
  EXPECT_NEAR(std::stod(line), frames[0].time, 1e-9);
  std::istringstream po(slurp(out / "poses.csv"));
  std::getline(po, line);
  EXPECT_EQ(line, "t,x,y,z,qw,qx,qy,qz");
  std::getline(po, line);
  EXPECT_LT(std::stod(line), frames[0].time);
  EXPECT_EQ(line.substr(line.find(',')), ",0,0,0,1,0,0,0");
  std::getline(po, line);
  EXPECT_GT(std::stod(line), frames[2].time);
  // A second conversion into the same folder needs overwrite.
  OculusReader again(kOculus);
  EXPECT_THROW(convertToDataset(again, out.string()), std::runtime_error);
  OculusReader again2(kOculus);
  ConvertOptions o;
  o.overwrite = true;
  o.max_frames = 1;
  EXPECT_EQ(convertToDataset(again2, out.string(), o).frames, 1u);
}

TEST(Convert, PosesFileIsCheckedAndCopied) {
  const fs::path dir = freshDir("poses");
  fs::create_directories(dir);
  const auto frames = readOculusFile(kOculus);
  const std::string good = (dir / "good.csv").string();
  std::ofstream(good) << "t,x,y,z,roll,pitch,yaw\n" << frames[0].time - 0.5 << ",0,0,0,0,0,0\n" << frames[2].time + 0.5 << ",1,0,0,0,0,0.1\n";
  ConvertOptions o;
  o.poses_path = good;
  OculusReader r1(kOculus);
  const ConvertResult r = convertToDataset(r1, (dir / "ds").string(), o);
  EXPECT_FALSE(r.static_pose);
  EXPECT_EQ(slurp(dir / "ds" / "poses.csv"), slurp(good));
  // The optional std columns (docs/formats.md) pass through; an unknown or repeated column does not.
  const std::string with_std = (dir / "std.csv").string();
  std::ofstream(with_std) << "t,x,y,z,roll,pitch,yaw,pos_std_m,yaw_std_rad\n" << frames[0].time - 0.5 << ",0,0,0,0,0,0,0.3,0.01\n"
                          << frames[2].time + 0.5 << ",1,0,0,0,0,0.1,0.4,0.02\n";
  o.poses_path = with_std;
  o.overwrite = true;
  OculusReader r_std(kOculus);
  convertToDataset(r_std, (dir / "ds").string(), o);
  EXPECT_EQ(slurp(dir / "ds" / "poses.csv"), slurp(with_std));
  for (const std::string header : {"t,x,y,z,roll,pitch,yaw,speed", "t,x,y,z,roll,pitch,yaw,pos_std_m,pos_std_m"}) {
    std::ofstream(with_std) << header << "\n" << frames[0].time - 0.5 << ",0,0,0,0,0,0,0,0\n";
    OculusReader r_bad(kOculus);
    EXPECT_THROW(convertToDataset(r_bad, (dir / "ds").string(), o), std::runtime_error) << header;
  }
  o.overwrite = false;
  // A record that does not cover the frames is an error naming the file.
  const std::string shortp = (dir / "short.csv").string();
  std::ofstream(shortp) << "t,x,y,z,qw,qx,qy,qz\n" << frames[0].time << ",0,0,0,1,0,0,0\n" << frames[1].time << ",0,0,0,1,0,0,0\n";
  o.poses_path = shortp;
  o.overwrite = true;
  OculusReader r2(kOculus);
  try {
    convertToDataset(r2, (dir / "ds").string(), o);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("short.csv"), std::string::npos) << e.what();
  }
  // Bad header / non-increasing times.
  const std::string bad = (dir / "bad.csv").string();
  std::ofstream(bad) << "time,x,y,z\n1,2,3,4\n";
  o.poses_path = bad;
  OculusReader r3(kOculus);
  EXPECT_THROW(convertToDataset(r3, (dir / "ds").string(), o), std::runtime_error);
  std::ofstream(bad) << "t,x,y,z,qw,qx,qy,qz\n5,0,0,0,1,0,0,0\n5,0,0,0,1,0,0,0\n";
  OculusReader r4(kOculus);
  try {
    convertToDataset(r4, (dir / "ds").string(), o);
    ADD_FAILURE() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("bad.csv:3"), std::string::npos) << e.what();
  }
}

TEST(Convert, ArisRangeChangeMakesSecondSensor) {
  std::vector<ArisWriteFrame> frames(3);
  for (std::size_t i = 0; i < 3; ++i) {
    frames[i].image = PolarImage(40, 64, static_cast<float>(i));
    frames[i].frame_time_us = 1000000 * (i + 1);
    frames[i].sample_start_delay_us = i < 2 ? 2000 : 3000;
  }
  const fs::path dir = freshDir("aris");
  fs::create_directories(dir);
  writeArisFile((dir / "x.aris").string(), frames);
  auto reader = openSonarReader((dir / "x.aris").string());
  const ConvertResult r = convertToDataset(*reader, (dir / "ds").string());
  EXPECT_EQ(r.sensor_ids, (std::vector<std::string>{"aris", "aris_2"}));
  const std::string csv = slurp(dir / "ds" / "frames.csv");
  EXPECT_NE(csv.find("3.000000000,aris_2,images/000002.png"), std::string::npos) << csv;
}

}  // namespace
}  // namespace sonarmap::io
