#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "sonarmap/model/probability_tensor.h"
#include "sonarmap/model/sensor_model.h"

namespace sonarmap::model {
namespace {

// Source A's model exactly: our first-return free space (on by default) switched off.
// Source A's model exactly: no first-return free space, overlapping returns summed in log-odds.
SensorModelConfig sourceA() {
  SensorModelConfig c;
  c.first_return_free_log_odds = 0.0;
  c.combination = TensorCombination::kLogOddsSum;
  return c;
}


constexpr double kDeg = std::numbers::pi / 180.0;

// Composite Simpson rule; the integrands are piecewise polynomials with breakpoints at integers,
// so many panels give far better than 1e-6.
template <class F>
double simpson(F&& f, double a, double b, int panels = 6000) {
  if (b <= a) return 0.0;
  const double h = (b - a) / panels;
  double s = f(a) + f(b);
  for (int i = 1; i < panels; ++i) s += f(a + i * h) * (i % 2 ? 4.0 : 2.0);
  return s * h / 3.0;
}

TEST(BSpline, KernelIsADensityWithUnitVariance) {
  EXPECT_NEAR(simpson(bsplineQ0, -3, 3), 1.0, 1e-12);
  EXPECT_NEAR(simpson([](double t) { return t * t * bsplineQ0(t); }, -3, 3), 1.0, 1e-10);
  EXPECT_NEAR(simpson([](double t) { return t * bsplineQ0(t); }, -3, 3), 0.0, 1e-12);
}

TEST(BSpline, CdfIsTheIntegralOfTheKernel) {
  for (double t = -4.0; t <= 4.0; t += 0.0625)
    EXPECT_NEAR(bsplineCdf(t), simpson(bsplineQ0, -3.0, std::min(t, 3.0)), 1e-9) << "t = " << t;
}

TEST(BSpline, SpecTestValues) {
  EXPECT_NEAR(bsplineCdf(-1.0), 1.0 / 6.0, 1e-12);
  EXPECT_NEAR(bsplineCdf(0.5), 0.682292, 1e-6);
  EXPECT_NEAR(bsplineCdf(2.0), 0.979167, 1e-6);
  EXPECT_DOUBLE_EQ(bsplineCdf(0.0), 0.5);
}

// The defining integral of source A (eq. 5.2): the probability is ½ plus the scaled integral of
// the three B-spline densities over the region the return explains. Without carving (A 5.21) the
// occupied region along each axis is the window [x−3σ, x+3σ] around the voxel; the azimuth and
// elevation factors integrate Q over that window. With carving (A 5.4) the range term integrates
// the signed kernel: +Q over the voxel's window minus ½ of the mass in front of it.
double integralWindow(double centre) {  // ∫_{centre−3}^{centre+3} Q0(t) dt, numerically
  return simpson(bsplineQ0, std::max(centre - 3.0, -3.0), std::min(centre + 3.0, 3.0));
}
double numericalNoCarving(double lambda, double o, double n, double m) {
  return 0.5 * (1.0 + lambda * integralWindow(o) * integralWindow(n) * integralWindow(m));
}
double numericalCarving(double lambda, double o, double n, double m) {
  // fc(o) = ∫_{-3}^{o} Q0 − ½ ∫_{-3}^{o−3} Q0 − ½  (A 5.20 before the closed form)
  const double fc = simpson(bsplineQ0, -3.0, std::min(o, 3.0)) - 0.5 * simpson(bsplineQ0, -3.0, std::min(o - 3.0, 3.0)) - 0.5;
  return 0.5 + lambda * fc * integralWindow(n) * integralWindow(m);
}

TEST(SensorModel, ClosedFormsMatchNumericalIntegration) {
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-7.0, 7.0), lam(0.0, 1.0);
  for (int i = 0; i < 400; ++i) {
    const double o = u(rng), n = u(rng), m = u(rng), l = lam(rng);
    EXPECT_NEAR(returnProbability(CarvingMode::kNoCarving, l, o, n, m), numericalNoCarving(l, o, n, m), 1e-3);
    EXPECT_NEAR(returnProbability(CarvingMode::kCarving, l, o, n, m), numericalCarving(l, o, n, m), 1e-3);
  }
}

struct Vector {
  CarvingMode mode;
  double o, n, m, p1, p05;
};

TEST(SensorModel, SpecTestVectors) {
  const Vector vectors[] = {
      {CarvingMode::kNoCarving, 0, 0, 0, 1.000000, 0.750000},   {CarvingMode::kNoCarving, 1.5, 0, 0, 0.964844, 0.732422},
      {CarvingMode::kNoCarving, -2, 0, 0, 0.916667, 0.708333},  {CarvingMode::kNoCarving, -10, 0, 0, 0.5, 0.5},
      {CarvingMode::kNoCarving, 0, 2, 0, 0.916667, 0.708333},   {CarvingMode::kNoCarving, 0, 0, 3, 0.75, 0.625},
      {CarvingMode::kNoCarving, 1, -1, 2, 0.899486, 0.699743},  {CarvingMode::kCarving, 0, 0, 0, 0.5, 0.5},
      {CarvingMode::kCarving, 1.5, 0, 0, 0.894531, 0.697266},   {CarvingMode::kCarving, -2, 0, 0, 0.020833, 0.260417},
      {CarvingMode::kCarving, -10, 0, 0, 0.0, 0.25},            {CarvingMode::kCarving, 4, 0, 0, 0.583333, 0.541667},
      {CarvingMode::kCarving, 1, -1, 2, 0.763491, 0.631746},
  };
  for (const auto& v : vectors) {
    EXPECT_NEAR(returnProbability(v.mode, 1.0, v.o, v.n, v.m), v.p1, 1e-6) << toString(v.mode) << " o=" << v.o;
    EXPECT_NEAR(returnProbability(v.mode, 0.5, v.o, v.n, v.m), v.p05, 1e-6) << toString(v.mode) << " o=" << v.o;
  }
}

TEST(SensorModel, LambdaZeroGivesNoInformation) {
  for (double o = -8; o <= 8; o += 0.5)
    for (double n = -7; n <= 7; n += 1.75) {
      EXPECT_EQ(returnProbability(CarvingMode::kNoCarving, 0.0, o, n, 0.3), 0.5);
      EXPECT_EQ(returnProbability(CarvingMode::kCarving, 0.0, o, n, -1.2), 0.5);
    }
}

TEST(SensorModel, StaysWithinBoundsAndIsSymmetric) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> u(-8.0, 8.0), lam(0.0, 1.0);
  for (int i = 0; i < 5000; ++i) {
    const double o = u(rng), n = u(rng), m = u(rng), l = lam(rng);
    const double pn = returnProbability(CarvingMode::kNoCarving, l, o, n, m);
    const double pc = returnProbability(CarvingMode::kCarving, l, o, n, m);
    EXPECT_GE(pn, 0.5);  // no carving never pushes below the prior
    EXPECT_LE(pn, 0.5 + 0.5 * l + 1e-15);
    EXPECT_GE(pc, 0.5 - 0.5 * l - 1e-15);
    EXPECT_LE(pc, 0.5 + 0.5 * l + 1e-15);
    for (auto mode : {CarvingMode::kNoCarving, CarvingMode::kCarving}) {
      const double p = returnProbability(mode, l, o, n, m);
      EXPECT_NEAR(returnProbability(mode, l, o, -n, m), p, 1e-15);  // azimuth symmetry
      EXPECT_NEAR(returnProbability(mode, l, o, n, -m), p, 1e-15);  // elevation symmetry
    }
  }
}

