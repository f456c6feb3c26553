#include "sonarmap/io/colormap.h"

#include <algorithm>
#include <cmath>

namespace sonarmap::io {

std::array<std::uint8_t, 3> divergingColour(double value, double limit) {
  const double t = limit > 0.0 ? std::clamp(value / limit, -1.0, 1.0) : 0.0;
  const auto c = [](double x) { return static_cast<std::uint8_t>(std::lround(std::clamp(x, 0.0, 1.0) * 255.0)); };
  if (t >= 0.0) return {c(1.0), c(1.0 - 0.85 * t), c(1.0 - 0.9 * t)};  // white → red
  const double s = -t;
  return {c(1.0 - 0.9 * s), c(1.0 - 0.6 * s), c(1.0)};  // white → blue
}

double tensorColourLimit(const model::ProbabilityTensor& tensor) {
  float limit = 0.0f;
  for (float v : tensor.data()) limit = std::max(limit, std::abs(v));
  return limit;
}

std::vector<std::uint8_t> tensorLevelRgb(const model::ProbabilityTensor& tensor, int level, double limit) {
  const auto bins = static_cast<std::size_t>(tensor.rangeBins());
  const auto beams = static_cast<std::size_t>(tensor.beams());
  std::vector<std::uint8_t> rgb(bins * beams * 3);
  for (std::size_t i = 0; i < bins; ++i)
    for (std::size_t j = 0; j < beams; ++j) {
      const auto colour = divergingColour(tensor.at(level, static_cast<int>(i), static_cast<int>(j)), limit);
      std::copy(colour.begin(), colour.end(), rgb.begin() + static_cast<std::ptrdiff_t>(((bins - 1 - i) * beams + j) * 3));
    }
  return rgb;
}

}  // namespace sonarmap::io
