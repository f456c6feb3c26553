// Return detection (image/detection.h) against closed forms: the false-alarm rate on Rayleigh noise
// (P(X > x) = exp(−x²/2σ²)), independence from the intensity scale (8- vs 16-bit, gain), targets on
// noise, a seabed that fills whole range bands (the lower envelope), the envelope against its
// brute-force definition, the band statistics against a plain nth_element implementation, and the
// mask's upsampling.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "sonarmap/image/detection.h"
#include "sonarmap/image/preprocess.h"

#include "noise_images.h"

namespace sonarmap {
namespace {

using test::rayleighNoise;

// The noise-floor detector (not the default yet, see detection.h).
DetectionConfig adaptive() {
  DetectionConfig c;
  c.detector = DetectorKind::kNoiseFloor;
  return c;
}

double fraction(const PolarImage& im) { return static_cast<double>(im.countNonZero()) / static_cast<double>(im.data().size()); }

TEST(Detection, FalseAlarmRateOnRayleighNoiseMatchesTheClosedForm) {
  // Sample quantiles of 32 × 512 = 16 384 pixels per band (32 bands): the threshold is m + k·s with m, s close to
  // the Rayleigh values (median 1.1774σ, (P90 − P50)/1.2816 = 0.7561σ), so the false-alarm rate is
  // close to exp(−T²/2σ²). Bounds: a factor 2 around the closed form, which the estimation noise of
  // the band quantiles (≈ 1 % in T) stays well inside.
  const PolarImage noise = rayleighNoise(1024, 512, 10.0, 7);
  for (const double k : {3.0, 3.5, 4.0}) {  // Pfa 2.6e-3, 7.8e-4, 1.5e-4: ≥ 75 expected false alarms
    DetectionConfig c = adaptive();
    c.threshold_sigmas = k;
    c.band_rows = 32;
    c.min_neighbours = 0;  // the per-pixel test alone
    const double t = 1.1774100225154747 + k * 0.7560909;  // in units of σ
    const double pfa = std::exp(-0.5 * t * t);
    const double measured = fraction(detectReturns(noise, c));
    EXPECT_GT(measured, pfa / 2) << "k = " << k;
    EXPECT_LT(measured, pfa * 2) << "k = " << k;
    if (k == 3.0) {
      // With one candidate neighbour required, independent noise survives with p·(1 − (1 − p)^8).
      c.min_neighbours = 1;
      const double pair = pfa * (1.0 - std::pow(1.0 - pfa, 8));
      const double m2 = fraction(detectReturns(noise, c));
      EXPECT_GT(m2, pair / 3) << "expected " << pair;
      EXPECT_LT(m2, pair * 3) << "expected " << pair;
    }
  }
}

TEST(Detection, DoesNotDependOnTheIntensityScale) {
  // The same scene as an 8-bit image and scaled to 16 bits (×257), or with 6 dB more gain: the same
  // returns, where a raw floor of 30 keeps almost every 16-bit pixel.
  PolarImage im = rayleighNoise(200, 128, 6.0, 3);
  for (int b = 20; b < 60; ++b)
    for (int r = 120; r < 124; ++r) im.at(r, b) += 120.0f;
  const DetectionConfig c = adaptive();
  const PolarImage a = detectReturns(im, c);
  for (const double scale : {257.0, 2.0}) {
    PolarImage scaled = im;
    for (float& v : scaled.data()) v = static_cast<float>(v * scale);
    const PolarImage b = detectReturns(scaled, c);
    ASSERT_EQ(a.countNonZero(), b.countNonZero()) << scale;
    for (size_t i = 0; i < a.data().size(); ++i) ASSERT_EQ(a.data()[i] != 0.0f, b.data()[i] != 0.0f) << i;
  }
  DetectionConfig raw;
  raw.detector = DetectorKind::kFloor;
  PolarImage sixteen = im;
  for (float& v : sixteen.data()) v *= 257.0f;
  EXPECT_GT(fraction(detectReturns(sixteen, raw)), 0.95);
  EXPECT_LT(fraction(a), 0.01);
}

TEST(Detection, FindsTargetsOnNoise) {
  PolarImage im = rayleighNoise(256, 96, 5.0, 11);
  // Two targets of 10 σ: a wall across 40 beams and a small object.
  for (int b = 10; b < 50; ++b) im.at(100, b) += 50.0f;
  for (int r = 180; r < 183; ++r) im.at(r, 70) += 50.0f;
  const PolarImage d = detectReturns(im, adaptive());
  int wall = 0, object = 0;
  for (int b = 10; b < 50; ++b) wall += d.at(100, b) != 0.0f;
  for (int r = 180; r < 183; ++r) object += d.at(r, 70) != 0.0f;
  EXPECT_GE(wall, 39);  // 50 + noise > m + 4s ≈ 20.9 except for a very unlikely draw
  EXPECT_EQ(object, 3);
  EXPECT_EQ(d.at(100, 10), im.at(100, 10));  // the intensity is kept where detected
}

TEST(Detection, SeabedFillingWholeBandsIsStillDetected) {
  // A seabed fills every beam from row 120 on (the last 8 of 16 bands): there the band statistics are
  // the seabed's own; the lower envelope limits them to g^d times the noise bands' thresholds.
  PolarImage im = rayleighNoise(256, 128, 4.0, 5);
  std::mt19937_64 rng(9);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (int r = 120; r < 256; ++r)
    for (int c = 0; c < 128; ++c) im.at(r, c) += static_cast<float>(60.0 * std::sqrt(-2.0 * std::log(1.0 - u(rng))) / 1.25);
  DetectionConfig c = adaptive();  // the default g = 1.1: thresholds 1.1^d·16.8 over the seabed, P(detect) 0.93 … 0.76
  const PolarImage d = detectReturns(im, c);
  long seabed = 0, seabed_found = 0, water_found = 0;
  for (int r = 0; r < 256; ++r)
    for (int col = 0; col < 128; ++col) {
      if (r >= 128) {
        ++seabed;
        seabed_found += d.at(r, col) != 0.0f;
      } else if (r < 112) {
        water_found += d.at(r, col) != 0.0f;
      }
    }
  EXPECT_GT(static_cast<double>(seabed_found) / static_cast<double>(seabed), 0.8);
  EXPECT_LT(static_cast<double>(water_found) / (112.0 * 128.0), 1e-3);
  // Without the envelope (g huge) the seabed bands set their own threshold and most of it is lost.
  c.max_band_ratio = 1e6;
  const PolarImage no_envelope = detectReturns(im, c);
  long kept = 0;
  for (int r = 128; r < 256; ++r)
    for (int col = 0; col < 128; ++col) kept += no_envelope.at(r, col) != 0.0f;
  EXPECT_LT(static_cast<double>(kept) / static_cast<double>(seabed), 0.2);
}

TEST(Detection, EnvelopeIsTheBruteForceMinimum) {
  // 15 bands of 11 rows: each band centre (r0 + 5) is a row, where the profile is the band's value.
  PolarImage im(165, 40);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int r = 0; r < 165; ++r)
    for (int c = 0; c < 40; ++c) im.at(r, c) = u(rng) * static_cast<float>(1 + (r * 7) % 23);  // uneven bands
  DetectionConfig c = adaptive();
  c.band_rows = 11;
  c.max_band_ratio = 1.3;
  const NoiseProfile p = estimateNoiseProfile(im, c);
  ASSERT_EQ(p.band_threshold.size(), 15u);
  ASSERT_EQ(p.row_threshold.size(), 165u);
  for (int b = 0; b < 15; ++b) {
    double expected = 1e300;
    for (int o = 0; o < 15; ++o) expected = std::min(expected, p.band_threshold[static_cast<size_t>(o)] * std::pow(1.3, std::abs(b - o)));
    EXPECT_NEAR(p.row_threshold[static_cast<size_t>(11 * b + 5)], expected, 1e-9 * expected) << "band " << b;
    EXPECT_NEAR(p.band_threshold[static_cast<size_t>(b)], p.band_location[static_cast<size_t>(b)] + c.threshold_sigmas * p.band_scale[static_cast<size_t>(b)], 1e-12);
    if (b + 1 < 15) {  // linear between centres
      const double lo = p.row_threshold[static_cast<size_t>(11 * b + 5)], hi = p.row_threshold[static_cast<size_t>(11 * b + 16)];
      EXPECT_NEAR(p.row_threshold[static_cast<size_t>(11 * b + 9)], lo + 4.0 / 11.0 * (hi - lo), 1e-9 * (lo + hi));
    }
  }
}

// The plain band statistics (before the radix selection): NumPy's linear-interpolated percentile by
// std::nth_element on a copy of the band.
double plainPercentile(std::vector<float> v, double p) {
  const double pos = p / 100.0 * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(lo), v.end());
  const double a = v[lo];
  if (lo + 1 >= v.size()) return a;
  const double b = *std::min_element(v.begin() + static_cast<std::ptrdiff_t>(lo) + 1, v.end());
  return a + (pos - static_cast<double>(lo)) * (b - a);
}

