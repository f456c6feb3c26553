// Safe free space: a frame in which the sonar misses a surface (a dropout of the whole ping, pure
// noise, or a detection gap with an echo farther behind) must not flip voxels that many frames saw
// occupied to free; and silence carves only up to where this frame detects anything at all.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "sonarmap/integrate/tensor_integrator.h"
#include "sonarmap/model/probability_tensor.h"

namespace sonarmap::integrate {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

PolarImage noise(int rows, int cols, double sigma, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PolarImage im(rows, cols);
  for (float& v : im.data()) v = static_cast<float>(sigma * std::sqrt(-2.0 * std::log(1.0 - u(rng))));
  return im;
}

// A wall across every beam at range bin `row` (8-bit-like intensities on Rayleigh noise of mean ~10).
PolarImage wall(int rows, int cols, int row, unsigned seed) {
  PolarImage im = noise(rows, cols, 8.0, seed);
  for (int b = 0; b < cols; ++b)
    for (int r = row; r < row + 2; ++r) im.at(r, b) += 150.0f;
  return im;
}

struct Fixture {
  SonarDescription sonar = SonarDescription::Uniform("d", 48, 40 * kDeg, 120, 0.2, 6.0, 12 * kDeg);
  map::OccupancyMapConfig mc;
  Fixture() {
    mc.voxel_size = 0.05;
    mc.block_size = 8;
  }
};

// Voxels occupied after `frames` frames of the wall, then whether each is still occupied after one
// more frame `last`; the same for the wall's saturated voxels (at the occupied clamp: every frame
// saw them occupied).
struct Outcome {
  size_t occupied_before = 0, still_occupied = 0;
  size_t saturated_before = 0, saturated_still_occupied = 0;
};

Outcome dropout(const TensorIntegratorConfig& config, const PolarImage& last, int frames = 20) {
  Fixture f;
  map::OccupancyMap m(f.mc);
  const TensorIntegrator integrator(config);
  for (int i = 0; i < frames; ++i) integrator.integrate(m, f.sonar, Pose(), wall(120, 48, 60, 100 + static_cast<unsigned>(i)));
  std::vector<map::Index3> occupied;
  std::vector<bool> saturated;
  m.layer().forEachVoxel([&](const map::Index3& v, const map::OccupancyVoxel& voxel) {
    if (m.classify(voxel) != map::Occupancy::kOccupied) return;
    occupied.push_back(v);
    saturated.push_back(voxel.log_odds >= m.clampHigh() - 1e-4f);
  });
  integrator.integrate(m, f.sonar, Pose(), last);
  Outcome o;
  o.occupied_before = occupied.size();
  for (size_t i = 0; i < occupied.size(); ++i) {
    const map::OccupancyVoxel* voxel = m.layer().findVoxel(occupied[i]);
    const bool still = voxel != nullptr && m.classify(*voxel) == map::Occupancy::kOccupied;
    o.still_occupied += still;
    o.saturated_before += saturated[i];
    o.saturated_still_occupied += saturated[i] && still;
  }
  return o;
}

// The safe free-space settings, which are the defaults since issue 9: silence trusted up to the
// frame's farthest last return, an occupied voxel loses at most 4 per frame.
TensorIntegratorConfig safe() {
  TensorIntegratorConfig c;
  EXPECT_EQ(c.model.silent_beams, model::SilentBeams::kMaxLastReturn);
  EXPECT_EQ(c.max_free_log_odds_per_frame, 4.0);
  return c;
}

TEST(SafeFreeSpace, OneDropoutFrameLeavesTheSurfaceOccupied) {
  const TensorIntegratorConfig defaults = safe();
  // The wall behind the missed surface: every beam returns at bin 100, none at the wall's bin 60, so
  // first-return free space carves the wall's voxels (−4) and compensation adds −ΔP.
  PolarImage farther = noise(120, 48, 8.0, 7);
  for (int b = 0; b < 48; ++b) farther.at(100, b) += 150.0f;
  const struct {
    const char* name;
    PolarImage image;
  } frames[] = {{"all zero", PolarImage(120, 48)}, {"noise only", noise(120, 48, 8.0, 3)}, {"echo behind the wall", farther}};
  for (const auto& frame : frames) {
    const Outcome o = dropout(defaults, frame.image);
    EXPECT_GT(o.saturated_before, 500u) << frame.name;
    EXPECT_EQ(o.saturated_still_occupied, o.saturated_before) << frame.name;
    // A frame without returns carves nothing at all (silence is not evidence when nothing is detected).
    if (frame.image.countNonZero() == 0) {
      EXPECT_EQ(o.still_occupied, o.occupied_before) << frame.name;
    }
  }
  // The test can fail: without the per-frame limit, the echo behind the wall flips the wall's voxels
  // (clamp +4.6 − 4 − 0.3 = +0.3 < the occupancy threshold +0.51) ...
  TensorIntegratorConfig unlimited = defaults;
  unlimited.max_free_log_odds_per_frame = 0.0;  // no limit
  const Outcome flipped = dropout(unlimited, farther);
  EXPECT_LT(flipped.saturated_still_occupied, flipped.saturated_before / 2);
  // ... and with silence trusted to max_range, so does a frame with no return at all.
  unlimited.model.silent_beams = model::SilentBeams::kMaxRange;
  const Outcome silent = dropout(unlimited, PolarImage(120, 48));
  EXPECT_LT(silent.saturated_still_occupied, silent.saturated_before / 2);
}

TEST(SafeFreeSpace, OneDropoutLeavesAClampedVoxelOccupiedTwoFlipIt) {
  // The documented margin of the limit 4: 4.595 − 4 = 0.595 ≥ 0.51 > 4.595 − 2 · 4.
  const TensorIntegratorConfig defaults = safe();
  const map::OccupancyMap m(Fixture{}.mc);
  EXPECT_GE(m.clampHigh() - defaults.max_free_log_odds_per_frame, m.occupiedLogOdds());
  EXPECT_LT(m.clampHigh() - 2.0 * defaults.max_free_log_odds_per_frame, m.occupiedLogOdds());
}

TEST(SafeFreeSpace, SilentBeamsCarveUpToTheMedianLastReturn) {
  const SonarDescription sonar = SonarDescription::Uniform("s", 5, 20 * kDeg, 50, 1.0, 6.0, 10 * kDeg);
  PolarImage im(50, 5);
  im.at(10, 0) = 1.0f;
  im.at(30, 1) = 1.0f;
  im.at(12, 1) = 1.0f;  // beam 1's last return is row 30
  im.at(45, 3) = 1.0f;  // beams 2 and 4 are silent
  // Last returns: rows 10, 30, 45 → the median (of 3) is row 30.
  EXPECT_DOUBLE_EQ(model::silentBeamFreeRange(sonar, im, model::SilentBeams::kMedianLastReturn), sonar.binCentre(30));
  EXPECT_DOUBLE_EQ(model::silentBeamFreeRange(sonar, im, model::SilentBeams::kMaxLastReturn), sonar.binCentre(45));
  EXPECT_DOUBLE_EQ(model::silentBeamFreeRange(sonar, im, model::SilentBeams::kMaxRange), 6.0);
  EXPECT_DOUBLE_EQ(model::silentBeamFreeRange(sonar, PolarImage(50, 5), model::SilentBeams::kMaxLastReturn), 1.0);
  EXPECT_DOUBLE_EQ(model::silentBeamFreeRange(sonar, im, model::SilentBeams::kNone), 1.0);
  EXPECT_DOUBLE_EQ(model::silentBeamFreeRange(sonar, PolarImage(50, 5), model::SilentBeams::kMedianLastReturn), 1.0);
  // In the tensor: a silent beam is free (−4) well in front of row 30 and untouched well behind it.
  model::SensorModelConfig mc;
  mc.silent_beams = model::SilentBeams::kMedianLastReturn;  // an option (the default is max_last_return)
  mc.sigma_azimuth = 1e-3;  // returns do not leak into the silent beams
  const auto t = model::buildProbabilityTensor(sonar, im, mc);
  EXPECT_NEAR(t.at(0, 20, 2), -4.0, 1e-6);
  EXPECT_NEAR(t.at(0, 40, 2), 0.0, 1e-6);
  EXPECT_NEAR(t.at(0, 40, 4), 0.0, 1e-6);
  mc.silent_beams = model::SilentBeams::kMaxRange;
  EXPECT_NEAR(model::buildProbabilityTensor(sonar, im, mc).at(0, 40, 2), -4.0, 1e-6);
}

}  // namespace
}  // namespace sonarmap::integrate
