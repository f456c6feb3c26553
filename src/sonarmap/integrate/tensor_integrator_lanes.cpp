#include "sonarmap/integrate/tensor_integrator_lanes.h"

#include <cmath>

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#define SONARMAP_LANES_AVX2 1
#endif

namespace sonarmap::integrate::detail {

// Function multiversioning where GCC has it (x86-64): compiled for AVX2 and for the baseline, the
// loader picks by the CPU it runs on (the build never assumes -march=native). Not under ThreadSanitizer
// (its runtime is not initialised when the loader runs the resolver; see model/probability_tensor.cpp).
#if defined(__GNUC__) && !defined(__clang__) && defined(__x86_64__) && !defined(__SANITIZE_THREAD__)
#define SONARMAP_SIMD_CLONES __attribute__((target_clones("avx2", "default")))
#else
#define SONARMAP_SIMD_CLONES
#endif

namespace {
inline double asinSeries(double s) {
  const double s2 = s * s;
  return s * (1.0 + s2 * (1.0 / 6.0 + s2 * (3.0 / 40.0 + s2 * (5.0 / 112.0 + s2 * (35.0 / 1152.0 + s2 * (63.0 / 2816.0))))));
}
}  // namespace

// Written without branches (a division by a zero x or r gives inf/NaN in lanes the caller does not
// use): a conditional in the loop, or std::sqrt with its errno path, keeps the compiler from
// vectorizing it.
SONARMAP_SIMD_CLONES void laneGeometry(const LaneParams& q, double px, double py, double pz, double dx, double dy,
                                       double dz, int len, LaneGeometry& g) {
  alignas(64) double r2s[kLanes];
  for (int i = 0; i < kLanes; ++i) {
    const double fi = static_cast<double>(i);
    const double x = px + fi * dx, y = py + fi * dy, z = pz + fi * dz;
    const double r2 = x * x + y * y + z * z;
    r2s[i] = r2;
    const double above_min = q.min_c * y - q.min_s * x, below_max = q.max_s * x - q.max_c * y;
    const bool a_in = above_min >= 0.0, b_in = below_max >= 0.0;
    const bool azimuth = q.wide ? (a_in | b_in) : (a_in & b_in);
    const bool in = (i < len) & (r2 >= q.rmin2) & (r2 <= q.rmax2) & (z * z <= r2 * q.sin2_half) & azimuth;
    g.inside[i] = in ? 1.0 : 0.0;
    g.tan_azimuth[i] = y / x;
  }
#if defined(__SSE2__)
  for (int i = 0; i < kLanes; i += 2) _mm_store_pd(g.r + i, _mm_sqrt_pd(_mm_load_pd(r2s + i)));
#else
  for (int i = 0; i < kLanes; ++i) g.r[i] = std::sqrt(r2s[i]);
#endif
  for (int i = 0; i < kLanes; ++i) {
    const double z = pz + static_cast<double>(i) * dz, r = g.r[i];
    g.bin[i] = (r - q.bin_r0) * q.inv_bin;
    const double s = z / r;
    g.sine[i] = s;
    g.level[i] = (asinSeries(s) - q.level0) * q.inv_level_step;
  }
}

#if defined(SONARMAP_LANES_AVX2)

namespace {

#define SONARMAP_AVX2 __attribute__((target("avx2")))

// Gathers through the masked forms with every lane enabled: the plain _mm256_i32gather_pd starts
// from _mm256_undefined_pd(), which GCC 12 reports as used uninitialized (-Werror).
SONARMAP_AVX2 inline __m256d gather4(const double* base, __m128i index) {
  const __m256d all = _mm256_castsi256_pd(_mm256_set1_epi64x(-1));
  return _mm256_mask_i32gather_pd(_mm256_setzero_pd(), base, index, all, 8);
}
SONARMAP_AVX2 inline __m128i gather4(const int* base, __m128i index) {
  return _mm_mask_i32gather_epi32(_mm_setzero_si128(), base, index, _mm_set1_epi32(-1), 4);
}
SONARMAP_AVX2 inline __m256 gather8(const float* base, __m256i index) {
  const __m256 all = _mm256_castsi256_ps(_mm256_set1_epi32(-1));
  return _mm256_mask_i32gather_ps(_mm256_setzero_ps(), base, index, all, 4);
}

// The low 32 bits of each 64-bit lane of a comparison mask: −1 where true, 0 where false.
SONARMAP_AVX2 inline __m128i narrow(__m256d mask) {
  const __m256i picked = _mm256_permutevar8x32_epi32(_mm256_castpd_si256(mask), _mm256_setr_epi32(0, 2, 4, 6, 0, 2, 4, 6));
  return _mm256_castsi256_si128(picked);
}

// Grid split with the semantics of ProbabilityTensor::interpolate: clamp into [0, n − 1], lower node
// min(⌊c⌋, max(n − 2, 0)), fraction c − node. NaN coordinates clamp to 0 (their lanes are flagged).
struct Split4 {
  __m128i i0;
  __m256d t;
};
SONARMAP_AVX2 inline Split4 split4(__m256d x, int n) {
  const __m256d c = _mm256_min_pd(_mm256_max_pd(x, _mm256_setzero_pd()), _mm256_set1_pd(static_cast<double>(n - 1)));
  const __m128i i0 = _mm_min_epi32(_mm256_cvttpd_epi32(c), _mm_set1_epi32(n > 2 ? n - 2 : 0));
  return {i0, _mm256_sub_pd(c, _mm256_cvtepi32_pd(i0))};
}

// Four lanes (offset o) up to the float interpolation: tensor indices, weights, free space, flags.
struct Half {
  __m128i index;  // of the (level, bin, beam) lower corner
  __m128i cell;   // of the (bin, beam) lower corner: index − level · level_stride
  __m128 tl, tr, tb, free;
  __m128i scalar;
};

SONARMAP_AVX2 Half half(const LaneTensor& v, const LaneGeometry& g, int o) {
  const __m256d one = _mm256_set1_pd(1.0);
  const __m256d t = _mm256_load_pd(g.tan_azimuth + o);
  // Beam: the bracket from the table, one step up or down, then lo + atan((t − t_lo)/(1 + t·t_lo)) /
  // (bearing lo+1 − bearing lo) with the arctangent series of smallAtan (|u| < 0.05).
  __m256d kf = _mm256_mul_pd(_mm256_sub_pd(t, _mm256_set1_pd(v.t0)), _mm256_set1_pd(v.inv_dt));
  kf = _mm256_min_pd(_mm256_max_pd(kf, _mm256_setzero_pd()), _mm256_set1_pd(static_cast<double>(v.lut_max)));
  __m128i lo = gather4(v.lut, _mm256_cvttpd_epi32(kf));
  lo = _mm_sub_epi32(lo, narrow(_mm256_cmp_pd(t, gather4(v.tan_next, lo), _CMP_GE_OQ)));
  lo = _mm_add_epi32(lo, narrow(_mm256_cmp_pd(t, gather4(v.tan_floor, lo), _CMP_LT_OQ)));
  const __m256d tl = gather4(v.tan, lo);
  const __m256d u = _mm256_div_pd(_mm256_sub_pd(t, tl), _mm256_add_pd(one, _mm256_mul_pd(t, tl)));
  const __m256d u2 = _mm256_mul_pd(u, u);
  __m256d poly = _mm256_add_pd(_mm256_set1_pd(1.0 / 5.0), _mm256_mul_pd(u2, _mm256_set1_pd(-1.0 / 7.0)));
  poly = _mm256_add_pd(_mm256_set1_pd(-1.0 / 3.0), _mm256_mul_pd(u2, poly));
  poly = _mm256_add_pd(one, _mm256_mul_pd(u2, poly));
  const __m256d beam =
      _mm256_add_pd(_mm256_cvtepi32_pd(lo), _mm256_mul_pd(_mm256_mul_pd(u, poly), gather4(v.inv_spacing, lo)));
  const Split4 b = split4(beam, v.beams);
  const Split4 r = split4(_mm256_load_pd(g.bin + o), v.bins);
  const Split4 l = split4(_mm256_load_pd(g.level + o), v.levels);
  // Flags (true also for NaN): |u| ≥ 0.05, |sine| ≥ 0.25, r not > 0.
  const __m256d s = _mm256_load_pd(g.sine + o);
  const __m256d range = _mm256_load_pd(g.r + o);
  const __m256d flag = _mm256_or_pd(
      _mm256_or_pd(_mm256_cmp_pd(u2, _mm256_set1_pd(0.0025), _CMP_NLT_UQ),
                   _mm256_cmp_pd(_mm256_mul_pd(s, s), _mm256_set1_pd(0.0625), _CMP_NLT_UQ)),
      _mm256_cmp_pd(range, _mm256_setzero_pd(), _CMP_NGT_UQ));
  Half h;
  h.scalar = narrow(flag);
  h.index = _mm_add_epi32(_mm_add_epi32(_mm_mullo_epi32(l.i0, _mm_set1_epi32(v.level_stride)),
                                        _mm_mullo_epi32(r.i0, _mm_set1_epi32(v.beams))),
                          b.i0);
  h.tl = _mm256_cvtpd_ps(l.t);
  h.tr = _mm256_cvtpd_ps(r.t);
  h.tb = _mm256_cvtpd_ps(b.t);
  if (v.up_to_last) {
    const __m256d last0 = gather4(v.last, b.i0);
    const __m256d last1 = gather4(v.last + 1, b.i0);
    const __m256d limit = _mm256_add_pd(last0, _mm256_mul_pd(_mm256_sub_pd(last1, last0), b.t));
    const __m256d in_front = _mm256_cmp_pd(range, limit, _CMP_LT_OQ);
    h.free = _mm256_cvtpd_ps(_mm256_and_pd(in_front, _mm256_set1_pd(static_cast<double>(v.free_delta))));
  } else {
    h.free = _mm_set1_ps(v.free_const);
  }
  return h;
}

// half() for kHalves halves at once (half h: lanes 4·(h % 2) … of group h / 2), each step issued for
// every half before the next step: the beam lookup is a chain of dependent gathers and a division,
// and one group alone leaves the core waiting on it; with the chains of several groups side by side
// their latencies overlap. The same operations on every lane as half(): the same results.
template <int kHalves>
SONARMAP_AVX2 inline void halves(const LaneTensor& v, const LaneGeometry* const* g, Half* out) {
  const __m256d one = _mm256_set1_pd(1.0);
  auto geometry = [&](int h) { return g[h / 2]; };
  auto offset = [](int h) { return 4 * (h % 2); };
  __m256d t[kHalves], u[kHalves], u2[kHalves], range[kHalves];
  __m128i lo[kHalves];
  Split4 b[kHalves];
  for (int h = 0; h < kHalves; ++h) {
    t[h] = _mm256_load_pd(geometry(h)->tan_azimuth + offset(h));
    __m256d kf = _mm256_mul_pd(_mm256_sub_pd(t[h], _mm256_set1_pd(v.t0)), _mm256_set1_pd(v.inv_dt));
    kf = _mm256_min_pd(_mm256_max_pd(kf, _mm256_setzero_pd()), _mm256_set1_pd(static_cast<double>(v.lut_max)));
    lo[h] = gather4(v.lut, _mm256_cvttpd_epi32(kf));
  }
  for (int h = 0; h < kHalves; ++h)
    lo[h] = _mm_sub_epi32(lo[h], narrow(_mm256_cmp_pd(t[h], gather4(v.tan_next, lo[h]), _CMP_GE_OQ)));
  for (int h = 0; h < kHalves; ++h)
    lo[h] = _mm_add_epi32(lo[h], narrow(_mm256_cmp_pd(t[h], gather4(v.tan_floor, lo[h]), _CMP_LT_OQ)));
  for (int h = 0; h < kHalves; ++h) {
    const __m256d tl = gather4(v.tan, lo[h]);
    u[h] = _mm256_div_pd(_mm256_sub_pd(t[h], tl), _mm256_add_pd(one, _mm256_mul_pd(t[h], tl)));
  }
  for (int h = 0; h < kHalves; ++h) {
    u2[h] = _mm256_mul_pd(u[h], u[h]);
    __m256d poly = _mm256_add_pd(_mm256_set1_pd(1.0 / 5.0), _mm256_mul_pd(u2[h], _mm256_set1_pd(-1.0 / 7.0)));
    poly = _mm256_add_pd(_mm256_set1_pd(-1.0 / 3.0), _mm256_mul_pd(u2[h], poly));
    poly = _mm256_add_pd(one, _mm256_mul_pd(u2[h], poly));
    const __m256d beam =
        _mm256_add_pd(_mm256_cvtepi32_pd(lo[h]), _mm256_mul_pd(_mm256_mul_pd(u[h], poly), gather4(v.inv_spacing, lo[h])));
    b[h] = split4(beam, v.beams);
  }
  for (int h = 0; h < kHalves; ++h) {
    const LaneGeometry& gh = *geometry(h);
    const int o = offset(h);
    const Split4 r = split4(_mm256_load_pd(gh.bin + o), v.bins);
    const Split4 l = split4(_mm256_load_pd(gh.level + o), v.levels);
    const __m256d sine = _mm256_load_pd(gh.sine + o);
    range[h] = _mm256_load_pd(gh.r + o);
    const __m256d flag = _mm256_or_pd(
        _mm256_or_pd(_mm256_cmp_pd(u2[h], _mm256_set1_pd(0.0025), _CMP_NLT_UQ),
                     _mm256_cmp_pd(_mm256_mul_pd(sine, sine), _mm256_set1_pd(0.0625), _CMP_NLT_UQ)),
        _mm256_cmp_pd(range[h], _mm256_setzero_pd(), _CMP_NGT_UQ));
    out[h].scalar = narrow(flag);
    out[h].cell = _mm_add_epi32(_mm_mullo_epi32(r.i0, _mm_set1_epi32(v.beams)), b[h].i0);
    out[h].index = _mm_add_epi32(_mm_mullo_epi32(l.i0, _mm_set1_epi32(v.level_stride)), out[h].cell);
    out[h].tl = _mm256_cvtpd_ps(l.t);
    out[h].tr = _mm256_cvtpd_ps(r.t);
    out[h].tb = _mm256_cvtpd_ps(b[h].t);
  }
  for (int h = 0; h < kHalves; ++h) {
    if (v.up_to_last) {
      const __m256d last0 = gather4(v.last, b[h].i0);
      const __m256d last1 = gather4(v.last + 1, b[h].i0);
      const __m256d limit = _mm256_add_pd(last0, _mm256_mul_pd(_mm256_sub_pd(last1, last0), b[h].t));
      const __m256d in_front = _mm256_cmp_pd(range[h], limit, _CMP_LT_OQ);
      out[h].free = _mm256_cvtpd_ps(_mm256_and_pd(in_front, _mm256_set1_pd(static_cast<double>(v.free_delta))));
    } else {
      out[h].free = _mm_set1_ps(v.free_const);
    }
  }
}

SONARMAP_AVX2 inline __m256 lerp8(__m256 a, __m256 b, __m256 t) { return _mm256_add_ps(a, _mm256_mul_ps(_mm256_sub_ps(b, a), t)); }

SONARMAP_AVX2 inline __m256d asin4(__m256d s) {
  const __m256d s2 = _mm256_mul_pd(s, s);
  __m256d p = _mm256_add_pd(_mm256_set1_pd(35.0 / 1152.0), _mm256_mul_pd(s2, _mm256_set1_pd(63.0 / 2816.0)));
  p = _mm256_add_pd(_mm256_set1_pd(5.0 / 112.0), _mm256_mul_pd(s2, p));
  p = _mm256_add_pd(_mm256_set1_pd(3.0 / 40.0), _mm256_mul_pd(s2, p));
  p = _mm256_add_pd(_mm256_set1_pd(1.0 / 6.0), _mm256_mul_pd(s2, p));
  p = _mm256_add_pd(_mm256_set1_pd(1.0), _mm256_mul_pd(s2, p));
  return _mm256_mul_pd(s, p);
}

// Four lanes (offset o) of laneGeometryFast: the membership mask of the points p + (o + i)·d.
SONARMAP_AVX2 inline __m256d inside4(const LaneParams& q, __m256d x, __m256d y, __m256d z, __m256d r2) {
  const __m256d zero = _mm256_setzero_pd();
  const __m256d above_min = _mm256_sub_pd(_mm256_mul_pd(_mm256_set1_pd(q.min_c), y), _mm256_mul_pd(_mm256_set1_pd(q.min_s), x));
  const __m256d below_max = _mm256_sub_pd(_mm256_mul_pd(_mm256_set1_pd(q.max_s), x), _mm256_mul_pd(_mm256_set1_pd(q.max_c), y));
  const __m256d a_in = _mm256_cmp_pd(above_min, zero, _CMP_GE_OQ), b_in = _mm256_cmp_pd(below_max, zero, _CMP_GE_OQ);
  const __m256d azimuth = q.wide ? _mm256_or_pd(a_in, b_in) : _mm256_and_pd(a_in, b_in);
  __m256d in = _mm256_and_pd(_mm256_cmp_pd(r2, _mm256_set1_pd(q.rmin2), _CMP_GE_OQ),
                             _mm256_cmp_pd(r2, _mm256_set1_pd(q.rmax2), _CMP_LE_OQ));
  in = _mm256_and_pd(in, _mm256_cmp_pd(_mm256_mul_pd(z, z), _mm256_mul_pd(r2, _mm256_set1_pd(q.sin2_half)), _CMP_LE_OQ));
  return _mm256_and_pd(in, azimuth);
}

// The points p + i·d of a group (lanes 4h … 4h + 3 in xs[h], …), their r² and membership (written to
// g.inside); returns whether any lane is inside.
SONARMAP_AVX2 inline bool groupMembership(const LaneParams& q, double px, double py, double pz, double dx, double dy,
                                          double dz, __m256d* xs, __m256d* ys, __m256d* zs, __m256d* r2s, LaneGeometry& g) {
  bool any = false;
  for (int h = 0; h < 2; ++h) {
    const __m256d i = _mm256_setr_pd(4.0 * h, 4.0 * h + 1, 4.0 * h + 2, 4.0 * h + 3);
    xs[h] = _mm256_add_pd(_mm256_set1_pd(px), _mm256_mul_pd(i, _mm256_set1_pd(dx)));
    ys[h] = _mm256_add_pd(_mm256_set1_pd(py), _mm256_mul_pd(i, _mm256_set1_pd(dy)));
    zs[h] = _mm256_add_pd(_mm256_set1_pd(pz), _mm256_mul_pd(i, _mm256_set1_pd(dz)));
    r2s[h] = _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(xs[h], xs[h]), _mm256_mul_pd(ys[h], ys[h])), _mm256_mul_pd(zs[h], zs[h]));
    const __m256d in = inside4(q, xs[h], ys[h], zs[h], r2s[h]);
    _mm256_store_pd(g.inside + 4 * h, _mm256_and_pd(in, _mm256_set1_pd(1.0)));
    any |= _mm256_movemask_pd(in) != 0;
  }
  return any;
}

