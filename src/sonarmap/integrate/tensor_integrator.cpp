#include "sonarmap/integrate/tensor_integrator.h"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <tuple>
#include <unordered_set>
#include <vector>

#include "sonarmap/integrate/tensor_integrator_lanes.h"
#include "sonarmap/model/probability_tensor.h"
#include "sonarmap/parallel/parallel_for.h"

namespace sonarmap::integrate {

std::string toString(FreeSpaceMode mode) {
  switch (mode) {
    case FreeSpaceMode::kNone: return "none";
    case FreeSpaceMode::kWholeFieldOfView: return "whole_fov";
    case FreeSpaceMode::kUpToLastReturn: return "up_to_last_return";
  }
  return "?";
}

FreeSpaceMode freeSpaceModeFromString(const std::string& s) {
  if (s == "none") return FreeSpaceMode::kNone;
  if (s == "whole_fov") return FreeSpaceMode::kWholeFieldOfView;
  if (s == "up_to_last_return") return FreeSpaceMode::kUpToLastReturn;
  throw std::invalid_argument("integrator.free_space: unknown mode '" + s +
                              "' (expected none, whole_fov or up_to_last_return)");
}

void TensorIntegratorConfig::validate() const {
  model.validate();
  preprocess.validate();
  elevation_attribution.validate();
  if (!std::isfinite(free_space_log_odds) || free_space_log_odds < 0.0)
    throw std::invalid_argument("integrator.free_space_log_odds: must be finite and >= 0, got " +
                                std::to_string(free_space_log_odds));
  if (!std::isfinite(max_free_log_odds_per_frame) || max_free_log_odds_per_frame < 0.0)
    throw std::invalid_argument("integrator.max_free_log_odds_per_frame: must be finite and >= 0 (0 = no limit), got " +
                                std::to_string(max_free_log_odds_per_frame));
}

namespace {

using Clock = std::chrono::steady_clock;
double seconds(Clock::time_point a, Clock::time_point b) { return std::chrono::duration<double>(b - a).count(); }

// Everything one frame needs, shared by the fast and the reference integrator so that both evaluate
// the same tensor and the same free-space limits.
using FramePrep = PreparedFrame;

// `stencils`: the TensorIntegrator's cached return stencils for this sonar, or a function of the
// pooled sonar returning nullptr (the reference: the plain separable evaluation).
// `storage`: tensor storage to reuse (TensorOptions::storage), or null.
template <class StencilsFor>
PreparedFrame prepareImage(const TensorIntegratorConfig& config, const SonarDescription& sonar, const PolarImage& raw,
                           StencilsFor&& stencils_for, std::vector<float>* storage = nullptr) {
  config.validate();
  sonar.validate();
  if (raw.rows() != sonar.range_bins || raw.cols() != sonar.beams)
    throw std::invalid_argument("integrator: raw image is " + std::to_string(raw.rows()) + " × " +
                                std::to_string(raw.cols()) + " (range bins × beams) but sonar '" + sonar.id +
                                "' has " + std::to_string(sonar.range_bins) + " × " + std::to_string(sonar.beams));
  const auto t0 = Clock::now();
  const PolarImage image = preprocessImage(raw, config.preprocess);
  const auto t1 = Clock::now();
  FramePrep prep;
  prep.ds = sonar.downsampled(config.preprocess.downsample);
  model::TensorBuildStats tstats;
  const std::shared_ptr<const model::ReturnStencils> stencils = stencils_for(prep.ds);
  model::TensorOptions options;
  options.stencils = stencils.get();
  options.structure = &prep.structure;
  options.storage = storage;
  prep.tensor = model::buildProbabilityTensor(prep.ds, image, config.model, options, &tstats);
  prep.returns = tstats.returns;
  if (config.free_space == FreeSpaceMode::kUpToLastReturn) {
    prep.last_return.assign(static_cast<size_t>(prep.ds.beams), model::silentBeamFreeRange(prep.ds, image, config.model.silent_beams));
    for (int b = 0; b < image.cols(); ++b)
      for (int row = image.rows() - 1; row >= 0; --row)
        if (image.at(row, b) != 0.0f) {
          prep.last_return[static_cast<size_t>(b)] = prep.ds.binCentre(row);
          break;
        }
  }
  const auto t2 = Clock::now();
  prep.preprocess_s = seconds(t0, t1);
  prep.tensor_s = seconds(t1, t2);
  return prep;
}

// The map-dependent part of the preparation (elevation attribution reads the map before the update).
void attachToMap(const TensorIntegratorConfig& config, FramePrep& prep, const map::OccupancyMap& map,
                 const Pose& world_from_sonar, FrameStats& stats) {
  const auto t0 = Clock::now();
  attributeElevationToMap(prep.tensor, prep.ds, map, world_from_sonar, config.elevation_attribution,
                          prep.structure.known && prep.structure.mirrored_levels);
  if (config.elevation_attribution.enabled) prep.structure.mirrored_levels = false;  // re-weighted per level
  stats.preprocess_s += prep.preprocess_s;
  stats.tensor_s += prep.tensor_s + seconds(t0, Clock::now());
  stats.returns += prep.returns;
}

template <class StencilsFor>
FramePrep prepareFrame(const TensorIntegratorConfig& config, const SonarDescription& sonar, const PolarImage& raw,
                       const map::OccupancyMap& map, const Pose& world_from_sonar, FrameStats& stats,
                       StencilsFor&& stencils_for) {
  FramePrep prep = prepareImage(config, sonar, raw, stencils_for);
  attachToMap(config, prep, map, world_from_sonar, stats);
  return prep;
}

// TensorIntegratorConfig::max_free_log_odds_per_frame: an occupied voxel loses at most −min_delta.
inline float limitLoss(const map::OccupancyVoxel& voxel, float delta, float occupied, float min_delta) {
  return voxel.log_odds >= occupied && delta < min_delta ? min_delta : delta;
}

// Free-space limit at a fractional beam index (linear between beams, clamped to the outer beams).
double lastReturnAt(const std::vector<double>& last, double beam) {
  const int n = static_cast<int>(last.size());
  if (n == 1) return last[0];
  const double c = std::clamp(beam, 0.0, static_cast<double>(n - 1));
  const int lo = std::min(static_cast<int>(c), n - 2);
  const double t = c - lo;
  return last[static_cast<size_t>(lo)] + (last[static_cast<size_t>(lo + 1)] - last[static_cast<size_t>(lo)]) * t;
}

double freeSpaceDelta(const TensorIntegratorConfig& config, const FramePrep& prep, double range, double beam) {
  switch (config.free_space) {
    case FreeSpaceMode::kNone: return 0.0;
    case FreeSpaceMode::kWholeFieldOfView: return -config.free_space_log_odds;
    case FreeSpaceMode::kUpToLastReturn:
      return range < lastReturnAt(prep.last_return, beam) ? -config.free_space_log_odds : 0.0;
  }
  return 0.0;
}

// ---------------------------------------------------------------------------------------------------
// Fast path
// ---------------------------------------------------------------------------------------------------

// atan for the small angle between a voxel and its bracketing beam (|u| < 0.05: error < 1.2e-10 rad).
inline double smallAtan(double u) {
  if (std::abs(u) >= 0.05) return std::atan(u);
  const double u2 = u * u;
  return u * (1.0 + u2 * (-1.0 / 3.0 + u2 * (1.0 / 5.0 + u2 * (-1.0 / 7.0))));
}

// Azimuth membership without atan2: (x, y) against the unit directions of the FOV's azimuth limits.
struct AzimuthTest {
  double min_c = 1, min_s = 0, max_c = 1, max_s = 0;
  bool wide = false;  // span > π: test the complement instead

