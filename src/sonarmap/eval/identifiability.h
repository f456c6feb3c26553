#pragma once
// Could ANY frame tell a point of water apart from the surface? (docs/detection.md §10)
//
// A binary-return sonar frame reports, per beam and range bin (one elevation arc), whether something
// on that arc returned. Whether a water voxel p is water or solid changes a frame's data only if
//   * p lies in the frame's field of view and in its line of sight (no surface in front of it), and
//   * either p is in FRONT of its beam's first return (the beam is empty up to there: first-return
//     free space can clear p; were p solid, the first return would move to p),
//   * or p's arc (same range bin and beam) holds no surface in the frame's line of sight (the arc is
//     silent; were p solid, it would return).
// A point for which no frame does either is *unidentifiable*: every frame's data are the same
// whether it is water or solid, so no estimator that uses only the data can clear it without also
// dropping the surface it shares its arcs with (a prior on the scene's shape could). The test needs only the trajectory (FrameView), the sonar geometry and the
// truth's ray caster; it never looks at a map or an image.
//
// How the truth is seen: each frame is rendered once on construction. Per render column
// (`azimuth_rays_per_beam` evenly across each beam of the sonar) rays are cast, out to twice
// range_max, at `elevation_rays` evenly spaced elevations across the aperture, edges included. Where
// two neighbouring rays' hits (along elevation, or along azimuth) fall more than one range bin
// apart, the interval is bisected (up to `refinement_depth` times), so that a continuous surface
// marks every bin it crosses and a gap is left only at a real depth discontinuity. Bins and beams
// are those of sonar.downsampled(pooling): the images the mapper integrates. Under-sampling errs
// towards "identifiable" (a missed surface makes an arc look silent), so the unidentifiable count,
// and the best phantom rate computed from it, are lower bounds, tighter with denser rendering.
//
// Assumptions (the mapper's model): returns are binary, every surface in line of sight returns, an
// arc's data do not depend on how much of it returns. Per-frame cost is proportional to the field of
// view (rays), per-point cost to the frames whose field-of-view box contains the point.
#include <cstddef>
#include <cstdint>
#include <vector>

#include "sonarmap/eval/ground_truth.h"
#include "sonarmap/eval/visibility.h"

namespace sonarmap::eval {

struct IdentifiabilityConfig {
  // The images' k × k pooling before mapping (preprocess.downsample; the default 2): arcs are the
  // range bins and beams of sonar.downsampled(pooling).
  int pooling = 2;
  // Rays per native beam, evenly across its width. 2: on the harbour the identifiable phantoms were
  // 102 080 / 78 131 / 71 729 with 1 / 2 / 4 rays per beam (and 1× / 2× / 4× the elevation rays):
  // sparse rays miss surfaces and over-count "identifiable" (docs/detection.md §10.1).
  int azimuth_rays_per_beam = 2;
  // Evenly spaced elevation rays from the lower to the upper edge of the aperture, before
  // refinement. 0: derived so that at range_max two neighbouring rays are at most a quarter voxel
  // apart (bounded to [16, 2048]).
  int elevation_rays = 0;
  // Bisections between two neighbouring rays (along elevation or azimuth) whose hits fall more than
  // one range bin apart.
  int refinement_depth = 6;
  // m. A surface met less than this in front of a point does not hide it (the line-of-sight test);
  // ≤ 0: one voxel edge.
  double occlusion_tolerance = 0.0;

  void validate() const;  // throws std::invalid_argument naming the field ("identifiability.pooling: …")
};

// What the frames can say about a point, the best verdict over all frames (in this order).
enum class ArcVerdict : std::uint8_t {
  kFreeSpace,  // identifiable: in some frame in line of sight and in front of its beam's first return
  kSilentArc,  // identifiable: never in front of a first return, but in some frame on a silent arc
               // nearer than its beam's last surface
  kSilentBeyond,  // identifiable only by a silent arc beyond its beam's last surface (silence that a
                  // mapper trusting it only up to the last return, the default, does not use)
  kShared,     // unidentifiable: in line of sight of some frame, every such frame's arc holds a surface
  kHidden,     // unidentifiable: in some field of view, in no frame's line of sight
  kUnseen,     // in no frame's field of view
};
inline bool identifiable(ArcVerdict v) {
  return v == ArcVerdict::kFreeSpace || v == ArcVerdict::kSilentArc || v == ArcVerdict::kSilentBeyond;
}
// "free_space" | "silent_arc" | "silent_beyond_last" | "shared" | "hidden" | "unseen"
const char* toString(ArcVerdict v);

class ArcIdentifiability {
 public:
  // Renders every frame against `truth` (in parallel). `frames` and `truth` must outlive this
  // object. `voxel_size` (m) sets the derived elevation sampling and the default tolerance.
  ArcIdentifiability(const std::vector<FrameView>& frames, const GroundTruthGeometry& truth, double voxel_size,
                     const IdentifiabilityConfig& config = {});
  ~ArcIdentifiability();
  ArcIdentifiability(const ArcIdentifiability&) = delete;
  ArcIdentifiability& operator=(const ArcIdentifiability&) = delete;

  // The verdict for a point (a voxel centre). Thread-safe.
  ArcVerdict classify(const Vec3& p) const;
  // What one frame says about p (kUnseen outside its field of view). Thread-safe.
  ArcVerdict classifyInFrame(size_t frame, const Vec3& p) const;

  size_t frames() const;
  int elevationRays() const { return elevation_rays_; }
  // Rays cast over all frames, refinement included (for the report).
  size_t raysCast() const { return rays_cast_; }

 private:
  struct Frame;
  std::vector<Frame> frames_;
  int elevation_rays_ = 0;
  size_t rays_cast_ = 0;
};

}  // namespace sonarmap::eval