SONARMAP_AVX2 bool laneInsideAvx2(const LaneParams& q, double px, double py, double pz, double dx, double dy, double dz,
                                  LaneGeometry& g) {
  __m256d xs[2], ys[2], zs[2], r2s[2];
  return groupMembership(q, px, py, pz, dx, dy, dz, xs, ys, zs, r2s, g);
}

SONARMAP_AVX2 bool laneGeometryAvx2(const LaneParams& q, double px, double py, double pz, double dx, double dy,
                                    double dz, LaneGeometry& g) {
  __m256d xs[2], ys[2], zs[2], r2s[2];
  if (!groupMembership(q, px, py, pz, dx, dy, dz, xs, ys, zs, r2s, g)) return false;
  for (int h = 0; h < 2; ++h) {
    const __m256d r = _mm256_sqrt_pd(r2s[h]);
    const __m256d inv = _mm256_div_pd(_mm256_set1_pd(1.0), _mm256_mul_pd(xs[h], r));  // 1 / (x·r)
    const __m256d s = _mm256_mul_pd(_mm256_mul_pd(zs[h], xs[h]), inv);                // z / r
    _mm256_store_pd(g.r + 4 * h, r);
    _mm256_store_pd(g.bin + 4 * h, _mm256_mul_pd(_mm256_sub_pd(r, _mm256_set1_pd(q.bin_r0)), _mm256_set1_pd(q.inv_bin)));
    _mm256_store_pd(g.sine + 4 * h, s);
    _mm256_store_pd(g.level + 4 * h,
                    _mm256_mul_pd(_mm256_sub_pd(asin4(s), _mm256_set1_pd(q.level0)), _mm256_set1_pd(q.inv_level_step)));
    _mm256_store_pd(g.tan_azimuth + 4 * h, _mm256_mul_pd(_mm256_mul_pd(ys[h], r), inv));  // y / x
  }
  return true;
}

