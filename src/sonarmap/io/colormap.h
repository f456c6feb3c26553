#pragma once
// Colour maps for inspection images (the CLI's PNGs and report.html).
#include <array>
#include <cstdint>
#include <vector>

#include "sonarmap/model/probability_tensor.h"

namespace sonarmap::io {

// Diverging map for log-odds: blue (−limit, free) → white (0) → red (+limit, occupied).
std::array<std::uint8_t, 3> divergingColour(double value, double limit);

// The largest |value| in the tensor: one symmetric colour limit, so all its levels compare.
double tensorColourLimit(const model::ProbabilityTensor& tensor);
// One elevation level as rangeBins × beams × 3 RGB bytes (divergingColour within ±limit), nearest
// range bin in the bottom row, as sonar displays show it.
std::vector<std::uint8_t> tensorLevelRgb(const model::ProbabilityTensor& tensor, int level, double limit);

}  // namespace sonarmap::io
