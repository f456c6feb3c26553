// Bags round trip: a simulated sequence is written as a bag with the rosbag API (images, PoseStamped,
// /tf, /tf_static), converted back with `sonarmap convert BAG`, and the dataset compared with the
// source: same sensors, same frames in the same order with the same pixels, same poses (times to the
// bag's nanosecond resolution). Then `sonarmap map BAG` against `sonarmap map` of the converted
// dataset (bit-identical map), and bad bags (backwards stamps, wrong image size, missing topic).
#include <geometry_msgs/PoseStamped.h>
#include <gtest/gtest.h>
#include <nav_msgs/Odometry.h>
#include <rosbag/bag.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "sonarmap/io/dataset.h"
#include "sonarmap/io/map_file.h"
#include "sonarmap/io/png_image.h"
#include "sonarmap/io/sonar_yaml.h"
#include "sonarmap/ros1/bag_dataset.h"
#include "sonarmap/ros1/messages.h"
#include "sonarmap/sim/scenario.h"

namespace sonarmap::ros1 {
namespace {
namespace fs = std::filesystem;

struct TempDir {
  fs::path path;
  TempDir() {
    std::string t = (fs::temp_directory_path() / "sonarmap-rosbag-test-XXXXXX").string();
    path = ::mkdtemp(t.data());
  }
  ~TempDir() { fs::remove_all(path); }
};

int runCli(const std::string& args, const fs::path& log) {
  return std::system((std::string(SONARMAP_CLI) + " " + args + " >" + log.string() + " 2>&1").c_str());
}
std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

io::Dataset simulate(const std::string& scenario, int frames, const fs::path& dir) {
  sim::Scenario sc = sim::loadScenario(scenario);
  sim::SimulationOptions o;
  o.frames = frames;
  o.seed = 3;
  sim::simulateDataset(sc, dir.string(), o);
  return io::readDataset(dir.string());
}

std::string writeSonarYaml(const SonarDescription& s, const fs::path& path) {
  std::ofstream(path) << io::sonarToYamlText(s) << "\n";
  return path.string();
}

// The bag's time resolution: ros::Time holds integer nanoseconds.
constexpr double kStampTolerance = 0.6e-9;

void expectSameDataset(const io::Dataset& a, const io::Dataset& b) {
  ASSERT_EQ(a.sensors.size(), b.sensors.size());
  for (std::size_t i = 0; i < a.sensors.size(); ++i) {
    EXPECT_EQ(io::sonarToYamlText(a.sensors[i]), io::sonarToYamlText(b.sensors[i])) << a.sensors[i].id;
  }
  EXPECT_EQ(a.world_frame, b.world_frame);
  const auto& pa = a.poses.samples();
  const auto& pb = b.poses.samples();
  ASSERT_EQ(pa.size(), pb.size());
  for (std::size_t i = 0; i < pa.size(); ++i) {
    EXPECT_NEAR(pa[i].time, pb[i].time, kStampTolerance) << "pose " << i;
    EXPECT_EQ(pa[i].pose.position(), pb[i].pose.position()) << "pose " << i;
    EXPECT_EQ(pa[i].pose.rotation().coeffs(), pb[i].pose.rotation().coeffs()) << "pose " << i;
  }
  ASSERT_EQ(a.frames.size(), b.frames.size());
  for (std::size_t i = 0; i < a.frames.size(); ++i) {
    EXPECT_EQ(a.frames[i].sensor, b.frames[i].sensor) << "frame " << i;
    EXPECT_NEAR(a.frames[i].time, b.frames[i].time, kStampTolerance) << "frame " << i;
    const io::GreyPng ia = io::readGreyPng(a.imagePath(a.frames[i]));
    const io::GreyPng ib = io::readGreyPng(b.imagePath(b.frames[i]));
    EXPECT_EQ(ia.image, ib.image) << "frame " << i;
    EXPECT_EQ(ia.bit_depth, ib.bit_depth) << "frame " << i;
  }
}

std::string imageArgs(const io::Dataset& d, const BagWriteOptions& o, const fs::path& dir, bool with_sonar) {
  std::string args;
  for (const auto& s : d.sensors) {
    args += " --image-topic " + imageTopicFor(o, s.id);
    if (with_sonar) args += " --sonar " + writeSonarYaml(s, dir / (s.id + ".yaml"));
  }
  return args;
}

TEST(RosBag, LakebedImagesAndPoseStampedRoundTrip) {
  TempDir tmp;
  const io::Dataset source = simulate("lakebed", 4, tmp.path / "sim");
  BagWriteOptions o;
  writeDatasetBag(source, (tmp.path / "seq.bag").string(), o);
  const std::string args = "convert " + (tmp.path / "seq.bag").string() + " -o " + (tmp.path / "conv").string() +
                           imageArgs(source, o, tmp.path, true) + " --pose-topic " + o.pose_topic;
  ASSERT_EQ(runCli(args, tmp.path / "log"), 0) << slurp(tmp.path / "log");
  expectSameDataset(source, io::readDataset((tmp.path / "conv").string()));

  // `map BAG` reads through the same reader: the map equals `map` of the converted dataset.
  // Coarse voxels: the test is about the input path, not the map's detail.
  std::ofstream(tmp.path / "coarse.yaml") << "map: {voxel_size_m: 0.4}\n";
  const std::string config = " -c " + (tmp.path / "coarse.yaml").string();
  ASSERT_EQ(runCli("map " + (tmp.path / "seq.bag").string() + " -o " + (tmp.path / "m_bag").string() + " -q --no-voxels-csv" + config +
                       imageArgs(source, o, tmp.path, true) + " --pose-topic " + o.pose_topic,
                   tmp.path / "log"),
            0)
      << slurp(tmp.path / "log");
  ASSERT_EQ(runCli("map " + (tmp.path / "conv").string() + " -o " + (tmp.path / "m_ds").string() + " -q --no-voxels-csv" + config, tmp.path / "log"), 0)
      << slurp(tmp.path / "log");
  const map::OccupancyMap from_bag = io::loadMap((tmp.path / "m_bag" / "map.vdb").string());
  const map::OccupancyMap from_dataset = io::loadMap((tmp.path / "m_ds" / "map.vdb").string());
  EXPECT_GT(from_bag.countObserved(), 0u);
  EXPECT_EQ(io::mapChecksum(from_bag), io::mapChecksum(from_dataset));
  EXPECT_EQ(from_bag.countOccupied(), from_dataset.countOccupied());
}

TEST(RosBag, BridgeTwoSonarsProjectedSonarImageAndTfRoundTrip) {
  TempDir tmp;
  const io::Dataset source = simulate("bridge", 3, tmp.path / "sim");
  ASSERT_EQ(source.sensors.size(), 2u);
  BagWriteOptions o;
  o.image_type = BagImageType::kProjectedSonarImage;
  o.pose_topic.clear();  // poses only on /tf
  writeDatasetBag(source, (tmp.path / "seq.bag").string(), o);
  // The sensor YAMLs give ids and mounting; the geometry in every message must match them.
  const std::string args = "convert " + (tmp.path / "seq.bag").string() + " -o " + (tmp.path / "conv").string() +
                           imageArgs(source, o, tmp.path, true) + " --pose-topic /tf --world-frame world --vehicle-frame base_link";
  ASSERT_EQ(runCli(args, tmp.path / "log"), 0) << slurp(tmp.path / "log");
  expectSameDataset(source, io::readDataset((tmp.path / "conv").string()));
}

TEST(RosBag, ProjectedSonarImageWithoutSensorYamlTakesTheGeometryFromTheMessages) {
  TempDir tmp;
  const io::Dataset source = simulate("lakebed", 2, tmp.path / "sim");
  BagWriteOptions o;
  o.image_type = BagImageType::kProjectedSonarImage;
  writeDatasetBag(source, (tmp.path / "seq.bag").string(), o);
  const std::string topic = imageTopicFor(o, source.sensors[0].id);
  ASSERT_EQ(runCli("convert " + (tmp.path / "seq.bag").string() + " -o " + (tmp.path / "conv").string() + " --image-topic " + topic +
                       " --pose-topic " + o.pose_topic,
                   tmp.path / "log"),
            0)
      << slurp(tmp.path / "log");
  const io::Dataset d = io::readDataset((tmp.path / "conv").string());
  ASSERT_EQ(d.sensors.size(), 1u);
  const SonarDescription& s = d.sensors[0];
  const SonarDescription& ref = source.sensors[0];
  EXPECT_EQ(s.id, "sonarmap_" + ref.id + "_image");
  EXPECT_EQ(s.beams, ref.beams);
  EXPECT_EQ(s.range_bins, ref.range_bins);
  EXPECT_NEAR(s.range_min, ref.range_min, 1e-4);  // float32 ranges in the message
  EXPECT_NEAR(s.range_max, ref.range_max, 1e-4);
  EXPECT_NEAR(s.elevation_aperture, ref.elevation_aperture, 1e-6);
  ASSERT_EQ(d.frames.size(), source.frames.size());
  EXPECT_EQ(io::readGreyPng(d.imagePath(d.frames[1])).image, io::readGreyPng(source.imagePath(source.frames[1])).image);
}

// A hand-made bag: Odometry poses, one frame of the wrong size, then a backwards stamp.
TEST(RosBag, BadBagsFailWithTheTopicAndMessage) {
  TempDir tmp;
  const SonarDescription s = SonarDescription::Uniform("fls", 8, 1.0, 6, 1.0, 7.0, 0.2);
  const std::string yaml = writeSonarYaml(s, tmp.path / "fls.yaml");
  auto makeBag = [&](const fs::path& path, int bad_width_at, bool backwards) {
    rosbag::Bag bag;
    bag.open(path.string(), rosbag::bagmode::Write);
    for (int i = 0; i < 10; ++i) {
      nav_msgs::Odometry odo;
      odo.header.stamp = toRosTime(1.0 + 0.1 * i);
      odo.pose.pose.orientation.w = 1.0;
      odo.pose.pose.position.x = 0.1 * i;
      bag.write("/odom", odo.header.stamp, odo);
    }
    for (int i = 0; i < 4; ++i) {
      sensor_msgs::Image m = polarImageToMsg(PolarImage(6, i == bad_width_at ? 7 : 8, 9.0f), 8);
      m.header.stamp = toRosTime(backwards && i == 3 ? 1.05 : 1.1 + 0.2 * i);
      bag.write("/img", toRosTime(1.1 + 0.2 * i), m);
    }
    bag.close();
  };
  makeBag(tmp.path / "good.bag", -1, false);
  const std::string base = " --image-topic /img --sonar " + yaml + " --pose-topic /odom";
  ASSERT_EQ(runCli("convert " + (tmp.path / "good.bag").string() + " -o " + (tmp.path / "good") .string() + base, tmp.path / "log"), 0)
      << slurp(tmp.path / "log");
  const io::Dataset good = io::readDataset((tmp.path / "good").string());
  EXPECT_EQ(good.frames.size(), 4u);
  EXPECT_EQ(good.poses.samples().size(), 10u);
  EXPECT_NEAR(good.poses.samples()[3].pose.position().x(), 0.3, 1e-15);

  makeBag(tmp.path / "size.bag", 2, false);
  EXPECT_NE(runCli("convert " + (tmp.path / "size.bag").string() + " -o " + (tmp.path / "size").string() + base, tmp.path / "log"), 0);
  std::string log = slurp(tmp.path / "log");
  EXPECT_NE(log.find("/img message 2"), std::string::npos) << log;
  EXPECT_NE(log.find("6 × 7"), std::string::npos) << log;
  EXPECT_FALSE(fs::exists(tmp.path / "size" / "dataset.yaml"));  // no half-written dataset

  makeBag(tmp.path / "back.bag", -1, true);
  EXPECT_NE(runCli("convert " + (tmp.path / "back.bag").string() + " -o " + (tmp.path / "back").string() + base, tmp.path / "log"), 0);
  log = slurp(tmp.path / "log");
  EXPECT_NE(log.find("/img message 3"), std::string::npos) << log;
  EXPECT_NE(log.find("not after"), std::string::npos) << log;

  EXPECT_NE(runCli("convert " + (tmp.path / "good.bag").string() + " -o " + (tmp.path / "x").string() +
                       " --image-topic /nope --sonar " + yaml + " --pose-topic /odom",
                   tmp.path / "log"),
            0);
  log = slurp(tmp.path / "log");
  EXPECT_NE(log.find("no topic '/nope'"), std::string::npos) << log;
  EXPECT_NE(log.find("/img (sensor_msgs/Image)"), std::string::npos) << log;  // the topics that are there
}

}  // namespace
}  // namespace sonarmap::ros1
