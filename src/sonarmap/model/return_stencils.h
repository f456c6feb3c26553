#pragma once
// The log-odds footprint of one return, precomputed per beam so that building a frame's probability
// tensor needs no logarithm at all (docs/performance.md, "tensor").
//
// Without carving and with one λ for every return (not intensity-weighted), the
// contribution of a return at (bin rb, beam cb) to tensor cell (l, rb + di, j) is
//     logit(P(f(di·Δr/σ_r), g((θ_j − θ_cb)/σ_θ), h_l))
// (range bins are uniform, so f depends on the bin offset di only; the bearing table may be non-uniform,
// so g depends on the beam). Every return of beam cb therefore adds the same stencil; a stencil has
// (2W+1) rows × the beam's azimuth window × levels, W = the range support in bins. The stencils depend
// only on the sonar and the model, not on the image: a TensorIntegrator computes them once and keeps them.
// Both combinations apply: the log-odds sum adds the stencils, the maximum takes the cell-wise maximum
// (without carving every contribution is ≥ 0, so a maximum started at 0 is the reference's maximum
// started at −∞ with untouched cells set to 0).
#include <cstdint>
#include <vector>

#include "sonarmap/geometry/sonar.h"
#include "sonarmap/model/sensor_model.h"

namespace sonarmap::model {

class ReturnStencils {
 public:
  // Whether the stencils apply: no carving, not intensity-weighted (either combination).
  static bool applicable(const SensorModelConfig& config);
  // `sonar` describes the image (after pooling). Throws std::invalid_argument if not applicable.
  ReturnStencils(const SonarDescription& sonar, const SensorModelConfig& config);

  // Built for exactly this sonar geometry and model?
  bool matches(const SonarDescription& sonar, const SensorModelConfig& config) const;

  int rowRadius() const { return radius_; }  // W: rows rb − W … rb + W
  int levels() const { return levels_; }
  // h is even in the elevation and the levels are symmetric about 0, so level l and level
  // levels − 1 − l have the same stencil (and, with the level-independent first-return free space,
  // the same tensor plane): only levels 0 … distinctLevels() − 1 are stored.
  int distinctLevels() const { return (levels_ + 1) / 2; }
  struct Column {
    int first = 0;  // first beam of the azimuth window
    int count = 0;  // beams in the window (0: the return adds nothing)
    int width = 0;  // stored row length: count rounded up to a multiple of 8, zero-padded (whole SIMD rows)
    const float* values = nullptr;  // [(l · (2W+1) + di + W) · width + (j − first)], l < distinctLevels()
  };
  Column column(int beam) const {
    const Window& w = windows_[static_cast<size_t>(beam)];
    return {w.first, w.count, w.width, values_.data() + w.offset};
  }
  std::uint64_t qcdfEvaluations() const { return qcdf_; }
  // Whether every stencil column (a beam j of a level) is non-decreasing in its rows −W … 0 and
  // non-increasing in 0 … W, as stored (checked on the floats, not assumed from the model). Then
  // the maximum of one column over a run of consecutive returns rb0 … rb1 of a beam is, at row i,
  // exactly the stencil's row i − rb0 before the run, row 0 inside it and row i − rb1 after it: the
  // nearest return of the run wins on each side. The maximum combination uses this to stamp a run
  // once instead of once per return (probability_tensor.cpp, buildWithStencils).
  bool centrePeaked() const { return centre_peaked_; }

 private:
  struct Window {
    int first = 0, count = 0, width = 0;
    size_t offset = 0;
  };
  SonarDescription sonar_;
  SensorModelConfig config_;
  int radius_ = 0, levels_ = 0;
  std::vector<Window> windows_;
  std::vector<float> values_;
  std::uint64_t qcdf_ = 0;
  bool centre_peaked_ = false;
};

}  // namespace sonarmap::model
