#pragma once
// The inverse sensor model of source A (ch. 5): the probability that a voxel is occupied given one
// binary return, with quadratic B-spline uncertainty in range, azimuth and elevation (SPEC §4).
//
//   o = (‖x‖ − r_M)/σ_r,  n = (θ_x − θ_M)/σ_θ,  m = φ_x/σ_φ
//   f  = Qcdf(o+3) − Qcdf(o−3)              (no carving range factor, support |o| < 6)
//   fc = Qcdf(o) − ½·Qcdf(o−3) − ½           (carving range factor: −½ in front, 0 for o ≥ 6)
//   g  = Qcdf(n+3) − Qcdf(n−3),  h = Qcdf(m+3) − Qcdf(m−3)
//   no carving: P = ½(1 + λ f g h)          carving: P = ½ + λ fc g h
#include <string>

#include "sonarmap/geometry/sonar.h"
#include "sonarmap/map/log_odds.h"
#include "sonarmap/model/bspline.h"

namespace sonarmap::model {

enum class CarvingMode { kNoCarving, kCarving };
enum class TensorCombination { kLogOddsSum, kMax };
// How far a beam with no detected return is evidence of empty space (first-return free space and
// the integrator's up-to-last-return compensation). Silence is only evidence where a return would
// have been detected; beyond the ranges where this frame detects anything at all, it says little
// (weak targets, spreading and absorption, a dropout of the whole ping).
enum class SilentBeams {
  kNone,              // a silent beam carves nothing
  kMedianLastReturn,  // up to the median, over the beams with a return, of their last return
  kMaxLastReturn,     // up to the farthest last return of any beam: the frame's detection range (default)
  kMaxRange,          // up to range_max (before issue 9: a dropout carves the whole FOV)
};

std::string toString(CarvingMode mode);
std::string toString(TensorCombination combination);
std::string toString(SilentBeams silent);  // "none" | "median_last_return" | "max_last_return" | "max_range"
SilentBeams silentBeamsFromString(const std::string& s);
CarvingMode carvingModeFromString(const std::string& s);            // "no_carving" | "carving"
TensorCombination tensorCombinationFromString(const std::string& s);  // "log_odds_sum" | "max"

struct SensorModelConfig {
  CarvingMode mode = CarvingMode::kNoCarving;  // A §5.4: no carving keeps objects on the floor
  double lambda = 0.5;                        // probability scaling [A 5.26]; 0.5 bounds one return to ±1.1 log-odds
  // Uncertainties; a value ≤ 0 means "derive from the sonar" (see resolveSigmas).
  double sigma_range = 0.0;      // m; default: one range bin of the (preprocessed) image
  double sigma_azimuth = 0.0;    // rad; default: the mean beam spacing
  double sigma_elevation = 0.0;  // rad; default: aperture/6, so the ±3σ window spans the aperture
  int elevation_levels = 11;     // tensor layers over [−aperture/2, +aperture/2] (A's example: 11)
  // Overlapping returns in one tensor cell: the maximum (default; source B's per-frame rule, one
  // frame is one observation) or source A's log-odds sum (Fig. 5.4), which lets the many returns of
  // one extended echo add up to certainty in a single frame. The maximum halved the lakebed phantom
  // rate (docs/detection.md §7.2, rows A → F); both run on the stencil fast path, at the same speed.
  TensorCombination combination = TensorCombination::kMax;
  // P is kept inside [ε, 1 − ε] before taking log-odds: unscaled no-carving reaches P = 1.
  double probability_epsilon = 1e-6;
  // Intensity-weighted returns: λ_i = λ · min(1, I / I_ref) instead of λ for every return.
  bool intensity_weighted = false;
  double intensity_reference = 0.0;  // ≤ 0: full scale of the sonar's bit depth (2^bits − 1)
  // Free space in front of each beam's FIRST return (ours): no echo came back from any elevation at
  // those ranges, so the whole arc there is empty. Every tensor cell nearer than the first return
  // of its beam gets −first_return_free_log_odds (tapered to 0 over the 3σ_r before the return by
  // the carving range factor); a beam without returns is free up to silentBeamFreeRange (see
  // silent_beams), as if its first return were there. Unlike the carving
  // model it never carves in front of later returns, which is what erases objects on the floor.
  // 0 switches it off (source A's model exactly). Default 4, measured on the lakebed (30 frames,
  // docs/experiments.md): F1 0.689 → 0.732 (precision 0.590 → 0.656, recall 0.828 → 0.827); 8 and 16
  // add little, and 4 is enough to outweigh the +1.1 of one return.
  double first_return_free_log_odds = 4.0;
  // Beams without any return: how far their silence is free space (SilentBeams). The farthest last
  // return of the frame's other beams is a range at which this frame demonstrably detects; a frame
  // with no return at all carves nothing (dropout test in tests/free_space_test.cpp), and the loss
  // limit (TensorIntegratorConfig::max_free_log_odds_per_frame) keeps one partial dropout from
  // flipping an occupied voxel. Default since issue 9 (kMaxRange carves a whole dropout ping's field
  // of view free). The median of the last returns (the first candidate) left the water between two
  // bridge pylons unswept by the horizontal sonar's silent beams, so the vertical sonar's lateral
  // smear joined them into one segment: at 1 m, 20 frames, pylons found 4 → 6 of 6, phantom rate
  // 59.2 % → 53.2 %, lakebed (30 frames) unchanged at 6.4 % (docs/detection.md §7).
  SilentBeams silent_beams = SilentBeams::kMaxLastReturn;

