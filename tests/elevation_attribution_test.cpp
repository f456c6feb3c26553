// Elevation attribution from the map (integrate/elevation_attribution.h): the identity on an
// unobserved map, the responsibility weights against a hand computation, negative evidence left
// alone, the library's evaluation (row by row, cached beliefs) equal to a plain one of the formula on a
// mapped scene, and the fast integrator equal to the reference with attribution on. Explaining away
// (detection_probability > 0): its weights against the closed form, an explained arc, repeated
// identical frames against a plain recurrence, the fast integrator against the reference.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <vector>
#include <numbers>
#include <random>

#include "sonarmap/integrate/elevation_attribution.h"
#include "sonarmap/integrate/tensor_integrator.h"
#include "sonarmap/model/probability_tensor.h"
#include "sonarmap/model/return_stencils.h"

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

// With mirrored levels declared, the search for positive arcs reads levels 0 … (L + 1) / 2 − 1 only:
// an arc whose one positive cell is the centre level (odd L), or whose positive cells are the two
// middle levels (even L), is still found and re-weighted like when every level is read.
TEST(ElevationAttribution, MirroredLevelsFindArcsPositiveOnlyInTheMiddleLevels) {
  Fixture f;
  for (const int levels : {11, 12}) {
    SCOPED_TRACE(testing::Message() << levels << " levels");
    model::ProbabilityTensor t(levels, f.sonar.range_bins, f.sonar.beams, model::tensorLevelElevations(f.sonar, levels));
    std::fill(t.data().begin(), t.data().end(), -0.5f);
    const int mid = (levels - 1) / 2;  // the centre level, or the lower of the two middle ones
    t.at(mid, f.bin, f.beam) = t.at(levels - 1 - mid, f.bin, f.beam) = 1.0f;  // one arc
    t.at(mid, 30, 3) = t.at(levels - 1 - mid, 30, 3) = 0.7f;                   // another
    // Beliefs at the even level count's two middle cells that differ, so its weights are not 1.
    const Vec3 a = f.pose * fromSpherical({f.sonar.binCentre(f.bin), f.sonar.bearings[static_cast<size_t>(f.beam)],
                                           t.levelElevations()[static_cast<size_t>(mid)]});
    f.setBelief(a, 2.0f);
    ElevationAttributionConfig config;
    model::ProbabilityTensor whole = t, half = t;
    EXPECT_EQ(attributeElevationToMap(whole, f.sonar, f.map, f.pose, config), 2u);
    EXPECT_EQ(attributeElevationToMap(half, f.sonar, f.map, f.pose, config, /*mirrored_levels=*/true), 2u);
    EXPECT_EQ(half.data(), whole.data());
    if (levels == 12) {
      EXPECT_NE(whole.at(mid, f.bin, f.beam), 1.0f);  // re-weighted
    }
  }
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

// Four frames of isolated returns from poses that move and turn, integrated by the fast and the
// reference integrator with `config` (each on its own map), and by the fast one with `other`: the
// first two agree voxel for voxel; returns how many voxels `other` changed by more than 1e-3.
size_t otherConfigChangesAfterFastEqualsReference(const Fixture& f, const TensorIntegratorConfig& config,
                                                  const TensorIntegratorConfig& other) {
  map::OccupancyMapConfig mc;
  mc.voxel_size = 0.08;
  mc.block_size = 8;
  map::OccupancyMap fast(mc), ref(mc), plain(mc);
  for (int k = 0; k < 4; ++k) {
    PolarImage image(f.sonar.range_bins, f.sonar.beams);
    for (int b = 0; b < f.sonar.beams; ++b) image.at(60 + (b * 3 + k * 7) % 30, b) = 150.0f;
    const Pose pose = f.pose * Pose::FromRollPitchYaw(Vec3(0.1 * k, 0.05 * k, -0.03 * k), {0.05 * k, -0.08 * k, 0.1 * k});
    TensorIntegrator(config).integrate(fast, f.sonar, pose, image);
    integrateReference(config, ref, f.sonar, pose, image);
    TensorIntegrator(other).integrate(plain, f.sonar, pose, image);
  }
  size_t compared = 0, differ = 0;
  for (const auto& [index, block] : ref.layer().blocks()) {
    const auto* a = fast.layer().findBlock(index);
    const auto* p = plain.layer().findBlock(index);
    EXPECT_NE(a, nullptr);
    EXPECT_NE(p, nullptr);
    if (a == nullptr || p == nullptr) return 0;
    for (size_t i = 0; i < block->voxels().size(); ++i) {
      EXPECT_NEAR(a->voxels()[i].log_odds, block->voxels()[i].log_odds, 1e-4);
      compared += block->voxels()[i].observations > 0;
      differ += std::abs(p->voxels()[i].log_odds - block->voxels()[i].log_odds) > 1e-3f;
    }
  }
  EXPECT_GT(compared, 1000u);
  return differ;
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
  TensorIntegratorConfig off = config;
  off.elevation_attribution.enabled = false;
  EXPECT_GT(otherConfigChangesAfterFastEqualsReference(f, config, off), 100u);  // attribution changed the map (from the second frame on)
}

// E_l = Π_{k≠l} (1 − P_d d_k π_k) / (1 − P_d d_k / 2), d_k = T_k / max T, recomputed here from the
// formula (not with the library's loop).
std::vector<double> explainingAwayWeights(const std::vector<double>& t, const std::vector<double>& pi, double pd,
                                          double exponent, double w_max) {
  const size_t n = t.size();
  const double peak = *std::max_element(t.begin(), t.end());
  double mass = 0, weighted = 0;
  for (size_t l = 0; l < n; ++l) {
    mass += t[l];
    weighted += t[l] * pi[l];
  }
  std::vector<double> w(n);
  for (size_t l = 0; l < n; ++l) {
    double e = 1.0;
    for (size_t k = 0; k < n; ++k)
      if (k != l) e *= (1.0 - pd * t[k] / peak * pi[k]) / (1.0 - pd * t[k] / peak * 0.5);
    w[l] = std::min(w_max, std::pow(pi[l] / (weighted / mass), exponent) * e);
  }
  return w;
}

TEST(ElevationAttribution, ExplainingAwayOnAnUnobservedMapIsSourceAsModel) {
  Fixture f;
  const model::ProbabilityTensor a = f.tensor();
  model::ProbabilityTensor b = a;
  ElevationAttributionConfig config;
  config.detection_probability = 0.9;
  EXPECT_GT(attributeElevationToMap(b, f.sonar, f.map, f.pose, config), 0u);
  for (size_t i = 0; i < a.data().size(); ++i) ASSERT_NEAR(a.data()[i], b.data()[i], 1e-6f * std::abs(a.data()[i]));
}

TEST(ElevationAttribution, ExplainingAwayWeightsAreTheClosedForm) {
  Fixture f;
  const model::ProbabilityTensor before = f.tensor();
  const int levels = before.levels();
  // Level 1 free, level 4 occupied at the clamp, level 9 slightly occupied; the rest unobserved.
  const float l1 = -3.0f, l4 = 4.595f, l9 = 0.8f;
  f.setBelief(f.node(before, 1), l1);
  f.setBelief(f.node(before, 4), l4);
  f.setBelief(f.node(before, 9), l9);
  std::vector<double> t(static_cast<size_t>(levels)), pi(static_cast<size_t>(levels), 0.5);
  for (int l = 0; l < levels; ++l) t[static_cast<size_t>(l)] = before.at(l, f.bin, f.beam);
  auto logistic = [](double x) { return 1.0 / (1.0 + std::exp(-x)); };
  pi.at(1) = logistic(l1);
  pi.at(4) = logistic(l4);
  pi.at(9) = logistic(l9);
  for (const double exponent : {0.0, 4.0}) {
    ElevationAttributionConfig config;
    config.exponent = exponent;
    config.max_weight = 3.0;
    config.detection_probability = 0.8;
    model::ProbabilityTensor after = before;
    attributeElevationToMap(after, f.sonar, f.map, f.pose, config);
    const std::vector<double> w = explainingAwayWeights(t, pi, 0.8, exponent, 3.0);
    for (int l = 0; l < levels; ++l)
      EXPECT_NEAR(after.at(l, f.bin, f.beam), t[static_cast<size_t>(l)] * w[static_cast<size_t>(l)], 1e-5)
          << "gamma " << exponent << ", level " << l;
  }
  // By hand for γ = 0: the unobserved level 6 is explained by level 4 (which would have returned the
  // echo with probability 0.8 · d_4 · 0.99), and is freed by level 1's emptiness.
  ElevationAttributionConfig config;
  config.exponent = 0.0;
  config.max_weight = 100.0;
  config.detection_probability = 0.8;
  model::ProbabilityTensor after = before;
  attributeElevationToMap(after, f.sonar, f.map, f.pose, config);
  const double peak = *std::max_element(t.begin(), t.end());
  auto factor = [&](int k) {
    const double d = 0.8 * t[static_cast<size_t>(k)] / peak;
    return (1.0 - d * pi[static_cast<size_t>(k)]) / (1.0 - d * 0.5);
  };
  EXPECT_NEAR(after.at(6, f.bin, f.beam) / t[6], factor(1) * factor(4) * factor(9), 1e-5);
  EXPECT_LT(after.at(6, f.bin, f.beam), 0.5 * t[6]);                           // explained by level 4
  EXPECT_GT(after.at(4, f.bin, f.beam), after.at(6, f.bin, f.beam) * 2.0);      // the explaining voxel keeps more
}

TEST(ElevationAttribution, DetectionProbabilityOutsideZeroOneIsRefused) {
  ElevationAttributionConfig c;
  for (const double bad : {-0.1, 1.5, std::nan("")}) {
    c.detection_probability = bad;
    try {
      c.validate();
      ADD_FAILURE() << bad;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find("elevation_attribution_detection_probability"), std::string::npos);
    }
  }
  c.detection_probability = 1.0;
  EXPECT_NO_THROW(c.validate());
}

