#include "sonarmap/image/detection.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <stdexcept>
#include <vector>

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

// Order statistics of one band by radix selection on the floats' bit patterns instead of
// std::nth_element on a copy (2-5 ms per frame on 720 × 512 images). The key of a float orders as the
// float does (sign flipped for positives, all bits for negatives; −0 is first made +0, so equal
// floats have equal keys): the k-th smallest key is the k-th smallest float — the same value that
// nth_element finds, so the percentiles, the thresholds and the detections are the same (a zero may
// come out as +0 where nth_element left −0; no comparison or sum tells them apart). NaN, which
// nth_element cannot order, sorts above +∞ here. Three digits (11, 11, 10 bits): one pass builds the
// keys and the top digit's histogram, one pass gathers each wanted top bucket's keys, the lower
// digits are selected within those buckets.
class BandOrderStatistics {
 public:
  // Loads the n values (n ≥ 1).
  void load(const float* v, size_t n) {
    keys_.resize(n);
    gathered_count_ = 0;
    std::fill(std::begin(top_), std::end(top_), 0u);
    for (size_t i = 0; i < n; ++i) {
      std::uint32_t u;
      const float x = v[i] + 0.0f;  // −0 + +0 = +0
      std::memcpy(&u, &x, sizeof u);
      u = (u & 0x80000000u) ? ~u : (u | 0x80000000u);
      keys_[i] = u;
      ++top_[u >> 21];
    }
  }

  // The rank-th smallest value (0-based, rank < n) into out[0] and, with `next`, the (rank + 1)-th
  // (rank + 1 < n) into out[1].
  void select(size_t rank, bool next, float* out) {
    const size_t wanted = rank;
    const std::uint32_t top = bucketOf(top_, 2048, rank);
    const std::vector<std::uint32_t>& bucket = gathered(top);
    // Middle digit (bits 10 … 20), then the low one (bits 0 … 9), within the gathered bucket.
    std::uint32_t mid_hist[2048] = {};
    for (const std::uint32_t k : bucket) ++mid_hist[(k >> 10) & 0x7ffu];
    const std::uint32_t mid = bucketOf(mid_hist, 2048, rank);
    std::uint32_t low_hist[1024] = {};
    const std::uint32_t prefix = (top << 11) | mid;
    for (const std::uint32_t k : bucket) low_hist[k & 0x3ffu] += (k >> 10) == prefix;
    const std::uint32_t low = bucketOf(low_hist, 1024, rank);
    std::uint32_t u = (prefix << 10) | low;
    u = (u & 0x80000000u) ? (u & 0x7fffffffu) : ~u;
    std::memcpy(&out[0], &u, sizeof u);
    if (!next) return;
    if (rank + 1 < low_hist[low]) {
      out[1] = out[0];  // the next one has the same key
      return;
    }
    select(wanted + 1, false, out + 1);
  }

 private:
  // The bucket holding the rank-th smallest (rank < total count); rank becomes the rank within it.
  static std::uint32_t bucketOf(const std::uint32_t* hist, std::uint32_t buckets, size_t& rank) {
    for (std::uint32_t b = 0; b < buckets; ++b) {
      if (rank < hist[b]) return b;
      rank -= hist[b];
    }
    return buckets - 1;  // unreachable for rank < total
  }
  // The keys whose top digit is `top` (gathered once per band and bucket).
  std::vector<std::uint32_t>& gathered(std::uint32_t top) {
    for (size_t g = 0; g < gathered_count_; ++g)
      if (gathered_top_[g] == top) return gathered_[g];
    const size_t g = gathered_count_ < kGathered ? gathered_count_++ : kGathered - 1;
    gathered_top_[g] = top;
    std::vector<std::uint32_t>& out = gathered_[g];
    const size_t count = top_[top];
    out.resize(count + 1);
    size_t n = 0;
    for (const std::uint32_t k : keys_) {  // branch-free: every key is written, the next one overwrites a miss
      out[n] = k;
      n += (k >> 21) == top;  // n ≤ count: exactly count keys match
    }
    out.resize(count);
    return out;
  }

 private:
  static constexpr size_t kGathered = 4;
  std::vector<std::uint32_t> keys_;
  std::uint32_t top_[2048];
  std::vector<std::uint32_t> gathered_[kGathered];
  std::uint32_t gathered_top_[kGathered] = {};
  size_t gathered_count_ = 0;
};

constexpr double kZ90 = 1.2815515655446004;  // 90th percentile of the standard normal

}  // namespace

NoiseProfile estimateNoiseProfile(const PolarImage& image, const DetectionConfig& config) {
  config.validate();
  NoiseProfile out;
  const int rows = image.rows(), cols = image.cols();
  if (rows == 0 || cols == 0) return out;
  const int bands = (rows + config.band_rows - 1) / config.band_rows;
  BandOrderStatistics order;
  for (int b = 0; b < bands; ++b) {
    const int r0 = b * config.band_rows, r1 = std::min(rows, r0 + config.band_rows);
    const size_t n = static_cast<size_t>(r1 - r0) * static_cast<size_t>(cols);
    order.load(image.rowData(r0), n);
    // Linear-interpolated percentiles (NumPy's default) from the order statistics at floor(pos) and
    // the next one.
    auto percentile = [&](double p) {
      const double pos = p / 100.0 * static_cast<double>(n - 1);
      const size_t lo = static_cast<size_t>(std::floor(pos));
      float v[2];
      order.select(lo, lo + 1 < n, v);
      const double a = v[0];
      if (lo + 1 >= n) return a;
      return a + (pos - static_cast<double>(lo)) * (static_cast<double>(v[1]) - a);
    };
    const double m = percentile(50.0);
    const double s = (percentile(90.0) - m) / kZ90;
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