TEST(SensorModel, OneReturnUpdateIsBoundedAtLambdaHalf) {
  // A 5.28: with λ = 0.5 a single return moves a voxel by at most logit(0.75) = 1.0986.
  double max_abs = 0.0;
  for (double o = -8; o <= 8; o += 0.01) {
    max_abs = std::max(max_abs, std::abs(logit(returnProbability(CarvingMode::kNoCarving, 0.5, o, 0, 0))));
    max_abs = std::max(max_abs, std::abs(logit(returnProbability(CarvingMode::kCarving, 0.5, o, 0, 0))));
  }
  EXPECT_NEAR(max_abs, std::log(3.0), 1e-9);
}

TEST(SensorModel, SerializedEqualsDirectForOneReturn) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-7.0, 7.0), lam(0.0, 1.0);
  for (int i = 0; i < 2000; ++i) {
    const double o = u(rng), n = u(rng), m = u(rng), l = lam(rng);
    for (auto mode : {CarvingMode::kNoCarving, CarvingMode::kCarving}) {
      auto cdf = [](double t) { return bsplineCdf(t); };
      const double p0 = probabilityFromFactors(mode, l, rangeFactor(mode, o, cdf), windowFactor(n, cdf), 1.0);
      EXPECT_NEAR(serializedProbability(p0, windowFactor(m, cdf)), returnProbability(mode, l, o, n, m), 1e-9);
    }
  }
}

