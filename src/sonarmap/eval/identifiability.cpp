#include "sonarmap/eval/identifiability.h"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <stdexcept>
#include <string>

#include "sonarmap/geometry/spherical.h"
#include "sonarmap/parallel/parallel_for.h"

namespace sonarmap::eval {

namespace {

constexpr float kNoHit = std::numeric_limits<float>::infinity();
constexpr int kMinElevationRays = 16;
constexpr int kMaxElevationRays = 2048;

}  // namespace

void IdentifiabilityConfig::validate() const {
  auto bad = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument("identifiability." + field + ": " + why);
  };
  if (pooling < 1) bad("pooling", "must be ≥ 1 (1 = no pooling), got " + std::to_string(pooling));
  if (azimuth_rays_per_beam < 1 || azimuth_rays_per_beam > 64)
    bad("azimuth_rays_per_beam", "must be in [1, 64], got " + std::to_string(azimuth_rays_per_beam));
  if (elevation_rays != 0 && (elevation_rays < 2 || elevation_rays > kMaxElevationRays))
    bad("elevation_rays", "must be 0 (derived) or in [2, 2048], got " + std::to_string(elevation_rays));
  if (refinement_depth < 0 || refinement_depth > 20)
    bad("refinement_depth", "must be in [0, 20], got " + std::to_string(refinement_depth));
  if (!std::isfinite(occlusion_tolerance)) bad("occlusion_tolerance", "must be finite");
}

const char* toString(ArcVerdict v) {
  switch (v) {
    case ArcVerdict::kFreeSpace: return "free_space";
    case ArcVerdict::kSilentArc: return "silent_arc";
    case ArcVerdict::kSilentBeyond: return "silent_beyond_last";
    case ArcVerdict::kShared: return "shared";
    case ArcVerdict::kHidden: return "hidden";
    case ArcVerdict::kUnseen: return "unseen";
  }
  return "unseen";
}

// One frame rendered against the truth.
struct ArcIdentifiability::Frame {
  const SonarDescription* native = nullptr;
  SonarDescription pooled;  // bins and beams of the arcs
  Pose world_from_sonar, sonar_from_world;
  AlignedBox box;
  int pooling = 1, rays_per_beam = 1;
  int columns = 0, elevations = 0;
  double elevation_step = 0.0;  // rad between rays; ray j at −aperture/2 + j·step, the last on +aperture/2
  double tolerance = 0.0;       // m
  std::vector<float> hit;       // columns × elevations: range of the first surface on the ray (kNoHit: none)
  std::vector<int> first_bin;   // per pooled beam: the nearest bin holding a surface (range_bins: none)
  std::vector<int> last_bin;    // per pooled beam: the farthest bin holding a surface (−1: none)
  std::vector<std::uint64_t> bits;  // per pooled beam, words_per_beam words: bins holding a surface
  int words_per_beam = 0;

  double columnAzimuth(int c) const {
    return native->beamToAzimuth((c + 0.5) / rays_per_beam - 0.5);
  }
  int columnOf(double azimuth) const {
    const double frac = native->azimuthToBeam(azimuth) + 0.5;  // in [0, beams] inside the field of view
    return std::clamp(static_cast<int>(std::floor(frac * rays_per_beam)), 0, columns - 1);
  }
  int pooledBeamOfColumn(int c) const { return std::min(pooled.beams - 1, (c / rays_per_beam) / pooling); }
  // The pooled bin holding range t, −1 outside [range_min, range_max].
  int binOf(double t) const {
    if (!(t >= pooled.range_min) || t > pooled.range_max) return -1;
    return std::clamp(static_cast<int>(std::floor((t - pooled.range_min) / pooled.binSize())), 0, pooled.range_bins - 1);
  }
  void mark(int beam, int bin) {
    if (bin < 0) return;
    bits[static_cast<size_t>(beam) * static_cast<size_t>(words_per_beam) + static_cast<size_t>(bin / 64)] |= std::uint64_t{1}
                                                                                                              << (bin % 64);
    first_bin[static_cast<size_t>(beam)] = std::min(first_bin[static_cast<size_t>(beam)], bin);
    last_bin[static_cast<size_t>(beam)] = std::max(last_bin[static_cast<size_t>(beam)], bin);
  }
  bool marked(int beam, int bin) const {
    return (bits[static_cast<size_t>(beam) * static_cast<size_t>(words_per_beam) + static_cast<size_t>(bin / 64)] >>
            (bin % 64)) & 1u;
  }
};

