#pragma once
// The planners' closed-form test scene (tests/plan_test.cpp, tests/ompl/plan_ompl_test.cpp).
#include <algorithm>
#include <cmath>

#include <vector>

#include "sonarmap/esdf/esdf_map.h"
#include "sonarmap/map/occupancy_map.h"
#include "sonarmap/plan/planner.h"

namespace sonarmap::test {

using map::Index3;

// A fully observed box [0, 6] × [0, 4] × [0, 4] m of 0.1 m voxels; a wall 0.4 m thick at x ∈ [2.8, 3.2]
// with (optionally) a 1.6 × 1.6 m window centred at (3, 2.8, 2.2).
struct WallScene {
  static constexpr double kVoxel = 0.1;
  bool window = true;
  bool inWall(const Vec3& p) const {
    if (p.x() < 2.8 || p.x() > 3.2) return false;
    if (!window) return true;
    return !(std::abs(p.y() - 2.8) < 0.8 && std::abs(p.z() - 2.2) < 0.8);
  }
  // Distance from p to the wall's solid (outside it), exact for the box-minus-window shape.
  double wallDistance(const Vec3& p) const {
    // The wall is the slab minus the window prism: the nearest point is on the slab face, or on the
    // window's rim when p's (y, z) projects into the window.
    const double dx = std::max({2.8 - p.x(), p.x() - 3.2, 0.0});
    if (!window) return dx;
    const double wy = std::abs(p.y() - 2.8) - 0.8, wz = std::abs(p.z() - 2.2) - 0.8;  // < 0 inside the window
    if (wy >= 0 || wz >= 0) return dx;  // projects onto the solid part
    return std::hypot(dx, std::max(wy, wz));  // to the rim (the nearer of its sides)
  }
  map::OccupancyMap build() const {
    map::OccupancyMapConfig mc;
    mc.voxel_size = kVoxel;
    mc.block_size = 8;
    map::OccupancyMap m(mc);
    for (int x = 0; x < 60; ++x)
      for (int y = 0; y < 40; ++y)
        for (int z = 0; z < 40; ++z) {
          const Index3 v(x, y, z);
          m.layer().allocateVoxel(v) = inWall(m.layer().voxelCentre(v)) ? map::OccupancyVoxel{4.0f, 3} : map::OccupancyVoxel{-4.0f, 3};
        }
    return m;
  }
};

// The box's outside is unknown (= obstacle): true distance to the obstacles = min(wall, box faces).
inline double trueClearance(const WallScene& s, const Vec3& p) {
  const double box = std::min({p.x(), 6.0 - p.x(), p.y(), 4.0 - p.y(), p.z(), 4.0 - p.z()});
  return std::min(box, s.wallDistance(p));
}

// A scene's map and its batch ESDF. The field refers to the map, so the two live (and stay) together.
struct WallField {
  explicit WallField(const WallScene& scene) : map(scene.build()), field(map, {}) { field.rebuild(); }
  WallField(const WallField&) = delete;
  WallField& operator=(const WallField&) = delete;
  map::OccupancyMap map;
  esdf::EsdfMap field;
};

// The vehicle of the tests through the window: R + margin = 0.6 m leaves 0.2 m either side in the
// window's 1.6 m.
inline plan::PlannerConfig windowVehicle() {
  plan::PlannerConfig pc;
  pc.radius = 0.4;
  pc.margin = 0.2;
  return pc;
}

// The smallest true clearance along a path, sampled every half voxel.
inline double trueMinClearance(const WallScene& s, const std::vector<Vec3>& path) {
  double true_min = 1e9;
  plan::samplePolyline(path, 0.5 * WallScene::kVoxel, [&](const Vec3& p) { true_min = std::min(true_min, trueClearance(s, p)); });
  return true_min;
}

}  // namespace sonarmap::test
