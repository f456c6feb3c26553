#include "sonarmap/integrate/elevation_attribution.h"

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <string>
#include <vector>

#include "sonarmap/geometry/spherical.h"
#include "sonarmap/model/sensor_model.h"
#include "sonarmap/parallel/parallel_for.h"

#if defined(__GNUC__) && defined(__x86_64__)
#include <immintrin.h>
#define SONARMAP_ATTRIBUTION_AVX2 1
#endif

namespace sonarmap::integrate {

void ElevationAttributionConfig::validate() const {
  if (!std::isfinite(exponent) || exponent < 0.0)
    throw std::invalid_argument("integrator.elevation_attribution_exponent: must be finite and >= 0, got " + std::to_string(exponent));
  if (!std::isfinite(max_weight) || max_weight < 1.0)
    throw std::invalid_argument("integrator.elevation_attribution_max_weight: must be finite and >= 1, got " + std::to_string(max_weight));
  if (!(detection_probability >= 0.0 && detection_probability <= 1.0))
    throw std::invalid_argument("integrator.elevation_attribution_detection_probability: must be in [0, 1], got " +
                                std::to_string(detection_probability));
}

namespace {

// x^γ: by multiplications for the small integer exponents of the defaults (γ = 4: two squarings),
// std::pow otherwise.
double weightPower(double x, double exponent) {
  if (exponent == 1.0) return x;
  if (exponent == 2.0) return x * x;
  if (exponent == 4.0) {
    const double x2 = x * x;
    return x2 * x2;
  }
  return std::pow(x, exponent);
}

// The voxel coordinates of one arc's nodes, levels 0 … n − 1: floor((origin + r · d_l) / voxel size)
// per axis, as integer-valued doubles — the operations of BlockLayer::pointToVoxel(origin + r · d_l),
// so the same voxels. A division and a floor per axis and cell were most of the attribution's time
// when done one cell at a time; the AVX2 path does four levels per instruction (chosen at run time,
// the build never assumes the CPU). `d*` and `v*` hold roundUp4(n) values (AVX2 reads and writes them).
constexpr int roundUp4(int n) { return (n + 3) & ~3; }

void arcVoxelsScalar(const double* dx, const double* dy, const double* dz, const Vec3& origin, double r,
                     double voxel_size, int n, double* vx, double* vy, double* vz) {
  for (int l = 0; l < n; ++l) {
    vx[l] = std::floor((origin.x() + r * dx[l]) / voxel_size);
    vy[l] = std::floor((origin.y() + r * dy[l]) / voxel_size);
    vz[l] = std::floor((origin.z() + r * dz[l]) / voxel_size);
  }
}

#if defined(SONARMAP_ATTRIBUTION_AVX2)
__attribute__((target("avx2"))) void arcVoxelsAvx2(const double* dx, const double* dy, const double* dz, const Vec3& origin,
                                                   double r, double voxel_size, int n, double* vx, double* vy, double* vz) {
  const __m256d rr = _mm256_set1_pd(r), size = _mm256_set1_pd(voxel_size);
  const __m256d ox = _mm256_set1_pd(origin.x()), oy = _mm256_set1_pd(origin.y()), oz = _mm256_set1_pd(origin.z());
  for (int l = 0; l < n; l += 4) {
    _mm256_storeu_pd(vx + l, _mm256_floor_pd(_mm256_div_pd(_mm256_add_pd(ox, _mm256_mul_pd(rr, _mm256_loadu_pd(dx + l))), size)));
    _mm256_storeu_pd(vy + l, _mm256_floor_pd(_mm256_div_pd(_mm256_add_pd(oy, _mm256_mul_pd(rr, _mm256_loadu_pd(dy + l))), size)));
    _mm256_storeu_pd(vz + l, _mm256_floor_pd(_mm256_div_pd(_mm256_add_pd(oz, _mm256_mul_pd(rr, _mm256_loadu_pd(dz + l))), size)));
  }
}
#endif

using ArcVoxels = void (*)(const double*, const double*, const double*, const Vec3&, double, double, int, double*, double*, double*);

ArcVoxels arcVoxelsForThisCpu() {
#if defined(SONARMAP_ATTRIBUTION_AVX2)
  if (__builtin_cpu_supports("avx2")) return arcVoxelsAvx2;
#endif
  return arcVoxelsScalar;
}

// The map's belief at the cells of one range bin, looked up in three phases so that the map's memory
// is read with many misses in flight instead of one at a time (a voxel read was a cache miss waiting
// for DRAM, 40 % of the attribution at k = 2):
//   1. `locate` each positive cell's voxel: the same voxel as the previous arc's cell at the same level
//      (neighbouring beams mostly share it) or one the thread's table of the last 4096 voxels knows
//      (the next range bins cross the same voxels again) needs nothing; otherwise its block is found
//      (a table of the last 1024 blocks before the map's hash) and the voxel's memory prefetched;
//   2. `resolve` computes the probability of each newly located voxel;
//   3. value() gives each cell's probability.
// A voxel's probability is thus computed about once per frame and thread, not once per tensor cell;
// the values are those of one map lookup and one logistic per cell. The map does not change during the
// attribution, so nothing in the tables goes stale.
class BeliefCache {
 public:
  BeliefCache(const map::BlockLayer<map::OccupancyVoxel>& layer, int levels)
      : layer_(layer), last_(static_cast<size_t>(levels)), voxels_(kVoxelSlots), blocks_(kBlockSlots) {}

