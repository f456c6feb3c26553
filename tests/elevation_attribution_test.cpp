// Elevation attribution from the map (integrate/elevation_attribution.h): the identity on an
// unobserved map, the responsibility weights against a hand computation, negative evidence left
// alone, and the fast integrator equal to the reference with attribution on.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sonarmap/integrate/elevation_attribution.h"
#include "sonarmap/integrate/tensor_integrator.h"
#include "sonarmap/model/probability_tensor.h"

namespace sonarmap::integrate {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Fixture {
  // 5 m sonar, 20° aperture, 11 levels: nodes of one arc are 2° ≈ 0.14 m apart at 4 m, three
  // voxels of 0.04 m, so every node has a voxel of its own.
  SonarDescription sonar = SonarDescription::Uniform("s", 21, 30 * kDeg, 100, 0.0, 5.0, 20 * kDeg);
  Pose pose = Pose::FromRollPitchYaw(Vec3(1.0, -2.0, 0.5), {0.1, 0.2, 0.7});
  model::SensorModelConfig model;
  map::OccupancyMap map{[] {
    map::OccupancyMapConfig c;
    c.voxel_size = 0.04;
    c.block_size = 8;
    return c;
  }()};
  int bin = 80, beam = 10;

  model::ProbabilityTensor tensor() const {
    PolarImage image(sonar.range_bins, sonar.beams);
    image.at(bin, beam) = 200.0f;
    return model::buildProbabilityTensor(sonar, image, model);
  }
  Vec3 node(const model::ProbabilityTensor& t, int level) const {
    return pose * fromSpherical({sonar.binCentre(bin), sonar.bearings[static_cast<size_t>(beam)],
                                 t.levelElevations()[static_cast<size_t>(level)]});
  }
  void setBelief(const Vec3& p, float log_odds) {
    auto& v = map.layer().allocateVoxel(map.layer().pointToVoxel(p));
    v.log_odds = log_odds;
    v.observations = 3;
  }
};

TEST(ElevationAttribution, OnAnUnobservedMapItIsSourceAsModel) {
  Fixture f;
  const model::ProbabilityTensor a = f.tensor();
  model::ProbabilityTensor b = a;
  ElevationAttributionConfig config;
  config.enabled = true;
  config.exponent = 3.0;
  EXPECT_GT(attributeElevationToMap(b, f.sonar, f.map, f.pose, config), 0u);
  EXPECT_EQ(a.data(), b.data());
}

TEST(ElevationAttribution, DisabledLeavesTheTensorAlone) {
  Fixture f;
  f.setBelief(f.node(f.tensor(), 5), -3.0f);
  model::ProbabilityTensor b = f.tensor();
  ElevationAttributionConfig off;
  off.enabled = false;  // on by default since docs/detection.md §8
  EXPECT_EQ(attributeElevationToMap(b, f.sonar, f.map, f.pose, off), 0u);
  EXPECT_EQ(f.tensor().data(), b.data());
}

TEST(ElevationAttribution, WeightsAreTheBeliefOverTheArcMeanToTheExponent) {
  Fixture f;
  const model::ProbabilityTensor before = f.tensor();
  const int levels = before.levels();
  ASSERT_EQ(levels, 11);
  // Level 2 is believed free, level 8 occupied, the rest unobserved (0.5).
  f.setBelief(f.node(before, 2), -2.0f);
  f.setBelief(f.node(before, 8), 2.5f);
  const double p2 = 1.0 / (1.0 + std::exp(2.0)), p8 = 1.0 / (1.0 + std::exp(-2.5));
  ElevationAttributionConfig config;
  config.enabled = true;
  config.exponent = 2.0;
  config.max_weight = 1.5;
  model::ProbabilityTensor after = before;
  attributeElevationToMap(after, f.sonar, f.map, f.pose, config);

  // Every cell of the return's arc (bin, beam) is positive; the arc mean is T-weighted.
  double mass = 0, weighted = 0;
  for (int l = 0; l < levels; ++l) {
    const double t = before.at(l, f.bin, f.beam);
    ASSERT_GT(t, 0.0) << l;
    const double p = l == 2 ? p2 : l == 8 ? p8 : 0.5;
    mass += t;
    weighted += t * p;
  }
  const double mean = weighted / mass;
  for (int l = 0; l < levels; ++l) {
    const double p = l == 2 ? p2 : l == 8 ? p8 : 0.5;
    const double w = std::min(1.5, std::pow(p / mean, 2.0));
    EXPECT_NEAR(after.at(l, f.bin, f.beam), before.at(l, f.bin, f.beam) * w, 1e-5) << "level " << l;
  }
  EXPECT_LT(after.at(2, f.bin, f.beam), 0.2 * before.at(2, f.bin, f.beam));  // the free voxel loses most
  EXPECT_NEAR(after.at(8, f.bin, f.beam), 1.5 * before.at(8, f.bin, f.beam), 1e-5);  // capped at w_max
  // Other arcs (no belief on them) are untouched.
  for (int l = 0; l < levels; ++l) EXPECT_EQ(after.at(l, f.bin - 1, f.beam + 1), before.at(l, f.bin - 1, f.beam + 1));
}

TEST(ElevationAttribution, NegativeEvidenceIsLeftAlone) {
  Fixture f;
  f.model.first_return_free_log_odds = 4.0;  // cells in front of the return become negative
  const model::ProbabilityTensor before = f.tensor();
  const int near_bin = 20;
  ASSERT_LT(before.at(5, near_bin, f.beam), 0.0f);
  for (int l = 0; l < before.levels(); ++l)
    f.setBelief(f.pose * fromSpherical({f.sonar.binCentre(near_bin), f.sonar.bearings[10], before.levelElevations()[static_cast<size_t>(l)]}),
                l % 2 ? 3.0f : -3.0f);
  ElevationAttributionConfig config;
  config.enabled = true;
  model::ProbabilityTensor after = before;
  attributeElevationToMap(after, f.sonar, f.map, f.pose, config);
  for (int l = 0; l < before.levels(); ++l) EXPECT_EQ(after.at(l, near_bin, f.beam), before.at(l, near_bin, f.beam));
}

TEST(ElevationAttribution, ConfigValidationNamesTheField) {
  ElevationAttributionConfig c;
  c.exponent = -1;
  EXPECT_THROW(
      try { c.validate(); } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("elevation_attribution_exponent"), std::string::npos);
        throw;
      },
      std::invalid_argument);
  c.exponent = 1;
  c.max_weight = 0.5;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