// Bilinear interpolation in one level: corners base, base + 1 (next beam), base + dr (next bin).
SONARMAP_AVX2 inline __m256 plane(const float* data, __m256i base, int dr, __m256 tb, __m256 tr) {
  const __m256 p00 = gather8(data, base);
  const __m256 p01 = gather8(data + 1, base);
  const __m256 p10 = gather8(data + dr, base);
  const __m256 p11 = gather8(data + dr + 1, base);
  return lerp8(lerp8(p00, p01, tb), lerp8(p10, p11, tb), tr);
}

// Interleaved voxels {log-odds, observations} ×8 at `voxels`: two registers hold voxels 0–3 and 4–7.
// The in-register order after de-interleaving is 0, 1, 4, 5, 2, 3, 6, 7 (per 128-bit half), so the
// deltas and the mask are permuted the same way; interleaving again restores memory order.
SONARMAP_AVX2 int laneApplyAvx2(const float* delta, const LaneGeometry& g, float* voxels, float occupied, float min_delta,
                                float clamp_low, float clamp_high) {
  const __m256d zero = _mm256_setzero_pd();
  const __m128i in_lo = narrow(_mm256_cmp_pd(_mm256_load_pd(g.inside), zero, _CMP_NEQ_OQ));
  const __m128i in_hi = narrow(_mm256_cmp_pd(_mm256_load_pd(g.inside + 4), zero, _CMP_NEQ_OQ));
  const __m256i order = _mm256_setr_epi32(0, 1, 4, 5, 2, 3, 6, 7);
  const __m256i inside = _mm256_permutevar8x32_epi32(_mm256_set_m128i(in_hi, in_lo), order);
  const __m256 d_in = _mm256_permutevar8x32_ps(_mm256_loadu_ps(delta), order);
  const __m256 v0 = _mm256_loadu_ps(voxels), v1 = _mm256_loadu_ps(voxels + 8);
  const __m256 l = _mm256_shuffle_ps(v0, v1, _MM_SHUFFLE(2, 0, 2, 0));
  const __m256 obs = _mm256_shuffle_ps(v0, v1, _MM_SHUFFLE(3, 1, 3, 1));
  // limitLoss: an occupied voxel's delta is at least min_delta.
  const __m256 limited = _mm256_and_ps(_mm256_cmp_ps(l, _mm256_set1_ps(occupied), _CMP_GE_OQ),
                                       _mm256_cmp_ps(d_in, _mm256_set1_ps(min_delta), _CMP_LT_OQ));
  const __m256 d = _mm256_blendv_ps(d_in, _mm256_set1_ps(min_delta), limited);
  const __m256 sum = _mm256_add_ps(l, d);
  // OccupancyMap::update: l < low ? low : (l > high ? high : l).
  __m256 clamped = _mm256_blendv_ps(sum, _mm256_set1_ps(clamp_high), _mm256_cmp_ps(sum, _mm256_set1_ps(clamp_high), _CMP_GT_OQ));
  clamped = _mm256_blendv_ps(clamped, _mm256_set1_ps(clamp_low), _mm256_cmp_ps(sum, _mm256_set1_ps(clamp_low), _CMP_LT_OQ));
  const __m256 mask = _mm256_castsi256_ps(inside);
  const __m256 l_new = _mm256_blendv_ps(l, clamped, mask);
  const __m256 obs_new = _mm256_castsi256_ps(_mm256_sub_epi32(_mm256_castps_si256(obs), inside));
  _mm256_storeu_ps(voxels, _mm256_unpacklo_ps(l_new, obs_new));
  _mm256_storeu_ps(voxels + 8, _mm256_unpackhi_ps(l_new, obs_new));
  return __builtin_popcount(static_cast<unsigned>(_mm256_movemask_ps(mask)));
}

