#pragma once
// Occupancy probability ↔ log-odds, the map's own representation (SPEC §2). The map owns these, so
// that it needs nothing from the sensor model; the model uses them for its tensors (model::logit
// etc. are these functions).
#include <cmath>

namespace sonarmap::map {

// log(p / (1 − p)); p in (0, 1).
inline double logit(double p) { return std::log(p / (1.0 - p)); }
// The inverse: 1 − 1 / (1 + e^l) (= 1 / (1 + e^−l)).
inline double logistic(double l) { return 1.0 - 1.0 / (1.0 + std::exp(l)); }
// Occupancy threshold in log-odds for an occupancy-space τ under scaling λ [A 6.8, SPEC §2].
inline double scaledThresholdLogOdds(double tau, double lambda) { return logit(0.5 + lambda * (tau - 0.5)); }

}  // namespace sonarmap::map