// Over several frames the map differs from A's: the fast and the reference integrator, each reading
// its own map, still agree voxel for voxel.
TEST(ElevationAttribution, FastIntegratorMatchesReferenceOverFrames) {
  Fixture f;
  TensorIntegratorConfig config;
  config.elevation_attribution.enabled = true;
  config.elevation_attribution.exponent = 2.0;
  config.model.first_return_free_log_odds = 2.0;
  config.preprocess.downsample = 1;
  // One isolated return per beam: the default noise-floor detector's neighbour test would reject
  // every one of them; this test is about the integrators, so the raw floor passes them all.
  config.preprocess.detection.detector = DetectorKind::kFloor;
  map::OccupancyMapConfig mc;
  mc.voxel_size = 0.08;
  mc.block_size = 8;
  map::OccupancyMap fast(mc), ref(mc), plain(mc);
  TensorIntegratorConfig off = config;
  off.elevation_attribution.enabled = false;
  for (int k = 0; k < 4; ++k) {
    PolarImage image(f.sonar.range_bins, f.sonar.beams);
    for (int b = 0; b < f.sonar.beams; ++b) image.at(60 + (b * 3 + k * 7) % 30, b) = 150.0f;
    const Pose pose = f.pose * Pose::FromRollPitchYaw(Vec3(0.1 * k, 0.05 * k, -0.03 * k), {0.05 * k, -0.08 * k, 0.1 * k});
    TensorIntegrator(config).integrate(fast, f.sonar, pose, image);
    integrateReference(config, ref, f.sonar, pose, image);
    TensorIntegrator(off).integrate(plain, f.sonar, pose, image);
  }
  size_t compared = 0, differ = 0;
  for (const auto& [index, block] : ref.layer().blocks()) {
    const auto* a = fast.layer().findBlock(index);
    const auto* p = plain.layer().findBlock(index);
    ASSERT_NE(a, nullptr);
    ASSERT_NE(p, nullptr);
    for (size_t i = 0; i < block->voxels().size(); ++i) {
      ASSERT_NEAR(a->voxels()[i].log_odds, block->voxels()[i].log_odds, 1e-4);
      compared += block->voxels()[i].observations > 0;
      differ += std::abs(p->voxels()[i].log_odds - block->voxels()[i].log_odds) > 1e-3f;
    }
  }
  EXPECT_GT(compared, 1000u);
  EXPECT_GT(differ, 100u);  // attribution changed the map (from the second frame on)
}

}  // namespace
}  // namespace sonarmap::integrate
