#include "sonarmap/sim/example_image.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>

#include "sonarmap/geometry/ray_box.h"

namespace sonarmap::sim {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

}  // namespace

ExampleImage makeExampleImage() {
  ExampleImage ex;
  ex.sonar_height = 2.0;
  ex.sonar = SonarDescription::Uniform("example", 128, 130 * kDeg, 110, 0.3, 10.0, 20 * kDeg, 8,
                                       Pose::FromRollPitchYaw(Vec3(0, 0, 0), {0.0, 20 * kDeg, 0.0}));
  ex.image = PolarImage(ex.sonar.range_bins, ex.sonar.beams);
  const Pose world_from_sonar(Vec3(0, 0, ex.sonar_height), Quat::Identity());
  const Pose pose = world_from_sonar * ex.sonar.mounting;
  const Vec3 box_lo(5.0, -1.0, 0.0), box_hi(6.0, 0.5, 1.0);  // a 1 m cube-ish box standing on the floor
  constexpr int kElevationSamples = 1024;
  std::vector<double> energy(ex.image.data().size(), 0.0);
  for (int b = 0; b < ex.sonar.beams; ++b) {
    for (int k = 0; k < kElevationSamples; ++k) {
      const double el = -ex.sonar.halfAperture() + ex.sonar.elevation_aperture * (k + 0.5) / kElevationSamples;
      const Vec3 d = pose.rotation() * fromSpherical({1.0, ex.sonar.bearings[static_cast<size_t>(b)], el});
      const Vec3& o = pose.position();
      double t = std::numeric_limits<double>::infinity();
      Vec3 n(0, 0, 1);
      if (d.z() < 0) t = -o.z() / d.z();  // floor plane z = 0
      // The sonar is outside the box, so an entry always has its face's normal.
      if (const auto box = rayBoxEntry(o, d, box_lo, box_hi); box && box->t < t) {
        t = box->t;
        n = box->normal;
      }
      if (!std::isfinite(t) || t < ex.sonar.range_min || t >= ex.sonar.range_max) continue;
      const int bin = static_cast<int>((t - ex.sonar.range_min) / ex.sonar.binSize());
      energy[static_cast<size_t>(bin) * static_cast<size_t>(ex.sonar.beams) + static_cast<size_t>(b)] +=
          std::max(0.0, -d.dot(n));
    }
  }
  double peak = 0.0;
  for (double e : energy) peak = std::max(peak, e);
  for (size_t i = 0; i < energy.size(); ++i)
    ex.image.data()[i] = peak > 0 ? static_cast<float>(std::round(255.0 * std::sqrt(energy[i] / peak))) : 0.0f;
  return ex;
}

}  // namespace sonarmap::sim
