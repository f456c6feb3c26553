// `sonarmap evaluate` end to end: a dataset with a ground-truth scene, a map file, the CLI run as a
// process, its JSON checked against hand-computed values.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <sstream>
#include <string>

#include "sonarmap/io/dataset.h"
#include "sonarmap/io/map_file.h"
#include "sonarmap/sim/scene_yaml.h"

namespace sonarmap {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;

struct CliResult {
  int status;
  std::string output;
};

CliResult runCli(const std::string& args) {
  const fs::path log = fs::temp_directory_path() / ("evaluate_cli_" + std::to_string(::getpid()) + ".log");
  const std::string cmd = std::string(SONARMAP_CLI) + " evaluate " + args + " > " + log.string() + " 2>&1";
  const int raw = std::system(cmd.c_str());
  std::ifstream in(log);
  std::stringstream text_stream;
  text_stream << in.rdbuf();
  const std::string text = text_stream.str();
  fs::remove(log);
  return {WIFEXITED(raw) ? WEXITSTATUS(raw) : -1, text};
}

nlohmann::json readJson(const fs::path& p) {
  std::ifstream in(p);
  return nlohmann::json::parse(in);
}

class EvaluateCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("sonarmap_evaluate_" + std::to_string(::getpid()) + "_" +
                                        ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_ / "ds" / "ground_truth");
    fs::create_directories(dir_ / "out");

    // Dataset: one sonar 5 m east of a pylon, looking west; two frames.
    io::Dataset d;
    d.directory = (dir_ / "ds").string();
    d.sensors = {SonarDescription::Uniform("s", 32, 60 * kDeg, 100, 0.5, 8.0, 60 * kDeg)};
    const Pose at = Pose::FromRollPitchYaw(Vec3(7.0, 3.0, 1.0), {0, 0, 180 * kDeg});
    d.poses = PoseRecord({{0.0, at}, {1.0, at}, {2.0, at}});
    d.frames = {{0.5, "s", "images/0.png"}, {1.5, "s", "images/1.png"}};
    io::writeDatasetIndex(d);

    // Scene: a floor at z = 0 and a pylon on the axis (2, 3), 1 m deep in it.
    sim::Scene scene;
    sim::Floor floor;
    floor.x_min = floor.y_min = -10;
    floor.x_max = floor.y_max = 10;
    scene.setFloor(floor);
    sim::Primitive pylon;
    pylon.type = sim::Primitive::Type::kCylinder;
    pylon.from = Vec3(2.0, 3.0, -1.0);
    pylon.to = Vec3(2.0, 3.0, 3.0);
    pylon.radius = 0.3;
    scene.addObject({"P1", false, {pylon}, 1.0, std::nullopt});
    sim::writeScene(scene, (dir_ / "ds" / "ground_truth" / "scene.yaml").string());

    // Map: a floor layer, a 3 × 3 column 2 m tall whose centres average (2.35, 3.55) beside the
    // pylon, and one phantom 4 m above the floor.
    map::OccupancyMapConfig cfg;
    cfg.voxel_size = 0.1;
    cfg.block_size = 8;
    map::OccupancyMap m(cfg);
    auto set = [&](const map::Index3& i, float l) {
      auto& v = m.layer().allocateVoxel(i);
      v.log_odds = l;
      v.observations = 3;
    };
    for (int x = 0; x < 40; ++x)
      for (int y = 10; y < 50; ++y) set(map::Index3(x, y, 0), 2.0f);
    for (int x = 22; x < 25; ++x)
      for (int y = 34; y < 37; ++y)
        for (int z = 1; z <= 20; ++z) set(map::Index3(x, y, z), 2.0f);
    set(map::Index3(0, 0, 40), 4.0f);  // centre z 4.05: 4 m above the floor
    io::saveMap(m, (dir_ / "out" / "map.vdb").string());
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string ds() const { return (dir_ / "ds").string(); }
  fs::path dir_;
};

