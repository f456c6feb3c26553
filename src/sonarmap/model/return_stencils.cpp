#include "sonarmap/model/return_stencils.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "sonarmap/model/probability_tensor.h"

namespace sonarmap::model {

bool ReturnStencils::applicable(const SensorModelConfig& config) {
  return config.mode == CarvingMode::kNoCarving && !config.intensity_weighted;
}

ReturnStencils::ReturnStencils(const SonarDescription& sonar, const SensorModelConfig& config)
    : sonar_(sonar), config_(config) {
  if (!applicable(config)) throw std::invalid_argument("ReturnStencils: needs no carving and one lambda");
  config.validate();
  const ModelSigmas sigma = resolveSigmas(config, sonar);
  QcdfCounter cdf;
  levels_ = config.elevation_levels;
  const std::vector<double> elevations = tensorLevelElevations(sonar, levels_);
  std::vector<double> h(static_cast<size_t>(levels_));
  for (int l = 0; l < levels_; ++l) h[static_cast<size_t>(l)] = windowFactor(elevations[static_cast<size_t>(l)] / sigma.elevation, cdf);
  // Rows with |di·Δr/σ_r| < 6 (the support of f; f is exactly 0 at the edge, so a row more or less
  // there adds 0).
  const double bin = sonar.binSize();
  radius_ = static_cast<int>(std::ceil(kWindowSupport * sigma.range / bin));
  const int rows = 2 * radius_ + 1;
  std::vector<double> f(static_cast<size_t>(rows));
  for (int di = -radius_; di <= radius_; ++di) {
    const double o = di * bin / sigma.range;
    f[static_cast<size_t>(di + radius_)] = std::abs(o) < kWindowSupport ? rangeFactor(config.mode, o, cdf) : 0.0;
  }
  windows_.resize(static_cast<size_t>(sonar.beams));
  std::vector<double> g;
  const double eps = config.probability_epsilon;
  for (int cb = 0; cb < sonar.beams; ++cb) {
    const double theta = sonar.bearings[static_cast<size_t>(cb)];
    // The beams strictly inside the azimuth support, as buildProbabilityTensor's window.
    int first = cb, last = cb;
    auto n_of = [&](int j) { return (sonar.bearings[static_cast<size_t>(j)] - theta) / sigma.azimuth; };
    while (first > 0 && n_of(first - 1) > -kWindowSupport) --first;
    while (last + 1 < sonar.beams && n_of(last + 1) < kWindowSupport) ++last;
    Window& w = windows_[static_cast<size_t>(cb)];
    w.first = first;
    w.count = last - first + 1;
    w.width = (w.count + 7) / 8 * 8;
    w.offset = values_.size();
    g.resize(static_cast<size_t>(w.count));
    for (int j = first; j <= last; ++j) g[static_cast<size_t>(j - first)] = windowFactor(n_of(j), cdf);
    values_.resize(values_.size() + static_cast<size_t>(distinctLevels()) * rows * w.width, 0.0f);
    float* out = values_.data() + w.offset;
    for (int l = 0; l < distinctLevels(); ++l)
      for (int r = 0; r < rows; ++r, out += w.width)
        for (int j = 0; j < w.count; ++j) {
          // Exactly buildProbabilityTensor's separable evaluation of the cell.
          const double p0 = probabilityFromFactors(config.mode, config.lambda, f[static_cast<size_t>(r)], g[static_cast<size_t>(j)], 1.0);
          const double p = serializedProbability(p0, h[static_cast<size_t>(l)]);
          out[j] = static_cast<float>(logit(std::clamp(p, eps, 1.0 - eps)));
        }
  }
  qcdf_ = cdf.evaluations;
  centre_peaked_ = true;
  for (const Window& w : windows_)
    for (int l = 0; l < distinctLevels(); ++l) {
      const float* level = values_.data() + w.offset + static_cast<size_t>(l) * rows * w.width;
      for (int j = 0; j < w.count; ++j)
        for (int r = 0; r + 1 < rows; ++r) {
          const float a = level[static_cast<size_t>(r) * w.width + j], b = level[static_cast<size_t>(r + 1) * w.width + j];
          if (r < radius_ ? !(a <= b) : !(a >= b)) centre_peaked_ = false;
        }
    }
}

bool ReturnStencils::matches(const SonarDescription& sonar, const SensorModelConfig& config) const {
  const SensorModelConfig& c = config_;
  return sonar.beams == sonar_.beams && sonar.range_bins == sonar_.range_bins && sonar.range_min == sonar_.range_min &&
         sonar.range_max == sonar_.range_max && sonar.bearings == sonar_.bearings &&
         sonar.elevation_aperture == sonar_.elevation_aperture && config.mode == c.mode && config.lambda == c.lambda &&
         config.sigma_range == c.sigma_range && config.sigma_azimuth == c.sigma_azimuth &&
         config.sigma_elevation == c.sigma_elevation && config.elevation_levels == c.elevation_levels &&
         config.combination == c.combination && config.probability_epsilon == c.probability_epsilon &&
         config.intensity_weighted == c.intensity_weighted;
}

}  // namespace sonarmap::model