SONARMAP_AVX2 bool laneValuesAvx2(const LaneTensor& v, const LaneGeometry& g, bool uniform, float uniform_value,
                                  LaneValues& out) {
  const Half a = half(v, g, 0), b = half(v, g, 4);
  const __m256 free = _mm256_set_m128(b.free, a.free);
  __m256 value;
  if (uniform) {
    value = _mm256_set1_ps(uniform_value);
  } else {
    const __m256i idx = _mm256_set_m128i(b.index, a.index);
    const __m256 tl = _mm256_set_m128(b.tl, a.tl), tr = _mm256_set_m128(b.tr, a.tr), tb = _mm256_set_m128(b.tb, a.tb);
    const int dl = v.levels > 1 ? v.level_stride : 0, dr = v.bins > 1 ? v.beams : 0;
    value = lerp8(plane(v.data, idx, dr, tb, tr), plane(v.data, _mm256_add_epi32(idx, _mm256_set1_epi32(dl)), dr, tb, tr), tl);
  }
  _mm256_store_ps(out.delta, _mm256_add_ps(value, free));
  const __m256i scalar = _mm256_set_m128i(b.scalar, a.scalar);
  _mm256_store_si256(reinterpret_cast<__m256i*>(out.scalar), scalar);
  return !_mm256_testz_si256(scalar, scalar);
}