  void validate() const;  // throws std::invalid_argument naming the field
};

struct ModelSigmas {
  double range = 0.0;      // m
  double azimuth = 0.0;    // rad
  double elevation = 0.0;  // rad
};

// Derives every σ the config leaves at ≤ 0 from the sonar (which must describe the image the model
// is applied to, i.e. after any downsampling).
ModelSigmas resolveSigmas(const SensorModelConfig& config, const SonarDescription& sonar);

// Folds pose uncertainty into the measurement σ (A §3.1.1): a position error of standard deviation
// σ_p (m) adds σ_p² to σ_r² and (σ_p / range)² to the angular variances; attitude errors (rad) add
// yaw to azimuth and pitch/roll to elevation. `range` is the distance the inflation is evaluated at.
ModelSigmas inflateForPoseUncertainty(const ModelSigmas& sigmas, double position_std, double yaw_std,
                                      double pitch_roll_std, double range);

// Standard deviations of a navigation solution (poses.csv's optional columns, docs/formats.md).
struct PoseUncertainty {
  double position = 0.0;    // m, of each position coordinate
  double yaw = 0.0;         // rad
  double pitch_roll = 0.0;  // rad, of pitch and of roll
  bool any() const { return position > 0.0 || yaw > 0.0 || pitch_roll > 0.0; }
};
inline ModelSigmas inflateForPoseUncertainty(const ModelSigmas& sigmas, const PoseUncertainty& u, double range) {
  return inflateForPoseUncertainty(sigmas, u.position, u.yaw, u.pitch_roll, range);
}

// Range factor f (no carving) or fc (carving) at normalized offset o.
template <class Cdf>
double rangeFactor(CarvingMode mode, double o, Cdf& cdf) {
  if (mode == CarvingMode::kNoCarving) return cdf(o + 3.0) - cdf(o - 3.0);
  return cdf(o) - 0.5 * cdf(o - 3.0) - 0.5;
}

// Azimuth / elevation window factor g or h at normalized offset n.
template <class Cdf>
double windowFactor(double n, Cdf& cdf) {
  return cdf(n + 3.0) - cdf(n - 3.0);
}

// P given the product of factors (λ already applied by the caller or passed here).
inline double probabilityFromFactors(CarvingMode mode, double lambda, double range_factor, double g, double h) {
  return mode == CarvingMode::kNoCarving ? 0.5 * (1.0 + lambda * range_factor * g * h)
                                         : 0.5 + lambda * range_factor * g * h;
}

// The direct formula for one return (A eq. 5.20/5.25 with 5.26/5.27): six Qcdf evaluations.
template <class Cdf>
double returnProbability(CarvingMode mode, double lambda, double o, double n, double m, Cdf& cdf) {
  const double f = rangeFactor(mode, o, cdf);
  const double g = windowFactor(n, cdf);
  const double h = windowFactor(m, cdf);
  return probabilityFromFactors(mode, lambda, f, g, h);
}

inline double returnProbability(CarvingMode mode, double lambda, double o, double n, double m) {
  auto cdf = [](double t) { return bsplineCdf(t); };
  return returnProbability(mode, lambda, o, n, m, cdf);
}

// A eq. 6.6: an elevation layer from the base plane P0 (the probability at zero elevation).
inline double serializedProbability(double base_probability, double h) {
  return base_probability * h + 0.5 * (1.0 - h);
}

// Normalized-offset limits of each factor's support: outside them the return changes nothing.
inline constexpr double kWindowSupport = 6.0;         // g, h, f are zero for |n| ≥ 6
inline constexpr double kCarvingBehindSupport = 6.0;  // fc is zero for o ≥ 6 and −½ for o ≤ −3

// Probability ↔ log-odds: the map's (sonarmap/map/log_odds.h), so the map needs nothing from here.
using map::logistic;
using map::logit;
using map::scaledThresholdLogOdds;

}  // namespace sonarmap::model
