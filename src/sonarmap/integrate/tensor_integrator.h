#pragma once
// Voxel update of source A (Algorithm 1, §6.3–6.5; SPEC §4.3): one preprocessed sonar image becomes a
// probability tensor over (elevation level × range bin × beam); every voxel whose centre lies in the
// sonar's field of view gets the trilinearly interpolated tensor log-odds added, minus a constant
// free-space compensation ΔP, then clamped by the map.
//
// Differences to source A, all deliberate:
//   * Block allocation: A visits every block of the FOV's bounding box. We allocate only blocks that
//     actually contain a voxel centre inside the FOV sector (blocks are first culled conservatively
//     against the sector with their bounding sphere, then checked voxel by voxel).
//   * Free space: besides A's "whole FOV", kUpToLastReturn subtracts ΔP only in front of the last
//     return of each beam, so space hidden behind an object is not marked free.
//
// Geometry conventions:
//   * The SET of updated voxels is the physical FOV of `sonar` (the raw, not downsampled, sonar):
//     a voxel is updated iff its centre c satisfies SonarDescription::inFieldOfView(toSpherical(H_SI c)).
//   * Tensor coordinates come from `sonar.downsampled(k)`: range bin through rangeToBin, beam through
//     the bearing table (azimuthToBeam), level through ProbabilityTensor::elevationToLevel; outside the
//     outermost nodes the tensor is constant (ProbabilityTensor::interpolate clamps).
//   * kUpToLastReturn: per beam of the preprocessed image, the last return is the centre range of its
//     farthest non-zero pixel; a beam without any return is free up to model::silentBeamFreeRange
//     (model.silent_beams; default: the farthest last return of the frame's beams). At a
//     voxel the limit is linearly interpolated in the fractional beam index (clamped to the outer
//     beams); the voxel is compensated iff its range is strictly below the limit.
#include <cstdint>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "sonarmap/geometry/pose.h"
#include "sonarmap/geometry/sonar.h"
#include "sonarmap/image/polar_image.h"
#include "sonarmap/image/preprocess.h"
#include "sonarmap/integrate/elevation_attribution.h"
#include "sonarmap/map/occupancy_map.h"
#include "sonarmap/model/return_stencils.h"
#include "sonarmap/model/probability_tensor.h"
#include "sonarmap/model/sensor_model.h"

namespace sonarmap::integrate {

enum class FreeSpaceMode {
  kNone,              // no compensation: only the sensor model's evidence
  kWholeFieldOfView,  // A §6.4: −ΔP for every voxel in the FOV
  kUpToLastReturn,    // −ΔP only for voxels nearer than the last return of their beam
};

std::string toString(FreeSpaceMode mode);                      // "none" | "whole_fov" | "up_to_last_return"
FreeSpaceMode freeSpaceModeFromString(const std::string& s);  // throws std::invalid_argument

struct TensorIntegratorConfig {
  model::SensorModelConfig model;  // sensor model (its defaults: no carving, λ = 0.5, σ from the sonar)
  PreprocessConfig preprocess;     // flooring + pooling applied to the raw image first
  // Which voxels of the FOV receive the free-space compensation. Default: up to the last return, so
  // occluded space behind objects stays unknown instead of decaying to free.
  FreeSpaceMode free_space = FreeSpaceMode::kUpToLastReturn;
  // ΔP [A 6.4, eq. 6.7], log-odds subtracted per frame from every compensated voxel. A leaves the value
  // open. 0.3 ≈ a quarter of one return's maximum evidence (+1.1 for λ = 0.5): a voxel must be
  // supported in a good fraction of the frames that see it to stay occupied, and ~15 empty frames take
  // a voxel from 0 to the default free clamp (−4.6). Measured on the lakebed (docs/experiments.md):
  // 0.05 left elevation smear and noise above the floor; 0.3 and 1.0 gave the same F1 with log-odds sum.
  double free_space_log_odds = 0.3;
  // Share each return's evidence along its elevation arc by the map's current belief
  // (elevation_attribution.h). Reads the map before the frame's update.
  ElevationAttributionConfig elevation_attribution;
  // No frame lowers an OCCUPIED voxel (log-odds ≥ the map's occupancy threshold before the frame)
  // by more than this: the sum of the tensor's evidence and the compensation is limited to
  // −max_free_log_odds_per_frame there. One frame in which a surface is missed (a dropout, a
  // detection gap with an echo behind it) then cannot flip a voxel that many frames saw occupied:
  // from the occupied clamp (+4.6) such a frame leaves it at +0.6, still above the threshold (+0.51);
  // a second one flips it. Without it, first-return free space (−4) plus ΔP (−0.3) took a clamped
  // voxel to +0.3 in one frame. Voxels that are not occupied get the full evidence. 0 = no limit.
  // Default 4 (issue 9 §3: one frame cannot flip a voxel at the occupied clamp; a limit of 2 cost
  // another 0.03 of lakebed recall at 30 frames, docs/detection.md). Dropout test:
  // tests/free_space_test.cpp.
  double max_free_log_odds_per_frame = 4.0;

