#include "sonarmap/model/probability_tensor.h"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "sonarmap/model/return_stencils.h"
#include "sonarmap/parallel/parallel_for.h"

namespace sonarmap::model {

void checkTensorShape(int levels, int range_bins, int beams) {
  if (levels <= 0 || range_bins <= 0 || beams <= 0) throw std::invalid_argument("ProbabilityTensor: empty shape");
  const long long cells = static_cast<long long>(levels) * range_bins * beams;  // < 2^63: each factor < 2^31
  if (cells > kMaxTensorCells)
    throw std::invalid_argument("model.elevation_levels: a tensor of " + std::to_string(levels) + " levels × " +
                                std::to_string(range_bins) + " range bins × " + std::to_string(beams) + " beams = " +
                                std::to_string(cells) + " cells is more than the " + std::to_string(kMaxTensorCells) +
                                " allowed (4 GiB); use fewer elevation levels or pool the image (preprocess.downsample)");
}

namespace {
size_t checkedCells(int levels, int range_bins, int beams) {
  checkTensorShape(levels, range_bins, beams);
  return static_cast<size_t>(levels) * static_cast<size_t>(range_bins) * static_cast<size_t>(beams);
}
}  // namespace

ProbabilityTensor::ProbabilityTensor(int levels, int range_bins, int beams, std::vector<double> level_elevations)
    : levels_(levels),
      range_bins_(range_bins),
      beams_(beams),
      level_elevations_(std::move(level_elevations)),
      data_(checkedCells(levels, range_bins, beams), 0.0f) {
  if (level_elevations_.size() != static_cast<size_t>(levels))
    throw std::invalid_argument("ProbabilityTensor: one elevation per level expected");
  level_step_ = levels > 1 ? (level_elevations_.back() - level_elevations_.front()) / (levels - 1) : 0.0;
}

ProbabilityTensor ProbabilityTensor::overStorage(int levels, int range_bins, int beams, std::vector<double> level_elevations,
                                                 std::vector<float> storage) {
  ProbabilityTensor t;
  const size_t cells = checkedCells(levels, range_bins, beams);
  if (level_elevations.size() != static_cast<size_t>(levels))
    throw std::invalid_argument("ProbabilityTensor: one elevation per level expected");
  t.levels_ = levels;
  t.range_bins_ = range_bins;
  t.beams_ = beams;
  t.level_elevations_ = std::move(level_elevations);
  t.level_step_ = levels > 1 ? (t.level_elevations_.back() - t.level_elevations_.front()) / (levels - 1) : 0.0;
  t.data_ = std::move(storage);
  t.data_.resize(cells);
  return t;
}

bool TensorStructure::reached(int r0, int r1, int b0, int b1) const {
  r0 = std::max(r0 - radius, 0), r1 = std::min(r1 + radius, rows - 1);
  b0 = std::max(b0 - beam_reach, 0), b1 = std::min(b1 + beam_reach, cols - 1);
  if (r1 < r0 || b1 < b0) return false;
  const size_t w = static_cast<size_t>(cols) + 1;
  auto at = [&](int r, int b) { return returns_sat[static_cast<size_t>(r) * w + static_cast<size_t>(b)]; };
  return at(r1 + 1, b1 + 1) - at(r0, b1 + 1) - at(r1 + 1, b0) + at(r0, b0) > 0;
}

double ProbabilityTensor::elevationToLevel(double elevation) const {
  if (levels_ == 1 || level_step_ <= 0.0) return 0.0;
  return (elevation - level_elevations_.front()) / level_step_;
}

float ProbabilityTensor::interpolate(double level, double bin, double beam) const {
  auto split = [](double x, int n, int& i0, double& t) {
    const double c = std::clamp(x, 0.0, static_cast<double>(n - 1));
    i0 = std::min(static_cast<int>(c), std::max(n - 2, 0));
    t = n > 1 ? c - i0 : 0.0;
  };
  int l0, r0, b0;
  double tl, tr, tb;
  split(level, levels_, l0, tl);
  split(bin, range_bins_, r0, tr);
  split(beam, beams_, b0, tb);
  const int l1 = std::min(l0 + 1, levels_ - 1), r1 = std::min(r0 + 1, range_bins_ - 1), b1 = std::min(b0 + 1, beams_ - 1);
  auto lerp = [](double a, double b, double t) { return a + (b - a) * t; };
  auto plane = [&](int l) {
    const double lo = lerp(at(l, r0, b0), at(l, r0, b1), tb);
    const double hi = lerp(at(l, r1, b0), at(l, r1, b1), tb);
    return lerp(lo, hi, tr);
  };
  return static_cast<float>(lerp(plane(l0), plane(l1), tl));
}

std::vector<double> tensorLevelElevations(const SonarDescription& sonar, int levels) {
  std::vector<double> out(static_cast<size_t>(levels), 0.0);
  if (levels == 1) return out;
  for (int l = 0; l < levels; ++l)
    out[static_cast<size_t>(l)] = -sonar.halfAperture() + sonar.elevation_aperture * l / (levels - 1);
  return out;
}

namespace {

struct Window {
  int first = 0;
  int last = -1;  // inclusive
};

// Indices i of the increasing coordinates c (i = 0…n−1) with (c_i − centre)/σ strictly inside
// (lo, hi): a binary search, so a return costs nothing outside its support.
template <class Coordinate>
Window supportWindow(int n, double centre, double sigma, double lo, double hi, Coordinate&& coordinate_of) {
  auto first_above = [&](double bound) {  // first index with (c − centre)/σ > bound
    int a = 0, b = n;
    while (a < b) {
      const int mid = (a + b) / 2;
      if ((coordinate_of(mid) - centre) / sigma > bound) b = mid; else a = mid + 1;
    }
    return a;
  };
  auto first_at_or_above = [&](double bound) {
    int a = 0, b = n;
    while (a < b) {
      const int mid = (a + b) / 2;
      if ((coordinate_of(mid) - centre) / sigma >= bound) b = mid; else a = mid + 1;
    }
    return a;
  };
  return Window{std::isinf(lo) ? 0 : first_above(lo), first_at_or_above(hi) - 1};
}

class Accumulator {
 public:
  Accumulator(ProbabilityTensor& tensor, TensorCombination combination, double epsilon)
      : tensor_(tensor), combination_(combination), epsilon_(epsilon) {
    if (combination_ == TensorCombination::kMax)
      std::fill(tensor_.data().begin(), tensor_.data().end(), -std::numeric_limits<float>::infinity());
  }
  void add(int level, int bin, int beam, double p) {
    // Outside a return's support P is exactly ½: no evidence, which the maximum must not count.
    if (p == 0.5 && combination_ == TensorCombination::kMax) return;
    const double l = logit(std::clamp(p, epsilon_, 1.0 - epsilon_));
    float& cell = tensor_.at(level, bin, beam);
    if (combination_ == TensorCombination::kLogOddsSum)
      cell += static_cast<float>(l);
    else
      cell = std::max(cell, static_cast<float>(l));
  }
  void finish() {
    if (combination_ != TensorCombination::kMax) return;
    for (float& v : tensor_.data())
      if (std::isinf(v)) v = 0.0f;  // untouched by any return: no information
  }