  AzimuthTest(double az_min, double az_max)
      : min_c(std::cos(az_min)), min_s(std::sin(az_min)), max_c(std::cos(az_max)), max_s(std::sin(az_max)),
        wide(az_max - az_min > std::numbers::pi) {}
  bool contains(double x, double y) const {
    const double above_min = min_c * y - min_s * x;  // sin(θ − θ_min)·ρ
    const double below_max = max_s * x - max_c * y;  // sin(θ_max − θ)·ρ
    if (!wide) return above_min >= 0.0 && below_max >= 0.0;
    return !(above_min < 0.0 && below_max < 0.0);
  }
};

// Azimuth → fractional beam of the tensor's sonar without atan2 for sonars inside ±80°: brackets the
// azimuth through tan θ = y/x in a uniform lookup table, then the exact fraction
// lo + (θ − b_lo)/(b_lo+1 − b_lo) with θ − b_lo = atan((t − t_lo)/(1 + t·t_lo)), a small angle.
// This is SonarDescription::azimuthToBeam (same extrapolation beyond the outer beams) to ~1e-10 rad.
class BeamLookup {
 public:
  explicit BeamLookup(const SonarDescription& ds, double az_min, double az_max) : ds_(ds) {
    n_ = ds.beams;
    constexpr double kLimit = 80.0 * std::numbers::pi / 180.0;
    fast_ = n_ >= 2 && az_min > -kLimit && az_max < kLimit && ds.bearings.front() > -kLimit &&
            ds.bearings.back() < kLimit;
    if (!fast_) return;
    tan_.resize(static_cast<size_t>(n_));
    inv_spacing_.resize(static_cast<size_t>(n_ - 1));
    for (int j = 0; j < n_; ++j) tan_[static_cast<size_t>(j)] = std::tan(ds.bearings[static_cast<size_t>(j)]);
    for (int j = 0; j + 1 < n_; ++j)
      inv_spacing_[static_cast<size_t>(j)] = 1.0 / (ds.bearings[static_cast<size_t>(j + 1)] - ds.bearings[static_cast<size_t>(j)]);
    t0_ = std::tan(std::min(az_min, ds.bearings.front()));
    const double t1 = std::tan(std::max(az_max, ds.bearings.back()));
    // At least 8 cells per beam, and cells narrower than half the smallest tan-spacing of two bearings,
    // so that a cell holds at most one bracket boundary (detail::laneValues takes one step only).
    double min_dtan = std::numeric_limits<double>::infinity();
    for (int j = 0; j + 1 < n_; ++j) min_dtan = std::min(min_dtan, tan_[static_cast<size_t>(j + 1)] - tan_[static_cast<size_t>(j)]);
    constexpr double kMaxCells = 1 << 22;
    const double wanted = std::ceil(2.0 * (t1 - t0_) / min_dtan);
    vector_ready_ = min_dtan > 0.0 && wanted <= kMaxCells;
    const int cells = std::max(8 * n_, vector_ready_ ? static_cast<int>(wanted) : 0);
    inv_dt_ = cells / (t1 - t0_);
    lut_.resize(static_cast<size_t>(cells) + 1);
    int lo = 0;
    for (int k = 0; k <= cells; ++k) {
      const double t = t0_ + k / inv_dt_;
      while (lo < n_ - 2 && t >= tan_[static_cast<size_t>(lo + 1)]) ++lo;
      lut_[static_cast<size_t>(k)] = lo;
    }
    tan_next_.assign(static_cast<size_t>(n_), std::numeric_limits<double>::infinity());
    tan_floor_ = tan_;
    tan_floor_[0] = -std::numeric_limits<double>::infinity();
    for (int j = 0; j < n_ - 2; ++j) tan_next_[static_cast<size_t>(j)] = tan_[static_cast<size_t>(j + 1)];
  }

  // The tables for detail::laneValues; false when they do not apply (not fast, or bearings too
  // irregular for a table of bounded size).
  bool vectorReady() const { return fast_ && vector_ready_; }
  void describe(detail::LaneTensor& v) const {
    v.lut = lut_.data();
    v.lut_max = static_cast<int>(lut_.size()) - 1;
    v.t0 = t0_;
    v.inv_dt = inv_dt_;
    v.tan = tan_.data();
    v.tan_next = tan_next_.data();
    v.tan_floor = tan_floor_.data();
    v.inv_spacing = inv_spacing_.data();
  }

