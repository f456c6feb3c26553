#include "sonarmap/image/preprocess.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <vector>

namespace sonarmap {

std::string toString(PoolingMode mode) {
  switch (mode) {
    case PoolingMode::kAverage: return "average";
    case PoolingMode::kMax: return "max";
    case PoolingMode::kPercentile: return "percentile";
  }
  return "percentile";
}

PoolingMode poolingModeFromString(const std::string& s) {
  if (s == "average") return PoolingMode::kAverage;
  if (s == "max") return PoolingMode::kMax;
  if (s == "percentile") return PoolingMode::kPercentile;
  throw std::invalid_argument("preprocess.pooling: expected 'average', 'max' or 'percentile', got '" + s + "'");
}

void PreprocessConfig::validate() const {
  detection.validate();
  if (downsample < 1 || downsample > 64) throw std::invalid_argument("preprocess.downsample: must be in [1, 64]");
  if (!(percentile >= 0.0 && percentile <= 100.0))
    throw std::invalid_argument("preprocess.percentile: must be in [0, 100]");
}

PolarImage floorImage(const PolarImage& image, double threshold) {
  PolarImage out = image;
  for (float& v : out.data())
    if (v < threshold) v = 0.0f;
  return out;
}

PolarImage poolImage(const PolarImage& image, int factor, PoolingMode mode, double percentile) {
  if (factor < 1) throw std::invalid_argument("poolImage: factor must be ≥ 1");
  if (factor == 1) return image;
  const int rows = (image.rows() + factor - 1) / factor, cols = (image.cols() + factor - 1) / factor;
  PolarImage out(rows, cols);
  // Average pooling of the whole blocks (all but a ragged last row/column of blocks), row by row: the
  // same additions in the same order as the general loop below (per block: its rows in turn, each
  // left to right, summed in double), so the same values, without gathering each block first.
  const int full_rows = image.rows() / factor, full_cols = image.cols() / factor;
  const bool fast_average = mode == PoolingMode::kAverage;
  if (fast_average) {
    const double n = static_cast<double>(factor) * static_cast<double>(factor);
    std::vector<double> sum(static_cast<size_t>(full_cols));
    for (int r = 0; r < full_rows; ++r) {
      std::fill(sum.begin(), sum.end(), 0.0);
      for (int y = r * factor; y < (r + 1) * factor; ++y) {
        const float* row = image.rowData(y);
        for (int c = 0; c < full_cols; ++c)
          for (int x = 0; x < factor; ++x) sum[static_cast<size_t>(c)] += row[c * factor + x];
      }
      float* dst = out.rowData(r);
      for (int c = 0; c < full_cols; ++c) dst[c] = static_cast<float>(sum[static_cast<size_t>(c)] / n);
    }
  }
  std::vector<float> block(static_cast<size_t>(factor) * static_cast<size_t>(factor));
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) {
      if (fast_average && r < full_rows && c < full_cols) continue;  // done above
      size_t n = 0;
      for (int y = r * factor; y < std::min(image.rows(), (r + 1) * factor); ++y) {
        const float* row = image.rowData(y);
        for (int x = c * factor; x < std::min(image.cols(), (c + 1) * factor); ++x) block[n++] = row[x];
      }
      const auto end = block.begin() + static_cast<std::ptrdiff_t>(n);
      float value = 0.0f;
      switch (mode) {
        case PoolingMode::kAverage: {
          double sum = 0.0;
          for (auto it = block.begin(); it != end; ++it) sum += *it;
          value = static_cast<float>(sum / static_cast<double>(n));
          break;
        }
        case PoolingMode::kMax: value = *std::max_element(block.begin(), end); break;
        case PoolingMode::kPercentile: {
          // Up to 4 × 4 blocks (the default k = 2 has 4 values) an insertion sort beats std::sort's
          // set-up; the block buffer is reused, nothing is allocated per pixel.
          if (n <= 16) {
            for (size_t i = 1; i < n; ++i)
              for (size_t j = i; j > 0 && block[j] < block[j - 1]; --j) std::swap(block[j], block[j - 1]);
          } else {
            std::sort(block.begin(), end);
          }
          const double pos = percentile / 100.0 * static_cast<double>(n - 1);
          const size_t lo = static_cast<size_t>(std::floor(pos));
          const size_t hi = std::min(lo + 1, n - 1);
          const double t = pos - static_cast<double>(lo);
          value = static_cast<float>(block[lo] + t * (block[hi] - block[lo]));
          break;
        }
      }
      out.at(r, c) = value;
    }
  return out;
}

PolarImage preprocessImage(const PolarImage& image, const PreprocessConfig& config) {
  config.validate();
  if (config.detect_before_pooling)
    return poolImage(detectReturns(image, config.detection), config.downsample, config.pooling, config.percentile);
  return detectReturns(poolImage(image, config.downsample, config.pooling, config.percentile), config.detection);
}

}  // namespace sonarmap
