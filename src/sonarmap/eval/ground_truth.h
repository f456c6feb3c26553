#pragma once
// The ground truth the metrics harness compares a map against (see docs/evaluation.md).
//
// The simulator's scene implements GroundTruthGeometry; eval/analytic_ground_truth.h is a small
// analytic implementation (planes, boxes, vertical cylinders) for tests. The metrics depend only on
// this interface, so any source of truth (a surveyed mesh, a CAD model) can be plugged in.
//
// All coordinates are world-frame metres, the frame the map is built in.
#include <optional>
#include <string>
#include <vector>

#include "sonarmap/geometry/aabb.h"
#include "sonarmap/geometry/pose.h"

namespace sonarmap::eval {

// A named object of the scene (objects.csv: name,x,y,z gives `reference`).
struct GroundTruthObject {
  std::string name;
  // Reference point, e.g. a point on a pylon's axis. For vertical_axis objects only its x and y matter.
  Vec3 reference = Vec3::Zero();
  // The object's axis-aligned bounds. For an object standing on or in the floor give its part above
  // the floor (what a sonar can see): the vertical-extent metric compares against bounds.min.z/max.z.
  AlignedBox bounds;
  // True for pylons, posts, piles: the object is localised by its vertical axis through `reference`
  // (horizontal distance only, as B's Table 8).
  bool vertical_axis = false;
};

class GroundTruthGeometry {
 public:
  virtual ~GroundTruthGeometry() = default;
  // Unsigned distance from p to the nearest surface of the scene, metres.
  virtual double distanceToSurface(const Vec3& p) const = 0;
  // True if p is inside a closed solid (or below a height-field floor). Points on a surface may
  // answer either way.
  virtual bool insideSolid(const Vec3& p) const = 0;
  // Points on all surfaces inside `region`, no two neighbours farther apart than `spacing` (metres)
  // along the surface, so every voxel of edge ≥ 2·spacing that a surface crosses receives a sample.
  // Surfaces buried inside another solid (a pylon below the sea floor) should be left out: they can
  // never be seen and would otherwise count against recall.
  virtual std::vector<Vec3> sampleSurfaces(double spacing, const AlignedBox& region) const = 0;
  // The scene's named objects (may be empty).
  virtual std::vector<GroundTruthObject> objects() const = 0;
  // Distance t in (0, t_max] along origin + t·direction (direction a unit vector) at which the ray
  // first meets a surface, nullopt if it meets none. The metrics use it for line of sight: a surface
  // counts for recall, and an object is expected, only if some frame's sonar could see it, not when
  // it is hidden behind another surface (the simulator's scene answers with its ray caster).
  virtual std::optional<double> firstHit(const Vec3& origin, const Vec3& direction, double t_max) const = 0;
};

}  // namespace sonarmap::eval
