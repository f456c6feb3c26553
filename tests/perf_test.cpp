// The benchmark suite's building blocks (sonarmap/perf): the fixed configurations, the median, the
// map comparison, and that the streaming lower bound and the OctoMap baseline see what they claim
// (checked against the reference integrator and the image's returns, on a small frame).
#include <gtest/gtest.h>

#include <numbers>
#include <set>

#include "sonarmap/image/preprocess.h"
#include "sonarmap/perf/bench_cases.h"
#include "sonarmap/perf/bench_suite.h"
#include "sonarmap/perf/frame_runners.h"
#include "sonarmap/perf/map_comparison.h"

namespace sonarmap::perf {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(BenchCases, TheIssuesConfigurations) {
  const auto cases = benchCases();
  std::set<std::string> names;
  for (const BenchCase& c : cases) {
    EXPECT_TRUE(names.insert(c.name).second) << c.name;
    for (const SonarDescription& s : c.sonars) EXPECT_NO_THROW(s.validate()) << c.name;
  }
  const BenchCase hf = findBenchCase("oculus_hf");
  ASSERT_EQ(hf.sonars.size(), 1u);
  EXPECT_EQ(hf.sonars[0].beams, 512);
  EXPECT_EQ(hf.sonars[0].range_bins, 720);
  EXPECT_NEAR(hf.sonars[0].fieldOfView(), 60 * kDeg, 1e-9);
  EXPECT_NEAR(hf.sonars[0].elevation_aperture, 12 * kDeg, 1e-12);
  EXPECT_DOUBLE_EQ(hf.sonars[0].range_max, 10.0);
  EXPECT_DOUBLE_EQ(hf.voxel_size, 0.05);
  const BenchCase b = findBenchCase("seed_b_50cm");
  EXPECT_EQ(b.sonars[0].beams, 2048);
  EXPECT_EQ(b.sonars[0].range_bins, 461);
  EXPECT_DOUBLE_EQ(b.voxel_size, 0.5);
  EXPECT_EQ(findBenchCase("dual").sonars.size(), 2u);
  try {
    findBenchCase("nope");
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("oculus_lf_20cm"), std::string::npos) << e.what();
  }
}

TEST(BenchSuite, Median) {
  EXPECT_DOUBLE_EQ(median({}), 0.0);
  EXPECT_DOUBLE_EQ(median({3.0, 1.0, 2.0}), 2.0);
  EXPECT_DOUBLE_EQ(median({4.0, 1.0, 3.0, 2.0}), 2.5);
}

TEST(BenchSuite, OptionsAreValidated) {
  BenchOptions o;
  o.repetitions = 0;
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.poolings = {0};
  EXPECT_THROW(o.validate(), std::invalid_argument);
  o = {};
  o.cases = {"nope"};
  EXPECT_THROW(o.validate(), std::invalid_argument);
}

TEST(MapComparison, FindsEveryDifference) {
  map::OccupancyMap a, b;
  EXPECT_EQ(compareMaps(a, b).compared, 0u);
  a.update(a.layer().allocateVoxel(map::Index3(1, 2, 3)), 2.0f);
  b.update(b.layer().allocateVoxel(map::Index3(1, 2, 3)), 2.0f);
  MapDifference d = compareMaps(a, b);
  EXPECT_EQ(d.compared, 1u);
  EXPECT_EQ(d.max_abs_log_odds, 0.0);
  EXPECT_EQ(d.class_mismatches, 0u);
  b.update(b.layer().allocateVoxel(map::Index3(1, 2, 3)), -3.0f);  // 2 → −1, observed twice
  a.update(a.layer().allocateVoxel(map::Index3(-40, 0, 0)), -4.0f);  // only in a
  d = compareMaps(a, b);
  EXPECT_EQ(d.compared, 2u);
  EXPECT_FLOAT_EQ(static_cast<float>(d.max_abs_log_odds), 4.0f);
  EXPECT_EQ(d.observed_mismatches, 2u);
  EXPECT_EQ(d.class_mismatches, 2u);  // occupied vs unknown, free vs unobserved
  EXPECT_EQ(compareMaps(b, a).compared, 2u);
}

// A small frame: 32 beams × 40 bins, 5 m, an arc of returns, 0.1 m voxels.
BenchFrame smallFrame() {
  BenchFrame f;
  f.bench.name = "small";
  f.bench.voxel_size = 0.1;
  f.bench.vehicle = Pose::FromRollPitchYaw(Vec3(0.3, -0.2, 1.0), {0.0, 10 * kDeg, 0.2});
  f.bench.sonars.push_back(SonarDescription::Uniform("s", 32, 60 * kDeg, 40, 0.5, 5.0, 12 * kDeg));
  PolarImage image(40, 32);
  for (int b = 0; b < 32; ++b) image.at(25 + b % 3, b) = 200.0f;
  f.images.push_back(image);
  return f;
}

TEST(StreamingBound, PassesExactlyTheFieldOfView) {
  const BenchFrame f = smallFrame();
  SonarmapRunner runner(f, 1);
  StreamingBound bound(f, runner.map());
  map::OccupancyMap reference(benchMapConfig(f.bench));
  const integrate::FrameStats s = integrate::integrateReference({}, reference, f.bench.sonars[0],
                                                                 f.bench.vehicle * f.bench.sonars[0].mounting, f.images[0]);
  ASSERT_GT(s.voxels_updated, 1000u);
  EXPECT_EQ(bound.voxels(), s.voxels_updated);
  // After the runner's one frame every FOV voxel was observed once; the pass updates each once more.
  const size_t before = runner.map().countObserved();
  EXPECT_EQ(before, s.voxels_updated);
  bound.pass();
  size_t twice = 0;
  runner.map().layer().forEachVoxel([&](const map::Index3&, const map::OccupancyVoxel& v) { twice += v.observations == 2; });
  EXPECT_EQ(twice, s.voxels_updated);
  EXPECT_EQ(runner.map().countObserved(), before);
}

TEST(OctomapBaseline, SixteenRaysPerReturnPixel) {
  const BenchFrame f = smallFrame();
  PreprocessConfig pre;
  pre.downsample = 1;
  OctomapBaseline octo(f, pre);
  EXPECT_EQ(octo.rays(), 16u * preprocessImage(f.images[0], pre).countNonZero());
  octo.insertFrame();
  EXPECT_GT(octo.leafNodes(), 0u);
}

TEST(BenchSuite, RendersRealisticFrames) {
  // Floor and objects are in view: a good share of returns, far from all pixels.
  const BenchFrame f = renderBenchFrame(findBenchCase("oculus_hf"));
  ASSERT_EQ(f.images.size(), 1u);
  const PolarImage pre = preprocessImage(f.images[0], PreprocessConfig{});
  const double fraction = static_cast<double>(pre.countNonZero()) / static_cast<double>(pre.data().size());
  EXPECT_GT(fraction, 0.01);
  EXPECT_LT(fraction, 0.5);
}

TEST(BenchSuite, FastIntegratorMatchesTheReferenceOnABenchFrame) {
  const BenchFrame f = smallFrame();
  integrate::TensorIntegratorConfig config;
  config.preprocess.downsample = 1;
  const MapDifference d = compareWithReference(f, config);
  EXPECT_GT(d.compared, 1000u);
  EXPECT_EQ(d.observed_mismatches, 0u);
  EXPECT_LT(d.max_abs_log_odds, 1e-4);
}

}  // namespace
}  // namespace sonarmap::perf
