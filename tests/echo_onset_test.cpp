// The noise-floor detector's optional steps (image/detection.h step 6 and the outward envelope)
// against closed forms: an echo with a known rising edge and core starts where the constant-fraction
// rule says, echoes split by a gap longer than echo_gap_rows keep their own onsets, groups smaller
// than min_echo_pixels go, the outward envelope is the brute-force minimum over the nearer bands,
// and none of it depends on the bit depth (real DIDSON frames scaled ×257 give the same mask). The
// last test runs the steps on the annotated DIDSON frames against the default detector.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <string>
#include <vector>

#include "sonarmap/eval/first_return_score.h"
#include "sonarmap/image/detection.h"
#include "sonarmap/image/preprocess.h"
#include "sonarmap/io/png_image.h"
#include "noise_images.h"
#include "test_data.h"

namespace sonarmap {
namespace {

using test::rayleighNoise;

int firstReturnRow(const PolarImage& mask, int col) {
  for (int r = 0; r < mask.rows(); ++r)
    if (mask.at(r, col) != 0.0f) return r;
  return -1;
}

DetectionConfig withOnset(double fraction) {
  DetectionConfig c;
  c.detector = DetectorKind::kNoiseFloor;
  c.echo_onset_fraction = fraction;
  return c;
}

// Beams 20–59 hold an echo: a rising edge at 0.4·A (rows 100–103) and a core at A (rows 104–107),
// A = 60 σ. The band's location m is the noise's median (≈ 1.18 σ: the echo is 8 of 16 rows in
// 40 of 128 beams, under the 10 % that moves P50/P90 by much) and the noise at most ~5 σ, so the
// excess of the edge is 0.4·A ± 5σ and that of the peak A ± 5σ: any f in (0.5, 0.85) puts the
// onset on row 104 in every echo beam, any f below 0.3 on row 100.
PolarImage echoWithEdge(unsigned seed) {
  const double sigma = 2.0, a = 60.0 * sigma;
  PolarImage im = rayleighNoise(256, 128, sigma, seed);
  for (int c = 20; c < 60; ++c) {
    for (int r = 100; r < 104; ++r) im.at(r, c) += static_cast<float>(0.4 * a);
    for (int r = 104; r < 108; ++r) im.at(r, c) += static_cast<float>(a);
  }
  return im;
}

TEST(EchoOnset, ConstantFractionPutsTheFirstReturnOnTheCore) {
  const PolarImage im = echoWithEdge(4);
  for (const double f : {0.55, 0.7, 0.8}) {
    const PolarImage d = detectReturns(im, withOnset(f));
    for (int c = 20; c < 60; ++c) {
      ASSERT_EQ(firstReturnRow(d, c), 104) << "f " << f << " beam " << c;
      for (int r = 104; r < 108; ++r) ASSERT_EQ(d.at(r, c), im.at(r, c)) << "the core is kept with its intensity";
    }
  }
  for (const double f : {0.0, 0.2}) {
    const PolarImage d = detectReturns(im, withOnset(f));
    for (int c = 20; c < 60; ++c) ASSERT_EQ(firstReturnRow(d, c), 100) << "f " << f << " beam " << c;
  }
}

TEST(EchoOnset, EchoesSeparatedByMoreThanTheGapKeepTheirOwnOnsets) {
  // A weak echo (0.3·A, rows 60–63) in front of the strong one (A, rows 60 + 4 + gap …): with a gap
  // of echo_gap_rows rows they are one echo and the weak part is its rising edge (trimmed); one row
  // more and they are two echoes, the weak one kept (its own peak is itself).
  const double sigma = 2.0, a = 60.0 * sigma;
  for (const int gap_rows : {0, 1, 2, 3}) {
    DetectionConfig c = withOnset(0.7);
    c.echo_gap_rows = gap_rows;
    for (const int gap : {gap_rows, gap_rows + 1}) {
      PolarImage im = rayleighNoise(200, 96, sigma, 7 + static_cast<unsigned>(gap));
      for (int col = 10; col < 50; ++col) {
        for (int r = 60; r < 64; ++r) im.at(r, col) += static_cast<float>(0.3 * a);
        for (int r = 64 + gap; r < 68 + gap; ++r) im.at(r, col) += static_cast<float>(a);
      }
      const PolarImage d = detectReturns(im, c);
      const int expected = gap <= gap_rows ? 64 + gap : 60;
      for (int col = 10; col < 50; ++col) ASSERT_EQ(firstReturnRow(d, col), expected) << "gap " << gap << " of " << gap_rows;
    }
  }
}

TEST(EchoOnset, GroupsSmallerThanMinEchoPixelsAreDropped) {
  // On an all-zero background every band's threshold is 0 and the candidates are the positive pixels.
  PolarImage im(64, 64);
  auto set = [&](int r, int c) { im.at(r, c) = 10.0f; };
  set(5, 5), set(5, 6), set(6, 5), set(6, 6);         // 2 × 2: 4 pixels
  set(20, 10), set(20, 11), set(20, 12);              // a run of 3
  set(40, 40), set(41, 41), set(42, 42), set(43, 43);  // 4, connected diagonally only
  set(50, 20), set(50, 21), set(51, 20), set(51, 21), set(52, 22);  // 5
  DetectionConfig c;
  c.min_echo_pixels = 4;
  const PolarImage d = detectReturns(im, c);
  EXPECT_EQ(d.countNonZero(), 4u + 4u + 5u);
  EXPECT_EQ(d.at(20, 11), 0.0f);
  EXPECT_NE(d.at(42, 42), 0.0f);
  c.min_echo_pixels = 5;
  EXPECT_EQ(detectReturns(im, c).countNonZero(), 5u);
  c.min_echo_pixels = 0;
  EXPECT_EQ(detectReturns(im, c).countNonZero(), 4u + 3u + 4u + 5u);
}

TEST(EchoOnset, OutwardEnvelopeIsTheBruteForceMinimumOverNearerBands) {
  PolarImage im(165, 40);
  std::mt19937 rng(2);
  std::uniform_real_distribution<float> u(0.0f, 1.0f);
  for (int r = 0; r < 165; ++r)
    for (int c = 0; c < 40; ++c) im.at(r, c) = u(rng) * static_cast<float>(1 + (r * 7) % 23);
  DetectionConfig c;
  c.band_rows = 11;
  c.max_band_ratio = 1.3;
  c.envelope_from_farther_bands = false;
  const NoiseProfile p = estimateNoiseProfile(im, c);
  ASSERT_EQ(p.row_location.size(), 165u);
  for (int b = 0; b < 15; ++b) {
    double expected = 1e300;
    for (int o = 0; o <= b; ++o) expected = std::min(expected, p.band_threshold[static_cast<size_t>(o)] * std::pow(1.3, b - o));
    EXPECT_NEAR(p.row_threshold[static_cast<size_t>(11 * b + 5)], expected, 1e-9 * expected) << "band " << b;
    EXPECT_EQ(p.row_location[static_cast<size_t>(11 * b + 5)], p.band_location[static_cast<size_t>(b)]);
  }
}

TEST(EchoOnset, ConfigIsChecked) {
  DetectionConfig bad;
  bad.echo_onset_fraction = 1.5;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = {};
  bad.echo_gap_rows = -1;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
  bad = {};
  bad.min_echo_pixels = -2;
  EXPECT_THROW(bad.validate(), std::invalid_argument);
}

struct AnnotatedFrame {
  PolarImage image;
  std::vector<int> first_return;
};

std::vector<AnnotatedFrame> didsonFrames() {
  std::vector<AnnotatedFrame> out;
  for (const char* stem : {"1468966347175925", "1468966376476216", "1468969086135548", "1468970271148135", "1468970745714629"}) {
    AnnotatedFrame f;
    f.image = io::readGreyPng(test::testData(std::string("didson_hull/test/") + stem + "_raw.png")).image;
    f.first_return = eval::firstNonZeroRowPerColumn(
        io::readGreyPng(test::testData(std::string("didson_hull/test/annotated/") + stem + "_annotated.png")).image);
    out.push_back(std::move(f));
  }
  return out;
}

// The setting chosen on the DIDSON frames (docs/detection.md §9).
PreprocessConfig echoSteps() {
  PreprocessConfig pre;
  pre.detection.detector = DetectorKind::kNoiseFloor;
  pre.detection.threshold_sigmas = 4.0;
  pre.detection.envelope_from_farther_bands = false;
  pre.detection.echo_onset_fraction = 0.9;
  pre.detection.min_echo_pixels = 8;
  return pre;
}

TEST(EchoOnset, RealDidsonFramesScaledToSixteenBitsGiveTheSameMask) {
  // The 8-bit frames ×257 are what a 16-bit sonar delivers for the same scene: every step is in
  // sigmas or ratios, so the mask (at the input resolution, as `sonarmap detect` writes it) is the same.
  for (const PreprocessConfig& pre : {echoSteps(), PreprocessConfig{}}) {
    for (const AnnotatedFrame& f : didsonFrames()) {
      PolarImage sixteen = f.image;
      for (float& v : sixteen.data()) v *= 257.0f;
      const PolarImage a = preprocessImage(f.image, pre), b = preprocessImage(sixteen, pre);
      ASSERT_GT(a.countNonZero(), 0u);
      ASSERT_EQ(a.countNonZero(), b.countNonZero());
      for (size_t i = 0; i < a.data().size(); ++i) ASSERT_EQ(a.data()[i] != 0.0f, b.data()[i] != 0.0f) << i;
    }
  }
}

TEST(EchoOnset, OnRealDidsonFramesTheFirstReturnMovesFromTheNearFieldToTheAnnotatedCore) {
  // Scored as `sonarmap learned-eval` scores it (±3 rows): the steps detect more beams on the
  // annotation and fewer in front of it than the default detector, on every annotated frame.
  for (const AnnotatedFrame& f : didsonFrames()) {
    auto score = [&](const PreprocessConfig& pre) {
      const PolarImage mask = upsampleMask(preprocessImage(f.image, pre), pre.downsample, f.image.rows(), f.image.cols());
      return eval::scoreFirstReturns(mask, 1e-9, f.first_return, 3);
    };
    const eval::FirstReturnScore base = score(PreprocessConfig{}), steps = score(echoSteps());
    if (base.annotated_beams == 0) continue;
    EXPECT_GT(steps.detected, base.detected);
    EXPECT_LT(steps.early, base.early);
  }
}

}  // namespace
}  // namespace sonarmap