namespace {

// Casts one ray of frame `f` at (azimuth, elevation); the range of its first hit or kNoHit. Rays
// reach twice range_max, so that a surface that runs on out of range (a bed at grazing incidence)
// is told from a silhouette edge: the bins between a ray's hit and its neighbour's beyond range_max
// get refined and marked.
template <class Frame>
float castRay(const Frame& f, const GroundTruthGeometry& truth, double azimuth, double elevation) {
  const Vec3 d = f.world_from_sonar.rotation() * fromSpherical({1.0, azimuth, elevation});
  const auto t = truth.firstHit(f.world_from_sonar.position(), d, 2.0 * f.native->range_max);
  return t ? static_cast<float>(*t) : kNoHit;
}

}  // namespace

ArcIdentifiability::ArcIdentifiability(const std::vector<FrameView>& views, const GroundTruthGeometry& truth, double voxel_size,
                                       const IdentifiabilityConfig& config) {
  config.validate();
  if (!(voxel_size > 0.0)) throw std::invalid_argument("identifiability: voxel size must be positive");
  frames_.resize(views.size());
  double max_arc = 0.0;  // rad·m: the widest aperture × range of the frames
  for (const auto& v : views) max_arc = std::max(max_arc, v.sonar.elevation_aperture * v.sonar.range_max);
  elevation_rays_ = config.elevation_rays > 0
                        ? config.elevation_rays
                        : std::clamp(static_cast<int>(std::ceil(max_arc / (0.25 * voxel_size))) + 1, kMinElevationRays, kMaxElevationRays);
  const double tolerance = config.occlusion_tolerance > 0.0 ? config.occlusion_tolerance : voxel_size;
  std::atomic<size_t> rays{0};
  parallel::parallelFor(tbb::blocked_range<size_t>(0, views.size(), 1), [&](const tbb::blocked_range<size_t>& range) {
    for (size_t i = range.begin(); i != range.end(); ++i) {
      Frame& f = frames_[i];
      f.native = &views[i].sonar;
      f.pooled = views[i].sonar.downsampled(config.pooling);
      f.world_from_sonar = views[i].world_from_sonar;
      f.sonar_from_world = f.world_from_sonar.inverse();
      f.box = views[i].sonar.fieldOfViewBox(f.world_from_sonar);
      f.pooling = config.pooling;
      f.rays_per_beam = config.azimuth_rays_per_beam;
      f.columns = f.native->beams * f.rays_per_beam;
      f.elevations = elevation_rays_;
      f.elevation_step = f.native->elevation_aperture / (f.elevations - 1);  // the first and last ray on the edges
      f.tolerance = tolerance;
      f.hit.assign(static_cast<size_t>(f.columns) * static_cast<size_t>(f.elevations), kNoHit);
      f.first_bin.assign(static_cast<size_t>(f.pooled.beams), f.pooled.range_bins);
      f.last_bin.assign(static_cast<size_t>(f.pooled.beams), -1);
      f.words_per_beam = (f.pooled.range_bins + 63) / 64;
      f.bits.assign(static_cast<size_t>(f.pooled.beams) * static_cast<size_t>(f.words_per_beam), 0);
      size_t cast = 0;
      const double h = f.native->halfAperture();
      auto elevationOf = [&](int j) { return -h + j * f.elevation_step; };
      for (int c = 0; c < f.columns; ++c) {
        const double az = f.columnAzimuth(c);
        const int beam = f.pooledBeamOfColumn(c);
        float* column = &f.hit[static_cast<size_t>(c) * static_cast<size_t>(f.elevations)];
        for (int j = 0; j < f.elevations; ++j) {
          column[j] = castRay(f, truth, az, elevationOf(j));
          f.mark(beam, f.binOf(column[j]));
        }
        cast += static_cast<size_t>(f.elevations);
      }
      // Where two neighbouring rays (along elevation, or along azimuth between adjacent columns) both
      // hit more than a bin apart, bisect: a continuous surface then marks every bin (of the pooled
      // beam the new ray falls in) it crosses; a real discontinuity (an edge, a silhouette) keeps its gap.
      struct Interval {
        double a0, e0, a1, e1;
        float t0, t1;
        int depth;
      };
      std::vector<Interval> todo;
      auto refine = [&](Interval first) {
        todo.push_back(first);
        while (!todo.empty()) {
          const Interval iv = todo.back();
          todo.pop_back();
          if (iv.depth == 0 || iv.t0 == kNoHit || iv.t1 == kNoHit) continue;
          const int b0 = f.binOf(iv.t0), b1 = f.binOf(iv.t1);
          if (b0 < 0 && b1 < 0) continue;
          if (b0 >= 0 && b1 >= 0 && std::abs(b0 - b1) <= 1) continue;
          const double am = 0.5 * (iv.a0 + iv.a1), em = 0.5 * (iv.e0 + iv.e1);
          const float tm = castRay(f, truth, am, em);
          ++cast;
          f.mark(f.pooledBeamOfColumn(f.columnOf(am)), f.binOf(tm));
          todo.push_back({iv.a0, iv.e0, am, em, iv.t0, tm, iv.depth - 1});
          todo.push_back({am, em, iv.a1, iv.e1, tm, iv.t1, iv.depth - 1});
        }
      };
      auto at = [&](int c, int j) { return f.hit[static_cast<size_t>(c) * static_cast<size_t>(f.elevations) + static_cast<size_t>(j)]; };
      for (int c = 0; c < f.columns; ++c) {
        const double az = f.columnAzimuth(c);
        for (int j = 0; j + 1 < f.elevations; ++j)
          refine({az, elevationOf(j), az, elevationOf(j + 1), at(c, j), at(c, j + 1), config.refinement_depth});
        if (c + 1 < f.columns) {
          const double next = f.columnAzimuth(c + 1);
          for (int j = 0; j < f.elevations; ++j)
            refine({az, elevationOf(j), next, elevationOf(j), at(c, j), at(c + 1, j), config.refinement_depth});
        }
      }
      rays += cast;
    }
  });
  rays_cast_ = rays.load();
}