  // (x, y): sensor-frame point with x > 0 when fast (guaranteed inside a FOV within ±80°).
  double beam(double x, double y) const {
    if (!fast_ || !(x > 0.0)) return ds_.azimuthToBeam(std::atan2(y, x));
    return beamFromTan(y / x);
  }
  // True when beamFromTan applies to every point with x > 0.
  bool fast() const { return fast_; }
  // The fast path of beam(x, y), given t = y / x (x > 0).
  double beamFromTan(double t) const {
    const double kf = (t - t0_) * inv_dt_;
    int k = kf <= 0.0 ? 0 : static_cast<int>(kf);
    if (k >= static_cast<int>(lut_.size())) k = static_cast<int>(lut_.size()) - 1;
    int lo = lut_[static_cast<size_t>(k)];
    while (lo < n_ - 2 && t >= tan_[static_cast<size_t>(lo + 1)]) ++lo;
    while (lo > 0 && t < tan_[static_cast<size_t>(lo)]) --lo;  // rounding at the cell start
    const double tl = tan_[static_cast<size_t>(lo)];
    const double dtheta = smallAtan((t - tl) / (1.0 + t * tl));
    return lo + dtheta * inv_spacing_[static_cast<size_t>(lo)];
  }

 private:
  const SonarDescription& ds_;
  int n_ = 0;
  bool fast_ = false, vector_ready_ = false;
  std::vector<double> tan_, inv_spacing_, tan_next_, tan_floor_;
  std::vector<int> lut_;
  double t0_ = 0, inv_dt_ = 1;
};

using detail::kLanes;
using detail::LaneGeometry;
using detail::LaneParams;

// Grid split with the semantics of ProbabilityTensor::interpolate: clamp into the grid, lower node and
// fraction (the last cell is used at the far edge).
struct Split {
  int i0;
  double t;
};
inline Split split(double x, int n) {
  const double c = std::clamp(x, 0.0, static_cast<double>(n - 1));
  const int i0 = std::min(static_cast<int>(c), std::max(n - 2, 0));
  return {i0, n > 1 ? c - i0 : 0.0};
}

// The tensor for the hot loop: inlined trilinear interpolation, the value of a (bin, beam) cell whose
// four corner nodes hold one value in every level (there the interpolated value is exactly that value,
// and neither the elevation nor the eight taps are needed; NaN for the other cells), and whether a
// range of cells is uniformly zero or uniformly `background`, so that a whole block can be recognised
// as lying in a part of the tensor that is constant. `background` is the first-return free space
// (−first_return_free_log_odds), the value of every cell well in front of a beam's first return; 0
// when that is off.
// With the tensor's structure (model::TensorStructure, from the stencil path) this needs no pass over
// the tensor: a node no stencil reaches holds its beam's free space in every level. Otherwise it reads
// the whole tensor once: per-node uniformity over the levels, then summed-area tables of the cells
// that are not zero and not background. The answers of the two agree wherever the structure says a
// cell is uniform; where it cannot tell (a reached node that happens to be uniform), the cell is
// treated as varying, which costs an interpolation and changes no value.
class TensorSampler {
 public:
  TensorSampler(const model::ProbabilityTensor& t, float background, const model::TensorStructure* structure)
      : data_(t.data().data()), levels_(t.levels()), bins_(t.rangeBins()), beams_(t.beams()), background_(background) {
    level_stride_ = static_cast<size_t>(bins_) * static_cast<size_t>(beams_);
    if (structure && structure->known && structure->rows == bins_ && structure->cols == beams_) {
      structure_ = structure;
      return;
    }
    constexpr float kVarying = std::numeric_limits<float>::quiet_NaN();
    std::vector<float> node(data_, data_ + level_stride_);  // the node's value if equal in every level
    for (int l = 1; l < levels_; ++l)
      for (size_t i = 0; i < level_stride_; ++i)
        if (!(data_[static_cast<size_t>(l) * level_stride_ + i] == node[i])) node[i] = kVarying;
    cell_.assign(level_stride_, kVarying);
    const size_t sat_size = static_cast<size_t>(bins_ + 1) * static_cast<size_t>(beams_ + 1);
    sat_.assign(sat_size, 0);
    sat_background_.assign(sat_size, 0);
    for (int r = 0; r < bins_; ++r)
      for (int b = 0; b < beams_; ++b) {
        const int r1 = std::min(r + 1, bins_ - 1), b1 = std::min(b + 1, beams_ - 1);
        const float v = node[idx(r, b)];
        const bool uniform = v == node[idx(r1, b)] && v == node[idx(r, b1)] && v == node[idx(r1, b1)];  // false for NaN
        if (uniform) cell_[idx(r, b)] = v;
        const int non_zero = !(uniform && v == 0.0f), non_background = !(uniform && v == background_);
        sat_[satIdx(r + 1, b + 1)] = non_zero + sat_[satIdx(r, b + 1)] + sat_[satIdx(r + 1, b)] - sat_[satIdx(r, b)];
        sat_background_[satIdx(r + 1, b + 1)] = non_background + sat_background_[satIdx(r, b + 1)] +
                                                 sat_background_[satIdx(r + 1, b)] - sat_background_[satIdx(r, b)];
      }
  }
  int bins() const { return bins_; }
  int beams() const { return beams_; }
  int levels() const { return levels_; }
  float background() const { return background_; }
  // The cell's one value, or NaN if it varies.
  float cellValue(int r0, int b0) const {
    if (!structure_) return cell_[idx(r0, b0)];
    const int r1 = std::min(r0 + 1, bins_ - 1), b1 = std::min(b0 + 1, beams_ - 1);
    if (structure_->reached(r0, r1, b0, b1)) return std::numeric_limits<float>::quiet_NaN();
    const float v = data_[idx(r0, b0)];  // level 0: an unreached node is the same in every level
    const bool uniform = v == data_[idx(r1, b0)] && v == data_[idx(r0, b1)] && v == data_[idx(r1, b1)];
    return uniform ? v : std::numeric_limits<float>::quiet_NaN();
  }
  // detail::LaneTensor::cell_code for every cell: what cellValue says, as kCellZero / kCellBackground
  // where its value is 0 / the background and kCellVarying elsewhere (`out`: resized to the cells + 3).
  void cellCodes(std::vector<std::uint8_t>& out) const {
    const size_t cells = level_stride_;
    out.resize(cells + 3);
    if (structure_) {
      detail::uniformCellCodes(data_, bins_, beams_, structure_->returns_sat.data(), structure_->radius,
                               structure_->beam_reach, background_, out.data());
      return;
    }
    for (size_t i = 0; i < cells; ++i) {
      const float v = cell_[i];
      out[i] = v == 0.0f ? detail::kCellZero : (v == background_ ? detail::kCellBackground : detail::kCellVarying);
    }
    out[cells] = out[cells + 1] = out[cells + 2] = 0;
  }
  // Any cell with lower corner in [r_lo, r_hi] × [b_lo, b_hi] (inclusive, clamped) that is not
  // uniformly zero / not uniformly the background?
  bool anyNonZero(int r_lo, int r_hi, int b_lo, int b_hi) const {
    if (!structure_) return any(sat_, r_lo, r_hi, b_lo, b_hi);
    return anyFromStructure(r_lo, r_hi, b_lo, b_hi, [&](int n_lo, int, int b) { return structure_->zero_start[static_cast<size_t>(b)] > n_lo; });
  }
  bool anyNonBackground(int r_lo, int r_hi, int b_lo, int b_hi) const {
    if (!structure_) return any(sat_background_, r_lo, r_hi, b_lo, b_hi);
    return anyFromStructure(r_lo, r_hi, b_lo, b_hi,
                            [&](int, int n_hi, int b) { return n_hi >= structure_->background_end[static_cast<size_t>(b)]; });
  }
  float operator()(double level, const Split& r, const Split& b) const {
    const Split l = split(level, levels_);
    const size_t dl = levels_ > 1 ? level_stride_ : 0, dr = bins_ > 1 ? static_cast<size_t>(beams_) : 0,
                 db = beams_ > 1 ? 1 : 0;
    const float* p = data_ + static_cast<size_t>(l.i0) * level_stride_ + idx(r.i0, b.i0);
    auto lerp = [](double a, double c, double t) { return a + (c - a) * t; };
    auto plane = [&](const float* q) {
      const double lo = lerp(q[0], q[db], b.t);
      const double hi = lerp(q[dr], q[dr + db], b.t);
      return lerp(lo, hi, r.t);
    };
    return static_cast<float>(lerp(plane(p), plane(p + dl), l.t));
  }

