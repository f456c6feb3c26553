#pragma once
// An analytic ground truth made of planes (optionally bounding a solid half-space, e.g. a flat
// floor), solid axis-aligned boxes and solid vertical cylinders (pylons). Exact distances, exact
// inside tests, deterministic surface samples: what the metrics tests are computed by hand against.
//
// The scene is the union of its primitives:
//   * distanceToSurface = the minimum over the primitives' own surfaces;
//   * insideSolid       = inside any primitive's solid (boundaries count as inside);
//   * sampleSurfaces    = every primitive's surface samples, minus those strictly inside another
//                         primitive's solid (buried parts, e.g. a pylon below the floor).
#include <string>
#include <vector>

#include "sonarmap/eval/ground_truth.h"

namespace sonarmap::eval {

class AnalyticGroundTruth final : public GroundTruthGeometry {
 public:
  // Infinite plane through `point` with normal `normal` (normalised here). solid_below: the
  // half-space the normal points away from is solid (a floor); otherwise the plane is a thin wall.
  AnalyticGroundTruth& addPlane(const Vec3& point, const Vec3& normal, bool solid_below = true);
  // Solid box. A non-empty name makes it an object (reference = box centre).
  AnalyticGroundTruth& addBox(const AlignedBox& box, const std::string& name = "");
  // Solid vertical cylinder of `radius` around the axis through (x, y) from z_min to z_max, caps
  // included. A non-empty name makes it a vertical_axis object (reference = axis mid-point; bounds =
  // the cylinder's box).
  AnalyticGroundTruth& addVerticalCylinder(double x, double y, double radius, double z_min, double z_max,
                                           const std::string& name = "");

  double distanceToSurface(const Vec3& p) const override;
  bool insideSolid(const Vec3& p) const override;
  std::vector<Vec3> sampleSurfaces(double spacing, const AlignedBox& region) const override;
  std::vector<GroundTruthObject> objects() const override { return objects_; }
  // Exact ray–plane, ray–box (slabs) and ray–capped-cylinder intersections.
  std::optional<double> firstHit(const Vec3& origin, const Vec3& direction, double t_max) const override;

 private:
  enum class Kind { kPlane, kBox, kCylinder };
  struct Primitive {
    Kind kind = Kind::kPlane;
    Vec3 point = Vec3::Zero();   // plane point; cylinder (x, y, ·)
    Vec3 normal = Vec3::UnitZ(); // plane normal
    bool solid = true;
    AlignedBox box;              // box; cylinder bounds
    double radius = 0.0;         // cylinder
  };
  static double surfaceDistance(const Primitive& q, const Vec3& p);
  static bool inside(const Primitive& q, const Vec3& p);
  static std::optional<double> hit(const Primitive& q, const Vec3& o, const Vec3& d, double t_max);
  static void sample(const Primitive& q, double spacing, const AlignedBox& region, std::vector<Vec3>& out);

  std::vector<Primitive> primitives_;
  std::vector<GroundTruthObject> objects_;
};

// Evenly spaced values from lo to hi inclusive, no gap larger than max_step (empty if hi < lo).
std::vector<double> linspaceMaxStep(double lo, double hi, double max_step);

}  // namespace sonarmap::eval
