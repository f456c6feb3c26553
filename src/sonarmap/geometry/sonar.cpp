#include "sonarmap/geometry/sonar.h"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <sstream>
#include <stdexcept>

namespace sonarmap {
namespace {

[[noreturn]] void fail(const std::string& id, const std::string& field, const std::string& why) {
  throw std::invalid_argument("sonar '" + id + "': " + field + ": " + why);
}

bool finite(double v) { return std::isfinite(v); }

}  // namespace

SonarDescription SonarDescription::Uniform(std::string id, int beams, double fov, int range_bins, double range_min,
                                           double range_max, double elevation_aperture, int intensity_bits,
                                           const Pose& mounting) {
  SonarDescription s;
  s.id = std::move(id);
  s.beams = beams;
  s.range_bins = range_bins;
  s.range_min = range_min;
  s.range_max = range_max;
  s.elevation_aperture = elevation_aperture;
  s.intensity_bits = intensity_bits;
  s.mounting = mounting;
  s.bearings.resize(static_cast<size_t>(std::max(beams, 0)));
  for (int b = 0; b < beams; ++b) s.bearings[static_cast<size_t>(b)] = -0.5 * fov + (b + 0.5) * fov / beams;
  return s;
}

void SonarDescription::validate() const {
  if (beams <= 0) fail(id, "beams", "must be positive, got " + std::to_string(beams));
  if (range_bins <= 0) fail(id, "range_bins", "must be positive, got " + std::to_string(range_bins));
  if (beams > kMaxSonarBeams) fail(id, "beams", "at most " + std::to_string(kMaxSonarBeams) + ", got " + std::to_string(beams));
  if (range_bins > kMaxSonarRangeBins)
    fail(id, "range_bins", "at most " + std::to_string(kMaxSonarRangeBins) + ", got " + std::to_string(range_bins));
  if (static_cast<long long>(beams) * range_bins > kMaxSonarPixels)
    fail(id, "beams × range_bins", std::to_string(static_cast<long long>(beams) * range_bins) + " pixels, more than the " +
                                       std::to_string(kMaxSonarPixels) + " an image may have");
  if (!finite(range_min) || !finite(range_max)) fail(id, "range_min_m/range_max_m", "must be finite");
  if (range_min < 0.0) fail(id, "range_min_m", "must not be negative");
  if (range_max <= range_min) fail(id, "range_max_m", "must be greater than range_min_m");
  if (!finite(elevation_aperture)) fail(id, "elevation_aperture_deg", "must be finite");
  if (elevation_aperture <= 0.0 || elevation_aperture >= std::numbers::pi)
    fail(id, "elevation_aperture_deg", "must be inside (0°, 180°)");
  if (intensity_bits != 8 && intensity_bits != 16) fail(id, "intensity_bits", "must be 8 or 16");
  if (bearings.size() != static_cast<size_t>(beams))
    fail(id, "bearings_deg", "has " + std::to_string(bearings.size()) + " entries for " + std::to_string(beams) + " beams");
  for (size_t b = 0; b < bearings.size(); ++b) {
    if (!finite(bearings[b])) fail(id, "bearings_deg[" + std::to_string(b) + "]", "must be finite");
    if (b > 0 && !(bearings[b] > bearings[b - 1]))
      fail(id, "bearings_deg[" + std::to_string(b) + "]", "bearings must be strictly increasing");
  }
  if (azimuthMin() <= -std::numbers::pi || azimuthMax() >= std::numbers::pi)
    fail(id, "bearings_deg", "the field of view must lie inside (−180°, 180°)");
  if (!mounting.position().allFinite() || !mounting.rotation().coeffs().allFinite())
    fail(id, "mounting", "must be finite");
}

double SonarDescription::azimuthMin() const {
  if (beams == 1) return bearings[0] - 0.5 * elevation_aperture;  // degenerate: no spacing known
  return bearings.front() - 0.5 * (bearings[1] - bearings[0]);
}

double SonarDescription::azimuthMax() const {
  if (beams == 1) return bearings[0] + 0.5 * elevation_aperture;
  const size_t n = bearings.size();
  return bearings[n - 1] + 0.5 * (bearings[n - 1] - bearings[n - 2]);
}

double SonarDescription::azimuthToBeam(double azimuth) const {
  const size_t n = bearings.size();
  if (n == 1) return 0.0;
  if (azimuth <= bearings.front()) return (azimuth - bearings[0]) / (bearings[1] - bearings[0]);
  if (azimuth >= bearings.back())
    return static_cast<double>(n - 1) + (azimuth - bearings[n - 1]) / (bearings[n - 1] - bearings[n - 2]);
  const auto it = std::upper_bound(bearings.begin(), bearings.end(), azimuth);
  const size_t hi = static_cast<size_t>(it - bearings.begin());
  const size_t lo = hi - 1;
  return static_cast<double>(lo) + (azimuth - bearings[lo]) / (bearings[hi] - bearings[lo]);
}

double SonarDescription::beamToAzimuth(double fractional_beam) const {
  const size_t n = bearings.size();
  if (n == 1) return bearings[0];
  const double clamped = std::clamp(fractional_beam, 0.0, static_cast<double>(n - 1));
  size_t lo = static_cast<size_t>(std::floor(clamped));
  if (lo >= n - 1) lo = n - 2;
  const double t = fractional_beam - static_cast<double>(lo);  // may extrapolate beyond the table
  return bearings[lo] + t * (bearings[lo + 1] - bearings[lo]);
}

AlignedBox SonarDescription::fieldOfViewBox(const Pose& world_from_sonar) const {
  // The FOV is a spherical shell sector. Its sensor-frame box is spanned by the corner directions,
  // the range extremes, and the axis crossings (θ = 0, φ = 0) where the sector bulges outwards.
  AlignedBox local;
  const double az[] = {azimuthMin(), azimuthMax(), 0.0};
  const double el[] = {-halfAperture(), halfAperture(), 0.0};
  for (double a : az) {
    if (a < azimuthMin() || a > azimuthMax()) continue;
    for (double e : el)
      for (double r : {range_min, range_max}) local.extend(fromSpherical({r, a, e}));
  }
  // Azimuth ±90° crossings (wide sonars) bulge along ±y.
  for (double a : {-std::numbers::pi / 2, std::numbers::pi / 2})
    if (a > azimuthMin() && a < azimuthMax())
      for (double e : el) local.extend(fromSpherical({range_max, a, e}));
  AlignedBox world;
  for (int corner = 0; corner < 8; ++corner) {
    const Vec3 c((corner & 1) ? local.max.x() : local.min.x(), (corner & 2) ? local.max.y() : local.min.y(),
                 (corner & 4) ? local.max.z() : local.min.z());
    world.extend(world_from_sonar * c);
  }
  // Re-boxing a rotated box inflates it; the ball of radius range_max around the sonar bounds the
  // sector too, and the intersection of two conservative boxes is conservative.
  const Vec3 reach = Vec3::Constant(range_max);
  world.min = world.min.cwiseMax(world_from_sonar.position() - reach);
  world.max = world.max.cwiseMin(world_from_sonar.position() + reach);
  return world;
}

SonarDescription SonarDescription::downsampled(int factor) const {
  if (factor <= 1) return *this;
  SonarDescription d = *this;
  d.range_bins = (range_bins + factor - 1) / factor;
  d.beams = (beams + factor - 1) / factor;
  // The pooled image's last row may be a partial block; keep Δr = k·Δr_original so bin centres
  // stay metric, which extends range_max by the padding of the partial block.
  d.range_max = range_min + d.range_bins * factor * binSize();
  d.bearings.assign(static_cast<size_t>(d.beams), 0.0);
  for (int b = 0; b < d.beams; ++b) {
    const int first = b * factor;
    const int last = std::min(beams, first + factor) - 1;
    d.bearings[static_cast<size_t>(b)] = 0.5 * (bearings[static_cast<size_t>(first)] + bearings[static_cast<size_t>(last)]);
  }
  return d;
}

}  // namespace sonarmap