// laneValuesAvx2 for kGroups groups at once (halves(): their chains side by side).
template <int kGroups>
SONARMAP_AVX2 bool laneValuesBatchAvx2(const LaneTensor& v, const LaneGeometry* const* g, bool uniform, float uniform_value,
                                       LaneValues* out) {
  Half h[2 * kGroups];
  halves<2 * kGroups>(v, g, h);
  __m256 value[kGroups];
  if (uniform) {
    for (int k = 0; k < kGroups; ++k) value[k] = _mm256_set1_ps(uniform_value);
  } else {
    // Groups whose inside, unflagged lanes all lie in uniform cells take the cells' values (0 or the
    // background, bit for bit what the interpolation gives there) and skip the eight gathers below.
    bool interpolate[kGroups];
    for (int k = 0; k < kGroups; ++k) interpolate[k] = true;
    if (v.cell_code) {
      const __m256d zero = _mm256_setzero_pd();
      for (int k = 0; k < kGroups; ++k) {
        const __m256i cell = _mm256_set_m128i(h[2 * k + 1].cell, h[2 * k].cell);
        const __m256i code = _mm256_and_si256(
            _mm256_mask_i32gather_epi32(_mm256_setzero_si256(), reinterpret_cast<const int*>(v.cell_code), cell,
                                        _mm256_set1_epi32(-1), 1),
            _mm256_set1_epi32(0xFF));
        const __m256i inside = _mm256_set_m128i(narrow(_mm256_cmp_pd(_mm256_load_pd(g[k]->inside + 4), zero, _CMP_NEQ_OQ)),
                                                narrow(_mm256_cmp_pd(_mm256_load_pd(g[k]->inside), zero, _CMP_NEQ_OQ)));
        const __m256i used = _mm256_andnot_si256(_mm256_set_m128i(h[2 * k + 1].scalar, h[2 * k].scalar), inside);
        const __m256i varying = _mm256_cmpeq_epi32(code, _mm256_set1_epi32(kCellVarying));
        if (_mm256_testz_si256(used, varying)) {
          interpolate[k] = false;
          value[k] = _mm256_and_ps(_mm256_castsi256_ps(_mm256_cmpeq_epi32(code, _mm256_set1_epi32(kCellBackground))),
                                   _mm256_set1_ps(v.background));
        }
      }
    }
    const int dl = v.levels > 1 ? v.level_stride : 0, dr = v.bins > 1 ? v.beams : 0;
    __m256 lower[kGroups];
    for (int k = 0; k < kGroups; ++k)
      if (interpolate[k])
        lower[k] = plane(v.data, _mm256_set_m128i(h[2 * k + 1].index, h[2 * k].index), dr,
                         _mm256_set_m128(h[2 * k + 1].tb, h[2 * k].tb), _mm256_set_m128(h[2 * k + 1].tr, h[2 * k].tr));
    for (int k = 0; k < kGroups; ++k) {
      if (!interpolate[k]) continue;
      const __m256i idx = _mm256_add_epi32(_mm256_set_m128i(h[2 * k + 1].index, h[2 * k].index), _mm256_set1_epi32(dl));
      const __m256 upper = plane(v.data, idx, dr, _mm256_set_m128(h[2 * k + 1].tb, h[2 * k].tb),
                                 _mm256_set_m128(h[2 * k + 1].tr, h[2 * k].tr));
      value[k] = lerp8(lower[k], upper, _mm256_set_m128(h[2 * k + 1].tl, h[2 * k].tl));
    }
  }
  bool flagged = false;
  for (int k = 0; k < kGroups; ++k) {
    _mm256_store_ps(out[k].delta, _mm256_add_ps(value[k], _mm256_set_m128(h[2 * k + 1].free, h[2 * k].free)));
    const __m256i scalar = _mm256_set_m128i(h[2 * k + 1].scalar, h[2 * k].scalar);
    _mm256_store_si256(reinterpret_cast<__m256i*>(out[k].scalar), scalar);
    flagged |= !_mm256_testz_si256(scalar, scalar);
  }
  return flagged;
}

}  // namespace