  void validate() const;  // throws std::invalid_argument naming the field ("integrator.free_space_log_odds: …")
};

// Per-frame timing by stage (seconds, wall clock) and counts.
struct FrameStats {
  double preprocess_s = 0, tensor_s = 0, allocate_s = 0, update_s = 0;
  std::uint64_t returns = 0;         // non-zero pixels of the preprocessed image
  std::uint64_t blocks_touched = 0;  // blocks with at least one voxel centre in the FOV
  std::uint64_t voxels_updated = 0;  // voxels whose centre is in the FOV (each updated once)
  // Those blocks' indices, in (z, y, x) lexicographic order: the only blocks whose voxels this frame
  // changed, so consumers (the incremental ESDF, change notifications) need not scan the map.
  std::vector<map::Index3> touched_blocks;
};

// The part of a frame that needs neither the map nor the pose: the preprocessed image's probability
// tensor and free-space limits. Computed by TensorIntegrator::prepare, so that a streaming mapper can
// prepare one frame while the previous one is being applied to the map.
struct PreparedFrame {
  SonarDescription ds;  // the sonar after pooling: describes the tensor's grid
  model::ProbabilityTensor tensor;
  model::TensorStructure structure;  // what the stencil path knows of the tensor (known = false otherwise)
  std::vector<double> last_return;  // per beam of ds: free-space limit (m), see the file comment
  std::uint64_t returns = 0;
  double preprocess_s = 0, tensor_s = 0;
};

class TensorIntegrator {
 public:
  explicit TensorIntegrator(const TensorIntegratorConfig& config = {});
  const TensorIntegratorConfig& config() const { return config_; }

  // integrate() = apply(prepare()), split so the two can run on different threads. prepare reads
  // neither the map nor the pose (throws std::invalid_argument if the image does not match `sonar`);
  // apply does everything that reads or writes the map (elevation attribution, then the update).
  PreparedFrame prepare(const SonarDescription& sonar, const PolarImage& raw_image) const;
  FrameStats apply(map::OccupancyMap& map, const SonarDescription& sonar, const Pose& world_from_sonar,
                   PreparedFrame prepared) const;

  // raw_image: the sensor's polar image (rows = range bins, cols = beams) BEFORE preprocessing; it must
  // match `sonar` (throws std::invalid_argument otherwise). Runs in parallel over blocks (TBB); the
  // result does not depend on the number of threads.
  FrameStats integrate(map::OccupancyMap& map, const SonarDescription& sonar, const Pose& world_from_sonar,
                       const PolarImage& raw_image) const;

 private:
  // The per-beam return stencils (model/return_stencils.h) of the last few sonar geometries seen,
  // computed once each: a frame's tensor then needs no logarithm. Thread-safe; copies start empty.
  class StencilCache {
   public:
    StencilCache() = default;
    StencilCache(const StencilCache&) {}
    StencilCache& operator=(const StencilCache&) { return *this; }
    // nullptr when the stencils do not apply to the model (ReturnStencils::applicable).
    std::shared_ptr<const model::ReturnStencils> get(const SonarDescription& pooled_sonar,
                                                      const model::SensorModelConfig& model) const;

   private:
    static constexpr size_t kCapacity = 4;
    mutable std::mutex mutex_;
    mutable std::vector<std::shared_ptr<const model::ReturnStencils>> entries_;
  };

  // Tensor storage handed back by apply() for the next prepare(): a frame's tensor (4–16 MB) is then
  // not a fresh zeroed allocation with its page faults. Thread-safe; copies start empty.
  class TensorStorage {
   public:
    TensorStorage() = default;
    TensorStorage(const TensorStorage&) {}
    TensorStorage& operator=(const TensorStorage&) { return *this; }
    std::vector<float> take() const;
    void give(std::vector<float> storage) const;

   private:
    static constexpr size_t kCapacity = 2;  // a streaming mapper has one frame in prepare, one in apply
    mutable std::mutex mutex_;
    mutable std::vector<std::vector<float>> free_;
  };

  TensorIntegratorConfig config_;
  StencilCache stencils_;
  TensorStorage storage_;
};

// The straightforward reference: every voxel of the FOV box, direct per-voxel evaluation of the tensor
// (toSpherical, SonarDescription::inFieldOfView, ProbabilityTensor::interpolate; no block-level culling,
// no shortcuts, single-threaded) — used by tests.
FrameStats integrateReference(const TensorIntegratorConfig& config, map::OccupancyMap& map, const SonarDescription& sonar,
                              const Pose& world_from_sonar, const PolarImage& raw_image);

}  // namespace sonarmap::integrate