// The same arc seen in identical frames: the node voxels' log-odds follow the plain recurrence
// L_l ← clamp(L_l + T_l · min(w_max, E_l(L))), and the evidence a frame adds falls as the arc becomes
// explained (the log-odds sum would add Σ T_l every frame).
TEST(ElevationAttribution, RepeatedIdenticalFramesFollowTheRecurrenceAndAddLessEachFrame) {
  Fixture f;
  const model::ProbabilityTensor fresh = f.tensor();
  const int levels = fresh.levels();
  ElevationAttributionConfig config;
  config.exponent = 0.0;
  config.max_weight = 4.0;
  config.detection_probability = 1.0;
  std::vector<double> t(static_cast<size_t>(levels)), expected(static_cast<size_t>(levels), 0.0);
  for (int l = 0; l < levels; ++l) t[static_cast<size_t>(l)] = fresh.at(l, f.bin, f.beam);
  auto logistic = [](double x) { return 1.0 / (1.0 + std::exp(-x)); };
  const double hi = f.map.clampHigh(), lo = f.map.clampLow();
  double previous_added = 1e9;
  for (int frame = 0; frame < 12; ++frame) {
    model::ProbabilityTensor tensor = fresh;
    attributeElevationToMap(tensor, f.sonar, f.map, f.pose, config);
    std::vector<double> pi(static_cast<size_t>(levels));
    for (int l = 0; l < levels; ++l) pi[static_cast<size_t>(l)] = frame == 0 ? 0.5 : logistic(expected[static_cast<size_t>(l)]);
    const std::vector<double> w = explainingAwayWeights(t, pi, 1.0, 0.0, 4.0);
    double added = 0;
    for (int l = 0; l < levels; ++l) {
      auto& voxel = f.map.layer().allocateVoxel(f.map.layer().pointToVoxel(f.node(fresh, l)));
      f.map.update(voxel, tensor.at(l, f.bin, f.beam));
      double& e = expected[static_cast<size_t>(l)];
      e = std::clamp(e + t[static_cast<size_t>(l)] * w[static_cast<size_t>(l)], lo, hi);
      ASSERT_NEAR(voxel.log_odds, e, 1e-4) << "frame " << frame << ", level " << l;
      added += tensor.at(l, f.bin, f.beam);
    }
    if (frame == 1) {
      EXPECT_LT(added, 0.5 * previous_added);  // the second view is mostly explained
    } else if (frame > 1) {
      EXPECT_LE(added, previous_added * (1.0 + 1e-6)) << "frame " << frame;
    }
    previous_added = added;
  }
  const double first = [&] {
    double s = 0;
    for (double x : t) s += x;
    return s;
  }();
  EXPECT_LT(previous_added, 0.1 * first);  // after 12 frames the arc is explained: < 10 % of a first view
}