 private:
  size_t idx(int r, int b) const { return static_cast<size_t>(r) * static_cast<size_t>(beams_) + static_cast<size_t>(b); }
  size_t satIdx(int r, int b) const { return static_cast<size_t>(r) * static_cast<size_t>(beams_ + 1) + static_cast<size_t>(b); }
  bool any(const std::vector<std::int32_t>& sat, int r_lo, int r_hi, int b_lo, int b_hi) const {
    r_lo = std::clamp(r_lo, 0, bins_ - 1), r_hi = std::clamp(r_hi, 0, bins_ - 1);
    b_lo = std::clamp(b_lo, 0, beams_ - 1), b_hi = std::clamp(b_hi, 0, beams_ - 1);
    if (r_hi < r_lo || b_hi < b_lo) return false;
    return sat[satIdx(r_hi + 1, b_hi + 1)] - sat[satIdx(r_lo, b_hi + 1)] - sat[satIdx(r_hi + 1, b_lo)] + sat[satIdx(r_lo, b_lo)] > 0;
  }
  // The nodes of the cells [r_lo, r_hi] × [b_lo, b_hi] (clamped): true if a stencil reaches one of them
  // or `differs(node_r_lo, node_r_hi, beam)` for one of their beams.
  template <class Differs>
  bool anyFromStructure(int r_lo, int r_hi, int b_lo, int b_hi, Differs&& differs) const {
    r_lo = std::clamp(r_lo, 0, bins_ - 1), r_hi = std::clamp(r_hi, 0, bins_ - 1);
    b_lo = std::clamp(b_lo, 0, beams_ - 1), b_hi = std::clamp(b_hi, 0, beams_ - 1);
    if (r_hi < r_lo || b_hi < b_lo) return false;
    const int n_hi = std::min(r_hi + 1, bins_ - 1), nb_hi = std::min(b_hi + 1, beams_ - 1);
    if (structure_->reached(r_lo, n_hi, b_lo, nb_hi)) return true;
    for (int b = b_lo; b <= nb_hi; ++b)
      if (differs(r_lo, n_hi, b)) return true;
    return false;
  }
  const float* data_;
  int levels_, bins_, beams_;
  float background_;
  size_t level_stride_;
  std::vector<float> cell_;
  std::vector<std::int32_t> sat_, sat_background_;
  const model::TensorStructure* structure_ = nullptr;
};

// Sub-block edge (voxels) for the finer planning of large blocks.
constexpr int kSubBlock = 8;

// How the voxels of one block are evaluated (decided from the block's bounding sphere).
enum class BlockKind {
  kGeneral,        // per voxel: coordinates, tensor where non-zero, free-space test
  kUniformTensor,  // the tensor is one value over the whole block (0, or the first-return free space):
                   // only the free-space test per voxel
  kConstant,       // a uniform tensor and a free-space decision common to the block: one delta for all
};

// A cubic part of a block, in local voxel indices.
struct SubBox {
  int ox, oy, oz, size;
};

struct FastContext {
  const TensorIntegratorConfig& config;
  const SonarDescription& sonar;
  const FramePrep& prep;
  Mat3 rot;  // sensor from world
  Vec3 trans;
  double voxel = 0;
  int n = 0;  // block size
  double rmin2 = 0, rmax2 = 0, sin2_half = 0;
  AzimuthTest az;
  BeamLookup beams;
  TensorSampler sampler;
  double level0 = 0, inv_level_step = 0;
  double bin_r0 = 0, inv_bin = 0;  // bin = (r − bin_r0)·inv_bin
  float free_delta = 0;
  float min_delta = 0;  // −max_free_log_odds_per_frame: no frame lowers a voxel by more

