#pragma once
// Forward-projection occupancy update of source B (eq. 3-8…3-11, 4-4; SPEC §5): every pixel of a
// detection-probability image P(z | occupied) and of the matching noise-probability image
// P(z | empty) is projected into the map along its unresolved angle, and each touched cell gets the
// Elfes update
//
//     p' = P(z|occ)·p / (P(z|occ)·p + P(z|empty)·(1 − p))       [B 4-4]
//
// applied in log-odds form: l' = l + ln P(z|occ) − ln P(z|empty), then clamped by the map.
//
// Which probabilities a cell keeps when several pixels (or spread samples) land in it:
//   * CellSelection::kSeparateMaxima (default, B's code HorImage2Map/VertImage2Map): the MAXIMUM
//     detection probability over those pixels and, separately, the MAXIMUM noise probability over the
//     same pixels — the two may come from different pixels. B names this max as an error source.
//   * CellSelection::kMaxLikelihoodRatio: the (P(z|occ), P(z|empty)) pair of the single pixel with
//     the largest ratio P(z|occ)/P(z|empty) — the most "occupied" pixel, a consistent pair.
// A cell is updated once per frame, whatever the number of pixels landing in it.
//
// Geometry: pixel (bin i, column j) is at range binCentre(i) (B: i·max_range/height). The resolved
// angle is bearings[j]; the unresolved angle is sampled symmetrically at k·step, |k·step| ≤ half_width
// (defaults ±7° at 0.5°: 29 samples, B's code). UnresolvedAngle::kElevation (a horizontal FLS in its
// own frame — and B's vertical sonar too when it is described as the same sonar rolled 90° about its
// boresight in `mounting`): direction = fromSpherical(r, bearings[j], φ_k). UnresolvedAngle::kAzimuth
// (B's vertical sonar described unrolled): the column angle is the ELEVATION and the azimuth is
// sampled: direction = fromSpherical(r, θ_k, bearings[j]). Samples are points; with coarse steps and
// fine cells the arc can skip cells (as in B).
#include <cstdint>
#include <string>
#include <vector>

#include "sonarmap/geometry/pose.h"
#include "sonarmap/geometry/sonar.h"
#include "sonarmap/image/polar_image.h"
#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::integrate {

enum class UnresolvedAngle { kElevation, kAzimuth };
enum class CellSelection { kSeparateMaxima, kMaxLikelihoodRatio };
std::string toString(UnresolvedAngle a);  // "elevation" | "azimuth"
std::string toString(CellSelection s);    // "separate_maxima" | "max_likelihood_ratio"
UnresolvedAngle unresolvedAngleFromString(const std::string& s);  // throws std::invalid_argument
CellSelection cellSelectionFromString(const std::string& s);      // throws std::invalid_argument

struct ForwardProjectionConfig {
  // rad; half-width of the spread over the unresolved angle. B: ±7°, matched to the other sonar's
  // resolution (SPEC §1). Use ~half the elevation aperture for a single sonar.
  double unresolved_half_width = 7.0 * 3.14159265358979323846 / 180.0;
  double unresolved_step = 0.5 * 3.14159265358979323846 / 180.0;  // rad; B's code (its text: 1°)
  UnresolvedAngle unresolved = UnresolvedAngle::kElevation;        // see the header comment
  CellSelection selection = CellSelection::kSeparateMaxima;        // B's behaviour
  // Likelihoods below this are raised to it before taking logarithms (B's ProbImages assigns 1e-4 to
  // unknown bins), so a zero never gives an infinite update.
  double probability_floor = 1e-4;

  void validate() const;  // throws std::invalid_argument naming the field ("forward_projection.…")
};

struct ForwardProjectionStats {
  double project_s = 0, update_s = 0;  // wall clock
  std::uint64_t pixels = 0;            // pixels projected
  std::uint64_t samples = 0;           // pixel × spread samples
  std::uint64_t cells_updated = 0;     // distinct cells given the Elfes update
  // The blocks holding those cells, in (z, y, x) lexicographic order (as FrameStats::touched_blocks):
  // the only blocks the frame changed, for incremental consumers (ESDF, change notifications).
  std::vector<map::Index3> touched_blocks;
};

class ForwardProjectionIntegrator {
 public:
  explicit ForwardProjectionIntegrator(const ForwardProjectionConfig& config = {});
  const ForwardProjectionConfig& config() const { return config_; }

  // Both images: rows = range bins, cols = beams of `sonar`, values = probabilities in [0, 1]
  // (throws std::invalid_argument on a size mismatch or a value outside [0, 1] / NaN).
  ForwardProjectionStats integrate(map::OccupancyMap& map, const SonarDescription& sonar, const Pose& world_from_sonar,
                                   const PolarImage& detection_probability, const PolarImage& noise_probability) const;

 private:
  ForwardProjectionConfig config_;
};

// Elfes update [B 4-4] in probability space, for tests and documentation.
double elfesUpdate(double prior, double p_measurement_given_occupied, double p_measurement_given_empty);

}  // namespace sonarmap::integrate
