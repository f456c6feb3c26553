// Flooring and k × k pooling (source A ch. 4) against hand-computed blocks, including the ragged
// last row/column of blocks, and percentile pooling with NumPy's linear interpolation.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>
#include <utility>

#include "sonarmap/image/preprocess.h"

namespace sonarmap {
namespace {

// 5 × 5 image, v(r, c) = 5r + c.
PolarImage ramp(int rows = 5, int cols = 5) {
  PolarImage im(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) im.at(r, c) = static_cast<float>(cols * r + c);
  return im;
}

TEST(Preprocess, FlooringZeroesStrictlyBelowThreshold) {
  const PolarImage out = floorImage(ramp(), 10.0);
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 5; ++c) {
      const float v = static_cast<float>(5 * r + c);
      EXPECT_EQ(out.at(r, c), v < 10 ? 0.0f : v) << r << "," << c;
    }
  EXPECT_EQ(out.countNonZero(), 15u);  // 10..24 survive, the threshold itself included
  EXPECT_EQ(floorImage(ramp(), 0.0), ramp());
}

TEST(Preprocess, AveragePoolingWithRaggedEdges) {
  const PolarImage out = poolImage(ramp(), 2, PoolingMode::kAverage);
  ASSERT_EQ(out.rows(), 3);  // ceil(5 / 2)
  ASSERT_EQ(out.cols(), 3);
  EXPECT_FLOAT_EQ(out.at(0, 0), 3.0f);   // {0, 1, 5, 6}
  EXPECT_FLOAT_EQ(out.at(0, 1), 5.0f);   // {2, 3, 7, 8}
  EXPECT_FLOAT_EQ(out.at(0, 2), 6.5f);   // ragged column: {4, 9}
  EXPECT_FLOAT_EQ(out.at(1, 1), 15.0f);  // {12, 13, 17, 18}
  EXPECT_FLOAT_EQ(out.at(2, 0), 20.5f);  // ragged row: {20, 21}
  EXPECT_FLOAT_EQ(out.at(2, 2), 24.0f);  // corner: {24}
  const PolarImage k3 = poolImage(ramp(), 3, PoolingMode::kAverage);
  ASSERT_EQ(k3.rows(), 2);
  EXPECT_FLOAT_EQ(k3.at(0, 0), 6.0f);   // rows 0–2, cols 0–2
  EXPECT_FLOAT_EQ(k3.at(1, 1), 21.0f);  // {18, 19, 23, 24}
  EXPECT_FLOAT_EQ(k3.at(0, 1), 8.5f);   // rows 0–2, cols 3–4: {3,4,8,9,13,14}
}

// The row-by-row average of whole blocks (preprocess.cpp's fast path) against a plain per-block
// average written here: bit-identical on random floats of mixed magnitudes, every factor 1–5, ragged
// sizes.
TEST(Preprocess, AveragePoolingEqualsAPlainPerBlockAverage) {
  std::mt19937 rng(5);
  std::uniform_real_distribution<float> mantissa(0.0f, 1.0f);
  std::uniform_int_distribution<int> exponent(-20, 20);
  for (const auto& [rows, cols] : {std::pair{37, 23}, std::pair{40, 64}, std::pair{9, 5}})
    for (int k = 1; k <= 5; ++k) {
      PolarImage im(rows, cols);
      for (float& v : im.data()) v = std::ldexp(mantissa(rng), exponent(rng));
      const PolarImage out = poolImage(im, k, PoolingMode::kAverage);
      for (int r = 0; r < out.rows(); ++r)
        for (int c = 0; c < out.cols(); ++c) {
          double sum = 0.0;
          int n = 0;
          for (int y = r * k; y < std::min(rows, (r + 1) * k); ++y)
            for (int x = c * k; x < std::min(cols, (c + 1) * k); ++x, ++n) sum += im.at(y, x);
          ASSERT_EQ(out.at(r, c), static_cast<float>(sum / n)) << rows << "x" << cols << " k " << k << " at " << r << "," << c;
        }
    }
}

TEST(Preprocess, MaxPoolingWithRaggedEdges) {
  const PolarImage out = poolImage(ramp(), 2, PoolingMode::kMax);
  EXPECT_EQ(out.at(0, 0), 6.0f);
  EXPECT_EQ(out.at(0, 2), 9.0f);
  EXPECT_EQ(out.at(2, 0), 21.0f);
  EXPECT_EQ(out.at(2, 2), 24.0f);
}

TEST(Preprocess, PercentilePoolingMatchesNumPyLinear) {
  // np.percentile([0, 1, 5, 6], 80) = 5.4; ([2, 3, 7, 8], 80) = 7.4; ([4, 9], 80) = 8.0;
  // ([20, 21], 80) = 20.8; ([0, 1, 5, 6], 50) = 3.0; ([0, 1, 5, 6], 25) = 0.75.
  const PolarImage p80 = poolImage(ramp(), 2, PoolingMode::kPercentile, 80.0);
  EXPECT_NEAR(p80.at(0, 0), 5.4, 1e-5);
  EXPECT_NEAR(p80.at(0, 1), 7.4, 1e-5);
  EXPECT_NEAR(p80.at(0, 2), 8.0, 1e-5);
  EXPECT_NEAR(p80.at(2, 0), 20.8, 1e-5);
  EXPECT_NEAR(p80.at(2, 2), 24.0, 1e-5);
  EXPECT_NEAR(poolImage(ramp(), 2, PoolingMode::kPercentile, 50.0).at(0, 0), 3.0, 1e-5);
  EXPECT_NEAR(poolImage(ramp(), 2, PoolingMode::kPercentile, 25.0).at(0, 0), 0.75, 1e-5);
  // Percentile 0 / 100 are min / max; order inside the block does not matter.
  PolarImage shuffled(2, 2);
  shuffled.at(0, 0) = 6, shuffled.at(0, 1) = 0, shuffled.at(1, 0) = 5, shuffled.at(1, 1) = 1;
  EXPECT_EQ(poolImage(shuffled, 2, PoolingMode::kPercentile, 0.0).at(0, 0), 0.0f);
  EXPECT_EQ(poolImage(shuffled, 2, PoolingMode::kPercentile, 100.0).at(0, 0), 6.0f);
  EXPECT_NEAR(poolImage(shuffled, 2, PoolingMode::kPercentile, 80.0).at(0, 0), 5.4, 1e-5);
}

TEST(Preprocess, PoolThenFloorAndSizes) {
  PreprocessConfig cfg;
  cfg.detect_before_pooling = false;
  cfg.detection.detector = DetectorKind::kFloor;
  cfg.detection.floor_threshold = 10;
  cfg.downsample = 2;
  cfg.pooling = PoolingMode::kAverage;
  const PolarImage out = preprocessImage(ramp(), cfg);
  EXPECT_EQ(out.at(0, 0), 0.0f);   // mean {0, 1, 5, 6} = 3 < 10
  EXPECT_EQ(out.at(0, 2), 0.0f);   // mean {4, 9} = 6.5
  EXPECT_EQ(out.at(1, 0), 13.0f);  // mean {10, 11, 15, 16}
  EXPECT_EQ(out.at(1, 2), 16.5f);  // mean {14, 19}
  // Pooling runs on intensities before detection: one bright pixel in a block of noise does not make
  // an 80th-percentile block a return (floored first, the block would be {0, 0, 0, 200} → 200·0.4).
  PolarImage speckle(2, 2, 5.0f);
  speckle.at(0, 1) = 200.0f;
  cfg.pooling = PoolingMode::kPercentile;
  cfg.detection.floor_threshold = 30;
  EXPECT_NEAR(poolImage(speckle, 2, PoolingMode::kPercentile, 80.0).at(0, 0), 5.0 + 0.4 * 195.0, 1e-4);
  PolarImage lone(2, 2, 5.0f);
  lone.at(0, 1) = 60.0f;  // 80th percentile of {5, 5, 5, 60} = 5 + 0.4·55 = 27 < 30
  EXPECT_EQ(preprocessImage(lone, cfg).at(0, 0), 0.0f);
  // detect_before_pooling: floor at full resolution, then pool the survivors: {0, 0, 0, 60} pools to
  // 0.4·60 (the 80th percentile of a mask is non-zero when one pixel is: max-like).
  cfg.detect_before_pooling = true;
  EXPECT_FLOAT_EQ(preprocessImage(lone, cfg).at(0, 0), 0.4f * 60.0f);
  cfg.detect_before_pooling = false;
  // A's M1200d example: 440 × 512 by 4 → 110 × 128; a ragged 703 × 256 by 4 → 176 × 64.
  EXPECT_EQ(poolImage(PolarImage(440, 512), 4, PoolingMode::kAverage).rows(), 110);
  EXPECT_EQ(poolImage(PolarImage(440, 512), 4, PoolingMode::kAverage).cols(), 128);
  EXPECT_EQ(poolImage(PolarImage(703, 256), 4, PoolingMode::kAverage).rows(), 176);
  EXPECT_EQ(poolImage(ramp(), 1, PoolingMode::kMax), ramp());
  EXPECT_THROW(poolImage(ramp(), 0, PoolingMode::kMax), std::invalid_argument);
  cfg.percentile = 101;
  EXPECT_THROW(preprocessImage(ramp(), cfg), std::invalid_argument);
  EXPECT_EQ(poolingModeFromString("percentile"), PoolingMode::kPercentile);
  EXPECT_THROW(poolingModeFromString("median"), std::invalid_argument);
}

}  // namespace
}  // namespace sonarmap
