#include "sonarmap/image/detection.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <iterator>
#include <limits>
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
  if (!std::isfinite(echo_onset_fraction) || echo_onset_fraction < 0.0 || echo_onset_fraction > 1.0)
    throw std::invalid_argument("detection.echo_onset_fraction: must be in [0, 1]");
  if (echo_gap_rows < 0) throw std::invalid_argument("detection.echo_gap_rows: must be >= 0");
  if (min_echo_pixels < 0) throw std::invalid_argument("detection.min_echo_pixels: must be >= 0");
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

// Clears the 8-connected groups of set pixels with fewer than `min_pixels` pixels (flood fill with an
// explicit stack; each pixel is pushed once).
void dropSmallGroups(std::vector<unsigned char>& mask, int rows, int cols, int min_pixels) {
  std::vector<unsigned char> seen(mask.size(), 0);
  std::vector<size_t> stack, group;
  for (size_t start = 0; start < mask.size(); ++start) {
    if (!mask[start] || seen[start]) continue;
    group.clear();
    stack.assign(1, start);
    seen[start] = 1;
    while (!stack.empty()) {
      const size_t i = stack.back();
      stack.pop_back();
      group.push_back(i);
      const int r = static_cast<int>(i / static_cast<size_t>(cols)), c = static_cast<int>(i % static_cast<size_t>(cols));
      for (int dr = -1; dr <= 1; ++dr)
        for (int dc = -1; dc <= 1; ++dc) {
          const int rr = r + dr, cc = c + dc;
          if (rr < 0 || rr >= rows || cc < 0 || cc >= cols) continue;
          const size_t j = static_cast<size_t>(rr) * static_cast<size_t>(cols) + static_cast<size_t>(cc);
          if (mask[j] && !seen[j]) {
            seen[j] = 1;
            stack.push_back(j);
          }
        }
    }
    if (group.size() < static_cast<size_t>(min_pixels))
      for (const size_t i : group) mask[i] = 0;
  }
}