 private:
  ProbabilityTensor& tensor_;
  TensorCombination combination_;
  double epsilon_;
};

}  // namespace

double silentBeamFreeRange(const SonarDescription& sonar, const PolarImage& image, SilentBeams mode) {
  if (mode == SilentBeams::kNone) return sonar.range_min;
  if (mode == SilentBeams::kMaxRange) return sonar.range_max;
  std::vector<double> last;
  for (int b = 0; b < image.cols(); ++b)
    for (int r = image.rows() - 1; r >= 0; --r)
      if (image.at(r, b) != 0.0f) {
        last.push_back(sonar.binCentre(r));
        break;
      }
  if (last.empty()) return sonar.range_min;
  if (mode == SilentBeams::kMaxLastReturn) return *std::max_element(last.begin(), last.end());
  const auto mid = last.begin() + static_cast<std::ptrdiff_t>(last.size() / 2);
  std::nth_element(last.begin(), mid, last.end());
  return *mid;
}

namespace {

// First row of every beam's first return (rows() for a beam without one).
std::vector<int> firstReturnRows(const PolarImage& image) {
  std::vector<int> first(static_cast<size_t>(image.cols()), image.rows());
  for (int b = 0; b < image.cols(); ++b)
    for (int r = 0; r < image.rows(); ++r)
      if (image.at(r, b) != 0.0f) {
        first[static_cast<size_t>(b)] = r;
        break;
      }
  return first;
}

// The first-return free space of a cell at row i of a beam whose first return is at row `first`. A
// silent beam (first = range_bins) is treated as if its first return were at `silent_limit`
// (silentBeamFreeRange; +inf for SilentBeams::kMaxRange: free over the whole beam, no taper), and
// cells at or beyond that limit get nothing.
template <class Cdf>
double firstReturnFree(const SonarDescription& sonar, const SensorModelConfig& config, const ModelSigmas& sigma, int i,
                       int first, double silent_limit, Cdf& cdf) {
  const double strength = config.first_return_free_log_odds;
  const double r_first = first < sonar.range_bins ? sonar.binCentre(first) : silent_limit;
  if (!(sonar.binCentre(i) < r_first)) return 0.0;
  // fc runs from −½ (o ≤ −3) to 0 (o = 0): a smooth edge in front of the return.
  const double o = std::isinf(r_first) ? -kWindowSupport : (sonar.binCentre(i) - r_first) / sigma.range;
  return o <= -3.0 ? -strength : 2.0 * strength * rangeFactor(CarvingMode::kCarving, o, cdf);
}

// The rows of one beam's first-return free space, from the same comparisons as firstReturnFree:
// rows < background_end get exactly −strength (o ≤ −3), rows ≥ zero_start get 0, rows between the
// taper. `first`: the beam's first return row (range_bins for a silent beam).
struct FreeSpaceExtent {
  int background_end = 0, zero_start = 0;
};
FreeSpaceExtent freeSpaceExtent(const SonarDescription& sonar, const ModelSigmas& sigma, int first, double silent_limit) {
  const int rows = sonar.range_bins;
  const double r_first = first < rows ? sonar.binCentre(first) : silent_limit;
  // First row in [lo, hi) where pred holds (pred monotone: false … false true … true); hi if none.
  auto first_where = [](int lo, int hi, auto&& pred) {
    while (lo < hi) {
      const int mid = lo + (hi - lo) / 2;
      if (pred(mid)) hi = mid; else lo = mid + 1;
    }
    return lo;
  };
  FreeSpaceExtent e;
  e.zero_start = first_where(0, std::min(first, rows), [&](int i) { return !(sonar.binCentre(i) < r_first); });
  e.background_end = first_where(0, e.zero_start, [&](int i) {
    const double o = std::isinf(r_first) ? -kWindowSupport : (sonar.binCentre(i) - r_first) / sigma.range;
    return !(o <= -3.0);
  });
  return e;
}

// Function multiversioning where GCC has it (x86-64): the function is compiled for AVX2 and for the
// baseline, and the loader picks by the CPU it runs on — never assuming the build machine's CPU.
// Not under ThreadSanitizer: the loader runs the clones' resolver (an IFUNC) while relocating the
// library, before the TSan runtime is initialised, and the instrumented resolver crashes there
// (SIGSEGV in _dl_relocate_object, scripts/tsan.sh); that build gets the baseline loop. ASan + UBSan
// handle the resolver (the tensor tests pass in build-asan).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_THREAD__)
#define SONARMAP_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define SONARMAP_SIMD_CLONES
#endif

// dst[0 … n) += src[0 … n).
SONARMAP_SIMD_CLONES void addRow(float* __restrict dst, const float* __restrict src, int n) {
  for (int j = 0; j < n; ++j) dst[j] += src[j];
}

// One return's stencil rows d0 … d1 of levels 0 … levels − 1 into the tensor: `dst` is the cell
// (level 0, row of d0, first beam of the window), `src` the stencil's row d0 of level 0. Rows of a
// multiple of 8 floats (all but a window cut at the last beam) are combined 8 floats at a time
// through GCC's vector extension (one AVX2 operation in the AVX2 clone, two SSE ones in the
// baseline): written as a scalar loop, the sum was
// vectorized but the maximum was not (GCC 12 unrolled it into scalar maxss). kMax: the maximum
// (TensorCombination::kMax), else the log-odds sum.
typedef float Float8 __attribute__((vector_size(32)));

template <bool kMax>
inline void combineStencil(float* __restrict dst, size_t level_stride, size_t row_stride, const float* __restrict src,
                           size_t src_level_stride, size_t src_row_stride, int levels, int rows, int n) {
  for (int l = 0; l < levels; ++l) {
    float* d = dst + static_cast<size_t>(l) * level_stride;
    const float* s = src + static_cast<size_t>(l) * src_level_stride;
    for (int r = 0; r < rows; ++r, d += row_stride, s += src_row_stride) {
      if (n % 8 == 0) {  // whole 8-float lanes: the common widths 8 and 16, and wider stencils (many beams per σ)
        for (int j = 0; j < n; j += 8) {
          Float8 a, b;
          __builtin_memcpy(&a, d + j, sizeof a);
          __builtin_memcpy(&b, s + j, sizeof b);
          if constexpr (kMax) {
            a = a < b ? b : a;
          } else {
            a = a + b;
          }
          __builtin_memcpy(d + j, &a, sizeof a);
        }
      } else {
        for (int j = 0; j < n; ++j) d[j] = kMax ? (d[j] < s[j] ? s[j] : d[j]) : d[j] + s[j];
      }
    }
  }
}

SONARMAP_SIMD_CLONES void addStencil(float* __restrict dst, size_t level_stride, size_t row_stride,
                                     const float* __restrict src, size_t src_level_stride, size_t src_row_stride,
                                     int levels, int rows, int n) {
  combineStencil<false>(dst, level_stride, row_stride, src, src_level_stride, src_row_stride, levels, rows, n);
}

// src_row_stride 0 combines one stencil row into `rows` consecutive tensor rows (a run's inside).
SONARMAP_SIMD_CLONES void maxStencil(float* __restrict dst, size_t level_stride, size_t row_stride,
                                     const float* __restrict src, size_t src_level_stride, size_t src_row_stride,
                                     int levels, int rows, int n) {
  combineStencil<true>(dst, level_stride, row_stride, src, src_level_stride, src_row_stride, levels, rows, n);
}

// SensorModelConfig::silent_beams as the limit firstReturnFree takes.
double silentLimit(const SonarDescription& sonar, const PolarImage& image, const SensorModelConfig& config) {
  return config.silent_beams == SilentBeams::kMaxRange ? std::numeric_limits<double>::infinity()
                                                       : silentBeamFreeRange(sonar, image, config.silent_beams);
}

// TensorStructure of a stencil-built tensor: the prefix counts of the image's returns, the stencils'
// reach, and each beam's free-space rows (all zero without first-return free space).
void fillStructure(const PolarImage& image, const ReturnStencils& stencils, const std::vector<FreeSpaceExtent>& extent,
                   TensorStructure& s) {
  const int rows = image.rows(), cols = image.cols();
  s.known = true;
  s.rows = rows;
  s.cols = cols;
  s.radius = stencils.rowRadius();
  s.beam_reach = 0;
  for (int cb = 0; cb < cols; ++cb) {
    const ReturnStencils::Column c = stencils.column(cb);
    if (c.count > 0) s.beam_reach = std::max({s.beam_reach, cb - c.first, c.first + c.count - 1 - cb});
  }
  const size_t w = static_cast<size_t>(cols) + 1;
  s.returns_sat.assign(static_cast<size_t>(rows + 1) * w, 0);
  for (int r = 0; r < rows; ++r) {
    const float* pixels = image.rowData(r);
    const std::int32_t* above = s.returns_sat.data() + static_cast<size_t>(r) * w;
    std::int32_t* row = s.returns_sat.data() + static_cast<size_t>(r + 1) * w;
    std::int32_t run = 0;
    for (int b = 0; b < cols; ++b) {
      run += pixels[b] != 0.0f;
      row[b + 1] = above[b + 1] + run;
    }
  }
  s.background_end.resize(static_cast<size_t>(cols));
  s.zero_start.resize(static_cast<size_t>(cols));
  for (int b = 0; b < cols; ++b) {
    s.background_end[static_cast<size_t>(b)] = extent[static_cast<size_t>(b)].background_end;
    s.zero_start[static_cast<size_t>(b)] = extent[static_cast<size_t>(b)].zero_start;
  }
}

// The stencil path (TensorOptions::stencils): every return adds its beam's precomputed stencil, then the
// first-return free space; in parallel over bands of rows, each band owning its rows of every level, so
// every cell receives its contributions in the serial order (returns row by row, beam by beam). Only
// the distinct levels are accumulated; the mirrored ones are copies (ReturnStencils::distinctLevels).
// The tensor's storage may hold stale values (TensorOptions::storage): each band zeroes its rows of the
// distinct levels before accumulating, in cache, and the mirrored levels are overwritten by the copy.
void buildWithStencils(const SonarDescription& sonar, const PolarImage& image, const SensorModelConfig& config,
                       const ModelSigmas& sigma, const ReturnStencils& stencils, bool merge_runs_option,
                       ProbabilityTensor& tensor, QcdfCounter& cdf, TensorStructure* structure) {
  const int rows = image.rows(), cols = image.cols(), levels = tensor.levels();
  const int distinct = stencils.distinctLevels();
  const int radius = stencils.rowRadius(), stencil_rows = 2 * radius + 1;
  const bool free_space = config.first_return_free_log_odds > 0.0;
  // The tensor starts at 0; see ReturnStencils on why the maximum may start there too.
  const bool use_max = config.combination == TensorCombination::kMax;
  const bool merge_runs = use_max && merge_runs_option && stencils.centrePeaked();
  const std::vector<int> first = free_space ? firstReturnRows(image) : std::vector<int>{};
  const double silent_limit = free_space ? silentLimit(sonar, image, config) : 0.0;
  std::vector<FreeSpaceExtent> extent(static_cast<size_t>(cols));
  if (free_space)
    for (int j = 0; j < cols; ++j)
      extent[static_cast<size_t>(j)] = freeSpaceExtent(sonar, sigma, first[static_cast<size_t>(j)], silent_limit);
  const float background = static_cast<float>(-config.first_return_free_log_odds);
  if (structure) {
    fillStructure(image, stencils, extent, *structure);
    structure->mirrored_levels = true;  // the copy at the end of every band
  }
  // The returns of each row (columns in increasing order), found once: every band visits the rows
  // within its reach, 2·radius + 8 of them, and most pixels are not returns.
  std::vector<int> row_begin(static_cast<size_t>(rows) + 1, 0), return_cols;
  return_cols.reserve(static_cast<size_t>(rows) * static_cast<size_t>(cols) / 8);
  for (int rb = 0; rb < rows; ++rb) {
    const float* pixels = image.rowData(rb);
    for (int cb = 0; cb < cols; ++cb)
      if (pixels[cb] != 0.0f) return_cols.push_back(cb);
    row_begin[static_cast<size_t>(rb) + 1] = static_cast<int>(return_cols.size());
  }
  constexpr int kBand = 8;
  const int bands = (rows + kBand - 1) / kBand;
  const size_t level_stride = static_cast<size_t>(rows) * static_cast<size_t>(cols);
  std::atomic<std::uint64_t> evaluations{0};
  parallel::parallelFor(tbb::blocked_range<int>(0, bands), [&](const tbb::blocked_range<int>& range) {
    QcdfCounter local;
    std::vector<float> free_row(static_cast<size_t>(cols));
    for (int band = range.begin(); band != range.end(); ++band) {
      const int a = band * kBand, b = std::min(rows, a + kBand);
      for (int l = 0; l < distinct; ++l)
        std::fill_n(tensor.data().begin() + static_cast<std::ptrdiff_t>(static_cast<size_t>(l) * level_stride +
                                                                         static_cast<size_t>(a) * static_cast<size_t>(cols)),
                    static_cast<size_t>(b - a) * static_cast<size_t>(cols), 0.0f);
      // The returns within reach of the band: rows lo … hi.
      const int lo = std::max(0, a - radius), hi = std::min(rows, b + radius) - 1;
      for (int rb = lo; rb <= hi; ++rb) {
        const float* above = rb > lo ? image.rowData(rb - 1) : nullptr;
        for (int k = row_begin[static_cast<size_t>(rb)]; k < row_begin[static_cast<size_t>(rb) + 1]; ++k) {
          const int cb = return_cols[static_cast<size_t>(k)];
          const ReturnStencils::Column c = stencils.column(cb);
          // Whole padded rows (their zero tail adds nothing) unless they would run past the last beam.
          const int n = c.first + c.width <= cols ? c.width : c.count;
          const size_t src_level_stride = static_cast<size_t>(stencil_rows) * static_cast<size_t>(c.width);
          // Stencil rows d0 … d1 (of d = tensor row − origin) into the band's rows, from src_row_stride
          // apart (0: row d0 repeated).
          auto stamp = [&](int origin, int d0, int d1, size_t src_row_stride) {
            d0 = std::max(d0, a - origin);
            d1 = std::min(d1, b - 1 - origin);
            if (d1 < d0) return;
            (use_max ? maxStencil : addStencil)(&tensor.at(0, origin + d0, c.first), level_stride,
                                                static_cast<size_t>(cols),
                                                c.values + static_cast<size_t>(d0 + radius) * static_cast<size_t>(c.width),
                                                src_level_stride, src_row_stride, distinct, d1 - d0 + 1, n);
          };
          if (!merge_runs) {
            stamp(rb, -radius, radius, static_cast<size_t>(c.width));
            continue;
          }
          // One stamp per run of consecutive returns of this beam (ReturnStencils::centrePeaked): the
          // run rb … re, cut to the rows within reach (a run's part beyond them changes nothing in
          // the band), taken where it starts.
          if (above && above[cb] != 0.0f) continue;
          int re = rb;
          while (re < hi && image.rowData(re + 1)[cb] != 0.0f) ++re;
          stamp(rb, -radius, -1, static_cast<size_t>(c.width));  // before the run: the first return's rows
          // Inside the run: the stencil's centre row (d = 0 of a return at the tensor row itself).
          const int i0 = std::max(rb, a), i1 = std::min(re, b - 1);
          if (i0 <= i1)
            maxStencil(&tensor.at(0, i0, c.first), level_stride, static_cast<size_t>(cols),
                       c.values + static_cast<size_t>(radius) * static_cast<size_t>(c.width), src_level_stride, 0,
                       distinct, i1 - i0 + 1, n);
          stamp(re, 1, radius, static_cast<size_t>(c.width));  // after the run: the last return's rows
        }
      }
      if (free_space)
        for (int i = a; i < b; ++i) {
          bool any = false;
          for (int beam = 0; beam < cols; ++beam) {
            // firstReturnFree, evaluated only in the taper: −strength before it, 0 from the return on.
            const FreeSpaceExtent& e = extent[static_cast<size_t>(beam)];
            const bool in_front = i < e.zero_start;
            free_row[static_cast<size_t>(beam)] =
                i < e.background_end ? background
                : in_front ? static_cast<float>(firstReturnFree(sonar, config, sigma, i, first[static_cast<size_t>(beam)],
                                                                silent_limit, local))
                           : 0.0f;
            any |= in_front;
          }
          if (!any) continue;
          for (int l = 0; l < distinct; ++l) addRow(&tensor.at(l, i, 0), free_row.data(), cols);
        }
      for (int l = distinct; l < levels; ++l)
        std::copy(&tensor.at(levels - 1 - l, a, 0), &tensor.at(levels - 1 - l, a, 0) + static_cast<size_t>(b - a) * cols,
                  &tensor.at(l, a, 0));
    }
    evaluations += local.evaluations;
  });
  cdf.evaluations += evaluations;
}

// See SensorModelConfig::first_return_free_log_odds.
void addFirstReturnFreeSpace(const SonarDescription& sonar, const PolarImage& image, const SensorModelConfig& config,
                             const ModelSigmas& sigma, ProbabilityTensor& tensor, QcdfCounter& cdf) {
  const std::vector<int> first = firstReturnRows(image);
  const double silent_limit = silentLimit(sonar, image, config);
  std::vector<float> free_row(static_cast<size_t>(image.cols()));
  for (int i = 0; i < image.rows(); ++i) {
    bool any = false;
    for (int b = 0; b < image.cols(); ++b) {
      const int f = first[static_cast<size_t>(b)];
      free_row[static_cast<size_t>(b)] = i < f ? static_cast<float>(firstReturnFree(sonar, config, sigma, i, f, silent_limit, cdf)) : 0.0f;
      any |= i < f;
    }
    if (!any) continue;
    for (int l = 0; l < tensor.levels(); ++l) {  // level outermost: the tensor's memory order
      float* dst = &tensor.at(l, i, 0);
      for (int b = 0; b < image.cols(); ++b) dst[b] += free_row[static_cast<size_t>(b)];
    }
  }
}

}  // namespace

ProbabilityTensor buildProbabilityTensor(const SonarDescription& sonar, const PolarImage& image,
                                         const SensorModelConfig& config, const TensorOptions& options,
                                         TensorBuildStats* stats) {
  config.validate();
  if (image.rows() != sonar.range_bins || image.cols() != sonar.beams)
    throw std::invalid_argument("image is " + std::to_string(image.rows()) + " × " + std::to_string(image.cols()) +
                                " (range bins × beams) but sonar '" + sonar.id + "' has " +
                                std::to_string(sonar.range_bins) + " × " + std::to_string(sonar.beams));
  const ModelSigmas sigma = resolveSigmas(config, sonar);
  const int levels = config.elevation_levels;
  if (options.structure) *options.structure = TensorStructure{};
  QcdfCounter cdf;
  if (options.stencils && options.scheme == TensorScheme::kSeparable && options.restrict_to_support &&
      options.stencils->matches(sonar, config)) {
    ProbabilityTensor tensor = ProbabilityTensor::overStorage(
        levels, sonar.range_bins, sonar.beams, tensorLevelElevations(sonar, levels),
        options.storage ? std::move(*options.storage) : std::vector<float>{});
    buildWithStencils(sonar, image, config, sigma, *options.stencils, options.merge_runs, tensor, cdf, options.structure);
    if (stats) {
      stats->qcdf_evaluations += cdf.evaluations;
      stats->returns += image.countNonZero();
    }
    return tensor;
  }
  ProbabilityTensor tensor(levels, sonar.range_bins, sonar.beams, tensorLevelElevations(sonar, levels));
  Accumulator acc(tensor, config.combination, config.probability_epsilon);

  // h depends only on the level: 2 Qcdf per level for the whole tensor (A §6.2).
  std::vector<double> h(static_cast<size_t>(levels));
  if (options.scheme != TensorScheme::kDirect)
    for (int l = 0; l < levels; ++l) h[static_cast<size_t>(l)] = windowFactor(tensor.levelElevations()[static_cast<size_t>(l)] / sigma.elevation, cdf);

  const double full_scale = config.intensity_reference > 0.0 ? config.intensity_reference
                                                             : std::ldexp(1.0, sonar.intensity_bits) - 1.0;
  const bool carving = config.mode == CarvingMode::kCarving;
  const double range_lo = carving ? -std::numeric_limits<double>::infinity() : -kWindowSupport;
  const double range_hi = carving ? kCarvingBehindSupport : kWindowSupport;
  std::vector<double> f, g;
  std::uint64_t returns = 0;

  for (int rb = 0; rb < image.rows(); ++rb) {
    for (int cb = 0; cb < image.cols(); ++cb) {
      const float intensity = image.at(rb, cb);
      if (intensity == 0.0f) continue;
      ++returns;
      const double lambda =
          config.intensity_weighted ? config.lambda * std::clamp(intensity / full_scale, 0.0, 1.0) : config.lambda;
      const double r_m = sonar.binCentre(rb);
      const double theta_m = sonar.bearings[static_cast<size_t>(cb)];
      auto o_of = [&](int i) { return (sonar.binCentre(i) - r_m) / sigma.range; };
      auto n_of = [&](int j) { return (sonar.bearings[static_cast<size_t>(j)] - theta_m) / sigma.azimuth; };
      Window rows{0, image.rows() - 1}, cols{0, image.cols() - 1};
      if (options.restrict_to_support) {
        rows = supportWindow(image.rows(), r_m, sigma.range, range_lo, range_hi,
                             [&](int i) { return sonar.binCentre(i); });
        cols = supportWindow(image.cols(), theta_m, sigma.azimuth, -kWindowSupport, kWindowSupport,
                             [&](int j) { return sonar.bearings[static_cast<size_t>(j)]; });
      }
      if (rows.last < rows.first || cols.last < cols.first) continue;

      switch (options.scheme) {
        case TensorScheme::kSeparable: {
          f.resize(static_cast<size_t>(rows.last - rows.first + 1));
          g.resize(static_cast<size_t>(cols.last - cols.first + 1));
          for (int i = rows.first; i <= rows.last; ++i) f[static_cast<size_t>(i - rows.first)] = rangeFactor(config.mode, o_of(i), cdf);
          for (int j = cols.first; j <= cols.last; ++j) g[static_cast<size_t>(j - cols.first)] = windowFactor(n_of(j), cdf);
          // Level outermost, beam innermost: the tensor's memory order.
          for (int l = 0; l < levels; ++l)
            for (int i = rows.first; i <= rows.last; ++i)
              for (int j = cols.first; j <= cols.last; ++j) {
                const double p0 = probabilityFromFactors(config.mode, lambda, f[static_cast<size_t>(i - rows.first)],
                                                         g[static_cast<size_t>(j - cols.first)], 1.0);
                acc.add(l, i, j, serializedProbability(p0, h[static_cast<size_t>(l)]));
              }
          break;
        }
        case TensorScheme::kSerializedPerPixel:
          for (int i = rows.first; i <= rows.last; ++i)
            for (int j = cols.first; j <= cols.last; ++j) {
              const double p0 =
                  probabilityFromFactors(config.mode, lambda, rangeFactor(config.mode, o_of(i), cdf), windowFactor(n_of(j), cdf), 1.0);
              for (int l = 0; l < levels; ++l) acc.add(l, i, j, serializedProbability(p0, h[static_cast<size_t>(l)]));
            }
          break;
        case TensorScheme::kDirect:
          for (int l = 0; l < levels; ++l) {
            const double m = tensor.levelElevations()[static_cast<size_t>(l)] / sigma.elevation;
            for (int i = rows.first; i <= rows.last; ++i)
              for (int j = cols.first; j <= cols.last; ++j)
                acc.add(l, i, j, returnProbability(config.mode, lambda, o_of(i), n_of(j), m, cdf));
          }
          break;
      }
    }
  }
  acc.finish();
  if (config.first_return_free_log_odds > 0.0) addFirstReturnFreeSpace(sonar, image, config, sigma, tensor, cdf);
  if (stats) {
    stats->qcdf_evaluations += cdf.evaluations;
    stats->returns += returns;
  }
  return tensor;
}

}  // namespace sonarmap::model