TEST(ElevationAttribution, ExplainingAwayFastIntegratorMatchesReferenceOverFrames) {
  Fixture f;
  TensorIntegratorConfig config;
  config.elevation_attribution.exponent = 0.0;
  config.elevation_attribution.detection_probability = 0.9;
  config.model.first_return_free_log_odds = 2.0;
  config.preprocess.downsample = 1;
  config.preprocess.detection.detector = DetectorKind::kFloor;  // isolated returns, as above
  TensorIntegratorConfig ratio = config;
  ratio.elevation_attribution.exponent = 4.0;
  ratio.elevation_attribution.detection_probability = 0.0;
  EXPECT_GT(otherConfigChangesAfterFastEqualsReference(f, config, ratio), 100u);  // explaining away is not the belief-ratio rule
}

// The formula of elevation_attribution.h evaluated plainly, one arc at a time: each positive cell's
// belief by its own map lookup at pose · fromSpherical(r, azimuth, elevation) and a logistic,
// (π_l / π̄)^γ by std::pow, E_l as the product over the other levels (no prefix or suffix products),
// no cache and no arc skipped. Returns the attributed tensor; `arcs`: arcs with a positive cell.
model::ProbabilityTensor plainAttribution(const model::ProbabilityTensor& in, const SonarDescription& sonar,
                                          const map::OccupancyMap& map, const Pose& pose,
                                          const ElevationAttributionConfig& c, size_t& arcs) {
  model::ProbabilityTensor out = in;
  arcs = 0;
  const int levels = in.levels();
  for (int i = 0; i < in.rangeBins(); ++i)
    for (int j = 0; j < in.beams(); ++j) {
      std::vector<double> t(static_cast<size_t>(levels)), pi(static_cast<size_t>(levels), 0.5);
      double mass = 0, weighted = 0, peak = 0;
      for (int l = 0; l < levels; ++l) {
        const size_t ul = static_cast<size_t>(l);
        t[ul] = in.at(l, i, j);
        if (!(t[ul] > 0)) continue;
        const Vec3 p = pose * fromSpherical({sonar.binCentre(i), sonar.bearings[static_cast<size_t>(j)], in.levelElevations()[ul]});
        const map::OccupancyVoxel* v = map.layer().findVoxel(p);
        if (v != nullptr && v->observations > 0) pi[ul] = 1.0 / (1.0 + std::exp(-static_cast<double>(v->log_odds)));
        mass += t[ul];
        weighted += t[ul] * pi[ul];
        peak = std::max(peak, t[ul]);
      }
      if (!(mass > 0)) continue;
      ++arcs;
      for (int l = 0; l < levels; ++l) {
        const size_t ul = static_cast<size_t>(l);
        if (!(t[ul] > 0)) continue;
        double e = 1.0;
        for (size_t k = 0; k < t.size(); ++k) {
          if (k == ul || !(t[k] > 0)) continue;
          const double d = c.detection_probability * t[k] / peak;
          e *= (1.0 - d * pi[k]) / (1.0 - d * 0.5);
        }
        out.at(l, i, j) = static_cast<float>(t[ul] * std::min(c.max_weight, std::pow(pi[ul] / (weighted / mass), c.exponent) * e));
      }
    }
  return out;
}

