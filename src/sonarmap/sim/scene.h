#pragma once
// Scenes with known geometry for the sonar simulator: a sea floor (plane or height field) and named
// objects built from analytic primitives (boxes, cylinders, thin bars, spheres) or triangle meshes
// loaded through assimp. Everything is triangulated into an Embree scene for ray casting; the
// ground-truth queries (distance, inside, surface samples) are analytic for primitives and
// point-to-triangle for meshes and the height-field floor (whose true surface IS its triangulation,
// the surface the sonar sees).
//
// Coordinates are world coordinates in metres. Heights are along the world z axis. In an ENU world
// "below the floor" means z < floor height; in NED it means z > floor height (z points down).
#include <array>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "sonarmap/eval/ground_truth.h"
#include "sonarmap/geometry/aabb.h"
#include "sonarmap/geometry/pose.h"

namespace sonarmap::sim {

using Vec2 = Eigen::Vector2d;

struct TriangleMesh {
  std::vector<Vec3> vertices;
  std::vector<std::array<std::uint32_t, 3>> triangles;

  void append(const TriangleMesh& other);
  AlignedBox bounds() const;
  size_t size() const { return triangles.size(); }
};

// Reads OBJ/PLY/STL (anything assimp reads), triangulated, all meshes of the file merged, node
// transforms applied. Throws std::runtime_error naming the file.
TriangleMesh loadMeshFile(const std::string& path);

// Smooth random dunes/ripples: a sum of `components` sinusoids whose directions scatter ±spread
// around a dominant direction, wavelengths log-uniform in [wavelength_min, wavelength_max], random
// phases; all drawn from `seed`. `amplitude` is the standard deviation of the resulting height.
struct DuneField {
  std::uint64_t seed = 1;
  double amplitude = 0.1;       // m (standard deviation of the height)
  double wavelength_min = 1.5;  // m
  double wavelength_max = 6.0;  // m
  int components = 8;
  double direction_spread = 0.5;  // rad, scatter of the crest directions

  double height(double x, double y) const;
};

// A raised ridge of the bed along a segment, with a raised-cosine cross-section of full base width
// `width` and crest height `height` (e.g. B's berm in front of the bridge pylons). Rounded ends.
struct Ridge {
  Vec2 from = Vec2::Zero();
  Vec2 to = Vec2::Zero();
  double height = 1.0;  // m
  double width = 4.0;   // m, full width at the base

  double height_at(double x, double y) const;
};

struct Floor {
  enum class Type { kPlane, kHeightField };
  Type type = Type::kPlane;
  double z = 0.0;  // m, base height
  // Extent of the triangulated floor (a plane is infinite for the ground-truth queries; rays only
  // see it inside the extent). Height fields are clamped to their edge heights outside it.
  double x_min = -50, x_max = 50, y_min = -50, y_max = 50;
  double resolution = 0.25;  // m, grid spacing of the height field triangulation
  double reflectivity = 0.3;  // backscatter strength relative to objects (1)
  std::optional<DuneField> dunes;
  std::vector<Ridge> ridges;
  // Optional explicit grid of heights above z: grid_rows × grid_cols values, row-major, row 0 at
  // y_min, column 0 at x_min, spanning the extent; interpolated bilinearly.
  int grid_rows = 0, grid_cols = 0;
  std::vector<double> grid;

  // The smooth (analytic) height; the scene's true surface is its piecewise-linear sampling at
  // `resolution`, see Scene::floorHeight.
  double analyticHeight(double x, double y) const;
};

// One analytic primitive or mesh, in world coordinates.
struct Primitive {
  enum class Type { kBox, kCylinder, kBar, kSphere, kMesh };
  Type type = Type::kBox;
  // Box: centre, full size, orientation. Sphere: centre, radius. Mesh: position/rotation/scale
  // applied to the file's coordinates.
  Vec3 centre = Vec3::Zero();
  Vec3 size = Vec3::Ones();
  Quat rotation = Quat::Identity();
  // Cylinder/bar: axis end points and radius (a bar is a thin cylinder with fewer facets).
  Vec3 from = Vec3::Zero();
  Vec3 to = Vec3::UnitZ();
  double radius = 0.5;
  // Mesh
  std::string mesh_file;  // as given (relative paths are relative to mesh_base_dir)
  std::string mesh_base_dir;
  double scale = 1.0;
  TriangleMesh mesh;  // world coordinates, filled when the scene is loaded

