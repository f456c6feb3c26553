#pragma once
// Synthetic sonar noise for the detection tests: speckle of a fully developed scene, whose
// amplitude is Rayleigh distributed (the closed forms the tests check thresholds against).
#include <cmath>
#include <random>

#include "sonarmap/image/polar_image.h"

namespace sonarmap::test {

// rows × cols of Rayleigh(σ) amplitudes (inverse-CDF sampling), reproducible from `seed`.
inline PolarImage rayleighNoise(int rows, int cols, double sigma, unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  PolarImage im(rows, cols);
  for (float& v : im.data()) v = static_cast<float>(sigma * std::sqrt(-2.0 * std::log(1.0 - u(rng))));
  return im;
}

}  // namespace sonarmap::test
