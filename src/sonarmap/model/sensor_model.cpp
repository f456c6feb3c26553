#include "sonarmap/model/sensor_model.h"

#include <cmath>
#include <stdexcept>

namespace sonarmap::model {

std::string toString(CarvingMode mode) { return mode == CarvingMode::kCarving ? "carving" : "no_carving"; }
std::string toString(TensorCombination c) { return c == TensorCombination::kMax ? "max" : "log_odds_sum"; }

std::string toString(SilentBeams s) {
  switch (s) {
    case SilentBeams::kNone: return "none";
    case SilentBeams::kMedianLastReturn: return "median_last_return";
    case SilentBeams::kMaxLastReturn: return "max_last_return";
    case SilentBeams::kMaxRange: return "max_range";
  }
  return "median_last_return";
}

SilentBeams silentBeamsFromString(const std::string& s) {
  if (s == "none") return SilentBeams::kNone;
  if (s == "median_last_return") return SilentBeams::kMedianLastReturn;
  if (s == "max_last_return") return SilentBeams::kMaxLastReturn;
  if (s == "max_range") return SilentBeams::kMaxRange;
  throw std::invalid_argument("model.silent_beams: expected 'none', 'median_last_return', 'max_last_return' or 'max_range', got '" + s + "'");
}

CarvingMode carvingModeFromString(const std::string& s) {
  if (s == "no_carving") return CarvingMode::kNoCarving;
  if (s == "carving") return CarvingMode::kCarving;
  throw std::invalid_argument("model.mode: expected 'no_carving' or 'carving', got '" + s + "'");
}

TensorCombination tensorCombinationFromString(const std::string& s) {
  if (s == "log_odds_sum") return TensorCombination::kLogOddsSum;
  if (s == "max") return TensorCombination::kMax;
  throw std::invalid_argument("model.combination: expected 'log_odds_sum' or 'max', got '" + s + "'");
}

void SensorModelConfig::validate() const {
  auto bad = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument("model." + field + ": " + why);
  };
  if (!std::isfinite(lambda) || lambda < 0.0 || lambda > 1.0) bad("lambda", "must be in [0, 1]");
  if (!std::isfinite(sigma_range)) bad("sigma_range_m", "must be finite");
  if (!std::isfinite(sigma_azimuth)) bad("sigma_azimuth_deg", "must be finite");
  if (!std::isfinite(sigma_elevation)) bad("sigma_elevation_deg", "must be finite");
  if (elevation_levels < 1 || elevation_levels > 1001) bad("elevation_levels", "must be in [1, 1001]");
  if (!(probability_epsilon > 0.0 && probability_epsilon < 0.5)) bad("probability_epsilon", "must be in (0, 0.5)");
  if (!std::isfinite(intensity_reference)) bad("intensity_reference", "must be finite");
  if (!std::isfinite(first_return_free_log_odds) || first_return_free_log_odds < 0.0)
    bad("first_return_free_log_odds", "must be a non-negative number");
}

ModelSigmas resolveSigmas(const SensorModelConfig& config, const SonarDescription& sonar) {
  ModelSigmas s;
  s.range = config.sigma_range > 0.0 ? config.sigma_range : sonar.binSize();
  s.azimuth = config.sigma_azimuth > 0.0 ? config.sigma_azimuth : sonar.meanBeamSpacing();
  s.elevation = config.sigma_elevation > 0.0 ? config.sigma_elevation : sonar.elevation_aperture / 6.0;
  return s;
}

ModelSigmas inflateForPoseUncertainty(const ModelSigmas& sigmas, double position_std, double yaw_std,
                                      double pitch_roll_std, double range) {
  if (!(range > 0.0)) throw std::invalid_argument("inflateForPoseUncertainty: range must be positive");
  const double angular_from_position = position_std / range;
  ModelSigmas out;
  out.range = std::sqrt(sigmas.range * sigmas.range + position_std * position_std);
  out.azimuth = std::sqrt(sigmas.azimuth * sigmas.azimuth + yaw_std * yaw_std +
                          angular_from_position * angular_from_position);
  out.elevation = std::sqrt(sigmas.elevation * sigmas.elevation + pitch_roll_std * pitch_roll_std +
                            angular_from_position * angular_from_position);
  return out;
}

}  // namespace sonarmap::model
