#include "sonarmap/integrate/forward_projection.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>
#include <unordered_map>
#include <unordered_set>
#include <vector>

namespace sonarmap::integrate {

std::string toString(UnresolvedAngle a) { return a == UnresolvedAngle::kAzimuth ? "azimuth" : "elevation"; }
std::string toString(CellSelection s) {
  return s == CellSelection::kMaxLikelihoodRatio ? "max_likelihood_ratio" : "separate_maxima";
}
UnresolvedAngle unresolvedAngleFromString(const std::string& s) {
  if (s == "elevation") return UnresolvedAngle::kElevation;
  if (s == "azimuth") return UnresolvedAngle::kAzimuth;
  throw std::invalid_argument("forward_projection.unresolved: expected 'elevation' or 'azimuth', got '" + s + "'");
}
CellSelection cellSelectionFromString(const std::string& s) {
  if (s == "separate_maxima") return CellSelection::kSeparateMaxima;
  if (s == "max_likelihood_ratio") return CellSelection::kMaxLikelihoodRatio;
  throw std::invalid_argument("forward_projection.selection: expected 'separate_maxima' or 'max_likelihood_ratio', got '" + s + "'");
}

void ForwardProjectionConfig::validate() const {
  auto bad = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument("forward_projection." + field + ": " + why);
  };
  if (!std::isfinite(unresolved_half_width) || unresolved_half_width < 0.0 || unresolved_half_width >= 1.5707963267948966)
    bad("unresolved_half_width", "must be in [0, 90°)");
  if (!std::isfinite(unresolved_step) || unresolved_step <= 0.0) bad("unresolved_step", "must be positive");
  if (unresolved_half_width / unresolved_step > 1e5) bad("unresolved_step", "too small for the half-width (> 2e5 samples)");
  if (!(probability_floor > 0.0 && probability_floor < 1.0)) bad("probability_floor", "must be in (0, 1)");
}

double elfesUpdate(double prior, double p_occ, double p_empty) {
  return p_occ * prior / (p_occ * prior + p_empty * (1.0 - prior));
}

ForwardProjectionIntegrator::ForwardProjectionIntegrator(const ForwardProjectionConfig& config) : config_(config) {
  config_.validate();
}

namespace {

struct CellEvidence {
  float detection = -1.0f;  // −1: no pixel yet
  float noise = -1.0f;
};

void checkImage(const PolarImage& image, const SonarDescription& sonar, const char* name) {
  if (image.rows() != sonar.range_bins || image.cols() != sonar.beams)
    throw std::invalid_argument(std::string("forward projection: ") + name + " image is " + std::to_string(image.rows()) +
                                " × " + std::to_string(image.cols()) + " but sonar '" + sonar.id + "' has " +
                                std::to_string(sonar.range_bins) + " × " + std::to_string(sonar.beams));
  for (float v : image.data())
    if (!(v >= 0.0f && v <= 1.0f))
      throw std::invalid_argument(std::string("forward projection: ") + name + " image holds " + std::to_string(v) +
                                  ", not a probability in [0, 1]");
}

}  // namespace

ForwardProjectionStats ForwardProjectionIntegrator::integrate(map::OccupancyMap& map, const SonarDescription& sonar,
                                                              const Pose& world_from_sonar, const PolarImage& detection,
                                                              const PolarImage& noise) const {
  using Clock = std::chrono::steady_clock;
  sonar.validate();
  checkImage(detection, sonar, "detection-probability");
  checkImage(noise, sonar, "noise-probability");
  ForwardProjectionStats stats;
  const auto t0 = Clock::now();

  // Spread samples: k·step for |k·step| ≤ half-width (symmetric, includes 0).
  const int k_max = static_cast<int>(std::floor(config_.unresolved_half_width / config_.unresolved_step + 1e-9));
  std::vector<double> spread;
  for (int k = -k_max; k <= k_max; ++k) spread.push_back(k * config_.unresolved_step);

  // World-frame unit directions per (beam, sample): the pixel's point is position + r·direction.
  const Mat3 rot = world_from_sonar.rotationMatrix();
  const Vec3 origin = world_from_sonar.position();
  const size_t samples = spread.size();
  std::vector<Vec3> direction(static_cast<size_t>(sonar.beams) * samples);
  for (int b = 0; b < sonar.beams; ++b)
    for (size_t s = 0; s < samples; ++s) {
      const double resolved = sonar.bearings[static_cast<size_t>(b)];
      const Spherical sph = config_.unresolved == UnresolvedAngle::kElevation ? Spherical{1.0, resolved, spread[s]}
                                                                                : Spherical{1.0, spread[s], resolved};
      direction[static_cast<size_t>(b) * samples + s] = rot * fromSpherical(sph);
    }

  const auto& layer = map.layer();
  std::unordered_map<map::Index3, CellEvidence, map::Index3Hash> cells;
  const bool ratio_mode = config_.selection == CellSelection::kMaxLikelihoodRatio;
  const double floor = config_.probability_floor;
  for (int row = 0; row < sonar.range_bins; ++row) {
    const double r = sonar.binCentre(row);
    for (int b = 0; b < sonar.beams; ++b) {
      const float pd = detection.at(row, b), pn = noise.at(row, b);
      ++stats.pixels;
      // Consecutive samples of one pixel usually share a cell: remember the last one.
      map::Index3 last_key(0, 0, 0);
      CellEvidence* last = nullptr;
      for (size_t s = 0; s < samples; ++s) {
        const map::Index3 key = layer.pointToVoxel(origin + r * direction[static_cast<size_t>(b) * samples + s]);
        ++stats.samples;
        if (!last || key != last_key) {
          last = &cells[key];
          last_key = key;
        }
        CellEvidence& cell = *last;
        if (!ratio_mode) {
          cell.detection = std::max(cell.detection, pd);
          cell.noise = std::max(cell.noise, pn);
        } else if (cell.detection < 0.0f ||
                   std::log(std::max<double>(pd, floor)) - std::log(std::max<double>(pn, floor)) >
                       std::log(std::max<double>(cell.detection, floor)) - std::log(std::max<double>(cell.noise, floor))) {
          cell.detection = pd;
          cell.noise = pn;
        }
      }
    }
  }
  const auto t1 = Clock::now();

  auto& mutable_layer = map.layer();
  std::unordered_set<map::Index3, map::Index3Hash> blocks;
  for (const auto& [key, cell] : cells) {
    const double delta = std::log(std::max<double>(cell.detection, floor)) - std::log(std::max<double>(cell.noise, floor));
    map.update(mutable_layer.allocateVoxel(key), static_cast<float>(delta));
    blocks.insert(mutable_layer.voxelToBlock(key));
  }
  stats.cells_updated = cells.size();
  stats.touched_blocks.assign(blocks.begin(), blocks.end());
  std::sort(stats.touched_blocks.begin(), stats.touched_blocks.end(), [](const map::Index3& a, const map::Index3& b) {
    return std::tie(a.z(), a.y(), a.x()) < std::tie(b.z(), b.y(), b.x());
  });
  const auto t2 = Clock::now();
  stats.project_s = std::chrono::duration<double>(t1 - t0).count();
  stats.update_s = std::chrono::duration<double>(t2 - t1).count();
  return stats;
}

}  // namespace sonarmap::integrate
