#pragma once
// Image preprocessing: k × k pooling of the intensities [A 4.2], then return detection
// (detection.h: thresholds from the frame's noise statistics by default, or source A's raw flooring
// [A 4.1]). After preprocessing every non-zero pixel is one return.
//
// Order: pooling runs on the intensities BEFORE detection, so that percentile pooling can reject
// speckle (a lone bright pixel does not raise the 80th percentile of its block much) and the
// detector sees the pooled noise statistics. Flooring first and pooling the binary result (the
// order before) made the 80th percentile of four values non-zero whenever one was: max pooling.
//
// Ragged edges: when the image size is not a multiple of k, the last row/column of blocks is
// partial and pools over the pixels that exist (the output has ceil(rows/k) × ceil(cols/k)
// pixels; SonarDescription::downsampled describes it). No padding value is invented: a partial
// block's average divides by its own pixel count, its max and percentile are those of its own
// pixels (a 1 × 1 corner block returns its single pixel). Example: 703 × 256 by 4 → 176 × 64, the
// last block row holding range bins 700–702 only. tests/preprocess_test.cpp checks this by hand.
#include <string>

#include "sonarmap/image/detection.h"
#include "sonarmap/image/polar_image.h"

namespace sonarmap {

enum class PoolingMode { kAverage, kMax, kPercentile };

std::string toString(PoolingMode mode);
PoolingMode poolingModeFromString(const std::string& s);  // "average" | "max" | "percentile"

struct PreprocessConfig {
  // What counts as a return (detection.h): thresholds in noise sigmas from each frame's own
  // statistics (default, `detector: noise_floor`), or source A's raw flooring (`detector: floor`).
  DetectionConfig detection;
  // Order of pooling and detection. pool_then_detect: the detector sees pooled intensities, so a
  // percentile can reject speckle. detect_then_pool: detection at the sonar's own resolution, then
  // the binary result is pooled (with the percentile pooling of a mask, a block is a return when any
  // of its pixels is: it keeps the sparse speckle peaks of weak, extended echoes such as a far
  // seabed). Default: pool, then detect (issue 9; measured in docs/detection.md §3 and §7).
  bool detect_before_pooling = false;
  // Pooling factor k [A 4.2]; 1 = no pooling. Default 2 × 2 AVERAGE pooling before detection: the
  // mean of 4 speckle samples halves the noise's spread, so the detector's sigma threshold rejects
  // speckle that a single pixel would pass (docs/detection.md §7: lakebed phantom rate 12.8 % with
  // the percentile and sum, 6.4 % with this and the maximum combination).
  int downsample = 2;
  PoolingMode pooling = PoolingMode::kAverage;
  double percentile = 80.0;      // for percentile pooling, in [0, 100] (A: 80th)

  void validate() const;
};

// Intensities below `threshold` become 0 [A 4.1] (detectReturns with DetectorKind::kFloor).
PolarImage floorImage(const PolarImage& image, double threshold);
// Percentile of each block with linear interpolation between order statistics (NumPy's default).
PolarImage poolImage(const PolarImage& image, int factor, PoolingMode mode, double percentile = 80.0);
// Pooling, then detection: the image the sensor model sees (sonar.downsampled(k) describes it).
PolarImage preprocessImage(const PolarImage& image, const PreprocessConfig& config);

}  // namespace sonarmap
