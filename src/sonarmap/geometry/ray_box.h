#pragma once
// Where a ray first meets an axis-aligned box, by the slab method. Used by the built-in example
// image and by tests that need an exact reference for ray casting.
#include <algorithm>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

#include "sonarmap/geometry/pose.h"

namespace sonarmap {

struct RayBoxEntry {
  double t = 0.0;               // distance along the ray, in units of |d|
  Vec3 normal = Vec3::Zero();   // outward normal of the face entered; zero when the ray starts inside
};

// The first point of o + t·d (t ≥ 0) inside the closed box [lo, hi], or nothing if the ray misses it.
inline std::optional<RayBoxEntry> rayBoxEntry(const Vec3& o, const Vec3& d, const Vec3& lo, const Vec3& hi) {
  double t0 = 0.0, t1 = std::numeric_limits<double>::infinity();
  int entry_axis = -1;  // stays −1 when the origin is already inside every slab
  for (int a = 0; a < 3; ++a) {
    if (std::abs(d[a]) < 1e-12) {  // parallel to this slab: inside it or never
      if (o[a] < lo[a] || o[a] > hi[a]) return std::nullopt;
      continue;
    }
    double near = (lo[a] - o[a]) / d[a], far = (hi[a] - o[a]) / d[a];
    if (near > far) std::swap(near, far);
    if (near > t0) {
      t0 = near;
      entry_axis = a;
    }
    t1 = std::min(t1, far);
    if (t0 > t1) return std::nullopt;
  }
  RayBoxEntry hit;
  hit.t = t0;
  if (entry_axis >= 0) hit.normal[entry_axis] = d[entry_axis] > 0 ? -1.0 : 1.0;
  return hit;
}

}  // namespace sonarmap