TEST_F(EvaluateCli, ReportsAndWritesJson) {
  const auto r = runCli((dir_ / "out" / "map.vdb").string() + " --ground-truth " + ds() + " --json " +
                        (dir_ / "eval" / "metrics.json").string());
  ASSERT_EQ(r.status, 0) << r.output;
  EXPECT_NE(r.output.find("phantom rate"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("P1"), std::string::npos) << r.output;
  const auto j = readJson(dir_ / "eval" / "metrics.json");
  EXPECT_EQ(j["frames"], 2);
  EXPECT_EQ(j["classes"]["occupied"], 1600 + 180 + 1);
  EXPECT_EQ(j["classes"]["phantom"], 1);
  EXPECT_EQ(j["classes"]["buried"], 0);
  EXPECT_GT(j["recall"]["surface_voxels"].get<int>(), 100);  // the pylon's east side and floor in view
  EXPECT_TRUE(j["localisation"]["objects"][0]["found"].get<bool>());
  EXPECT_TRUE(j["localisation"]["false_objects"].empty());  // the single phantom voxel is below the segment volume
  ASSERT_EQ(j["localisation"]["objects"].size(), 1u);
  EXPECT_NEAR(j["localisation"]["mean_error_m"].get<double>(), std::hypot(0.35, 0.55), 1e-9);
  EXPECT_EQ(j["pr_curve"]["points"].size(), 10u);
  EXPECT_EQ(j["input"]["map"], (dir_ / "out" / "map.vdb").string());
}

TEST_F(EvaluateCli, OutputDirectoryRunJsonObjectsCsvAndThreshold) {
  // Surveyed position of the pylon at the reconstructed centroid: the error vanishes.
  std::ofstream(dir_ / "ds" / "ground_truth" / "objects.csv") << "name,x,y,z\nP1,2.35,3.55,0\n";
  std::ofstream(dir_ / "out" / "run.json") << R"({"frames": [1]})";
  const auto r = runCli((dir_ / "out").string() + " --ground-truth " + ds() + " --threshold 0.95 --json " +
                        (dir_ / "m.json").string() + " --open-water gap:4,4,0.5,6,6,2");
  ASSERT_EQ(r.status, 0) << r.output;
  const auto j = readJson(dir_ / "m.json");
  EXPECT_EQ(j["frames"], 1);
  EXPECT_EQ(j["classes"]["occupied"], 1);  // only the phantom's l = 4 reaches logit(0.95) = 2.94
  EXPECT_FALSE(j["localisation"]["objects"][0]["found"].get<bool>());
  EXPECT_EQ(j["localisation"]["missing"][0], "P1");
  ASSERT_EQ(j["open_water"]["regions"].size(), 1u);
  EXPECT_EQ(j["open_water"]["regions"][0]["name"], "gap");

  const auto r2 = runCli((dir_ / "out").string() + " --ground-truth " + ds() + " --json " + (dir_ / "m2.json").string());
  ASSERT_EQ(r2.status, 0) << r2.output;
  EXPECT_NEAR(readJson(dir_ / "m2.json")["localisation"]["mean_error_m"].get<double>(), 0.0, 1e-9);
}

TEST_F(EvaluateCli, BadInputFailsNamingTheProblem) {
  auto r = runCli((dir_ / "out").string() + " --ground-truth " + (dir_ / "nowhere").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("nowhere"), std::string::npos) << r.output;

  r = runCli((dir_ / "out").string() + " --ground-truth " + ds() + " --threshold 0.4");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("probability_threshold"), std::string::npos) << r.output;

  r = runCli((dir_ / "out").string() + " --ground-truth " + ds() + " --region 1,2,3");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("--region"), std::string::npos) << r.output;

  std::ofstream(dir_ / "out" / "run.json") << R"({"frames": [7]})";
  r = runCli((dir_ / "out").string() + " --ground-truth " + ds());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("run.json"), std::string::npos) << r.output;

  fs::remove(dir_ / "ds" / "ground_truth" / "scene.yaml");
  r = runCli((dir_ / "out").string() + " --ground-truth " + ds() + " --json " + (dir_ / "x.json").string());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("scene.yaml"), std::string::npos) << r.output;
  EXPECT_FALSE(fs::exists(dir_ / "x.json"));

  fs::remove(dir_ / "out" / "map.vdb");
  r = runCli((dir_ / "out").string() + " --ground-truth " + ds());
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.output.find("map."), std::string::npos) << r.output;
}

}  // namespace
}  // namespace sonarmap
