// Pose uncertainty from poses.csv (optional std columns, docs/formats.md) widening the sensor model
// (model::inflateForPoseUncertainty, A §3.1.1): the reader, the run's root mean square, the σ a run
// uses against the closed form, and a wider model spreading a return's evidence over more voxels.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include "engine_fixtures.h"
#include "sonarmap/engine/mapping_run.h"
#include "sonarmap/io/dataset.h"
#include "sonarmap/io/dataset_source.h"

namespace sonarmap {
namespace {
namespace fs = std::filesystem;

struct TempDir {
  fs::path path = fs::temp_directory_path() / ("sonarmap-poseu-" + std::to_string(::getpid()) + "-" +
                                                ::testing::UnitTest::GetInstance()->current_test_info()->name());
  TempDir() {
    fs::remove_all(path);
    fs::create_directories(path);
    std::ofstream(path / "dataset.yaml") << "format: sonarmap-dataset/1\nworld_frame: ENU\nsensors:\n"
                                            "  - {id: s, beams: 13, range_bins: 20, range_min_m: 0.5, range_max_m: 5.0,"
                                            " fov_deg: 60, elevation_aperture_deg: 12, intensity_bits: 8}\n";
    std::ofstream(path / "frames.csv") << "t,sensor,image\n0.5,s,images/0.png\n";
  }
  ~TempDir() { fs::remove_all(path); }
  void poses(const std::string& text) const { std::ofstream(path / "poses.csv") << text; }
};

TEST(PoseUncertainty, ReaderTakesTheOptionalStdColumnsAndRefusesBadOnes) {
  const TempDir dir;
  dir.poses("t,x,y,z,qw,qx,qy,qz\n0,0,0,1,1,0,0,0\n1,0.1,0,1,1,0,0,0\n");
  EXPECT_TRUE(io::readDataset(dir.path.string()).pose_uncertainty.empty());
  // Any subset of the columns, in any position; an absent one is 0.
  dir.poses("t,yaw_std_rad,x,y,z,qw,qx,qy,qz,pos_std_m\n0,0.01,0,0,1,1,0,0,0,0.3\n1,0.02,0.1,0,1,1,0,0,0,0.4\n");
  const io::Dataset d = io::readDataset(dir.path.string());
  ASSERT_EQ(d.pose_uncertainty.size(), 2u);
  EXPECT_EQ(d.pose_uncertainty[1].position, 0.4);
  EXPECT_EQ(d.pose_uncertainty[1].yaw, 0.02);
  EXPECT_EQ(d.pose_uncertainty[1].pitch_roll, 0.0);
  // The dataset's run uncertainty: the root mean square over the samples.
  const io::DatasetSource source(d);
  const auto u = source.poseUncertainty();
  ASSERT_TRUE(u);
  EXPECT_NEAR(u->position, std::sqrt((0.09 + 0.16) / 2), 1e-15);
  EXPECT_NEAR(u->yaw, std::sqrt((0.0001 + 0.0004) / 2), 1e-15);
  EXPECT_EQ(u->pitch_roll, 0.0);
  // The writer keeps them (round trip), all three columns.
  io::Dataset copy = d;
  copy.directory = (dir.path / "copy").string();
  io::writeDatasetIndex(copy);
  const io::Dataset back = io::readDataset(copy.directory);
  ASSERT_EQ(back.pose_uncertainty.size(), 2u);
  EXPECT_EQ(back.pose_uncertainty[0].position, 0.3);
  EXPECT_EQ(back.pose_uncertainty[0].yaw, 0.01);
  for (const std::string bad : {"-0.1", "nan", "inf"}) {
    dir.poses("t,x,y,z,qw,qx,qy,qz,pitch_roll_std_rad\n0,0,0,1,1,0,0,0,0\n1,0.1,0,1,1,0,0,0," + bad + "\n");
    try {
      io::readDataset(dir.path.string());
      ADD_FAILURE() << bad << " accepted";
    } catch (const std::runtime_error& e) {
      const std::string what = e.what();
      EXPECT_NE(what.find("poses.csv: line 3"), std::string::npos) << what;
      EXPECT_NE(what.find("pitch_roll_std_rad"), std::string::npos) << what;
    }
  }
}

// One sonar, frames in memory, and a pose uncertainty the test chooses.
class UncertainSource : public engine::MappingSource {
 public:
  std::vector<SonarDescription> sonars{test::smallSonar("ahead")};
  PoseRecord record = test::straightTrack(0.0, 6.0, 0.1);
  std::vector<PolarImage> images;
  std::optional<model::PoseUncertainty> uncertainty;
  UncertainSource() {
    std::mt19937 rng(3);
    for (int i = 0; i < 8; ++i) images.push_back(test::randomFrame(sonars[0], rng));
  }
  const std::vector<SonarDescription>& sensors() const override { return sonars; }
  const PoseRecord& poses() const override { return record; }
  std::size_t frameCount() const override { return images.size(); }
  engine::SourceFrame frame(std::size_t i) const override { return {0.5 + 0.5 * static_cast<double>(i), "ahead", "img"}; }
  std::string name() const override { return "memory"; }
  std::string framesName() const override { return "memory frames"; }
  std::string where(std::size_t i) const override { return "frame " + std::to_string(i); }
  PolarImage readImage(std::size_t i, const SonarDescription&) override { return images.at(i); }
  std::optional<model::PoseUncertainty> poseUncertainty() const override { return uncertainty; }
};

std::size_t supported(const map::OccupancyMap& m) {  // voxels with positive evidence
  std::size_t n = 0;
  for (const auto& [i, block] : m.layer().blocks())
    for (const auto& v : block->voxels()) n += v.observations > 0 && v.log_odds > 0.0f;
  return n;
}

TEST(PoseUncertainty, WidensTheModelByTheClosedFormAndSpreadsTheEvidence) {
  engine::MappingConfig c;
  c.map.voxel_size = 0.1;
  c.map.block_size = 8;
  UncertainSource source;
  const engine::MappingResult plain = engine::runMapping(source, c);
  EXPECT_TRUE(plain.pose_inflated_sigmas.empty());
  source.uncertainty = model::PoseUncertainty{};  // all zero: the same run
  std::string why;
  EXPECT_TRUE(test::sameMap(engine::runMapping(source, c).map, plain.map, &why)) << why;

  const SonarDescription& raw = source.sonars[0];
  // The σ derived from the sonar are those of the preprocessed (pooled) image.
  const SonarDescription s = raw.downsampled(c.integrator.preprocess.downsample);
  std::size_t previous = supported(plain.map);
  double previous_azimuth = s.meanBeamSpacing();
  for (double std_m : {0.05, 0.2}) {
    source.uncertainty = model::PoseUncertainty{std_m, 0.5 * test::kDeg, 1.0 * test::kDeg};
    const engine::MappingResult wide = engine::runMapping(source, c);
    ASSERT_EQ(wide.pose_inflated_sigmas.count("ahead"), 1u);
    const model::ModelSigmas& used = wide.pose_inflated_sigmas.at("ahead");
    // Closed form at mid-range r = 2.5 m (bin and beam spacing of the pooled image): σ_r² = bin² + σ_p², σ_θ² = spacing² + yaw² + (σ_p/r)², σ_φ² = (aperture/6)² + pr² + (σ_p/r)².
    const double r = 0.5 * (s.range_min + s.range_max), a = std_m / r;
    EXPECT_NEAR(used.range, std::hypot(s.binSize(), std_m), 1e-12);
    EXPECT_NEAR(used.azimuth, std::sqrt(std::pow(s.meanBeamSpacing(), 2) + std::pow(0.5 * test::kDeg, 2) + a * a), 1e-12);
    EXPECT_NEAR(used.elevation, std::sqrt(std::pow(s.elevation_aperture / 6, 2) + std::pow(1.0 * test::kDeg, 2) + a * a), 1e-12);
    EXPECT_GT(used.azimuth, previous_azimuth);
    previous_azimuth = used.azimuth;
    // A wider model spreads each return's evidence over more voxels.
    const std::size_t n = supported(wide.map);
    EXPECT_GT(n, previous) << "std " << std_m;
    previous = n;
  }
}

}  // namespace
}  // namespace sonarmap
