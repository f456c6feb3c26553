#include "sonarmap/image/detection.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace sonarmap {

std::string toString(DetectorKind kind) {
  switch (kind) {
    case DetectorKind::kNoiseFloor: return "noise_floor";
    case DetectorKind::kFloor: return "floor";
  }
  return "noise_floor";
}

DetectorKind detectorKindFromString(const std::string& s) {
  if (s == "noise_floor") return DetectorKind::kNoiseFloor;
  if (s == "floor") return DetectorKind::kFloor;
  throw std::invalid_argument("detection.detector: expected 'noise_floor' or 'floor', got '" + s + "'");
}

void DetectionConfig::validate() const {
  if (!std::isfinite(floor_threshold) || floor_threshold < 0.0)
    throw std::invalid_argument("detection.floor_threshold: must be a non-negative number");
  if (!std::isfinite(threshold_sigmas) || threshold_sigmas < 0.0)
    throw std::invalid_argument("detection.threshold_sigmas: must be a non-negative number");
  if (band_rows < 1) throw std::invalid_argument("detection.band_rows: must be >= 1");
  if (!std::isfinite(max_band_ratio) || max_band_ratio < 1.0)
    throw std::invalid_argument("detection.max_band_ratio: must be >= 1");
  if (min_neighbours < 0 || min_neighbours > 8) throw std::invalid_argument("detection.min_neighbours: must be in [0, 8]");
}

namespace {

// Linear-interpolated percentile (NumPy's default) of v; reorders v.
double percentile(std::vector<float>& v, double p) {
  if (v.empty()) return 0.0;
  const double pos = p / 100.0 * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(lo), v.end());
  const double a = v[lo];
  if (lo + 1 >= v.size()) return a;
  const double b = *std::min_element(v.begin() + static_cast<std::ptrdiff_t>(lo) + 1, v.end());
  return a + (pos - static_cast<double>(lo)) * (b - a);
}

constexpr double kZ90 = 1.2815515655446004;  // 90th percentile of the standard normal

}  // namespace

NoiseProfile estimateNoiseProfile(const PolarImage& image, const DetectionConfig& config) {
  config.validate();
  NoiseProfile out;
  const int rows = image.rows(), cols = image.cols();
  if (rows == 0 || cols == 0) return out;
  const int bands = (rows + config.band_rows - 1) / config.band_rows;
  std::vector<float> values;
  for (int b = 0; b < bands; ++b) {
    const int r0 = b * config.band_rows, r1 = std::min(rows, r0 + config.band_rows);
    values.assign(image.rowData(r0), image.rowData(r0) + static_cast<size_t>(r1 - r0) * static_cast<size_t>(cols));
    const double m = percentile(values, 50.0);
    const double s = (percentile(values, 90.0) - m) / kZ90;
    out.band_location.push_back(m);
    out.band_scale.push_back(s);
    out.band_threshold.push_back(m + config.threshold_sigmas * s);
  }
  // Lower envelope of bounded log-slope: two passes (forward, backward) of T_b ← min(T_b, g·T_b±1)
  // give exactly min over b' of T_b' · g^|b − b'|.
  std::vector<double> t = out.band_threshold;
  const double g = config.max_band_ratio;
  for (int b = 1; b < bands; ++b) t[static_cast<size_t>(b)] = std::min(t[static_cast<size_t>(b)], g * t[static_cast<size_t>(b - 1)]);
  for (int b = bands - 2; b >= 0; --b) t[static_cast<size_t>(b)] = std::min(t[static_cast<size_t>(b)], g * t[static_cast<size_t>(b + 1)]);
  // Per row: linear between band centres, constant beyond the outer centres.
  out.row_threshold.resize(static_cast<size_t>(rows));
  auto centre = [&](int b) {
    const int r0 = b * config.band_rows, r1 = std::min(rows, r0 + config.band_rows);
    return 0.5 * (r0 + r1 - 1);
  };
  for (int r = 0; r < rows; ++r) {
    const int b = std::min(r / config.band_rows, bands - 1);
    const int other = static_cast<double>(r) < centre(b) ? b - 1 : b + 1;
    double v = t[static_cast<size_t>(b)];
    if (other >= 0 && other < bands) {
      const double w = std::abs(r - centre(b)) / std::abs(centre(other) - centre(b));
      v += w * (t[static_cast<size_t>(other)] - v);
    }
    out.row_threshold[static_cast<size_t>(r)] = v;
  }
  return out;
}

PolarImage detectReturns(const PolarImage& image, const DetectionConfig& config) {
  config.validate();
  PolarImage out = image;
  if (config.detector == DetectorKind::kFloor) {
    for (float& v : out.data())
      if (v < config.floor_threshold) v = 0.0f;
    return out;
  }
  const NoiseProfile profile = estimateNoiseProfile(image, config);
  const int rows = out.rows(), cols = out.cols();
  std::vector<unsigned char> candidate(out.data().size(), 0);
  for (int r = 0; r < rows; ++r) {
    const double t = profile.row_threshold[static_cast<size_t>(r)];
    const float* row = image.rowData(r);
    for (int c = 0; c < cols; ++c) candidate[static_cast<size_t>(r) * static_cast<size_t>(cols) + static_cast<size_t>(c)] = row[c] > t && row[c] > 0.0f;
  }
  auto is = [&](int r, int c) {
    return r >= 0 && r < rows && c >= 0 && c < cols && candidate[static_cast<size_t>(r) * static_cast<size_t>(cols) + static_cast<size_t>(c)];
  };
  for (int r = 0; r < rows; ++r) {
    float* row = out.rowData(r);
    for (int c = 0; c < cols; ++c) {
      bool keep = is(r, c);
      if (keep && config.min_neighbours > 0) {
        int n = 0;
        for (int dr = -1; dr <= 1; ++dr)
          for (int dc = -1; dc <= 1; ++dc) n += (dr != 0 || dc != 0) && is(r + dr, c + dc);
        keep = n >= config.min_neighbours;
      }
      if (!keep) row[c] = 0.0f;
    }
  }
  return out;
}

PolarImage upsampleMask(const PolarImage& pooled, int factor, int rows, int cols) {
  if (factor < 1) throw std::invalid_argument("upsampleMask: factor must be >= 1");
  if ((rows + factor - 1) / factor != pooled.rows() || (cols + factor - 1) / factor != pooled.cols())
    throw std::invalid_argument("upsampleMask: the pooled image does not match " + std::to_string(rows) + " × " +
                                std::to_string(cols) + " pooled by " + std::to_string(factor));
  PolarImage out(rows, cols);
  for (int r = 0; r < rows; ++r)
    for (int c = 0; c < cols; ++c) out.at(r, c) = pooled.at(r / factor, c / factor);
  return out;
}

}  // namespace sonarmap