// Every band's location, scale and threshold equal the plain implementation's exactly, on continuous
// and quantized intensities, zero-inflated and constant bands, negative values and −0, bands of one
// pixel, a band taller than the image and a ragged last band.
TEST(Detection, BandStatisticsEqualThePlainNthElementPercentiles) {
  std::mt19937_64 rng(8);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int shapes[][3] = {{720, 512, 16}, {360, 256, 16}, {37, 19, 5}, {1, 1, 1}, {2, 3, 1}, {9, 7, 100}, {50, 64, 3}};
  int trial = 0;
  for (const auto& shape : shapes)
    for (int kind = 0; kind < 6; ++kind, ++trial) {
      const int rows = shape[0], cols = shape[1];
      PolarImage im(rows, cols);
      for (float& v : im.data()) {
        const double rayleigh = 7.7 * std::sqrt(-2.0 * std::log(1.0 - u(rng)));
        switch (kind) {
          case 0: v = static_cast<float>(rayleigh); break;                                    // continuous
          case 1: v = static_cast<float>(std::min(255.0, std::round(rayleigh)) * 0.25); break;  // pooled 8-bit
          case 2: v = u(rng) < 0.63 ? 0.0f : static_cast<float>(257.0 * std::round(rayleigh)); break;  // zero-inflated 16-bit
          case 3: v = 42.0f; break;                                                           // constant
          case 4: v = static_cast<float>(rayleigh - 10.0) * (u(rng) < 0.2 ? 0.0f : 1.0f); break;  // negatives, ±0
          default: v = u(rng) < 0.5 ? -0.0f : (u(rng) < 0.5 ? 0.0f : static_cast<float>(1e-40 * u(rng)));  // ±0, denormals
        }
      }
      if (kind != 3) im.at(rows - 1, cols - 1) = 1e30f;  // a bright return
      DetectionConfig c = adaptive();
      c.band_rows = shape[2];
      const NoiseProfile p = estimateNoiseProfile(im, c);
      const int bands = (rows + c.band_rows - 1) / c.band_rows;
      ASSERT_EQ(p.band_location.size(), static_cast<size_t>(bands));
      for (int b = 0; b < bands; ++b) {
        const int r0 = b * c.band_rows, r1 = std::min(rows, r0 + c.band_rows);
        const std::vector<float> band(im.rowData(r0), im.rowData(r0) + static_cast<size_t>(r1 - r0) * static_cast<size_t>(cols));
        const double m = plainPercentile(band, 50.0);
        const double s = (plainPercentile(band, 90.0) - m) / 1.2815515655446004;
        ASSERT_EQ(p.band_location[static_cast<size_t>(b)], m) << "trial " << trial << " band " << b;
        ASSERT_EQ(p.band_scale[static_cast<size_t>(b)], s) << "trial " << trial << " band " << b;
        ASSERT_EQ(p.band_threshold[static_cast<size_t>(b)], m + c.threshold_sigmas * s) << "trial " << trial << " band " << b;
      }
    }
}