TEST(Occupancy, ThresholdAndClampingExamples) {
  // SPEC §2: λ 0.5, τ 0.75 → τ_scaled 0.625 → τ_log 0.511.
  EXPECT_NEAR(scaledThresholdLogOdds(0.75, 0.5), std::log(0.625 / 0.375), 1e-12);
  EXPECT_NEAR(scaledThresholdLogOdds(0.75, 0.5), 0.511, 5e-4);
  EXPECT_NEAR(logit(0.99), 4.595, 5e-4);
  EXPECT_NEAR(logit(0.01), -4.595, 5e-4);
  EXPECT_NEAR(logistic(logit(0.3)), 0.3, 1e-12);
}

TEST(SensorModel, DefaultSigmasComeFromTheSonar) {
  const auto sonar = SonarDescription::Uniform("s", 128, 64 * kDeg, 100, 1.0, 11.0, 12 * kDeg);
  const ModelSigmas s = resolveSigmas(SensorModelConfig{}, sonar);
  EXPECT_NEAR(s.range, 0.1, 1e-12);
  EXPECT_NEAR(s.azimuth, 0.5 * kDeg, 1e-12);
  EXPECT_NEAR(s.elevation, 2 * kDeg, 1e-12);
  SensorModelConfig c;
  c.sigma_range = 0.3;
  c.sigma_azimuth = 0.01;
  c.sigma_elevation = 0.02;
  const ModelSigmas o = resolveSigmas(c, sonar);
  EXPECT_EQ(o.range, 0.3);
  EXPECT_EQ(o.azimuth, 0.01);
  EXPECT_EQ(o.elevation, 0.02);
  const ModelSigmas inflated = inflateForPoseUncertainty(o, 0.4, 0.0, 0.0, 10.0);
  EXPECT_NEAR(inflated.range, 0.5, 1e-12);
  EXPECT_NEAR(inflated.azimuth, std::sqrt(0.01 * 0.01 + 0.04 * 0.04), 1e-12);
}

// ------------------------------------------------------------------------------------------------
// Probability tensor

SonarDescription smallSonar(int bins, int beams) {
  return SonarDescription::Uniform("t", beams, 60 * kDeg, bins, 1.0, 1.0 + 0.05 * bins, 12 * kDeg);
}

TEST(Tensor, ReproducesSourceAsEvaluationCount) {
  // A §6.2: 110 × 128 image, 11 levels; one return, evaluated over the whole image.
  const auto sonar = smallSonar(110, 128);
  PolarImage image(110, 128);
  image.at(55, 64) = 100;
  SensorModelConfig config = sourceA();
  TensorBuildStats direct, serialized, separable;
  const auto td = buildProbabilityTensor(sonar, image, config, {TensorScheme::kDirect, false}, &direct);
  const auto ts = buildProbabilityTensor(sonar, image, config, {TensorScheme::kSerializedPerPixel, false}, &serialized);
  const auto tf = buildProbabilityTensor(sonar, image, config, {TensorScheme::kSeparable, false}, &separable);
  EXPECT_EQ(direct.qcdf_evaluations, 110u * 128u * 11u * 6u);  // 929 280
  EXPECT_EQ(serialized.qcdf_evaluations, 110u * 128u * 4u + 11u * 2u);  // 56 342
  const double reduction = 1.0 - static_cast<double>(serialized.qcdf_evaluations) / direct.qcdf_evaluations;
  EXPECT_NEAR(reduction, 0.94, 0.005);
  EXPECT_EQ(separable.qcdf_evaluations, 110u * 2u + 128u * 2u + 11u * 2u);
  for (size_t i = 0; i < td.data().size(); ++i) {
    ASSERT_NEAR(ts.data()[i], td.data()[i], 1e-5);
    ASSERT_NEAR(tf.data()[i], td.data()[i], 1e-5);
  }
  // Restricting to the finite support evaluates far less and changes nothing.
  TensorBuildStats supported;
  const auto tr = buildProbabilityTensor(sonar, image, config, {TensorScheme::kSeparable, true}, &supported);
  EXPECT_LT(supported.qcdf_evaluations, separable.qcdf_evaluations);
  for (size_t i = 0; i < td.data().size(); ++i) ASSERT_NEAR(tr.data()[i], td.data()[i], 1e-6);
}