// Step 6's onset trim, beam by beam: an echo is a run of returns whose gaps are ≤ echo_gap_rows; the
// returns before its first one with excess (v − m_row) ≥ f × the echo's largest excess are cleared.
void trimEchoOnsets(const PolarImage& image, const std::vector<double>& row_location, const DetectionConfig& config,
                    std::vector<unsigned char>& mask) {
  const int rows = image.rows(), cols = image.cols();
  auto at = [&](int r, int c) { return static_cast<size_t>(r) * static_cast<size_t>(cols) + static_cast<size_t>(c); };
  auto excess = [&](int r, int c) { return static_cast<double>(image.at(r, c)) - row_location[static_cast<size_t>(r)]; };
  for (int c = 0; c < cols; ++c) {
    int r = 0;
    while (r < rows) {
      if (!mask[at(r, c)]) {
        ++r;
        continue;
      }
      // The echo: from r to its last return `last`, no gap longer than echo_gap_rows.
      int last = r;
      double peak = excess(r, c);
      for (int q = r + 1; q < rows && q - last <= config.echo_gap_rows + 1; ++q)
        if (mask[at(q, c)]) {
          last = q;
          peak = std::max(peak, excess(q, c));
        }
      const double onset = config.echo_onset_fraction * peak;
      for (int q = r; q <= last; ++q) {
        if (!mask[at(q, c)]) continue;
        if (excess(q, c) >= onset) break;
        mask[at(q, c)] = 0;
      }
      r = last + 1;
    }
  }
}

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
  // give exactly min over b' of T_b' · g^|b − b'|; the forward pass alone gives the min over b' ≤ b.
  // A band without spread (P90 = P50: blanked rows, the black outside a fan, a band of over 90 %
  // zeros) measures no noise: its threshold m + k·0 = m (often 0) would otherwise bound every other
  // band's through the envelope, and a blanked near field made every non-zero pixel of the frame a
  // return. Such bands take no part in the envelope (+inf), and get their own threshold back only
  // where no band with spread bounds them.
  const double kNone = std::numeric_limits<double>::infinity();
  std::vector<double> t(out.band_threshold.size());
  for (size_t b = 0; b < t.size(); ++b) t[b] = out.band_scale[b] > 0.0 ? out.band_threshold[b] : kNone;
  const double g = config.max_band_ratio;
  for (int b = 1; b < bands; ++b) t[static_cast<size_t>(b)] = std::min(t[static_cast<size_t>(b)], g * t[static_cast<size_t>(b - 1)]);
  if (config.envelope_from_farther_bands)
    for (int b = bands - 2; b >= 0; --b) t[static_cast<size_t>(b)] = std::min(t[static_cast<size_t>(b)], g * t[static_cast<size_t>(b + 1)]);
  for (size_t b = 0; b < t.size(); ++b)
    if (t[b] == kNone) t[b] = out.band_threshold[b];
  // Per row: linear between band centres, constant beyond the outer centres.
  auto centre = [&](int b) {
    const int r0 = b * config.band_rows, r1 = std::min(rows, r0 + config.band_rows);
    return 0.5 * (r0 + r1 - 1);
  };
  auto perRow = [&](const std::vector<double>& band) {
    std::vector<double> row(static_cast<size_t>(rows));
    for (int r = 0; r < rows; ++r) {
      const int b = std::min(r / config.band_rows, bands - 1);
      const int other = static_cast<double>(r) < centre(b) ? b - 1 : b + 1;
      double v = band[static_cast<size_t>(b)];
      if (other >= 0 && other < bands) {
        const double w = std::abs(r - centre(b)) / std::abs(centre(other) - centre(b));
        v += w * (band[static_cast<size_t>(other)] - v);
      }
      row[static_cast<size_t>(r)] = v;
    }
    return row;
  };
  out.row_threshold = perRow(t);
  out.row_location = perRow(out.band_location);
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
  // The candidates (above their row's threshold), framed by one pixel of non-candidates on every
  // side, so that the neighbour test reads its 8 neighbours without bounds checks (outside the image
  // is not a candidate, as before).
  const size_t framed_cols = static_cast<size_t>(cols) + 2;
  std::vector<unsigned char> candidate((static_cast<size_t>(rows) + 2) * framed_cols, 0);
  for (int r = 0; r < rows; ++r) {
    const double t = profile.row_threshold[static_cast<size_t>(r)];
    const float* row = image.rowData(r);
    unsigned char* is = candidate.data() + (static_cast<size_t>(r) + 1) * framed_cols + 1;
    for (int c = 0; c < cols; ++c) is[c] = row[c] > t && row[c] > 0.0f;
  }
  std::vector<unsigned char> keep(static_cast<size_t>(rows) * static_cast<size_t>(cols), 0);
  for (int r = 0; r < rows; ++r) {
    const unsigned char* mid = candidate.data() + (static_cast<size_t>(r) + 1) * framed_cols + 1;
    const unsigned char* up = mid - framed_cols;
    const unsigned char* down = mid + framed_cols;
    unsigned char* k = keep.data() + static_cast<size_t>(r) * static_cast<size_t>(cols);
    for (int c = 0; c < cols; ++c) {
      if (!mid[c]) continue;
      if (config.min_neighbours > 0) {
        const int n = up[c - 1] + up[c] + up[c + 1] + mid[c - 1] + mid[c + 1] + down[c - 1] + down[c] + down[c + 1];
        k[c] = n >= config.min_neighbours;
      } else {
        k[c] = 1;
      }
    }
  }
  if (config.min_echo_pixels > 1) dropSmallGroups(keep, rows, cols, config.min_echo_pixels);
  if (config.echo_onset_fraction > 0.0) trimEchoOnsets(image, profile.row_location, config, keep);
  for (size_t i = 0; i < keep.size(); ++i)
    if (!keep[i]) out.data()[i] = 0.0f;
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