TEST(Detection, BandsWithoutSpreadBoundNoOtherBand) {
  // A blanked near field (the first 2 bands all 0, as sonars blank their first rows and a fan image is
  // black outside the fan), then Rayleigh noise: the blank bands' threshold (0) bounded every band
  // through the envelope, and every noise pixel was a return. Now the envelope is the brute-force
  // minimum over the bands with spread only.
  PolarImage im = rayleighNoise(240, 128, 4.0, 21);
  for (int r = 0; r < 30; ++r)
    for (int c = 0; c < 128; ++c) im.at(r, c) = 0.0f;
  for (const bool both_ways : {true, false}) {
    DetectionConfig c = adaptive();
    c.envelope_from_farther_bands = both_ways;
    c.band_rows = 15;  // odd: each band's centre (r0 + 7) is a row
    const NoiseProfile p = estimateNoiseProfile(im, c);
    ASSERT_EQ(p.band_scale[0], 0.0);
    ASSERT_EQ(p.band_threshold[0], 0.0);
    for (int b = 0; b < 16; ++b) {
      double expected = std::numeric_limits<double>::infinity();
      for (int o = 2; o < 16; ++o)
        if (both_ways || o <= b) expected = std::min(expected, p.band_threshold[static_cast<size_t>(o)] * std::pow(1.1, std::abs(b - o)));
      if (b < 2 && !both_ways) expected = 0.0;  // nothing nearer bounds the blank bands: their own threshold
      EXPECT_NEAR(p.row_threshold[static_cast<size_t>(15 * b + 7)], expected, 1e-9 * (1.0 + expected))
          << "band " << b << (both_ways ? " both ways" : " outward");
    }
    long noise_found = 0;
    const PolarImage d = detectReturns(im, c);
    for (int r = 45; r < 240; ++r)
      for (int col = 0; col < 128; ++col) noise_found += d.at(r, col) != 0.0f;
    EXPECT_LT(static_cast<double>(noise_found) / (195.0 * 128.0), 1e-3);  // k = 3 on Rayleigh noise with a neighbour: ~1e-4
  }
}

