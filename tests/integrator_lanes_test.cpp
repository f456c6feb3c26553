// The voxel update's batch of trilinear groups (integrate/tensor_integrator_lanes.h) with and without the
// uniform-cell codes: a group whose used lanes (inside, not flagged) all lie in uniform cells takes the
// cells' values instead of the eight gathers, and must give bit for bit what the interpolation gives.
#include <gtest/gtest.h>

#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <random>
#include <vector>

#include "sonarmap/integrate/tensor_integrator_lanes.h"

namespace sonarmap::integrate::detail {
namespace {

// A uniform fan of `beams` bearings with the tables of BeamLookup (tensor_integrator.cpp).
struct Beams {
  std::vector<double> bearing, tan, tan_next, tan_floor, inv_spacing;
  std::vector<int> lut;
  double t0 = 0, inv_dt = 1;
  Beams(int beams, double spacing) {
    for (int j = 0; j < beams; ++j) bearing.push_back((j - 0.5 * (beams - 1)) * spacing);
    for (double b : bearing) tan.push_back(std::tan(b));
    for (int j = 0; j + 1 < beams; ++j) inv_spacing.push_back(1.0 / spacing);
    t0 = tan.front();
    const int cells = 64 * beams;
    inv_dt = cells / (tan.back() - t0);
    int lo = 0;
    for (int k = 0; k <= cells; ++k) {
      const double t = t0 + k / inv_dt;
      while (lo < beams - 2 && t >= tan[static_cast<size_t>(lo + 1)]) ++lo;
      lut.push_back(lo);
    }
    tan_next.assign(static_cast<size_t>(beams), std::numeric_limits<double>::infinity());
    for (int j = 0; j < beams - 2; ++j) tan_next[static_cast<size_t>(j)] = tan[static_cast<size_t>(j + 1)];
    tan_floor = tan;
    tan_floor[0] = -std::numeric_limits<double>::infinity();
  }
  void describe(LaneTensor& v) const {
    v.lut = lut.data();
    v.lut_max = static_cast<int>(lut.size()) - 1;
    v.t0 = t0, v.inv_dt = inv_dt;
    v.tan = tan.data(), v.tan_next = tan_next.data(), v.tan_floor = tan_floor.data();
    v.inv_spacing = inv_spacing.data();
  }
};

std::uint32_t bits(float f) {
  std::uint32_t u;
  std::memcpy(&u, &f, sizeof u);
  return u;
}

TEST(TensorLanes, UniformCellsSkipTheGathersWithTheInterpolatedValuesBitForBit) {
  if (!laneValuesAvailable()) GTEST_SKIP() << "no AVX2 on this CPU";
  constexpr int kLevels = 5, kBins = 40, kBeams = 32;
  constexpr double kSpacing = 0.01;
  constexpr float kBackground = -2.75f;
  const Beams fan(kBeams, kSpacing);
  // Patches of 4 × 4 nodes: every third is reached (a return on each of its nodes, values varying over
  // the levels), the others hold 0 or the background in every level; one patch in 7 of those holds 0.5.
  std::mt19937 rng(12);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const size_t stride = static_cast<size_t>(kBins) * kBeams;
  std::vector<float> tensor(stride * kLevels);
  std::vector<std::int32_t> returns(stride, 0);
  for (int r = 0; r < kBins; ++r)
    for (int b = 0; b < kBeams; ++b) {
      const int patch = r / 4 + b / 4 * 3;
      const size_t node = static_cast<size_t>(r) * kBeams + static_cast<size_t>(b);
      const bool reached = patch % 3 == 0;
      returns[node] = reached;
      const float value = patch % 7 == 1 ? 0.5f : (r / 4 % 2 == 0 ? 0.0f : kBackground);
      for (int l = 0; l < kLevels; ++l)
        tensor[static_cast<size_t>(l) * stride + node] = reached ? static_cast<float>(u(rng) * 3.0 - 1.0) : value;
    }
  std::vector<std::int32_t> sat(static_cast<size_t>(kBins + 1) * (kBeams + 1), 0);
  auto at = [&](int r, int b) -> std::int32_t& { return sat[static_cast<size_t>(r) * (kBeams + 1) + static_cast<size_t>(b)]; };
  for (int r = 0; r < kBins; ++r)
    for (int b = 0; b < kBeams; ++b)
      at(r + 1, b + 1) = returns[static_cast<size_t>(r) * kBeams + static_cast<size_t>(b)] + at(r, b + 1) + at(r + 1, b) - at(r, b);
  // Reach 0: a cell is uniform when none of its nodes is a return and the four are equal.
  std::vector<std::uint8_t> codes(stride + 3, 0xFF);
  uniformCellCodes(tensor.data(), kBins, kBeams, sat.data(), 0, 0, kBackground, codes.data());
  auto expected_code = [&](int r, int b) {
    const int r1 = std::min(r + 1, kBins - 1), b1 = std::min(b + 1, kBeams - 1);
    const float v = tensor[static_cast<size_t>(r) * kBeams + static_cast<size_t>(b)];
    for (int l = 0; l < kLevels; ++l)
      for (int rr : {r, r1})
        for (int bb : {b, b1})
          if (!(tensor[static_cast<size_t>(l) * stride + static_cast<size_t>(rr) * kBeams + static_cast<size_t>(bb)] == v))
            return kCellVarying;
    return v == 0.0f ? kCellZero : (v == kBackground ? kCellBackground : kCellVarying);
  };
  int zero_cells = 0, background_cells = 0;
  for (int r = 0; r < kBins; ++r)
    for (int b = 0; b < kBeams; ++b) {
      const std::uint8_t c = codes[static_cast<size_t>(r) * kBeams + static_cast<size_t>(b)];
      ASSERT_EQ(c, expected_code(r, b)) << "cell " << r << ", " << b;
      zero_cells += c == kCellZero;
      background_cells += c == kCellBackground;
    }
  EXPECT_GT(zero_cells, 50);
  EXPECT_GT(background_cells, 50);
  for (size_t i = stride; i < codes.size(); ++i) EXPECT_EQ(codes[i], 0);
  // With reach 1 every cell next to a reached patch becomes varying too: fewer uniform cells.
  std::vector<std::uint8_t> wide(stride + 3, 0xFF);
  uniformCellCodes(tensor.data(), kBins, kBeams, sat.data(), 1, 1, kBackground, wide.data());
  int wide_uniform = 0;
  for (size_t i = 0; i < stride; ++i) {
    EXPECT_TRUE(wide[i] == kCellVarying || wide[i] == codes[i]);
    wide_uniform += wide[i] != kCellVarying;
  }
  EXPECT_LT(wide_uniform, zero_cells + background_cells);
  EXPECT_GT(wide_uniform, 0);

  std::vector<double> last(kBeams);
  for (int b = 0; b < kBeams; ++b) last[static_cast<size_t>(b)] = 0.5 + 0.05 * b;
  LaneTensor plain;
  plain.data = tensor.data();
  plain.levels = kLevels, plain.bins = kBins, plain.beams = kBeams;
  plain.level_stride = static_cast<int>(stride);
  fan.describe(plain);
  plain.last = last.data();
  plain.up_to_last = true;
  plain.free_delta = -0.3f;
  LaneTensor skipping = plain;
  skipping.cell_code = codes.data();
  skipping.background = kBackground;

  // Groups of 8 lanes around a random point, spread over a cell or two (some over one patch only),
  // 1 in 10 lanes outside the FOV, 1 in 20 flagged (|sine| ≥ 0.25).
  int skipped = 0, interpolated = 0, compared = 0;
  for (int trial = 0; trial < 4000; ++trial) {
    const int count = 1 + trial % kBatch;
    LaneGeometry geometry[kBatch];
    const LaneGeometry* g[kBatch];
    bool all_uniform[kBatch];
    for (int k = 0; k < count; ++k) {
      LaneGeometry& q = geometry[k];
      g[k] = &q;
      const double bin0 = u(rng) * (kBins - 1), beam0 = u(rng) * (kBeams - 1), level0 = u(rng) * (kLevels - 1);
      const double spread = trial % 3 == 0 ? 0.3 : 2.0;
      all_uniform[k] = true;
      for (int i = 0; i < kLanes; ++i) {
        const double bin = std::clamp(bin0 + spread * (u(rng) - 0.5), 0.0, kBins - 1.0);
        const double beam = std::clamp(beam0 + spread * (u(rng) - 0.5), 0.0, kBeams - 1.0);
        q.inside[i] = u(rng) < 0.9 ? 1.0 : 0.0;
        q.r[i] = 0.4 + 0.05 * beam + (u(rng) - 0.5) * 0.2;
        q.bin[i] = bin;
        q.sine[i] = u(rng) < 0.05 ? 0.3 : 0.1;
        q.level[i] = std::clamp(level0 + u(rng) - 0.5, 0.0, kLevels - 1.0);
        q.tan_azimuth[i] = std::tan(fan.bearing[0] + beam * kSpacing);
        const int r0 = std::min(static_cast<int>(bin), kBins - 2), b0 = std::min(static_cast<int>(beam), kBeams - 2);
        if (q.inside[i] != 0.0 && q.sine[i] < 0.25 && expected_code(r0, b0) == kCellVarying) all_uniform[k] = false;
      }
      (all_uniform[k] ? skipped : interpolated) += 1;
    }
    LaneValues a[kBatch], b[kBatch];
    const bool fa = laneValuesBatch(plain, g, count, false, 0.0f, a);
    const bool fb = laneValuesBatch(skipping, g, count, false, 0.0f, b);
    EXPECT_EQ(fa, fb);
    for (int k = 0; k < count; ++k)
      for (int i = 0; i < kLanes; ++i) {
        ASSERT_EQ(a[k].scalar[i], b[k].scalar[i]);
        if (g[k]->inside[i] == 0.0 || a[k].scalar[i] != 0) continue;  // the caller does not use these
        ASSERT_EQ(bits(a[k].delta[i]), bits(b[k].delta[i]))
            << "trial " << trial << " group " << k << " lane " << i << ": " << a[k].delta[i] << " vs " << b[k].delta[i];
        ++compared;
      }
  }
  // Both sides of the branch were taken, many times.
  EXPECT_GT(skipped, 500);
  EXPECT_GT(interpolated, 500);
  EXPECT_GT(compared, 40000);
}

}  // namespace
}  // namespace sonarmap::integrate::detail
