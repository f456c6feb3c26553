#pragma once
// Internal to tensor_integrator.cpp: the voxel update's per-voxel arithmetic over groups of kLanes
// consecutive voxels of an x-run, as whole vector operations.
//   * laneGeometry: each voxel centre's FOV membership, range, fractional range bin, elevation level
//     and tan(azimuth) — branch-free, multiversioned (AVX2 / baseline), in double precision.
//   * laneValues: from that geometry, each voxel's delta = trilinear tensor value + free-space
//     compensation — AVX2 gathers (when the CPU has AVX2), the trilinear interpolation in float.
//     Lanes whose coordinates fall outside the ranges of the series used here (elevations beyond
//     |sin| 0.25, a voxel more than 0.05 rad from its beam's bearing, a centre at the sonar's origin)
//     are flagged, and the caller evaluates them with the scalar code. laneValuesBatch does the same
//     for up to kBatch groups with their dependent gather chains interleaved.
// Equivalence with the scalar path and the reference integrator: tests/integrator_test.cpp.
#include <cstdint>

namespace sonarmap::integrate::detail {

constexpr int kLanes = 8;

// What laneGeometry needs of the frame: the FOV in the sensor frame and the tensor's grid.
struct LaneParams {
  double rmin2 = 0, rmax2 = 0, sin2_half = 0;          // range², sin²(half aperture)
  double min_c = 1, min_s = 0, max_c = 1, max_s = 0;  // unit directions of the azimuth limits
  bool wide = false;                                  // span > π: the complement test
  double bin_r0 = 0, inv_bin = 0;                     // bin = (r − bin_r0)·inv_bin
  double level0 = 0, inv_level_step = 0;              // level = (elevation − level0)·inv_level_step
};

// Per lane: whether the voxel centre is in the FOV (1/0), its range, fractional range bin, sine of the
// elevation, fractional level (from the arcsine series, exact to 3e-10 rad for |sine| < 0.25; lanes
// beyond are flagged by laneValues) and y/x.
struct LaneGeometry {
  alignas(64) double inside[kLanes];
  alignas(64) double r[kLanes];
  alignas(64) double bin[kLanes];
  alignas(64) double sine[kLanes];
  alignas(64) double level[kLanes];
  alignas(64) double tan_azimuth[kLanes];
};

// Lanes i = 0 … kLanes − 1 are the sensor-frame points p + i·d; lanes ≥ len are outside. Membership
// uses the same tests as the scalar sweep (range², elevation through z² ≤ r²·sin², the azimuth limits).
void laneGeometry(const LaneParams& q, double px, double py, double pz, double dx, double dy, double dz, int len,
                  LaneGeometry& g);

// laneGeometry on AVX2 (laneValuesAvailable()), computing the coordinates only when some lane is
// inside, one division per lane (t and the sine share 1 / (x·r)). Returns whether any lane is inside;
// when none is, only `inside` is written.
bool laneGeometryFast(const LaneParams& q, double px, double py, double pz, double dx, double dy, double dz,
                      LaneGeometry& g);

// Only the membership part of laneGeometryFast (writes `inside` alone, the same values): for groups
// whose delta is one constant, which need no coordinates.
bool laneInsideFast(const LaneParams& q, double px, double py, double pz, double dx, double dy, double dz,
                    LaneGeometry& g);

// The tensor ([level][bin][beam] floats), the azimuth → beam lookup and the free-space limits.
struct LaneTensor {
  const float* data = nullptr;
  int levels = 1, bins = 1, beams = 2;  // beams ≥ 2
  int level_stride = 0;                 // bins · beams
  // Beam lookup (see BeamLookup in tensor_integrator.cpp): lut[k] is the bracketing beam at
  // tan = t0 + k / inv_dt, cells narrower than any beam's tan-spacing, so that one step up or down
  // finds the bracket; tan_next[j] = tan(bearing j+1) (+inf for the last bracket), tan_floor[j] =
  // tan(bearing j) (−inf for j = 0).
  const int* lut = nullptr;
  int lut_max = 0;
  double t0 = 0, inv_dt = 1;
  const double* tan = nullptr;
  const double* tan_next = nullptr;
  const double* tan_floor = nullptr;
  const double* inv_spacing = nullptr;  // 1 / (bearing j+1 − bearing j)
  // Free space: up_to_last: free_delta where r < the limit interpolated in `last` (per beam), else 0;
  // otherwise free_const everywhere.
  const double* last = nullptr;
  bool up_to_last = false;
  float free_delta = 0, free_const = 0;
  // Optional (nullptr: every group is interpolated): per (bin, beam) cell, bins · beams bytes plus 3 of
  // padding (uniformCellCodes), whether the cell's four corner nodes hold one value in every level:
  // kCellVarying, kCellZero (0), kCellBackground (`background`). A group of laneValuesBatch whose
  // inside, unflagged lanes all lie in such cells skips the trilinear gathers: its value is the cell's,
  // exactly what the interpolation gives there (v + (v − v)·t = v, −0 becoming +0).
  const std::uint8_t* cell_code = nullptr;
  float background = 0;
};

enum : std::uint8_t { kCellVarying = 0, kCellZero = 1, kCellBackground = 2 };

// The codes of LaneTensor::cell_code for a tensor whose nodes no return's stencil reaches hold one value
// in every level (model::TensorStructure): a cell (r, b) is uniform when no stencil reaches its nodes
// r … min(r + 1, bins − 1) × b … min(b + 1, beams − 1) (`returns_sat`: (bins + 1) × (beams + 1), the
// reach `radius` rows and `beam_reach` beams) and its four nodes are equal in level 0 (`level0`); its
// code is kCellZero for 0, kCellBackground for `background` (≠ 0), else kCellVarying. `out`: bins · beams
// + 3 bytes (the padding is zeroed).
void uniformCellCodes(const float* level0, int bins, int beams, const std::int32_t* returns_sat, int radius,
                      int beam_reach, float background, std::uint8_t* out);

struct LaneValues {
  alignas(32) float delta[kLanes];     // tensor value + free space (before limitLoss)
  alignas(32) std::int32_t scalar[kLanes];  // non-zero: evaluate this lane with the scalar code
};

// True when laneValues can run on this CPU (x86-64 with AVX2).
bool laneValuesAvailable();

// All lanes, whether inside or not (the caller uses the inside ones). `uniform`: the tensor is the
// one value `uniform_value` over these voxels (only the free space varies). Returns whether any lane
// is flagged (LaneValues::scalar).
bool laneValues(const LaneTensor& v, const LaneGeometry& g, bool uniform, float uniform_value, LaneValues& out);

// Groups evaluated side by side by laneValuesBatch.
constexpr int kBatch = 4;

// laneValues of `count` (1 … kBatch) groups g[0 … count), into out[0 … count): the same values as
// one laneValues call per group, with the groups' dependent gather chains interleaved so that their
// latencies overlap. Returns whether any lane of any group is flagged.
bool laneValuesBatch(const LaneTensor& v, const LaneGeometry* const* g, int count, bool uniform, float uniform_value,
                     LaneValues* out);

// The map's voxel update (OccupancyMap::update after TensorIntegrator's limitLoss) of the kLanes
// consecutive voxels at `voxels` whose lanes are inside: a voxel at or above `occupied` loses at most
// −min_delta, the sum is clamped to [clamp_low, clamp_high], observations + 1. Needs
// laneValuesAvailable(). Returns the number of voxels updated.
int laneApply(const float* delta, const LaneGeometry& g, float* voxels, float occupied, float min_delta, float clamp_low,
              float clamp_high);

}  // namespace sonarmap::integrate::detail