ArcIdentifiability::~ArcIdentifiability() = default;
size_t ArcIdentifiability::frames() const { return frames_.size(); }

ArcVerdict ArcIdentifiability::classifyInFrame(size_t i, const Vec3& p) const {
  const Frame& f = frames_.at(i);
  if (!f.box.contains(p)) return ArcVerdict::kUnseen;
  const Spherical s = toSpherical(f.sonar_from_world * p);
  if (!f.native->inFieldOfView(s)) return ArcVerdict::kUnseen;
  const int c = f.columnOf(s.azimuth);
  const int j = std::clamp(static_cast<int>(std::lround((s.elevation + f.native->halfAperture()) / f.elevation_step)), 0,
                           f.elevations - 1);
  const float in_front = f.hit[static_cast<size_t>(c) * static_cast<size_t>(f.elevations) + static_cast<size_t>(j)];
  if (static_cast<double>(in_front) < s.range - f.tolerance) return ArcVerdict::kHidden;
  const int beam = f.pooledBeamOfColumn(c);
  const int bin = f.binOf(s.range);
  if (bin < 0) return ArcVerdict::kUnseen;
  if (bin < f.first_bin[static_cast<size_t>(beam)]) return ArcVerdict::kFreeSpace;
  if (f.marked(beam, bin)) return ArcVerdict::kShared;
  return bin < f.last_bin[static_cast<size_t>(beam)] ? ArcVerdict::kSilentArc : ArcVerdict::kSilentBeyond;
}

ArcVerdict ArcIdentifiability::classify(const Vec3& p) const {
  ArcVerdict best = ArcVerdict::kUnseen;
  for (size_t i = 0; i < frames_.size() && best != ArcVerdict::kFreeSpace; ++i)
    best = std::min(best, classifyInFrame(i, p));
  return best;
}

}  // namespace sonarmap::eval
