// End to end: a synthetic dataset (flat floor and a box under a downward-looking sonar, analytic
// polar images) through the mapping pipeline; occupied voxels must lie on the true surfaces.
//
// Setting SONARMAP_MAP_TEST_DATASET=DIR makes MapPipeline.SyntheticDataset write its dataset to DIR
// and keep it (tests/scripts/map_cli.sh uses that to get a dataset without a simulator).
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <numbers>
#include <set>
#include <sys/wait.h>

#include "sonarmap/geometry/ray_box.h"
#include "sonarmap/io/dataset.h"
#include "sonarmap/io/esdf_file.h"
#include "sonarmap/io/map_file.h"
#include "sonarmap/io/mapping_pipeline.h"
#include "sonarmap/io/png_image.h"

namespace sonarmap {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;

const Vec3 kBoxLo(4.0, -0.6, 0.0), kBoxHi(5.0, 0.4, 1.0);

// Ray/plane (z = 0) and ray/box per beam and elevation sample, Lambertian energy per range bin.
PolarImage render(const SonarDescription& sonar, const Pose& world_from_sonar) {
  PolarImage image(sonar.range_bins, sonar.beams);
  constexpr int kSamples = 48;
  std::vector<double> energy(image.data().size(), 0.0);
  for (int b = 0; b < sonar.beams; ++b)
    for (int k = 0; k < kSamples; ++k) {
      const double el = -sonar.halfAperture() + sonar.elevation_aperture * (k + 0.5) / kSamples;
      const Vec3 d = world_from_sonar.rotation() * fromSpherical({1.0, sonar.bearings[static_cast<size_t>(b)], el});
      const Vec3& o = world_from_sonar.position();
      double t = std::numeric_limits<double>::infinity();
      Vec3 n(0, 0, 1);
      if (d.z() < 0) t = -o.z() / d.z();
      if (const auto box = rayBoxEntry(o, d, kBoxLo, kBoxHi); box && box->t < t) {
        t = box->t;
        n = box->normal;
      }
      if (!std::isfinite(t) || t < sonar.range_min || t >= sonar.range_max) continue;
      const int bin = static_cast<int>((t - sonar.range_min) / sonar.binSize());
      energy[static_cast<size_t>(bin) * static_cast<size_t>(sonar.beams) + static_cast<size_t>(b)] += std::max(0.0, -d.dot(n));
    }
  for (size_t i = 0; i < energy.size(); ++i)
    image.data()[i] = static_cast<float>(std::min(255.0, std::round(255.0 * std::sqrt(energy[i] / 6.0))));
  return image;
}

// The dataset: a sonar looking straight down (pitch +90°: boresight −z, beams fan across y,
// elevation along x) on a vehicle 3 m above the floor, moving along x over the box.
io::Dataset makeDataset(const std::string& dir) {
  io::Dataset d;
  d.directory = dir;
  d.sensors.push_back(SonarDescription::Uniform("down", 64, 60 * kDeg, 96, 0.5, 5.3, 10 * kDeg, 8,
                                                Pose::FromRollPitchYaw(Vec3(0.2, 0, -0.1), {0, 90 * kDeg, 0})));
  std::vector<TimedPose> poses;
  auto vehicle = [](double t) { return Pose::FromRollPitchYaw(Vec3(1.5 + 0.1 * t, 0.0, 3.1), {0, 0, 0}); };
  for (int i = -5; i <= 65; ++i) poses.push_back({static_cast<double>(i), vehicle(i)});
  d.poses = PoseRecord(poses);
  fs::create_directories(dir + "/images");
  for (int i = 0; i < 61; ++i) {
    const double t = i + 0.5;
    char name[64];
    std::snprintf(name, sizeof name, "images/down_%03d.png", i);
    d.frames.push_back({t, "down", name});
    io::writeGreyPng(dir + "/" + name, render(d.sensors[0], vehicle(t) * d.sensors[0].mounting), 8);
  }
  io::writeDatasetIndex(d);
  return d;
}

double distanceToSurfaces(const Vec3& p) {
  // The floor plane z = 0 (under the box it is inside the box, where |z| ≥ the distance to a face).
  const double floor = std::abs(p.z());
  // Distance to the box surface (outside: to the box; inside: to the nearest face).
  const Vec3 outside = (kBoxLo - p).cwiseMax(p - kBoxHi).cwiseMax(Vec3::Zero());
  double box = outside.norm();
  if (box == 0.0) box = std::min((p - kBoxLo).minCoeff(), (kBoxHi - p).minCoeff());
  return std::min(floor, box);
}

TEST(MapPipeline, SyntheticDataset) {
  const char* keep = std::getenv("SONARMAP_MAP_TEST_DATASET");
  const std::string dir = keep ? std::string(keep) : (fs::temp_directory_path() / ("sonarmap_pipeline_" + std::to_string(::getpid()))).string();
  if (!keep) fs::remove_all(dir);
  makeDataset(dir);
  const io::Dataset dataset = io::readDataset(dir);
  ASSERT_EQ(dataset.frames.size(), 61u);
  io::MappingConfig config;
  // No pooling: this sonar's 5 cm bins and ~1° beams are already at the 0.1 m voxel scale, where the
  // default 2 × 2 pooling (measured best on the lakebed's 3.4 cm bins) doubles σ_r and σ_θ and
  // thickens every surface (measured: 61 % of occupied voxels within 1.5 diagonals, vs 99 % at k = 1).
  config.integrator.preprocess.downsample = 1;
  const io::MappingResult result = io::runMapping(dataset, config);
  ASSERT_EQ(result.frames.size(), 61u);
  const auto& m = result.map;
  const double diag = m.config().voxel_size * std::sqrt(3.0);
  size_t occupied = 0, near_surface = 0;
  std::set<std::pair<std::int64_t, std::int64_t>> top_cells;
  m.layer().forEachVoxel([&](const map::Index3& i, const map::OccupancyVoxel& v) {
    if (m.classify(v) != map::Occupancy::kOccupied) return;
    const Vec3 c = m.layer().voxelCentre(i);
    ++occupied;
    near_surface += distanceToSurfaces(c) <= 1.5 * diag;
    if (c.x() > kBoxLo.x() && c.x() < kBoxHi.x() && c.y() > kBoxLo.y() && c.y() < kBoxHi.y() && std::abs(c.z() - kBoxHi.z()) < 0.16)
      top_cells.insert({i.x(), i.y()});
  });
  ASSERT_GT(occupied, 500u);
  const double fraction = static_cast<double>(near_surface) / static_cast<double>(occupied);
  std::printf("occupied %zu, within 1.5 voxel diagonals of a surface: %.1f %%, box top cells found %zu of 100\n", occupied,
              100.0 * fraction, top_cells.size());
  EXPECT_GE(fraction, 0.90);
  EXPECT_GE(top_cells.size(), 50u);  // the 1 m × 1 m top face is 10 × 10 voxel columns

  // Outputs: the map file round-trips, run.json and the exports exist.
  const std::string out = dir + "_out";
  io::writeMappingOutputs(result, dataset, config, out, {.voxels_csv = true});
  EXPECT_EQ(io::mapChecksum(io::loadMap(out + "/map.vdb")), io::mapChecksum(m));
  for (const char* f : {"occupied.ply", "voxels.csv", "run.json"}) EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
  fs::remove_all(out);
  if (!keep) fs::remove_all(dir);
}

TEST(MapPipeline, FrameOutsidePoseRecordNamesTheLine) {
  const std::string dir = (fs::temp_directory_path() / ("sonarmap_pipeline_bad_" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  io::Dataset d = makeDataset(dir);
  d.frames.resize(4);  // the last frame leaves the record; frame times stay increasing
  d.frames[3].time = 500.0;
  io::writeDatasetIndex(d);
  const io::Dataset dataset = io::readDataset(dir);
  try {
    io::runMapping(dataset, io::MappingConfig{});
    FAIL() << "frame outside the pose record accepted";
  } catch (const std::runtime_error& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("frames.csv: line 5"), std::string::npos) << what;
    EXPECT_NE(what.find("down_003.png"), std::string::npos) << what;
  }
  // A clock offset that moves every frame out of the record is caught the same way.
  io::MappingConfig shifted;
  shifted.navigation.clock_offset_s = 1000.0;
  EXPECT_THROW(io::runMapping(io::readDataset(dir), shifted), std::runtime_error);
  fs::remove_all(dir);
}

// `sonarmap map --esdf` (the CLI, run as a process) starts from the config file's esdf section, and a
// flag replaces a field only when it is given: the written ESDF records the values it was built with.
TEST(MapPipeline, MapEsdfTakesTheConfigSectionAndOnlyTheGivenFlags) {
  const std::string dir = (fs::temp_directory_path() / ("sonarmap_pipeline_esdf_" + std::to_string(::getpid()))).string();
  fs::remove_all(dir);
  io::Dataset d = makeDataset(dir + "/ds");
  d.frames.resize(8);  // a few frames are enough to get an ESDF
  io::writeDatasetIndex(d);
  std::ofstream(dir + "/esdf.yaml") << "preprocess: {downsample: 1}\nesdf: {max_distance_m: 3.5, unknown_is_occupied: false}\n";
  const auto mapEsdf = [&](const std::string& name, const std::string& args) {
    const std::string out = dir + "/" + name;
    const std::string cmd = std::string(SONARMAP_CLI) + " map " + dir + "/ds -o " + out + " --esdf -q " + args + " > " + dir + "/log.txt 2>&1";
    const int raw = std::system(cmd.c_str());
    EXPECT_TRUE(WIFEXITED(raw) && WEXITSTATUS(raw) == 0) << cmd;
    return io::loadEsdf(out + "/esdf.vdb");
  };
  const io::EsdfFileContents defaults = mapEsdf("defaults", "");
  EXPECT_EQ(defaults.max_distance, esdf::EsdfConfig{}.max_distance);
  EXPECT_EQ(defaults.unknown_is_occupied, esdf::EsdfConfig{}.unknown_is_occupied);
  const io::EsdfFileContents from_config = mapEsdf("config", "-c " + dir + "/esdf.yaml");
  EXPECT_EQ(from_config.max_distance, 3.5);
  EXPECT_FALSE(from_config.unknown_is_occupied);
  EXPECT_EQ(defaults.max_negative_distance, esdf::EsdfConfig{}.max_negative_distance);
  EXPECT_EQ(from_config.max_negative_distance, esdf::EsdfConfig{}.max_negative_distance);
  const io::EsdfFileContents flag_wins = mapEsdf("flag", "-c " + dir + "/esdf.yaml --max-distance 2 --max-negative-distance 0.3");
  EXPECT_EQ(flag_wins.max_distance, 2.0);
  EXPECT_EQ(flag_wins.max_negative_distance, 0.3);
  EXPECT_EQ(flag_wins.background, 2.0);  // unknown is free in esdf.yaml: the free side's extreme
  EXPECT_FALSE(flag_wins.unknown_is_occupied);  // kept from the file: the flag changed one field only
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sonarmap
