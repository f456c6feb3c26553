#include "model_options.h"

#include <numbers>

namespace sonarmap::cli {

void ModelOptions::addTo(CLI::App& app) {
  app.add_option("--mode", mode, "Inverse sensor model: no_carving (A's choice) or carving")
      ->default_val(mode)
      ->check(CLI::IsMember({"no_carving", "carving"}));
  app.add_option("--lambda", model.lambda, "Probability scaling λ in [0, 1]")->default_val(model.lambda);
  app.add_option("--sigma-range", model.sigma_range, "σ_r in metres (0 = one range bin)");
  app.add_option("--sigma-azimuth-deg", sigma_azimuth_deg, "σ_θ in degrees (0 = mean beam spacing)");
  app.add_option("--sigma-elevation-deg", sigma_elevation_deg, "σ_φ in degrees (0 = aperture / 6)");
  app.add_option("--levels", model.elevation_levels, "Elevation levels of the tensor")->default_val(model.elevation_levels);
  app.add_option("--combination", combination, "Overlapping returns: max (one frame is one observation) or log_odds_sum (source A)")
      ->default_val(combination)
      ->check(CLI::IsMember({"log_odds_sum", "max"}));
  app.add_option("--first-return-free", model.first_return_free_log_odds,
                 "Log-odds subtracted in front of each beam's first return (ours; 0 = source A's model)")
      ->default_val(model.first_return_free_log_odds);
  app.add_flag("--intensity-weighted", model.intensity_weighted, "Scale λ by intensity / full scale per return");
  app.add_option("--detector", detector, "Return detection: noise_floor (thresholds from the frame's noise) or floor (raw units)")
      ->default_val(detector)
      ->check(CLI::IsMember({"noise_floor", "floor"}));
  app.add_option("--threshold-sigmas", preprocess.detection.threshold_sigmas, "noise_floor: threshold in noise sigmas")
      ->default_val(preprocess.detection.threshold_sigmas);
  app.add_option("--floor", preprocess.detection.floor_threshold, "floor: flooring threshold in raw units (intensities below are not returns)")
      ->default_val(preprocess.detection.floor_threshold);
  app.add_option("--downsample", preprocess.downsample, "Pooling factor k (k × k blocks)")->default_val(preprocess.downsample);
  app.add_option("--pooling", pooling, "Pooling: average, percentile or max")
      ->default_val(pooling)
      ->check(CLI::IsMember({"percentile", "average", "max"}));
  app.add_option("--percentile", preprocess.percentile, "Percentile for percentile pooling")->default_val(80.0);
}

void ModelOptions::resolve() {
  constexpr double kDeg = std::numbers::pi / 180.0;
  model.mode = model::carvingModeFromString(mode);
  model.combination = model::tensorCombinationFromString(combination);
  model.sigma_azimuth = sigma_azimuth_deg * kDeg;
  model.sigma_elevation = sigma_elevation_deg * kDeg;
  preprocess.pooling = poolingModeFromString(pooling);
  preprocess.detection.detector = detectorKindFromString(detector);
  model.validate();
  preprocess.validate();
}

}  // namespace sonarmap::cli
