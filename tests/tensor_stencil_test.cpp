// The stencil path of the tensor (model/return_stencils.h): the same tensor as the plain separable
// evaluation (and the direct formula) on random images and non-uniform bearing tables, with and without
// first-return free space, at any σ, for the log-odds sum and the maximum; independent of the thread
// count; not used where it does not apply.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <limits>
#include <numbers>
#include <random>

#include "sonarmap/model/probability_tensor.h"
#include "sonarmap/model/return_stencils.h"

namespace sonarmap::model {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

SonarDescription randomSonar(std::mt19937& rng, int trial) {
  std::uniform_int_distribution<int> beams(16, 90), bins(20, 120);
  auto sonar = SonarDescription::Uniform("t", beams(rng), (40 + 10 * trial) * kDeg, bins(rng), 0.5, 12.0, (8 + trial) * kDeg);
  if (trial % 2)  // non-uniform: narrower beams at the centre
    for (int b = 0; b < sonar.beams; ++b) {
      const double u = -1.0 + 2.0 * (b + 0.5) / sonar.beams;
      sonar.bearings[static_cast<size_t>(b)] = 0.5 * sonar.fieldOfView() * (0.6 * u + 0.4 * u * u * u);
    }
  return sonar;
}

// TensorStructure (what the voxel update's block planning relies on instead of reading the tensor),
// checked against the tensor itself: a node no stencil reaches holds one value in every level, exactly
// the background before background_end, 0 from zero_start on; rows without any return anywhere near
// are reached by nothing. Also: a tensor built over stale storage (NaN everywhere) is the tensor built
// over fresh, zeroed storage — every cell is written.
TEST(TensorStencils, StructureDescribesTheTensorAndStaleStorageIsOverwritten) {
  std::mt19937 rng(31);
  for (int trial = 0; trial < 12; ++trial) {
    SonarDescription sonar = randomSonar(rng, trial % 8);
    PolarImage image(sonar.range_bins, sonar.beams);
    std::bernoulli_distribution hit(trial % 3 == 0 ? 0.002 : 0.02);
    for (int r = sonar.range_bins / 3; r < sonar.range_bins; ++r)  // near rows free of returns
      for (int b = 0; b < sonar.beams; ++b) image.at(r, b) = hit(rng) && b % 5 != 2 ? 60.0f : 0.0f;
    SensorModelConfig config;
    config.combination = trial % 2 ? TensorCombination::kMax : TensorCombination::kLogOddsSum;
    config.first_return_free_log_odds = trial % 4 == 3 ? 0.0 : 4.0;
    config.silent_beams = trial % 3 == 0 ? SilentBeams::kMaxRange : SilentBeams::kMaxLastReturn;
    config.elevation_levels = 5 + 2 * (trial % 3);
    const ReturnStencils stencils(sonar, config);
    TensorStructure structure;
    TensorOptions fast;
    fast.stencils = &stencils;
    fast.structure = &structure;
    const ProbabilityTensor t = buildProbabilityTensor(sonar, image, config, fast);
    ASSERT_TRUE(structure.known);
    ASSERT_EQ(structure.rows, sonar.range_bins);
    ASSERT_EQ(structure.cols, sonar.beams);
    const float background = static_cast<float>(-config.first_return_free_log_odds);
    size_t unreached = 0, background_nodes = 0, zero_nodes = 0;
    for (int i = 0; i < t.rangeBins(); ++i)
      for (int j = 0; j < t.beams(); ++j) {
        if (structure.reached(i, i, j, j)) continue;
        ++unreached;
        const float v = t.at(0, i, j);
        for (int l = 1; l < t.levels(); ++l) ASSERT_EQ(t.at(l, i, j), v) << "trial " << trial << " node " << i << ", " << j;
        if (i < structure.background_end[static_cast<size_t>(j)]) {
          ASSERT_EQ(v, background) << "trial " << trial << " node " << i << ", " << j;
          ++background_nodes;
        }
        if (i >= structure.zero_start[static_cast<size_t>(j)]) {
          ASSERT_EQ(v, 0.0f) << "trial " << trial << " node " << i << ", " << j;
          ++zero_nodes;
        }
      }
    EXPECT_GT(unreached, 0u) << "trial " << trial;
    if (config.first_return_free_log_odds > 0.0) {
      EXPECT_GT(background_nodes, 0u) << "trial " << trial;
    }
    // Independent of the structure: the reached nodes are those within the stencils' reach of a return.
    for (int i = 0; i < t.rangeBins(); i += 3)
      for (int j = 0; j < t.beams(); j += 2) {
        bool near = false;
        for (int r = std::max(0, i - structure.radius); r <= std::min(t.rangeBins() - 1, i + structure.radius); ++r)
          for (int b = std::max(0, j - structure.beam_reach); b <= std::min(t.beams() - 1, j + structure.beam_reach); ++b)
            near |= image.at(r, b) != 0.0f;
        ASSERT_EQ(structure.reached(i, i, j, j), near) << "trial " << trial << " node " << i << ", " << j;
      }
    (void)zero_nodes;
    std::vector<float> stale(t.data().size() + 17, std::numeric_limits<float>::quiet_NaN());
    fast.storage = &stale;
    const ProbabilityTensor reused = buildProbabilityTensor(sonar, image, config, fast);
    ASSERT_EQ(reused.data().size(), t.data().size());
    for (size_t k = 0; k < t.data().size(); ++k) ASSERT_EQ(reused.data()[k], t.data()[k]) << "trial " << trial << " cell " << k;
  }
}

TEST(TensorStencils, SameTensorAsThePlainSeparableEvaluation) {
  std::mt19937 rng(12);
  for (int trial = 0; trial < 16; ++trial) {
    const SonarDescription sonar = randomSonar(rng, trial % 8);
    PolarImage image(sonar.range_bins, sonar.beams);
    std::bernoulli_distribution hit(0.03 + 0.02 * (trial % 8));
    for (float& v : image.data()) v = hit(rng) ? 60.0f : 0.0f;
    SensorModelConfig config;
    // Trials 8-15 repeat 0-7 with the maximum (source B's combination) in place of the sum.
    if (trial >= 8) config.combination = TensorCombination::kMax;
    config.elevation_levels = 3 + 2 * (trial % 8);
    config.first_return_free_log_odds = trial % 3 == 0 ? 0.0 : 4.0;
    if (trial % 4 == 1) config.sigma_range = 2.3 * sonar.binSize();  // σ not a whole number of bins
    if (trial % 4 == 2) config.sigma_azimuth = 0.6 * sonar.meanBeamSpacing();
    ASSERT_TRUE(ReturnStencils::applicable(config));
    const ReturnStencils stencils(sonar, config);
    ASSERT_TRUE(stencils.matches(sonar, config));
    TensorOptions fast;
    fast.stencils = &stencils;
    TensorBuildStats stats;
    const auto t_fast = buildProbabilityTensor(sonar, image, config, fast, &stats);
    const auto t_plain = buildProbabilityTensor(sonar, image, config);
    const auto t_direct = buildProbabilityTensor(sonar, image, config, {TensorScheme::kDirect, false});
    EXPECT_EQ(stats.returns, image.countNonZero());
    ASSERT_EQ(t_fast.data().size(), t_plain.data().size());
    for (size_t i = 0; i < t_fast.data().size(); ++i) {
      ASSERT_NEAR(t_fast.data()[i], t_plain.data()[i], 1e-5) << "trial " << trial << " cell " << i;
      ASSERT_NEAR(t_fast.data()[i], t_direct.data()[i], 1e-4) << "trial " << trial << " cell " << i;
    }
  }
}

// The maximum combination stamps a run of consecutive returns of a beam once (TensorOptions::merge_runs):
// bit for bit the tensor of one stencil per return, and within float rounding of the plain separable
// evaluation. Images with runs of every length (1 to longer than a band of 8 rows and than the stencil),
// stencil rows of 8, 16 and more floats,
// runs touching the first and the last row, neighbouring beams with overlapping runs, and isolated returns.
TEST(TensorStencils, RunsOfReturnsStampTheSameTensorAsOneStencilPerReturn) {
  std::mt19937 rng(44);
  for (int trial = 0; trial < 16; ++trial) {
    const SonarDescription sonar = randomSonar(rng, trial % 8);
    const int rows = sonar.range_bins, cols = sonar.beams;
    PolarImage image(rows, cols);
    std::uniform_int_distribution<int> length(1, trial % 2 ? 6 : 40), gap(0, 12);
    std::bernoulli_distribution lone(0.01);
    int long_runs = 0, edge_runs = 0;
    for (int b = 0; b < cols; ++b) {
      if (b % 7 == 3) continue;  // silent beams
      if (trial % 8 == 6 && b % 37 != 0) continue;  // wide stencils (below): few beams, so that no nearer return hides a stencil's tail
      for (int r = b % 3 == 0 ? 0 : gap(rng); r < rows;) {
        const int n = length(rng);
        for (int k = r; k < std::min(rows, r + n); ++k) image.at(k, b) = 60.0f;
        long_runs += n > 16;
        edge_runs += r == 0 || r + n >= rows;
        r += n + 1 + gap(rng);
      }
    }
    if (trial % 8 != 6)
      for (float& v : image.data())
        if (lone(rng)) v = 80.0f;
    SensorModelConfig config;
    config.combination = TensorCombination::kMax;
    config.elevation_levels = 3 + 2 * (trial % 5);
    config.first_return_free_log_odds = trial % 3 == 0 ? 0.0 : 4.0;
    if (trial % 4 == 1) config.sigma_range = 2.3 * sonar.binSize();  // σ not a whole number of bins
    if (trial % 4 == 2) config.sigma_azimuth = 0.6 * sonar.meanBeamSpacing();
    if (trial % 4 == 3) config.sigma_range = 0.4 * sonar.binSize();  // a stencil of few rows
    if (trial % 8 == 6) config.sigma_azimuth = 2.5 * sonar.meanBeamSpacing();  // rows wider than 16 floats
    const ReturnStencils stencils(sonar, config);
    ASSERT_TRUE(stencils.centrePeaked()) << "trial " << trial << ": the runs would not be used";
    TensorOptions runs, each;
    runs.stencils = each.stencils = &stencils;
    each.merge_runs = false;
    const auto t_runs = buildProbabilityTensor(sonar, image, config, runs);
    const auto t_each = buildProbabilityTensor(sonar, image, config, each);
    const auto t_plain = buildProbabilityTensor(sonar, image, config);
    ASSERT_EQ(t_runs.data().size(), t_each.data().size());
    for (size_t i = 0; i < t_runs.data().size(); ++i) {
      ASSERT_EQ(t_runs.data()[i], t_each.data()[i]) << "trial " << trial << " cell " << i;
      ASSERT_NEAR(t_runs.data()[i], t_plain.data()[i], 1e-5) << "trial " << trial << " cell " << i;
    }
    if (trial % 2 == 0) {
      EXPECT_GT(long_runs, 0) << "trial " << trial;
    }
    EXPECT_GT(edge_runs, 0) << "trial " << trial;
  }
}

TEST(TensorStencils, IndependentOfTheThreadCount) {
  std::mt19937 rng(3);
  const SonarDescription sonar = randomSonar(rng, 1);
  PolarImage image(sonar.range_bins, sonar.beams);
  std::bernoulli_distribution hit(0.1);
  for (float& v : image.data()) v = hit(rng) ? 60.0f : 0.0f;
  const SensorModelConfig config;
  const ReturnStencils stencils(sonar, config);
  TensorOptions fast;
  fast.stencils = &stencils;
  const auto all = buildProbabilityTensor(sonar, image, config, fast);
  const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const auto single = buildProbabilityTensor(sonar, image, config, fast);
  EXPECT_EQ(all.data(), single.data());  // bit for bit
}

TEST(TensorStencils, OnlyWhereTheyApply) {
  SensorModelConfig config;
  EXPECT_TRUE(ReturnStencils::applicable(config));
  config.mode = CarvingMode::kCarving;
  EXPECT_FALSE(ReturnStencils::applicable(config));
  const auto sonar = SonarDescription::Uniform("s", 20, 40 * kDeg, 30, 0.5, 5.0, 10 * kDeg);
  EXPECT_THROW(ReturnStencils(sonar, config), std::invalid_argument);
  config = {};
  config.combination = TensorCombination::kMax;
  EXPECT_TRUE(ReturnStencils::applicable(config));
  config = {};
  config.intensity_weighted = true;
  EXPECT_FALSE(ReturnStencils::applicable(config));
  // Stencils of another sonar or model are ignored (the plain evaluation runs).
  config = {};
  const ReturnStencils stencils(sonar, config);
  SensorModelConfig other = config;
  other.lambda = 0.3;
  EXPECT_FALSE(stencils.matches(sonar, other));
  PolarImage image(30, 20);
  image.at(10, 5) = 100.0f;
  TensorOptions options;
  options.stencils = &stencils;
  const auto with = buildProbabilityTensor(sonar, image, other, options);
  const auto without = buildProbabilityTensor(sonar, image, other);
  EXPECT_EQ(with.data(), without.data());
  auto wider = sonar;
  wider.range_max = 6.0;
  EXPECT_FALSE(stencils.matches(wider, config));
}

}  // namespace
}  // namespace sonarmap::model