  // Starts a range bin: forgets its cells' values.
  void beginRow(std::int64_t row) {
    row_ = row;
    values_.clear();
    pending_.clear();
    for (Last& last : last_) last.x = std::numeric_limits<double>::quiet_NaN();  // equal to nothing
  }
  // The voxel (integer coordinates as doubles, from arcVoxels) of a positive cell at `level`;
  // returns the handle of its value for value() after resolve().
  std::int32_t locate(double x, double y, double z, int level) {
    Last& last = last_[static_cast<size_t>(level)];
    if (last.x == x && last.y == y && last.z == z) return last.value;
    last.x = x;
    last.y = y;
    last.z = z;
    const map::Index3 v(static_cast<std::int64_t>(x), static_cast<std::int64_t>(y), static_cast<std::int64_t>(z));
    const size_t slot = hashSlot(v, kVoxelBits);
    VoxelSlot& e = voxels_[slot];
    if (e.filled && e.voxel == v) {
      last.value = e.pending_row == row_ ? e.pending_value : push(e.prob);
      return last.value;
    }
    e.filled = true;
    e.voxel = v;
    const map::OccupancyVoxel* voxel = find(v);
    if (voxel == nullptr) {  // no block: unobserved
      e.prob = 0.5;
      e.pending_row = -1;
      last.value = push(0.5);
      return last.value;
    }
    __builtin_prefetch(voxel);
    last.value = push(0.5);
    e.pending_row = row_;
    e.pending_value = last.value;
    pending_.push_back({voxel, last.value, static_cast<std::uint32_t>(slot)});
    return last.value;
  }
  // The probabilities of the voxels located since beginRow.
  void resolve() {
    for (const Pending& p : pending_) {
      const double prob = p.voxel->observations > 0 ? model::logistic(p.voxel->log_odds) : 0.5;
      values_[static_cast<size_t>(p.value)] = prob;
      VoxelSlot& e = voxels_[p.slot];
      if (e.pending_row == row_ && e.pending_value == p.value) {
        e.prob = prob;
        e.pending_row = -1;
      }
    }
  }
  double value(std::int32_t handle) const { return values_[static_cast<size_t>(handle)]; }

 private:
  static constexpr int kVoxelBits = 12, kBlockBits = 10;
  static constexpr size_t kVoxelSlots = size_t{1} << kVoxelBits, kBlockSlots = size_t{1} << kBlockBits;
  struct Last {
    double x = std::numeric_limits<double>::quiet_NaN(), y = 0, z = 0;
    std::int32_t value = -1;
  };
  struct VoxelSlot {
    map::Index3 voxel = map::Index3::Zero();
    double prob = 0.5;               // known unless pending_row is the current row
    std::int64_t pending_row = -1;   // located in this row, resolved at its end: use pending_value
    std::int32_t pending_value = -1;
    bool filled = false;
  };
  struct BlockSlot {
    map::Index3 index = map::Index3::Zero();
    const map::BlockLayer<map::OccupancyVoxel>::BlockType* block = nullptr;
    bool filled = false;
  };
  struct Pending {
    const map::OccupancyVoxel* voxel;
    std::int32_t value;
    std::uint32_t slot;
  };
  static size_t hashSlot(const map::Index3& v, int bits) {
    const std::uint64_t h = static_cast<std::uint64_t>(v.x()) * 0x9E3779B97F4A7C15ull ^
                            static_cast<std::uint64_t>(v.y()) * 0xC2B2AE3D27D4EB4Full ^
                            static_cast<std::uint64_t>(v.z()) * 0x165667B19E3779F9ull;
    return static_cast<size_t>(h >> (64 - bits));
  }
  std::int32_t push(double prob) {
    values_.push_back(prob);
    return static_cast<std::int32_t>(values_.size() - 1);
  }
  const map::OccupancyVoxel* find(const map::Index3& v) {
    const map::Index3 b = layer_.voxelToBlock(v);
    BlockSlot& s = blocks_[hashSlot(b, kBlockBits)];
    if (!(s.filled && s.index == b)) {
      s.filled = true;
      s.index = b;
      s.block = layer_.findBlock(b);
    }
    if (!s.block) return nullptr;
    const map::Index3 l = layer_.voxelToLocal(v);
    return &s.block->at(static_cast<int>(l.x()), static_cast<int>(l.y()), static_cast<int>(l.z()));
  }