  // Signed distance (negative inside). Meshes: unsigned distance with the sign from a parity test.
  double signedDistance(const Vec3& p) const;
  bool inside(const Vec3& p) const;
  TriangleMesh triangulate() const;
  bool isVerticalCylinder() const;
  std::string meshPath() const;
};

struct SceneObject {
  std::string name;
  bool group = false;  // written as `type: group` with `parts`
  std::vector<Primitive> parts;
  double reflectivity = 1.0;
  std::optional<Vec3> reference;  // default: see Scene::objects()
};

struct RayHit {
  double distance = 0.0;  // m along the (unit) ray
  Vec3 normal = Vec3::UnitZ();  // unit, facing the ray's origin
  int object = -1;  // index into Scene::items(), −1 for the floor
  double reflectivity = 1.0;
};

class Scene final : public eval::GroundTruthGeometry {
 public:
  Scene();
  ~Scene() override;
  Scene(Scene&&) noexcept;
  Scene& operator=(Scene&&) noexcept;
  Scene(const Scene&) = delete;
  Scene& operator=(const Scene&) = delete;

  WorldFrame world_frame = WorldFrame::kENU;

  void setFloor(Floor floor);
  const std::optional<Floor>& floor() const { return floor_; }
  // Loads mesh files of the object's parts (if not loaded yet). Names must be unique.
  void addObject(SceneObject object);
  const std::vector<SceneObject>& items() const { return objects_; }

  // Triangulates everything and builds the Embree scene. Call after the last change; ray casting
  // before it throws std::logic_error. Changing the scene un-commits it.
  void commit();
  bool committed() const { return rt_ != nullptr; }
  size_t triangleCount() const;

  // Closest hit along origin + t·direction (direction need not be unit), t in [t_min, t_max].
  std::optional<RayHit> intersect(const Vec3& origin, const Vec3& direction, double t_min, double t_max) const;
  // 16 rays at once (rtcIntersect16); `valid[i]` false skips ray i.
  void intersect16(const Vec3& origin, const std::array<Vec3, 16>& directions, const std::array<bool, 16>& valid,
                   double t_min, double t_max, std::array<std::optional<RayHit>, 16>& hits) const;

  // The floor's true surface height at (x, y) (the triangulated height field, or the plane).
  double floorHeight(double x, double y) const;

  // eval::GroundTruthGeometry
  double distanceToSurface(const Vec3& p) const override;
  bool insideSolid(const Vec3& p) const override;
  // Points on every surface, about `spacing` apart, inside `region` (an empty region = everywhere).
  std::vector<Vec3> sampleSurfaces(double spacing, const AlignedBox& region) const override;
  // One entry per named object. reference: the object's `reference` if given; for an object made
  // of vertical cylinders (a pylon) the axis point at floor height; otherwise its bounding-box centre.
  std::vector<eval::GroundTruthObject> objects() const override;
  // The ray caster's first hit (intersect); the scene must be committed.
  std::optional<double> firstHit(const Vec3& origin, const Vec3& direction, double t_max) const override;

 private:
  struct Embree;
  void uncommit();
  double floorDistance(const Vec3& p) const;
  void buildFloorGrid();

  std::optional<Floor> floor_;
  std::vector<SceneObject> objects_;
  // Height-field samples (what is triangulated): nx × ny, row-major in y.
  int nx_ = 0, ny_ = 0;
  double dx_ = 0, dy_ = 0;
  std::vector<double> heights_;
  double height_min_ = 0, height_max_ = 0;
  // Height range per tile of kFloorTile × kFloorTile cells: floorDistance skips tiles that cannot
  // hold the nearest point.
  static constexpr int kFloorTile = 8;
  int tiles_x_ = 0, tiles_y_ = 0;
  std::vector<double> tile_min_, tile_max_;
  std::unique_ptr<Embree> rt_;
};

}  // namespace sonarmap::sim