  FastContext(const TensorIntegratorConfig& c, const SonarDescription& s, const FramePrep& p, const Pose& world_from_sonar,
              double voxel_size, int block_size)
      : config(c),
        sonar(s),
        prep(p),
        az(s.azimuthMin(), s.azimuthMax()),
        beams(p.ds, s.azimuthMin(), s.azimuthMax()),
        sampler(p.tensor, static_cast<float>(-c.model.first_return_free_log_odds), &p.structure) {
    const Pose sensor_from_world = world_from_sonar.inverse();
    rot = sensor_from_world.rotationMatrix();
    trans = sensor_from_world.position();
    voxel = voxel_size;
    n = block_size;
    rmin2 = s.range_min * s.range_min;
    rmax2 = s.range_max * s.range_max;
    const double sh = std::sin(s.halfAperture());
    sin2_half = sh * sh;
    const auto& le = p.tensor.levelElevations();
    level0 = le.front();
    const int levels = p.tensor.levels();
    const double step = levels > 1 ? (le.back() - le.front()) / (levels - 1) : 0.0;
    inv_level_step = step > 0.0 ? 1.0 / step : 0.0;
    inv_bin = 1.0 / p.ds.binSize();
    bin_r0 = p.ds.range_min + 0.5 * p.ds.binSize();
    free_delta = static_cast<float>(-c.free_space_log_odds);
    min_delta = c.max_free_log_odds_per_frame > 0.0 ? static_cast<float>(-c.max_free_log_odds_per_frame)
                                                    : -std::numeric_limits<float>::infinity();
    lanes.rmin2 = rmin2;
    lanes.rmax2 = rmax2;
    lanes.sin2_half = sin2_half;
    lanes.min_c = az.min_c, lanes.min_s = az.min_s, lanes.max_c = az.max_c, lanes.max_s = az.max_s;
    lanes.wide = az.wide;
    lanes.bin_r0 = bin_r0, lanes.inv_bin = inv_bin;
    lanes.level0 = level0, lanes.inv_level_step = inv_level_step;
    const model::ProbabilityTensor& t = p.tensor;
    lane_values = detail::laneValuesAvailable() && beams.vectorReady() && t.beams() >= 2 &&
                  (c.free_space != FreeSpaceMode::kUpToLastReturn || p.last_return.size() == static_cast<size_t>(t.beams()));
    if (lane_values) {
      lane_tensor.data = t.data().data();
      lane_tensor.levels = t.levels(), lane_tensor.bins = t.rangeBins(), lane_tensor.beams = t.beams();
      lane_tensor.level_stride = t.rangeBins() * t.beams();
      beams.describe(lane_tensor);
      lane_tensor.up_to_last = c.free_space == FreeSpaceMode::kUpToLastReturn;
      lane_tensor.last = p.last_return.data();
      lane_tensor.free_delta = free_delta;
      lane_tensor.free_const = c.free_space == FreeSpaceMode::kWholeFieldOfView ? free_delta : 0.0f;
      sampler.cellCodes(cell_codes);
      lane_tensor.cell_code = cell_codes.data();
      lane_tensor.background = sampler.background();
    }
  }

  // Calls fn(linear_voxel_index, x, y, z, r²) for every voxel centre of the block in the FOV (sensor
  // frame), in memory order; fn returns false to stop.
  template <class Fn>
  void sweep(const map::Index3& block, Fn&& fn) const {
    sweep(block, SubBox{0, 0, 0, n}, fn);
  }
  // The same over the sub-box [o, o + size)³ of the block's local voxels.
  template <class Fn>
  void sweep(const map::Index3& block, const SubBox& box, Fn&& fn) const {
    const Vec3 c0 = ((block.cast<double>() * static_cast<double>(n)).array() + 0.5).matrix() +
                    Vec3(box.ox, box.oy, box.oz);
    const Vec3 p0 = rot * (c0 * voxel) + trans;
    const Vec3 dx = rot.col(0) * voxel, dy = rot.col(1) * voxel, dz = rot.col(2) * voxel;
    const size_t stride = static_cast<size_t>(n);
    for (int z = 0; z < box.size; ++z)
      for (int y = 0; y < box.size; ++y) {
        Vec3 p = p0 + static_cast<double>(y) * dy + static_cast<double>(z) * dz;
        size_t idx = (static_cast<size_t>(box.oz + z) * stride + static_cast<size_t>(box.oy + y)) * stride +
                     static_cast<size_t>(box.ox);
        for (int x = 0; x < box.size; ++x, ++idx, p += dx) {
          const double px = p.x(), py = p.y(), pz = p.z();
          const double r2 = px * px + py * py + pz * pz;
          if (r2 < rmin2 || r2 > rmax2) continue;
          if (pz * pz > r2 * sin2_half) continue;
          if (!az.contains(px, py)) continue;
          if (!fn(idx, px, py, pz, r2)) return;
        }
      }
  }

  float freeSpace(double r, const Split& b) const {
    switch (config.free_space) {
      case FreeSpaceMode::kNone: return 0.0f;
      case FreeSpaceMode::kWholeFieldOfView: return free_delta;
      case FreeSpaceMode::kUpToLastReturn: {
        const auto& last = prep.last_return;
        const double limit = last.size() == 1 ? last[0]
                                              : last[static_cast<size_t>(b.i0)] +
                                                    (last[static_cast<size_t>(b.i0) + 1] - last[static_cast<size_t>(b.i0)]) * b.t;
        return r < limit ? free_delta : 0.0f;
      }
    }
    return 0.0f;
  }

  LaneParams lanes;  // the FOV and the grid for laneGeometry
  detail::LaneTensor lane_tensor;  // the tensor, beam tables and free space for laneValues
  bool lane_values = false;        // laneValues applies (AVX2, beam tables ready, ≥ 2 beams)
  std::vector<std::uint8_t> cell_codes;  // lane_tensor.cell_code (TensorSampler::cellCodes)

  struct BlockPlan;
  // The voxel update of the sub-box `box` of `block` (voxels: the block's array): every voxel centre
  // in the FOV (the voxels sweep() visits) gets the tensor's trilinear value plus the free-space
  // compensation (or the plan's constant), limited by limitLoss, added and clamped by the map.
  // Per x-run, kLanes voxels at a time: on AVX2 (lane_values) the membership, the coordinates, the
  // tensor and the update are whole vector operations (tensor_integrator_lanes.h), the rare lanes
  // outside the series' ranges go through scalarDelta; elsewhere, and for runs shorter than kLanes,
  // laneGeometry then scalarDelta per voxel. Returns the number of voxels updated.
  std::uint64_t updateBox(const map::OccupancyMap& map, const map::Index3& block, const SubBox& box,
                          const BlockPlan& plan, map::OccupancyVoxel* voxels) const;
  // The delta of lane i of a group whose geometry is g (first voxel centre p, step dx), scalar, in
  // double precision: the tensor's one value where the cell is uniform, else the trilinear value.
  float scalarDelta(const LaneGeometry& g, int i, const Vec3& p, const Vec3& dx, const BlockPlan& plan) const;

