#pragma once
// Voxel traversal along a ray (Amanatides & Woo 1987): every voxel the ray passes through, in order,
// with the distance at which the ray enters it. Work is proportional to the ray's length in voxels,
// never to the map.
#include <cmath>
#include <limits>
#include <stdexcept>

#include "sonarmap/map/block_layer.h"

namespace sonarmap::map {

struct RaycastHit {
  bool hit = false;
  Index3 voxel = Index3::Zero();  // the first voxel that stopped the ray
  double distance = 0.0;          // m along the ray where it enters that voxel (0: the origin's own voxel)
};

// Walks from the voxel containing `origin` along `direction` (any length > 0; normalised here) and
// returns the first voxel entered within `max_range` m for which stop(voxel_index) is true.
// Throws std::invalid_argument for a zero or non-finite direction, origin or range.
template <class Stop>
RaycastHit raycastVoxels(double voxel_size, const Vec3& origin, const Vec3& direction, double max_range, Stop&& stop) {
  const double norm = direction.norm();
  if (!(norm > 0.0) || !std::isfinite(norm) || !origin.allFinite() || !std::isfinite(max_range))
    throw std::invalid_argument("raycast: origin, direction and range must be finite and the direction non-zero");
  const Vec3 d = direction / norm;
  constexpr double kInf = std::numeric_limits<double>::infinity();
  Index3 v(static_cast<std::int64_t>(std::floor(origin.x() / voxel_size)),
           static_cast<std::int64_t>(std::floor(origin.y() / voxel_size)),
           static_cast<std::int64_t>(std::floor(origin.z() / voxel_size)));
  Index3 step = Index3::Zero();
  Vec3 t_max(kInf, kInf, kInf), t_delta(kInf, kInf, kInf);
  for (int a = 0; a < 3; ++a) {
    if (d[a] > 0.0) {
      step[a] = 1;
      t_max[a] = ((static_cast<double>(v[a]) + 1.0) * voxel_size - origin[a]) / d[a];
      t_delta[a] = voxel_size / d[a];
    } else if (d[a] < 0.0) {
      step[a] = -1;
      t_max[a] = (static_cast<double>(v[a]) * voxel_size - origin[a]) / d[a];
      t_delta[a] = -voxel_size / d[a];
    }
  }
  RaycastHit out;
  double t = 0.0;
  while (t <= max_range) {
    if (stop(static_cast<const Index3&>(v))) {
      out.hit = true;
      out.voxel = v;
      out.distance = t;
      return out;
    }
    int a = 0;
    if (t_max[1] < t_max[a]) a = 1;
    if (t_max[2] < t_max[a]) a = 2;
    t = t_max[a];
    v[a] += step[a];
    t_max[a] += t_delta[a];
  }
  return out;
}

}  // namespace sonarmap::map