bool laneValuesAvailable() {
  static const bool available = __builtin_cpu_supports("avx2");
  return available;
}

bool laneValues(const LaneTensor& v, const LaneGeometry& g, bool uniform, float uniform_value, LaneValues& out) {
  return laneValuesAvx2(v, g, uniform, uniform_value, out);
}

bool laneValuesBatch(const LaneTensor& v, const LaneGeometry* const* g, int count, bool uniform, float uniform_value,
                     LaneValues* out) {
  static_assert(kBatch == 4, "one instantiation per batch size below");
  switch (count) {
    case 1: return laneValuesAvx2(v, *g[0], uniform, uniform_value, out[0]);
    case 2: return laneValuesBatchAvx2<2>(v, g, uniform, uniform_value, out);
    case 3: return laneValuesBatchAvx2<3>(v, g, uniform, uniform_value, out);
    default: return laneValuesBatchAvx2<4>(v, g, uniform, uniform_value, out);
  }
}

bool laneGeometryFast(const LaneParams& q, double px, double py, double pz, double dx, double dy, double dz,
                      LaneGeometry& g) {
  return laneGeometryAvx2(q, px, py, pz, dx, dy, dz, g);
}

bool laneInsideFast(const LaneParams& q, double px, double py, double pz, double dx, double dy, double dz,
                    LaneGeometry& g) {
  return laneInsideAvx2(q, px, py, pz, dx, dy, dz, g);
}