// A scene mapped from three poses (the integrator, attribution on), then a fourth view that also
// reaches unmapped space; its tensor has many returns (random pixels and a floor arc), so arcs cross
// free, occupied, unobserved and unallocated voxels. 5, 11 and 18 levels (the vector geometry's
// padding), every weighting option.
TEST(ElevationAttribution, EqualsAPlainEvaluationOfTheFormulaOnAMappedScene) {
  const SonarDescription sonar = SonarDescription::Uniform("s", 96, 60 * kDeg, 240, 0.3, 8.0, 20 * kDeg);
  map::OccupancyMapConfig mc;
  mc.voxel_size = 0.05;
  mc.block_size = 8;
  map::OccupancyMap map(mc);
  auto image = [&](int seed) {
    PolarImage im(sonar.range_bins, sonar.beams);
    std::mt19937 rng(static_cast<unsigned>(seed));
    std::bernoulli_distribution hit(0.12);
    for (float& v : im.data()) v = hit(rng) ? 180.0f : 0.0f;
    for (int b = 0; b < sonar.beams; ++b) im.at(150 + (b * 7) % 40, b) = 220.0f;
    return im;
  };
  TensorIntegratorConfig ic;
  ic.preprocess.downsample = 1;
  ic.preprocess.detection.detector = DetectorKind::kFloor;
  const Pose base = Pose::FromRollPitchYaw(Vec3(0.3, -0.2, 1.5), {0.05, 0.35, 0.2});
  for (int k = 0; k < 3; ++k)
    TensorIntegrator(ic).integrate(map, sonar, base * Pose::FromRollPitchYaw(Vec3(0.2 * k, -0.1 * k, 0.0), {0.0, 0.03 * k, -0.08 * k}),
                                   image(k));
  const Pose pose = base * Pose::FromRollPitchYaw(Vec3(0.5, 0.4, -0.1), {0.02, -0.05, 0.45});  // turned towards unmapped space
  const PolarImage last = image(7);

  for (const int levels : {5, 11, 18}) {
    model::SensorModelConfig model;
    model.elevation_levels = levels;
    const model::ProbabilityTensor before = model::buildProbabilityTensor(sonar, last, model);
    // The integrator's tensor (the stencil path): its mirrored levels are copies, which lets the
    // attribution's search for positive arcs read half the levels.
    const model::ReturnStencils stencils(sonar, model);
    model::TensorStructure structure;
    model::TensorOptions options;
    options.stencils = &stencils;
    options.structure = &structure;
    const model::ProbabilityTensor mirrored = model::buildProbabilityTensor(sonar, last, model, options);
    ASSERT_TRUE(structure.known && structure.mirrored_levels);
    for (int l = 0; l < levels; ++l)
      for (int i = 0; i < sonar.range_bins; ++i)
        for (int j = 0; j < sonar.beams; ++j) ASSERT_EQ(mirrored.at(l, i, j), mirrored.at(levels - 1 - l, i, j));
    ElevationAttributionConfig defaults, sharp, explain, both, linear;
    sharp.exponent = 2.5;  // std::pow
    sharp.max_weight = 1.5;
    explain.exponent = 0.0;
    explain.detection_probability = 0.9;
    both.max_weight = 8.0;
    both.detection_probability = 0.3;
    linear.exponent = 1.0;
    linear.detection_probability = 1.0;
    std::vector<ElevationAttributionConfig> configs{defaults, sharp, explain, both, linear};
    if (levels == 18) configs = {both};  // another padding of the levels only
    for (const ElevationAttributionConfig& c : configs) {
      SCOPED_TRACE(testing::Message() << levels << " levels, gamma " << c.exponent << ", w_max " << c.max_weight << ", P_d "
                                      << c.detection_probability);
      size_t plain_arcs = 0;
      const model::ProbabilityTensor expected = plainAttribution(before, sonar, map, pose, c, plain_arcs);
      model::ProbabilityTensor fast = before;
      EXPECT_EQ(attributeElevationToMap(fast, sonar, map, pose, c), plain_arcs);
      size_t changed = 0, unchanged_positive = 0, bad = 0;
      for (size_t n = 0; n < before.data().size(); ++n) {
        const float want = expected.data()[n], got = fast.data()[n];
        if (!(std::abs(got - want) <= 1e-6f * std::abs(want)) && ++bad < 5)
          ADD_FAILURE() << "cell " << n << ": " << got << " instead of " << want << " (before " << before.data()[n] << ")";
        if (before.data()[n] > 0.0f) (want == before.data()[n] ? unchanged_positive : changed) += 1;
      }
      EXPECT_EQ(bad, 0u);
      EXPECT_GT(changed, 20000u);             // re-weighted by the map
      EXPECT_GT(unchanged_positive, 1000u);   // arcs in unmapped space keep A's evidence
      // The same tensor on one thread (the rows are shared out differently).
      model::ProbabilityTensor one = before;
      {
        const tbb::global_control single(tbb::global_control::max_allowed_parallelism, 1);
        attributeElevationToMap(one, sonar, map, pose, c);
      }
      EXPECT_EQ(one.data(), fast.data());
      // Mirrored levels declared: the same arcs and the same tensor as when the whole tensor is read.
      model::ProbabilityTensor whole = mirrored, half = mirrored;
      const size_t whole_arcs = attributeElevationToMap(whole, sonar, map, pose, c);
      EXPECT_EQ(attributeElevationToMap(half, sonar, map, pose, c, /*mirrored_levels=*/true), whole_arcs);
      EXPECT_GT(whole_arcs, 1000u);
      EXPECT_EQ(half.data(), whole.data());
    }
  }
}

}  // namespace
}  // namespace sonarmap::integrate