TEST(Tensor, SchemesAgreeOnRandomImages) {
  std::mt19937 rng(4);
  for (int trial = 0; trial < 6; ++trial) {
    auto sonar = smallSonar(40 + trial * 3, 24 + trial);
    // A non-uniform bearing table: narrower beams at the centre.
    for (int b = 0; b < sonar.beams; ++b) {
      const double u = -1.0 + 2.0 * (b + 0.5) / sonar.beams;
      sonar.bearings[static_cast<size_t>(b)] = 30 * kDeg * (0.6 * u + 0.4 * u * u * u);
    }
    PolarImage image(sonar.range_bins, sonar.beams);
    std::bernoulli_distribution hit(0.04);
    for (float& v : image.data()) v = hit(rng) ? 50.0f : 0.0f;
    for (auto mode : {CarvingMode::kNoCarving, CarvingMode::kCarving})
      for (auto comb : {TensorCombination::kLogOddsSum, TensorCombination::kMax}) {
        SensorModelConfig config;
        config.mode = mode;
        config.combination = comb;
        config.elevation_levels = 5 + trial;
        const auto direct = buildProbabilityTensor(sonar, image, config, {TensorScheme::kDirect, false});
        const auto fast = buildProbabilityTensor(sonar, image, config, {TensorScheme::kSeparable, true});
        for (size_t i = 0; i < direct.data().size(); ++i) ASSERT_NEAR(fast.data()[i], direct.data()[i], 1e-4);
      }
  }
}

TEST(Tensor, OneReturnTensorEqualsLogOddsOfTheDirectFormula) {
  const auto sonar = smallSonar(60, 40);
  PolarImage image(60, 40);
  image.at(30, 20) = 10;
  SensorModelConfig config = sourceA();
  config.mode = CarvingMode::kCarving;
  const auto t = buildProbabilityTensor(sonar, image, config);
  const ModelSigmas s = resolveSigmas(config, sonar);
  for (int l = 0; l < t.levels(); ++l)
    for (int i = 0; i < 60; ++i)
      for (int j = 0; j < 40; ++j) {
        const double o = (sonar.binCentre(i) - sonar.binCentre(30)) / s.range;
        const double n = (sonar.bearings[static_cast<size_t>(j)] - sonar.bearings[20]) / s.azimuth;
        const double m = t.levelElevations()[static_cast<size_t>(l)] / s.elevation;
        ASSERT_NEAR(t.at(l, i, j), logit(returnProbability(CarvingMode::kCarving, 0.5, o, n, m)), 1e-5);
      }
}

TEST(Tensor, OverlappingReturnsAddInLogOddsOrTakeTheMaximum) {
  const auto sonar = smallSonar(50, 30);
  PolarImage a(50, 30), b(50, 30), both(50, 30);
  a.at(20, 10) = both.at(20, 10) = 1;
  b.at(22, 11) = both.at(22, 11) = 1;
  SensorModelConfig sum = sourceA(), max = sourceA();
  max.combination = TensorCombination::kMax;
  const auto ta = buildProbabilityTensor(sonar, a, sum), tb = buildProbabilityTensor(sonar, b, sum);
  const auto ts = buildProbabilityTensor(sonar, both, sum), tm = buildProbabilityTensor(sonar, both, max);
  for (size_t i = 0; i < ts.data().size(); ++i) {
    ASSERT_NEAR(ts.data()[i], ta.data()[i] + tb.data()[i], 1e-5);
    ASSERT_NEAR(tm.data()[i], std::max(ta.data()[i], tb.data()[i]), 1e-6);
  }
}