int laneApply(const float* delta, const LaneGeometry& g, float* voxels, float occupied, float min_delta, float clamp_low,
              float clamp_high) {
  return laneApplyAvx2(delta, g, voxels, occupied, min_delta, clamp_low, clamp_high);
}

#else  // no AVX2 path on this compiler or architecture: the caller uses its scalar code

bool laneValuesAvailable() { return false; }
bool laneValues(const LaneTensor&, const LaneGeometry&, bool, float, LaneValues& out) {
  for (int i = 0; i < kLanes; ++i) out.scalar[i] = 1;
  return true;
}
bool laneValuesBatch(const LaneTensor&, const LaneGeometry* const*, int count, bool, float, LaneValues* out) {
  for (int k = 0; k < count; ++k)
    for (int i = 0; i < kLanes; ++i) out[k].scalar[i] = 1;
  return true;
}
int laneApply(const float*, const LaneGeometry&, float*, float, float, float, float) { return 0; }
bool laneGeometryFast(const LaneParams&, double, double, double, double, double, double, LaneGeometry&) { return false; }
bool laneInsideFast(const LaneParams&, double, double, double, double, double, double, LaneGeometry&) { return false; }

#endif


SONARMAP_SIMD_CLONES void uniformCellCodes(const float* level0, int bins, int beams, const std::int32_t* returns_sat,
                                           int radius, int beam_reach, float background, std::uint8_t* out) {
  const size_t w = static_cast<size_t>(beams) + 1;
  for (int r = 0; r < bins; ++r) {
    const int r1 = r + 1 < bins ? r + 1 : bins - 1;
    // The SAT rows of the reach of nodes r … r1 (TensorStructure::reached).
    const std::int32_t* top = returns_sat + static_cast<size_t>(r - radius > 0 ? r - radius : 0) * w;
    const std::int32_t* bottom = returns_sat + static_cast<size_t>((r1 + radius < bins - 1 ? r1 + radius : bins - 1) + 1) * w;
    const float* n0 = level0 + static_cast<size_t>(r) * static_cast<size_t>(beams);
    const float* n1 = level0 + static_cast<size_t>(r1) * static_cast<size_t>(beams);
    std::uint8_t* o = out + static_cast<size_t>(r) * static_cast<size_t>(beams);
    auto code = [&](int b, int b1, int lo, int hi) {  // SAT columns [lo, hi)
      const bool reached = bottom[hi] - top[hi] - bottom[lo] + top[lo] > 0;
      const float v = n0[b];
      const bool uniform = !reached & (v == n0[b1]) & (v == n1[b]) & (v == n1[b1]);
      return static_cast<std::uint8_t>(uniform ? (v == 0.0f ? kCellZero : (v == background ? kCellBackground : kCellVarying))
                                               : kCellVarying);
    };
    // Interior beams (no clamping: b − beam_reach ≥ 0, b + 1 + beam_reach ≤ beams − 1) in a loop the
    // compiler vectorizes; the edges with the clamps.
    const int lo_end = beam_reach < beams ? beam_reach : beams;
    const int hi_begin = beams - 1 - beam_reach > lo_end ? beams - 1 - beam_reach : lo_end;
    auto clamped = [&](int b) {
      const int b1 = b + 1 < beams ? b + 1 : beams - 1;
      const int lo = b - beam_reach > 0 ? b - beam_reach : 0;
      const int hi = (b1 + beam_reach < beams - 1 ? b1 + beam_reach : beams - 1) + 1;
      o[b] = code(b, b1, lo, hi);
    };
    for (int b = 0; b < lo_end; ++b) clamped(b);
    for (int b = lo_end; b < hi_begin; ++b) o[b] = code(b, b + 1, b - beam_reach, b + beam_reach + 2);
    for (int b = hi_begin; b < beams; ++b) clamped(b);
  }
  const size_t cells = static_cast<size_t>(bins) * static_cast<size_t>(beams);
  out[cells] = out[cells + 1] = out[cells + 2] = 0;
}

}  // namespace sonarmap::integrate::detail
