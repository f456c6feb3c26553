#pragma once
// The probability tensor of source A (§6.2, Algorithm 1 lines 5–9): for one preprocessed image, the
// combined log-odds evidence of all its returns over (elevation level × range bin × beam).
//
// Elevation levels are spaced uniformly over [−aperture/2, +aperture/2] (one level: just 0).
// Each non-zero pixel of the image is one return; only its finite support is evaluated.
#include <cstdint>
#include <vector>

#include "sonarmap/geometry/sonar.h"
#include "sonarmap/image/polar_image.h"
#include "sonarmap/model/sensor_model.h"

namespace sonarmap::model {

// Most cells (levels × range bins × beams) a tensor may have: 2^30 floats = 4 GiB. A max-size image
// (kMaxSonarPixels) fits at 11 levels; beyond this, fewer elevation levels or pooling are needed.
inline constexpr long long kMaxTensorCells = 1LL << 30;
// Throws std::invalid_argument naming model.elevation_levels when a tensor of this shape would be
// empty or larger than kMaxTensorCells — before anything is allocated.
void checkTensorShape(int levels, int range_bins, int beams);

class ProbabilityTensor {
 public:
  ProbabilityTensor() = default;
  ProbabilityTensor(int levels, int range_bins, int beams, std::vector<double> level_elevations);
  // The same shape over `storage`, resized to the cell count: cells it already had keep their (stale)
  // values, so the caller must write every cell.
  static ProbabilityTensor overStorage(int levels, int range_bins, int beams, std::vector<double> level_elevations,
                                       std::vector<float> storage);

  int levels() const { return levels_; }
  int rangeBins() const { return range_bins_; }
  int beams() const { return beams_; }
  const std::vector<double>& levelElevations() const { return level_elevations_; }

  float& at(int level, int bin, int beam) { return data_[index(level, bin, beam)]; }
  float at(int level, int bin, int beam) const { return data_[index(level, bin, beam)]; }
  std::vector<float>& data() { return data_; }
  const std::vector<float>& data() const { return data_; }

  // Fractional level index of an elevation (uniform spacing).
  double elevationToLevel(double elevation) const;
  // Trilinear interpolation at fractional (level, bin, beam); indices are clamped into the grid, so
  // the result is exact at the nodes and constant beyond the outermost node.
  float interpolate(double level, double bin, double beam) const;

 private:
  size_t index(int level, int bin, int beam) const {
    return (static_cast<size_t>(level) * static_cast<size_t>(range_bins_) + static_cast<size_t>(bin)) *
               static_cast<size_t>(beams_) + static_cast<size_t>(beam);
  }

  int levels_ = 0;
  int range_bins_ = 0;
  int beams_ = 0;
  std::vector<double> level_elevations_;
  double level_step_ = 0.0;
  std::vector<float> data_;
};

// How the tensor is computed. All three give the same tensor; they differ in Qcdf evaluations.
enum class TensorScheme {
  kSeparable,           // ours: f per range bin, g per beam, h per level (2 Qcdf each)
  kSerializedPerPixel,  // A §6.2: base matrix with 4 Qcdf per pixel, then 2 per elevation level
  kDirect,              // 6 Qcdf per tensor cell (the reference)
};

class ReturnStencils;

// What the stencil path knows of the tensor it built (TensorOptions::structure), so that a consumer
// can recognise uniform parts without reading the tensor (the voxel update's block planning). A node
// (bin i, beam j) that no return's stencil reaches holds the first-return free space F(i, j) in every
// level: exactly the background −first_return_free_log_odds for i < background_end[j], 0 for
// i ≥ zero_start[j], the taper between. A return at (rb, cb) reaches nodes with |i − rb| ≤ radius and
// |j − cb| ≤ beam_reach. Elevation attribution keeps it valid: it rescales only cells with positive
// evidence, which are reached ones.
struct TensorStructure {
  bool known = false;  // false: nothing is known (another build path); consumers read the tensor
  // Levels l and L − 1 − l hold bit-identical values (the stencil path stores the distinct levels and
  // copies the mirrored ones), so a maximum over the levels needs only levels 0 … (L + 1) / 2 − 1.
  // Elevation attribution re-weights each level by the map and ends it (the integrator clears it).
  bool mirrored_levels = false;
  int rows = 0, cols = 0, radius = 0, beam_reach = 0;
  std::vector<std::int32_t> returns_sat;  // (rows + 1) × (cols + 1): returns in rows [0, i) × beams [0, j)
  std::vector<int> background_end, zero_start;  // per beam, see above

  // Does any return's stencil reach a node in rows [r0, r1] × beams [b0, b1] (inclusive)?
  bool reached(int r0, int r1, int b0, int b1) const;
};

struct TensorOptions {
  TensorScheme scheme = TensorScheme::kSeparable;
  // false evaluates every return over the whole image (A's cost example counts it that way).
  bool restrict_to_support = true;
  // Precomputed per-beam log-odds footprints (return_stencils.h) for this sonar and model: with them
  // (kSeparable, restricted to the support, and stencils->matches()) the tensor is built without any
  // logarithm, in parallel over bands of range bins (TBB). The result equals the separable scheme's
  // up to float rounding and does not depend on the number of threads. Ignored when it does not apply.
  const ReturnStencils* stencils = nullptr;
  // The stencil path with the maximum combination: a run of consecutive returns of a beam is combined
  // as one stamp (the first return's rows before it, the centre row inside it, the last return's rows
  // after it) instead of one stencil per return. Exactly the same tensor when the stencils peak at
  // their centre row (ReturnStencils::centrePeaked, else ignored); false stamps every return (the
  // reference the tests compare the runs with).
  bool merge_runs = true;
  // Filled by the stencil path (left `known = false` by the others).
  TensorStructure* structure = nullptr;
  // A buffer the stencil path takes for the tensor's cells instead of allocating a zeroed one (its
  // contents do not matter: every cell is written). A caller that hands each frame's tensor storage
  // back (std::move(tensor.data())) avoids a fresh allocation and its page faults per frame.
  std::vector<float>* storage = nullptr;
};

struct TensorBuildStats {
  std::uint64_t qcdf_evaluations = 0;
  std::uint64_t returns = 0;
};

// Elevation of each tensor level for a sonar and a level count.
std::vector<double> tensorLevelElevations(const SonarDescription& sonar, int levels);

// The range up to which a beam of `image` (detected returns: non-zero = return; `sonar` describes it)
// that has no return counts as empty (SensorModelConfig::silent_beams): range_min (nothing) for
// kNone and for an image without any return, range_max for kMaxRange, else the median over the beams
// with a return of their last return's bin centre.
double silentBeamFreeRange(const SonarDescription& sonar, const PolarImage& image, SilentBeams mode);

// `sonar` must describe `image` (same beams and bins, i.e. after any downsampling).
// Throws std::invalid_argument on a size mismatch or a bad config.
ProbabilityTensor buildProbabilityTensor(const SonarDescription& sonar, const PolarImage& image,
                                         const SensorModelConfig& config, const TensorOptions& options = {},
                                         TensorBuildStats* stats = nullptr);

}  // namespace sonarmap::model
