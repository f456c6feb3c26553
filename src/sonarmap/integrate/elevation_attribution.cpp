#include "sonarmap/integrate/elevation_attribution.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>
#include <vector>

#include "sonarmap/geometry/spherical.h"
#include "sonarmap/model/sensor_model.h"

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

// The map's belief at world points, remembering the last block looked up: the cells of one arc and
// of neighbouring beams mostly fall in the same block, so most lookups need no hash probe.
class BeliefLookup {
 public:
  explicit BeliefLookup(const map::BlockLayer<map::OccupancyVoxel>& layer) : layer_(layer) {}
  double at(const Vec3& p) {
    const map::Index3 v = layer_.pointToVoxel(p);
    const map::Index3 b = layer_.voxelToBlock(v);
    if (!valid_ || b != block_index_) {
      block_index_ = b;
      block_ = layer_.findBlock(b);
      valid_ = true;
    }
    if (!block_) return 0.5;
    const map::Index3 l = layer_.voxelToLocal(v);
    const map::OccupancyVoxel& voxel = block_->at(static_cast<int>(l.x()), static_cast<int>(l.y()), static_cast<int>(l.z()));
    return voxel.observations > 0 ? model::logistic(voxel.log_odds) : 0.5;
  }

 private:
  const map::BlockLayer<map::OccupancyVoxel>& layer_;
  map::Index3 block_index_ = map::Index3::Zero();
  const map::BlockLayer<map::OccupancyVoxel>::BlockType* block_ = nullptr;
  bool valid_ = false;
};

}  // namespace

size_t attributeElevationToMap(model::ProbabilityTensor& tensor, const SonarDescription& sonar,
                               const map::OccupancyMap& map, const Pose& world_from_sonar,
                               const ElevationAttributionConfig& config) {
  if (!config.enabled) return 0;
  config.validate();
  const int levels = tensor.levels(), bins = tensor.rangeBins(), beams = tensor.beams();
  if (levels < 2) return 0;  // one level: nothing to share out
  const auto& elevations = tensor.levelElevations();
  const Mat3 rot = world_from_sonar.rotationMatrix();
  const Vec3 origin = world_from_sonar.position();
  // World direction of every (beam, level) ray, once per frame: a cell is origin + r · direction.
  std::vector<Vec3> direction(static_cast<size_t>(beams) * static_cast<size_t>(levels));
  for (int j = 0; j < beams; ++j) {
    const double az = sonar.bearings[static_cast<size_t>(j)];
    for (int l = 0; l < levels; ++l) {
      const double el = elevations[static_cast<size_t>(l)];
      direction[static_cast<size_t>(j) * static_cast<size_t>(levels) + static_cast<size_t>(l)] =
          rot * Vec3(std::cos(az) * std::cos(el), std::sin(az) * std::cos(el), std::sin(el));
    }
  }
  const auto& layer = map.layer();
  const bool explain = config.detection_probability > 0.0;
  std::atomic<size_t> arcs{0};
  tbb::parallel_for(tbb::blocked_range<int>(0, bins), [&](const tbb::blocked_range<int>& rows) {
    std::vector<double> prob(static_cast<size_t>(levels)), factor(static_cast<size_t>(levels)), others(static_cast<size_t>(levels));
    BeliefLookup belief(layer);
    size_t local = 0;
    for (int i = rows.begin(); i != rows.end(); ++i) {
      const double r = sonar.binCentre(i);
      for (int j = 0; j < beams; ++j) {
        double mass = 0.0, weighted = 0.0;
        const Vec3* dir = direction.data() + static_cast<size_t>(j) * static_cast<size_t>(levels);
        for (int l = 0; l < levels; ++l) {
          const float t = tensor.at(l, i, j);
          if (!(t > 0.0f)) continue;
          const double pi = belief.at(origin + r * dir[l]);
          prob[static_cast<size_t>(l)] = pi;
          mass += t;
          weighted += t * pi;
        }
        if (!(mass > 0.0)) continue;
        const double mean = weighted / mass;
        // Explaining away: E_l = the product over the arc's other candidates k of
        // (1 − P_d d_k π_k) / (1 − P_d d_k π_0), by prefix and suffix products (no division, so a
        // factor of 0 at P_d d_k = π_k = 1 is exact). Non-candidates (T ≤ 0) contribute 1.
        if (explain) {
          double peak = 0.0;
          for (int l = 0; l < levels; ++l) peak = std::max(peak, static_cast<double>(tensor.at(l, i, j)));
          for (int l = 0; l < levels; ++l) {
            const double t = tensor.at(l, i, j);
            const double pd = t > 0.0 ? config.detection_probability * (t / peak) : 0.0;
            factor[static_cast<size_t>(l)] = pd > 0.0 ? (1.0 - pd * prob[static_cast<size_t>(l)]) / (1.0 - pd * 0.5) : 1.0;
          }
          double prefix = 1.0;
          for (int l = 0; l < levels; ++l) {
            others[static_cast<size_t>(l)] = prefix;
            prefix *= factor[static_cast<size_t>(l)];
          }
          double suffix = 1.0;
          for (int l = levels - 1; l >= 0; --l) {
            others[static_cast<size_t>(l)] *= suffix;
            suffix *= factor[static_cast<size_t>(l)];
          }
        }
        for (int l = 0; l < levels; ++l) {
          float& t = tensor.at(l, i, j);
          if (!(t > 0.0f)) continue;
          double w = weightPower(prob[static_cast<size_t>(l)] / mean, config.exponent);
          if (explain) w *= others[static_cast<size_t>(l)];
          t = static_cast<float>(t * std::min(config.max_weight, w));
        }
        ++local;
      }
    }
    arcs += local;
  });
  return arcs.load();
}

}  // namespace sonarmap::integrate