  struct BlockPlan {
    bool may_intersect = false;
    BlockKind kind = BlockKind::kGeneral;
    float tensor = 0.0f;    // kUniformTensor, kConstant: the tensor's one value over the block
    float constant = 0.0f;  // kConstant: the whole delta (tensor + free space)
  };

  // Conservative sector test of a block: its voxel centres lie in a sphere around the block centre;
  // may_intersect is false only if that sphere misses the FOV in range, elevation or azimuth. The same
  // sphere bounds the block's range bins and beams, which decides the evaluation kind.
  BlockPlan plan(const map::Index3& block) const { return plan(block, SubBox{0, 0, 0, n}); }
  BlockPlan plan(const map::Index3& block, const SubBox& box) const {
    BlockPlan out;
    const Vec3 centre_w = ((block.cast<double>() * static_cast<double>(n)).array() + 0.5 * box.size).matrix() +
                          Vec3(box.ox, box.oy, box.oz);
    const Vec3 c = rot * (centre_w * voxel) + trans;
    const double rho = 0.5 * (box.size - 1) * voxel * std::sqrt(3.0) * (1.0 + 1e-9) + 1e-12;
    const double d = c.norm();
    if (d + rho < sonar.range_min || d - rho > sonar.range_max) return out;
    bool all_azimuths = false;
    double theta_lo = 0, theta_hi = 0;
    if (d > rho) {
      const double ang = std::asin(std::min(1.0, rho / d));
      const double elevation = std::asin(std::clamp(c.z() / d, -1.0, 1.0));
      if (std::abs(elevation) - ang > sonar.halfAperture()) return out;
      const double dxy = std::hypot(c.x(), c.y());
      if (dxy > rho) {
        const double half = std::asin(std::min(1.0, rho / dxy));
        const double theta = std::atan2(c.y(), c.x());
        const double amin = sonar.azimuthMin(), amax = sonar.azimuthMax();
        if (!(theta >= amin && theta <= amax)) {
          auto wrapped = [](double a) { return std::abs(std::remainder(a, 2.0 * std::numbers::pi)); };
          if (std::min(wrapped(theta - amin), wrapped(theta - amax)) > half) return out;
        }
        theta_lo = theta - half;
        theta_hi = theta + half;
        // Beyond ±π the interval wraps; the FOV lies inside (−π, π), so clip to it instead.
        if (theta_lo < -std::numbers::pi || theta_hi > std::numbers::pi) all_azimuths = true;
      } else {
        all_azimuths = true;
      }
    } else {
      all_azimuths = true;
    }
    out.may_intersect = true;
    // Range bins and beams the block's voxels can sample (one node of margin for interpolation and
    // rounding; the sampler clamps to the grid).
    const int r_lo = static_cast<int>(std::floor((std::max(0.0, d - rho) - bin_r0) * inv_bin)) - 1;
    const int r_hi = static_cast<int>(std::ceil((d + rho - bin_r0) * inv_bin)) + 1;
    int b_lo = 0, b_hi = sampler.beams() - 1;
    if (!all_azimuths) {
      b_lo = std::max(b_lo, static_cast<int>(std::floor(prep.ds.azimuthToBeam(std::max(theta_lo, sonar.azimuthMin() - 1.0)))) - 1);
      b_hi = std::min(b_hi, static_cast<int>(std::ceil(prep.ds.azimuthToBeam(std::min(theta_hi, sonar.azimuthMax() + 1.0)))) + 1);
    }
    if (!sampler.anyNonZero(r_lo, r_hi, b_lo, b_hi)) {
      out.tensor = 0.0f;
    } else if (sampler.background() != 0.0f && !sampler.anyNonBackground(r_lo, r_hi, b_lo, b_hi)) {
      out.tensor = sampler.background();
    } else {
      return out;
    }
    out.kind = BlockKind::kUniformTensor;
    switch (config.free_space) {
      case FreeSpaceMode::kNone: out.kind = BlockKind::kConstant; out.constant = out.tensor; break;
      case FreeSpaceMode::kWholeFieldOfView: out.kind = BlockKind::kConstant; out.constant = out.tensor + free_delta; break;
      case FreeSpaceMode::kUpToLastReturn: {
        const auto& last = prep.last_return;
        const int lo = std::clamp(b_lo, 0, static_cast<int>(last.size()) - 1);
        const int hi = std::clamp(b_hi, 0, static_cast<int>(last.size()) - 1);
        const auto [mn, mx] = std::minmax_element(last.begin() + lo, last.begin() + hi + 1);
        if (d + rho < *mn) {
          out.kind = BlockKind::kConstant;
          out.constant = out.tensor + free_delta;
        } else if (d - rho >= *mx) {
          out.kind = BlockKind::kConstant;
          out.constant = out.tensor;
        }
        break;
      }
    }
    return out;
  }
};

float FastContext::scalarDelta(const LaneGeometry& g, int i, const Vec3& p, const Vec3& dx, const BlockPlan& plan) const {
  const double fi = static_cast<double>(i), x = p.x() + fi * dx.x();
  const double beam = beams.fast() && x > 0.0 ? beams.beamFromTan(g.tan_azimuth[i]) : beams.beam(x, p.y() + fi * dx.y());
  const Split b = split(beam, sampler.beams());
  const double r = g.r[i];
  if (plan.kind == BlockKind::kUniformTensor) return plan.tensor + freeSpace(r, b);
  const Split rb = split(g.bin[i], sampler.bins());
  float d = sampler.cellValue(rb.i0, b.i0);
  if (std::isnan(d)) {
    const double s = g.sine[i];
    const double level = !(r > 0.0)          ? -level0 * inv_level_step  // the sonar's origin: elevation 0
                         : std::abs(s) < 0.25 ? g.level[i]                  // the arcsine series' range
                                              : (std::asin(s) - level0) * inv_level_step;
    d = sampler(level, rb, b);
  }
  return d + freeSpace(r, b);
}

std::uint64_t FastContext::updateBox(const map::OccupancyMap& map, const map::Index3& block, const SubBox& box,
                                     const BlockPlan& plan, map::OccupancyVoxel* voxels) const {
  const float occupied = map.occupiedLogOdds();
  const Vec3 c0 = ((block.cast<double>() * static_cast<double>(n)).array() + 0.5).matrix() + Vec3(box.ox, box.oy, box.oz);
  const Vec3 p0 = rot * (c0 * voxel) + trans;
  const Vec3 dx = rot.col(0) * voxel, dy = rot.col(1) * voxel, dz = rot.col(2) * voxel;
  const size_t stride = static_cast<size_t>(n);
  LaneGeometry g;
  detail::LaneValues values;
  std::uint64_t count = 0;
  // Groups through the tensor wait in a batch of kBatch and are evaluated side by side
  // (laneValuesBatch); each voxel is still written exactly once, so the order does not matter.
  struct Pending {
    LaneGeometry g;
    Vec3 p;
    map::OccupancyVoxel* run;
  };
  Pending pending[detail::kBatch];
  detail::LaneValues batch[detail::kBatch];
  int waiting = 0;
  auto flush = [&] {
    if (waiting == 0) return;
    const LaneGeometry* geometry[detail::kBatch];
    for (int k = 0; k < waiting; ++k) geometry[k] = &pending[k].g;
    const bool flagged = detail::laneValuesBatch(lane_tensor, geometry, waiting, plan.kind == BlockKind::kUniformTensor,
                                                 plan.tensor, batch);
    for (int k = 0; k < waiting; ++k) {
      const Pending& q = pending[k];
      if (flagged)
        for (int i = 0; i < kLanes; ++i)
          if (batch[k].scalar[i] != 0 && q.g.inside[i] != 0.0) batch[k].delta[i] = scalarDelta(q.g, i, q.p, dx, plan);
      count += static_cast<std::uint64_t>(detail::laneApply(batch[k].delta, q.g, &q.run->log_odds, occupied, min_delta,
                                                            map.clampLow(), map.clampHigh()));
    }
    waiting = 0;
  };
  for (int z = 0; z < box.size; ++z)
    for (int y = 0; y < box.size; ++y) {
      const Vec3 row = p0 + static_cast<double>(y) * dy + static_cast<double>(z) * dz;
      const size_t row_idx = (static_cast<size_t>(box.oz + z) * stride + static_cast<size_t>(box.oy + y)) * stride +
                             static_cast<size_t>(box.ox);
      for (int x0 = 0; x0 < box.size; x0 += kLanes) {
        const Vec3 p = row + static_cast<double>(x0) * dx;
        const int len = std::min(kLanes, box.size - x0);
        map::OccupancyVoxel* run = voxels + row_idx + static_cast<size_t>(x0);
        static_assert(sizeof(map::OccupancyVoxel) == 2 * sizeof(float));
        if (lane_values && len == kLanes && plan.kind != BlockKind::kConstant) {
          Pending& q = pending[waiting];
          if (!detail::laneGeometryFast(lanes, p.x(), p.y(), p.z(), dx.x(), dx.y(), dx.z(), q.g)) continue;
          q.p = p;
          q.run = run;
          if (++waiting == detail::kBatch) flush();
          continue;
        }
        if (lane_values && len == kLanes) {  // one delta for the whole plan
          if (!detail::laneInsideFast(lanes, p.x(), p.y(), p.z(), dx.x(), dx.y(), dx.z(), g)) continue;
          std::fill(values.delta, values.delta + kLanes, plan.constant);
          count += static_cast<std::uint64_t>(detail::laneApply(values.delta, g, &run->log_odds, occupied, min_delta,
                                                                map.clampLow(), map.clampHigh()));
          continue;
        }
        detail::laneGeometry(lanes, p.x(), p.y(), p.z(), dx.x(), dx.y(), dx.z(), len, g);
        for (int i = 0; i < len; ++i) {
          if (g.inside[i] == 0.0) continue;
          const float d = plan.kind == BlockKind::kConstant ? plan.constant : scalarDelta(g, i, p, dx, plan);
          map.update(run[i], limitLoss(run[i], d, occupied, min_delta));
          ++count;
        }
      }
    }
  flush();
  return count;
}

}  // namespace

TensorIntegrator::TensorIntegrator(const TensorIntegratorConfig& config) : config_(config) { config_.validate(); }

std::shared_ptr<const model::ReturnStencils> TensorIntegrator::StencilCache::get(const SonarDescription& pooled_sonar,
                                                                                  const model::SensorModelConfig& model) const {
  if (!model::ReturnStencils::applicable(model)) return nullptr;
  const std::lock_guard<std::mutex> lock(mutex_);
  for (const auto& e : entries_)
    if (e->matches(pooled_sonar, model)) return e;
  if (entries_.size() == kCapacity) entries_.erase(entries_.begin());
  entries_.push_back(std::make_shared<const model::ReturnStencils>(pooled_sonar, model));
  return entries_.back();
}

FrameStats TensorIntegrator::integrate(map::OccupancyMap& map, const SonarDescription& sonar, const Pose& world_from_sonar,
                                       const PolarImage& raw_image) const {
  return apply(map, sonar, world_from_sonar, prepare(sonar, raw_image));
}

std::vector<float> TensorIntegrator::TensorStorage::take() const {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (free_.empty()) return {};
  std::vector<float> out = std::move(free_.back());
  free_.pop_back();
  return out;
}

void TensorIntegrator::TensorStorage::give(std::vector<float> storage) const {
  const std::lock_guard<std::mutex> lock(mutex_);
  if (free_.size() < kCapacity) free_.push_back(std::move(storage));
}

PreparedFrame TensorIntegrator::prepare(const SonarDescription& sonar, const PolarImage& raw_image) const {
  std::vector<float> storage = storage_.take();
  return prepareImage(
      config_, sonar, raw_image, [&](const SonarDescription& ds) { return stencils_.get(ds, config_.model); }, &storage);
}

FrameStats TensorIntegrator::apply(map::OccupancyMap& map, const SonarDescription& sonar, const Pose& world_from_sonar,
                                   PreparedFrame prepared) const {
  FrameStats stats;
  attachToMap(config_, prepared, map, world_from_sonar, stats);
  const FramePrep& prep = prepared;
  auto& layer = map.layer();
  const auto t0 = Clock::now();
  const FastContext ctx(config_, sonar, prep, world_from_sonar, layer.voxelSize(), layer.blockSize());

  // 1. Candidate blocks of the FOV box, culled against the sector.
  const AlignedBox box = sonar.fieldOfViewBox(world_from_sonar);
  const map::Index3 bmin = layer.pointToBlock(box.min), bmax = layer.pointToBlock(box.max);
  std::vector<map::Index3> candidates;
  std::vector<FastContext::BlockPlan> plans;
  for (std::int64_t z = bmin.z(); z <= bmax.z(); ++z)
    for (std::int64_t y = bmin.y(); y <= bmax.y(); ++y)
      for (std::int64_t x = bmin.x(); x <= bmax.x(); ++x) {
        const map::Index3 b(x, y, z);
        const FastContext::BlockPlan plan = ctx.plan(b);
        if (!plan.may_intersect) continue;
        candidates.push_back(b);
        plans.push_back(plan);
      }

  // 2. Existing blocks are used as they are; a missing block is allocated only if a voxel centre of
  //    it lies in the FOV (checked in parallel, allocated serially: the hash map is not thread-safe).
  using BlockType = map::BlockLayer<map::OccupancyVoxel>::BlockType;
  std::vector<BlockType*> blocks(candidates.size(), nullptr);
  std::vector<size_t> missing;
  for (size_t i = 0; i < candidates.size(); ++i) {
    blocks[i] = layer.findBlock(candidates[i]);
    if (!blocks[i]) missing.push_back(i);
  }
  std::vector<char> needed(missing.size(), 0);
  parallel::parallelFor(tbb::blocked_range<size_t>(0, missing.size()), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t k = range.begin(); k != range.end(); ++k) {
      bool any = false;
      ctx.sweep(candidates[missing[k]], [&](size_t, double, double, double, double) {
        any = true;
        return false;
      });
      needed[k] = any;
    }
  });
  for (size_t k = 0; k < missing.size(); ++k)
    if (needed[k]) blocks[missing[k]] = &layer.allocateBlock(candidates[missing[k]]);
  const auto t1 = Clock::now();

  // 3. The update: each block is one task; each voxel is written by exactly one task.
  std::vector<std::uint64_t> counts(candidates.size(), 0);
  parallel::parallelFor(tbb::blocked_range<size_t>(0, candidates.size()), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t i = range.begin(); i != range.end(); ++i) {
      BlockType* block = blocks[i];
      if (!block) continue;
      map::OccupancyVoxel* voxels = block->data();
      std::uint64_t count = 0;
      auto run = [&](const FastContext::BlockPlan& plan, const SubBox& part) {
        count += ctx.updateBox(map, candidates[i], part, plan, voxels);
      };
      // Large blocks that are not constant as a whole are planned again per sub-block: a tighter
      // bounding sphere finds more of the block in uniform or constant parts of the tensor.
      const int n = ctx.n;
      if (plans[i].kind == BlockKind::kConstant || n <= kSubBlock) {
        run(plans[i], SubBox{0, 0, 0, n});
      } else {
        for (int oz = 0; oz < n; oz += kSubBlock)
          for (int oy = 0; oy < n; oy += kSubBlock)
            for (int ox = 0; ox < n; ox += kSubBlock) {
              const SubBox part{ox, oy, oz, kSubBlock};
              const FastContext::BlockPlan sub = ctx.plan(candidates[i], part);
              if (sub.may_intersect) run(sub, part);
            }
      }
      counts[i] = count;
    }
  });
  for (size_t i = 0; i < counts.size(); ++i) {
    stats.voxels_updated += counts[i];
    if (counts[i] > 0) stats.touched_blocks.push_back(candidates[i]);  // candidates run z, y, x
  }
  stats.blocks_touched = stats.touched_blocks.size();
  const auto t2 = Clock::now();
  stats.allocate_s = seconds(t0, t1);
  stats.update_s = seconds(t1, t2);
  storage_.give(std::move(prepared.tensor.data()));
  return stats;
}