  const map::BlockLayer<map::OccupancyVoxel>& layer_;
  std::int64_t row_ = -1;
  std::vector<Last> last_;  // per level
  std::vector<VoxelSlot> voxels_;
  std::vector<BlockSlot> blocks_;
  std::vector<double> values_;
  std::vector<Pending> pending_;
};

// Per-thread buffers: the belief cache; for one range bin each beam's largest evidence over the levels,
// the arcs with a positive cell and their cells' value handles; one arc's beliefs and factors.
struct Scratch {
  Scratch(const map::BlockLayer<map::OccupancyVoxel>& layer, int levels, int beams)
      : belief(layer, levels), node_max(static_cast<size_t>(beams)), prob(static_cast<size_t>(levels)), factor(prob.size()),
        others(prob.size()), vx(static_cast<size_t>(roundUp4(levels))), vy(vx.size()), vz(vx.size()) {
    arcs.reserve(static_cast<size_t>(beams));
  }
  BeliefCache belief;
  std::vector<float> node_max;
  std::vector<int> arcs;                 // beams of the bin with a positive cell
  std::vector<std::int32_t> handles;     // [arc][level]: the cell's value handle (−1: T ≤ 0)
  std::vector<float> cells;              // [arc][level]: the cell's evidence T
  std::vector<double> prob, factor, others;
  std::vector<double> vx, vy, vz;  // the arc's voxel coordinates (arcVoxels)
};

}  // namespace

size_t attributeElevationToMap(model::ProbabilityTensor& tensor, const SonarDescription& sonar,
                               const map::OccupancyMap& map, const Pose& world_from_sonar,
                               const ElevationAttributionConfig& config, bool mirrored_levels) {
  if (!config.enabled) return 0;
  config.validate();
  const int levels = tensor.levels(), bins = tensor.rangeBins(), beams = tensor.beams();
  if (levels < 2) return 0;  // one level: nothing to share out
  const auto& elevations = tensor.levelElevations();
  const Mat3 rot = world_from_sonar.rotationMatrix();
  const Vec3 origin = world_from_sonar.position();
  const size_t nb = static_cast<size_t>(beams), nl = static_cast<size_t>(roundUp4(levels));  // nl: padded
  // World direction of every (beam, level) ray, once per frame, by axis: a cell is origin + r · direction.
  std::vector<double> dir_x(nb * nl, 0.0), dir_y(nb * nl, 0.0), dir_z(nb * nl, 0.0);
  for (int j = 0; j < beams; ++j) {
    const double az = sonar.bearings[static_cast<size_t>(j)];
    for (int l = 0; l < levels; ++l) {
      const double el = elevations[static_cast<size_t>(l)];
      const Vec3 d = rot * Vec3(std::cos(az) * std::cos(el), std::sin(az) * std::cos(el), std::sin(el));
      const size_t at = static_cast<size_t>(j) * nl + static_cast<size_t>(l);
      dir_x[at] = d.x();
      dir_y[at] = d.y();
      dir_z[at] = d.z();
    }
  }
  const double voxel_size = map.layer().voxelSize();
  static const ArcVoxels arc_voxels = arcVoxelsForThisCpu();
  const auto& layer = map.layer();
  const bool explain = config.detection_probability > 0.0;
  float* const data = tensor.data().data();
  const size_t level_stride = static_cast<size_t>(bins) * nb;  // [level][bin][beam]
  // The levels whose maximum is every level's (the others are their mirror images).
  const int scanned_levels = mirrored_levels ? (levels + 1) / 2 : levels;
  std::atomic<size_t> arcs{0};
  tbb::enumerable_thread_specific<Scratch> scratch([&] { return Scratch(layer, levels, beams); });
  parallel::parallelFor(tbb::blocked_range<int>(0, bins), [&](const tbb::blocked_range<int>& rows) {
    Scratch& s = scratch.local();
    std::vector<double>& prob = s.prob;
    size_t local = 0;
    for (int i = rows.begin(); i != rows.end(); ++i) {
      const double r = sonar.binCentre(i);
      float* const bin_row = data + static_cast<size_t>(i) * nb;  // level 0's row of bin i
      // Which arcs have a positive cell at all: the largest evidence over the levels, whole rows at a
      // time (the tensor's order, no branch per cell). Most arcs have none (free space only).
      float* const node_max = s.node_max.data();
      std::copy(bin_row, bin_row + nb, node_max);
      for (int l = 1; l < scanned_levels; ++l) {
        const float* row = bin_row + static_cast<size_t>(l) * level_stride;
        for (size_t j = 0; j < nb; ++j) node_max[j] = row[j] > node_max[j] ? row[j] : node_max[j];
      }
      s.arcs.clear();
      for (int j = 0; j < beams; ++j)
        if (node_max[j] > 0.0f) s.arcs.push_back(j);
      if (s.arcs.empty()) continue;
      // Every positive cell's voxel, then their beliefs (phases 1 and 2 of BeliefCache).
      s.belief.beginRow(i);
      s.handles.resize(s.arcs.size() * nl);
      s.cells.resize(s.arcs.size() * nl);
      for (size_t a = 0; a < s.arcs.size(); ++a) {
        const size_t j = static_cast<size_t>(s.arcs[a]);
        arc_voxels(dir_x.data() + j * nl, dir_y.data() + j * nl, dir_z.data() + j * nl, origin, r, voxel_size, levels,
                   s.vx.data(), s.vy.data(), s.vz.data());
        std::int32_t* handle = s.handles.data() + a * nl;
        float* arc = s.cells.data() + a * nl;
        for (int l = 0; l < levels; ++l) {
          const size_t ul = static_cast<size_t>(l);
          arc[ul] = bin_row[ul * level_stride + j];
          handle[ul] = arc[ul] > 0.0f ? s.belief.locate(s.vx[ul], s.vy[ul], s.vz[ul], l) : -1;
        }
      }
      s.belief.resolve();
      // Each arc: the formula of the header, operation for operation as one arc at a time. Its cells
      // are read from the copy made above (contiguous, not a level apart) and the loops have no branch
      // per cell: a cell with T ≤ 0 adds an exact +0 to the sums and keeps its value.
      for (size_t a = 0; a < s.arcs.size(); ++a) {
        float* const cell = bin_row + static_cast<size_t>(s.arcs[a]);  // cell[l · level_stride] = T(l, i, j)
        const float* const arc = s.cells.data() + a * nl;               // arc[l] = T(l, i, j)
        const std::int32_t* handle = s.handles.data() + a * nl;
        double mass = 0.0, weighted = 0.0;
        bool observed = false;
        for (int l = 0; l < levels; ++l) {
          const size_t ul = static_cast<size_t>(l);
          const float t = arc[ul];
          const bool positive = t > 0.0f;
          // Handle 0 exists (the arc has a positive cell); its value is not used where T ≤ 0.
          const double belief = s.belief.value(std::max(handle[ul], std::int32_t{0}));
          const double pi = positive ? belief : 0.5;
          prob[ul] = pi;
          mass += positive ? static_cast<double>(t) : 0.0;
          weighted += positive ? t * pi : 0.0;
          observed = observed || pi != 0.5;
        }
        if (!(mass > 0.0)) continue;
        ++local;
        // An arc whose positive cells all have belief 0.5 (unobserved) has mean 0.5 and every weight
        // exactly 1 (with explaining away too: each factor is x / x): it stays as it is.
        if (!observed) continue;
        const double mean = weighted / mass;
        // Explaining away: E_l = the product over the arc's other candidates k of
        // (1 − P_d d_k π_k) / (1 − P_d d_k π_0), by prefix and suffix products (no division, so a
        // factor of 0 at P_d d_k = π_k = 1 is exact). Non-candidates (T ≤ 0) contribute 1.
        if (explain) {
          double peak = 0.0;
          for (int l = 0; l < levels; ++l) peak = std::max(peak, static_cast<double>(arc[static_cast<size_t>(l)]));
          for (int l = 0; l < levels; ++l) {
            const double t = arc[static_cast<size_t>(l)];
            const double pd = t > 0.0 ? config.detection_probability * (t / peak) : 0.0;
            s.factor[static_cast<size_t>(l)] = pd > 0.0 ? (1.0 - pd * prob[static_cast<size_t>(l)]) / (1.0 - pd * 0.5) : 1.0;
          }
          double prefix = 1.0;
          for (int l = 0; l < levels; ++l) {
            s.others[static_cast<size_t>(l)] = prefix;
            prefix *= s.factor[static_cast<size_t>(l)];
          }
          double suffix = 1.0;
          for (int l = levels - 1; l >= 0; --l) {
            s.others[static_cast<size_t>(l)] *= suffix;
            suffix *= s.factor[static_cast<size_t>(l)];
          }
        }
        for (int l = 0; l < levels; ++l) {
          const size_t ul = static_cast<size_t>(l);
          const float t = arc[ul];
          double w = weightPower(prob[ul] / mean, config.exponent);
          if (explain) w *= s.others[ul];
          const float weighted_t = static_cast<float>(t * std::min(config.max_weight, w));
          cell[ul * level_stride] = t > 0.0f ? weighted_t : t;
        }
      }
    }
    arcs += local;
  });
  return arcs.load();
}

}  // namespace sonarmap::integrate