TEST(Tensor, TrilinearInterpolationIsExactAtNodesAndLinearBetween) {
  const auto sonar = smallSonar(20, 16);
  ProbabilityTensor t(3, 20, 16, tensorLevelElevations(sonar, 3));
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> u(-3, 3);
  for (float& v : t.data()) v = u(rng);
  for (int l = 0; l < 3; ++l)
    for (int i = 0; i < 20; ++i)
      for (int j = 0; j < 16; ++j) ASSERT_FLOAT_EQ(t.interpolate(l, i, j), t.at(l, i, j));
  // A linear field is reproduced exactly anywhere inside.
  for (int l = 0; l < 3; ++l)
    for (int i = 0; i < 20; ++i)
      for (int j = 0; j < 16; ++j) t.at(l, i, j) = static_cast<float>(0.5 * l - 0.25 * i + 0.125 * j);
  std::uniform_real_distribution<double> fl(0, 2), fi(0, 19), fj(0, 15);
  for (int k = 0; k < 1000; ++k) {
    const double l = fl(rng), i = fi(rng), j = fj(rng);
    ASSERT_NEAR(t.interpolate(l, i, j), 0.5 * l - 0.25 * i + 0.125 * j, 1e-5);
  }
  EXPECT_NEAR(t.elevationToLevel(0.0), 1.0, 1e-12);
  EXPECT_NEAR(t.elevationToLevel(sonar.halfAperture()), 2.0, 1e-12);
}

TEST(Tensor, RejectsAnImageOfTheWrongSize) {
  const auto sonar = smallSonar(20, 16);
  EXPECT_THROW(buildProbabilityTensor(sonar, PolarImage(16, 20), SensorModelConfig{}), std::invalid_argument);
}

TEST(Tensor, FirstReturnFreeSpaceClearsOnlyInFrontOfEachBeamsFirstReturn) {
  const auto sonar = smallSonar(40, 6);
  PolarImage image(40, 6);
  image.at(20, 2) = 1;  // beam 2: first return at bin 20, a second one at 30
  image.at(30, 2) = 1;
  image.at(25, 3) = 1;
  SensorModelConfig plain = sourceA(), freed = sourceA();
  EXPECT_EQ(SensorModelConfig{}.first_return_free_log_odds, 4.0);  // on by default (docs/experiments.md)
  freed.first_return_free_log_odds = 0.7;
  freed.silent_beams = SilentBeams::kMaxRange;  // silent beams free throughout (the default's limit: free_space_test)
  const auto a = buildProbabilityTensor(sonar, image, plain), b = buildProbabilityTensor(sonar, image, freed);
  const ModelSigmas s = resolveSigmas(plain, sonar);
  auto cdf = [](double t) { return bsplineCdf(t); };
  for (int l = 0; l < a.levels(); ++l)
    for (int i = 0; i < 40; ++i)
      for (int j = 0; j < 6; ++j) {
        const int first = j == 2 ? 20 : j == 3 ? 25 : 40;  // beams without returns are free throughout
        double expected = 0.0;
        if (i < first) {
          const double o = first < 40 ? (sonar.binCentre(i) - sonar.binCentre(first)) / s.range : -10.0;
          expected = o <= -3.0 ? -0.7 : 1.4 * rangeFactor(CarvingMode::kCarving, o, cdf);
        }
        ASSERT_NEAR(b.at(l, i, j) - a.at(l, i, j), expected, 1e-5) << l << " " << i << " " << j;
      }
  // Nothing in front of the second return of beam 2 is carved beyond what its first return does.
  EXPECT_NEAR(b.at(5, 28, 2), a.at(5, 28, 2), 1e-6);
}

TEST(Tensor, UnscaledNoCarvingStaysFinite) {
  const auto sonar = smallSonar(20, 16);
  PolarImage image(20, 16);
  image.at(10, 8) = 1;
  SensorModelConfig config;
  config.lambda = 1.0;
  const auto t = buildProbabilityTensor(sonar, image, config);
  for (float v : t.data()) ASSERT_TRUE(std::isfinite(v));
  EXPECT_NEAR(t.at(t.levels() / 2, 10, 8), logit(1.0 - config.probability_epsilon), 1e-3);
}

}  // namespace
}  // namespace sonarmap::model