FrameStats integrateReference(const TensorIntegratorConfig& config, map::OccupancyMap& map, const SonarDescription& sonar,
                              const Pose& world_from_sonar, const PolarImage& raw_image) {
  FrameStats stats;
  const FramePrep prep = prepareFrame(config, sonar, raw_image, map, world_from_sonar, stats, [](const SonarDescription&) {
    return std::shared_ptr<const model::ReturnStencils>();
  });
  const auto t0 = Clock::now();
  auto& layer = map.layer();
  const Pose sensor_from_world = world_from_sonar.inverse();
  const AlignedBox box = sonar.fieldOfViewBox(world_from_sonar);
  const map::Index3 vmin = layer.pointToVoxel(box.min), vmax = layer.pointToVoxel(box.max);
  std::unordered_set<map::Index3, map::Index3Hash> touched;
  for (std::int64_t z = vmin.z(); z <= vmax.z(); ++z)
    for (std::int64_t y = vmin.y(); y <= vmax.y(); ++y)
      for (std::int64_t x = vmin.x(); x <= vmax.x(); ++x) {
        const map::Index3 v(x, y, z);
        const Spherical s = toSpherical(sensor_from_world * layer.voxelCentre(v));
        if (!sonar.inFieldOfView(s)) continue;
        const double beam = prep.ds.azimuthToBeam(s.azimuth);
        const double value = prep.tensor.interpolate(prep.tensor.elevationToLevel(s.elevation),
                                                     prep.ds.rangeToBin(s.range), beam);
        const double delta = value + freeSpaceDelta(config, prep, s.range, beam);
        map::OccupancyVoxel& voxel = layer.allocateVoxel(v);
        map.update(voxel, limitLoss(voxel, static_cast<float>(delta), map.occupiedLogOdds(),
                                    config.max_free_log_odds_per_frame > 0.0 ? static_cast<float>(-config.max_free_log_odds_per_frame)
                                                                             : -std::numeric_limits<float>::infinity()));
        ++stats.voxels_updated;
        touched.insert(layer.voxelToBlock(v));
      }
  stats.touched_blocks.assign(touched.begin(), touched.end());
  std::sort(stats.touched_blocks.begin(), stats.touched_blocks.end(), [](const map::Index3& a, const map::Index3& b) {
    return std::tie(a.z(), a.y(), a.x()) < std::tie(b.z(), b.y(), b.x());
  });
  stats.blocks_touched = stats.touched_blocks.size();
  stats.update_s = seconds(t0, Clock::now());
  return stats;
}

}  // namespace sonarmap::integrate