TEST(Detection, ZerosAreNeverReturnsAndConfigIsChecked) {
  EXPECT_EQ(detectReturns(PolarImage(64, 32), adaptive()).countNonZero(), 0u);
  DetectionConfig bad;
  bad.band_rows = 0;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = {};
  bad.max_band_ratio = 0.5;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = {};
  bad.threshold_sigmas = -1;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  EXPECT_EQ(detectorKindFromString("floor"), DetectorKind::kFloor);
  EXPECT_EQ(toString(DetectorKind::kNoiseFloor), "noise_floor");
  EXPECT_THROW(detectorKindFromString("cfar"), std::invalid_argument);
}

TEST(Detection, UpsampledMaskCoversEachPooledPixelsBlock) {
  PolarImage pooled(3, 2);
  pooled.at(1, 0) = 7.0f;
  pooled.at(2, 1) = 9.0f;  // the ragged corner: raw rows 4, cols 2
  const PolarImage full = upsampleMask(pooled, 2, 5, 3);
  ASSERT_EQ(full.rows(), 5);
  ASSERT_EQ(full.cols(), 3);
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(full.at(r, c), pooled.at(r / 2, c / 2)) << r << "," << c;
  EXPECT_THROW(upsampleMask(pooled, 2, 7, 3), std::invalid_argument);
  // The pipeline's own output at input size: preprocessImage then upsampleMask.
  PreprocessConfig cfg;
  const PolarImage raw = rayleighNoise(101, 37, 3.0, 1);
  EXPECT_EQ(upsampleMask(preprocessImage(raw, cfg), cfg.downsample, 101, 37).rows(), 101);
}

}  // namespace
}  // namespace sonarmap
