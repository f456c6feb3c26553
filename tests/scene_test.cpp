// Scenes: analytic ground truth against hand-computed values, ray casting, YAML round trip and
// errors, mesh loading through assimp.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>
#include <random>
#include <unistd.h>

#include "sonarmap/io/yaml_error.h"
#include "sonarmap/sim/scene.h"
#include "sonarmap/sim/scene_yaml.h"

namespace sonarmap::sim {
namespace {

namespace fs = std::filesystem;
constexpr double kDeg = std::numbers::pi / 180.0;

fs::path tempDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sonarmap_scene_test_" + name + "_" + std::to_string(::getpid()));
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

SceneObject single(const std::string& name, Primitive p) {
  SceneObject o;
  o.name = name;
  o.parts.push_back(std::move(p));
  return o;
}

Primitive box(const Vec3& c, const Vec3& size, double yaw = 0.0) {
  Primitive p;
  p.type = Primitive::Type::kBox;
  p.centre = c;
  p.size = size;
  p.rotation = quaternionFromRollPitchYaw({0, 0, yaw});
  return p;
}

Primitive cylinder(const Vec3& a, const Vec3& b, double r, bool bar = false) {
  Primitive p;
  p.type = bar ? Primitive::Type::kBar : Primitive::Type::kCylinder;
  p.from = a;
  p.to = b;
  p.radius = r;
  return p;
}

TEST(Scene, OrientedBoxDistanceAndInside) {
  Scene s;
  s.addObject(single("box", box({0, 0, 0.5}, {1, 2, 1}, 90 * kDeg)));  // world extent: x ±1, y ±0.5
  EXPECT_NEAR(s.distanceToSurface({2, 0, 0.5}), 1.0, 1e-12);            // unrotated it would be 1.5
  EXPECT_NEAR(s.distanceToSurface({0, 1.5, 0.5}), 1.0, 1e-12);
  EXPECT_NEAR(s.distanceToSurface({0, 0.4, 0.5}), 0.1, 1e-12);          // inside, 0.1 from the y face
  EXPECT_TRUE(s.insideSolid({0, 0.4, 0.5}));
  EXPECT_FALSE(s.insideSolid({0, 0.6, 0.5}));
  EXPECT_NEAR(s.distanceToSurface({2, 1.5, 2}), std::sqrt(1.0 + 1.0 + 1.0), 1e-12);  // corner
}

TEST(Scene, CylindersBarsSpheres) {
  Scene s;
  s.addObject(single("pylon", cylinder({1, 1, -1}, {1, 1, 2}, 0.5)));
  s.addObject(single("bar", cylinder({10, 0, 0}, {11, 1, 0}, 0.1, true)));
  Primitive sp;
  sp.type = Primitive::Type::kSphere;
  sp.centre = {-10, 0, 0};
  sp.radius = 2;
  s.addObject(single("ball", sp));
  EXPECT_NEAR(s.distanceToSurface({3, 1, 0}), 1.5, 1e-12);
  EXPECT_NEAR(s.distanceToSurface({1, 1, 2.5}), 0.5, 1e-12);   // above the top cap
  EXPECT_NEAR(s.distanceToSurface({1.2, 1, 0}), 0.3, 1e-12);   // inside, nearest the side
  EXPECT_TRUE(s.insideSolid({1.2, 1, 0}));
  EXPECT_FALSE(s.insideSolid({1, 1, 2.1}));
  EXPECT_NEAR(s.distanceToSurface({10, 1, 0}), std::sqrt(0.5) - 0.1, 1e-12);  // off a diagonal bar
  EXPECT_NEAR(s.distanceToSurface({-10, 0, 5}), 3.0, 1e-12);
  EXPECT_TRUE(s.insideSolid({-10, 1.9, 0}));
  const auto objs = s.objects();
  ASSERT_EQ(objs.size(), 3u);
  EXPECT_TRUE(objs[0].vertical_axis);
  EXPECT_FALSE(objs[1].vertical_axis);
  EXPECT_NEAR(objs[0].reference.z(), -1.0, 1e-12);  // no floor: the axis' lower end
}

TEST(Scene, PlaneFloorAndPylonReferenceAtFloorHeight) {
  Scene s;
  Floor f;
  f.z = -2;
  s.setFloor(f);
  s.addObject(single("pylon", cylinder({5, 5, -3}, {5, 5, 7}, 0.9)));
  EXPECT_NEAR(s.distanceToSurface({0, 0, 1}), 3.0, 1e-12);
  EXPECT_TRUE(s.insideSolid({0, 0, -3}));
  EXPECT_FALSE(s.insideSolid({0, 0, -1}));
  const auto o = s.objects().at(0);
  EXPECT_EQ(o.name, "pylon");
  EXPECT_TRUE(o.vertical_axis);
  EXPECT_NEAR((o.reference - Vec3(5, 5, -2)).norm(), 0.0, 1e-12);
  EXPECT_NEAR(o.bounds.min.z(), -2, 1e-9);  // the part above the floor
  EXPECT_NEAR(o.bounds.max.z(), 7, 1e-9);
  // Buried surfaces (the pylon below the floor, the floor inside the pylon) are not sampled.
  const auto pts = s.sampleSurfaces(0.1, AlignedBox{Vec3(3, 3, -4), Vec3(7, 7, 8)});
  size_t on_pylon = 0;
  for (const Vec3& p : pts) {
    EXPECT_GE(p.z(), -2 - 1e-6);
    EXPECT_FALSE(std::hypot(p.x() - 5, p.y() - 5) < 0.85 && std::abs(p.z() + 2) < 1e-9) << p.transpose();
    on_pylon += std::abs(std::hypot(p.x() - 5, p.y() - 5) - 0.9) < 1e-6;
  }
  EXPECT_GT(on_pylon, 1000u);
}

TEST(Scene, HeightFieldRidgeAndExactTriangleDistance) {
  Scene s;
  Floor f;
  f.type = Floor::Type::kHeightField;
  f.x_min = -10;
  f.x_max = 10;
  f.y_min = -5;
  f.y_max = 5;
  f.resolution = 0.25;
  f.ridges.push_back({{0, -5}, {0, 5}, 1.0, 4.0});
  s.setFloor(f);
  EXPECT_NEAR(s.floorHeight(0, 0), 1.0, 1e-12);  // crest on a grid line
  EXPECT_NEAR(s.floorHeight(5, 0), 0.0, 1e-12);
  EXPECT_NEAR(s.floorHeight(1, 2), 0.5, 1e-12);  // raised cosine: half height at a quarter width
  EXPECT_TRUE(s.insideSolid({0, 0, 0.9}));
  EXPECT_FALSE(s.insideSolid({3, 0, 0.1}));
  EXPECT_NEAR(s.distanceToSurface({0, 0, 3}), 2.0, 1e-3);
  // Off the crest, above the slope: the ring search must equal a brute-force search of dense samples.
  std::mt19937_64 rng(3);
  std::uniform_real_distribution<double> ux(-3, 3), uz(-0.5, 3);
  const auto samples = s.sampleSurfaces(0.02, AlignedBox{Vec3(-6, -1.5, -1), Vec3(6, 1.5, 3)});
  for (int i = 0; i < 10; ++i) {
    const Vec3 p(ux(rng), 0.0, uz(rng));
    double brute = 1e9;
    for (const Vec3& q : samples) brute = std::min(brute, (q - p).norm());
    const double d = s.distanceToSurface(p);
    EXPECT_LE(d, brute + 1e-9) << p.transpose();
    EXPECT_GE(d, brute - 0.03) << p.transpose();
  }
}

// The floor's pruned search (tiles and cells skipped by lower bounds) against every triangle of the
// same height field, tested as one mesh (Primitive::signedDistance tests every triangle): equal to
// rounding, for points above, below, beside and outside a bed with dunes and a steep ridge.
TEST(Scene, HeightFieldDistanceEqualsEveryTriangleSearch) {
  Scene s;
  Floor f;
  f.type = Floor::Type::kHeightField;
  f.x_min = -7;
  f.x_max = 9.3;  // not a multiple of the resolution or of the search's tiles
  f.y_min = -4;
  f.y_max = 5;
  f.resolution = 0.3;
  f.dunes = DuneField{};
  f.dunes->amplitude = 0.3;
  f.ridges.push_back({{1, -4}, {2, 5}, 2.5, 3.0});
  s.setFloor(f);
  const int nx = static_cast<int>(std::ceil((f.x_max - f.x_min) / f.resolution)) + 1;
  const int ny = static_cast<int>(std::ceil((f.y_max - f.y_min) / f.resolution)) + 1;
  const double dx = (f.x_max - f.x_min) / (nx - 1), dy = (f.y_max - f.y_min) / (ny - 1);
  Primitive mesh;
  mesh.type = Primitive::Type::kMesh;
  for (int j = 0; j < ny; ++j)
    for (int i = 0; i < nx; ++i) {
      const double x = f.x_min + i * dx, y = f.y_min + j * dy;
      mesh.mesh.vertices.emplace_back(x, y, s.floorHeight(x, y));
    }
  for (int j = 0; j + 1 < ny; ++j)
    for (int i = 0; i + 1 < nx; ++i) {
      const auto v = [&](int a, int b) { return static_cast<std::uint32_t>(b * nx + a); };
      mesh.mesh.triangles.push_back({v(i, j), v(i + 1, j), v(i + 1, j + 1)});
      mesh.mesh.triangles.push_back({v(i, j), v(i + 1, j + 1), v(i, j + 1)});
    }
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> ux(-9, 11), uy(-6, 7), uz(-3, 8);
  for (int k = 0; k < 400; ++k) {
    const Vec3 p(ux(rng), uy(rng), uz(rng));
    ASSERT_NEAR(s.distanceToSurface(p), std::abs(mesh.signedDistance(p)), 1e-9) << p.transpose();
  }
}

TEST(Scene, SurfaceSamplesLieOnSurfacesWithTheRequestedDensity) {
  Scene s;
  Primitive sp;
  sp.type = Primitive::Type::kSphere;
  sp.centre = {0, 0, 0};
  sp.radius = 1;
  s.addObject(single("ball", sp));
  s.addObject(single("pylon", cylinder({5, 0, 0}, {5, 0, 4}, 0.5)));
  const double spacing = 0.05;
  const auto pts = s.sampleSurfaces(spacing, AlignedBox{});
  ASSERT_FALSE(pts.empty());
  for (const Vec3& p : pts) EXPECT_LT(s.distanceToSurface(p), 2e-3);
  const double area = 4 * std::numbers::pi + 2 * std::numbers::pi * 0.5 * 4 + 2 * std::numbers::pi * 0.25;
  const double expected = area / (spacing * spacing);
  EXPECT_GT(pts.size(), 0.5 * expected);
  EXPECT_LT(pts.size(), 3.0 * expected);
  // A region keeps only the points inside it.
  const AlignedBox region{Vec3(4, -1, -1), Vec3(6, 1, 1)};
  for (const Vec3& p : s.sampleSurfaces(spacing, region)) EXPECT_TRUE(region.contains(p));
}

// At a spacing wider than a facet (1 m voxels sample at 0.5 m; a 0.9 m pylon's 32 facets are 0.18 m
// wide) every facet still gets its line of samples: the pylon's side is sampled, no gap wider than
// the spacing along it.
TEST(Scene, FacetsNarrowerThanTheSpacingAreSampled) {
  Scene s;
  s.addObject(single("pylon", cylinder({0, 0, 0}, {0, 0, 11}, 0.9)));
  const double spacing = 0.5;
  size_t side = 0;
  double z_lo = 1e9, z_hi = -1e9;
  for (const Vec3& p : s.sampleSurfaces(spacing, AlignedBox{}))
    if (std::abs(std::hypot(p.x(), p.y()) - 0.9) < 1e-6 && p.z() > 1e-6 && p.z() < 11 - 1e-6) {
      ++side;
      z_lo = std::min(z_lo, p.z());
      z_hi = std::max(z_hi, p.z());
    }
  // The side's area over spacing², 2π·0.9·11 / 0.25 ≈ 249, at the least.
  EXPECT_GE(side, 249u);
  EXPECT_LE(z_lo, spacing);
  EXPECT_GE(z_hi, 11 - spacing);
}

TEST(Scene, EmbreeRayCasting) {
  Scene s;
  Floor f;
  f.z = 0;
  s.setFloor(f);
  s.addObject(single("box", box({5, 0, 1}, {1, 1, 2})));
  EXPECT_THROW(s.intersect({0, 0, 5}, {0, 0, -1}, 0, 100), std::logic_error);
  s.commit();
  const auto down = s.intersect({0, 0, 5}, {0, 0, -2}, 0, 100);
  ASSERT_TRUE(down);
  EXPECT_NEAR(down->distance, 5.0, 1e-5);
  EXPECT_NEAR(down->normal.z(), 1.0, 1e-6);
  EXPECT_EQ(down->object, -1);
  EXPECT_NEAR(down->reflectivity, f.reflectivity, 1e-12);
  const auto side = s.intersect({0, 0, 1}, {1, 0, 0}, 0, 100);
  ASSERT_TRUE(side);
  EXPECT_NEAR(side->distance, 4.5, 1e-5);
  EXPECT_NEAR(side->normal.x(), -1.0, 1e-6);
  EXPECT_EQ(side->object, 0);
  EXPECT_FALSE(s.intersect({0, 0, 1}, {1, 0, 0}, 0, 4.0));  // beyond t_max
  EXPECT_FALSE(s.intersect({0, 0, 1}, {0, 0, 1}, 0, 100));  // up: nothing
  // The 16-wide packet agrees with single rays.
  std::array<Vec3, 16> dirs;
  std::array<bool, 16> valid;
  for (int i = 0; i < 16; ++i) {
    const double a = -0.6 + 0.08 * i;
    dirs[static_cast<size_t>(i)] = Vec3(std::cos(a), std::sin(a), -0.1);
    valid[static_cast<size_t>(i)] = i != 7;
  }
  std::array<std::optional<RayHit>, 16> hits;
  s.intersect16({0, 0, 1}, dirs, valid, 0, 100, hits);
  for (size_t i = 0; i < 16; ++i) {
    if (!valid[i]) {
      EXPECT_FALSE(hits[i]);
      continue;
    }
    const auto one = s.intersect({0, 0, 1}, dirs[i], 0, 100);
    ASSERT_EQ(one.has_value(), hits[i].has_value()) << i;
    if (one) {
      EXPECT_NEAR(one->distance, hits[i]->distance, 1e-6);
      EXPECT_EQ(one->object, hits[i]->object);
    }
  }
}

void writeCubeObj(const fs::path& path) {
  std::ofstream o(path);
  o << "# unit cube\n";
  for (int c = 0; c < 8; ++c) o << "v " << ((c & 1) ? 0.5 : -0.5) << ' ' << ((c & 2) ? 0.5 : -0.5) << ' ' << ((c & 4) ? 0.5 : -0.5) << "\n";
  const int faces[6][4] = {{1, 3, 4, 2}, {5, 6, 8, 7}, {1, 2, 6, 5}, {3, 7, 8, 4}, {1, 5, 7, 3}, {2, 4, 8, 6}};
  for (const auto& f : faces) o << "f " << f[0] << ' ' << f[1] << ' ' << f[2] << ' ' << f[3] << "\n";
}

TEST(Scene, MeshThroughAssimp) {
  const fs::path dir = tempDir("mesh");
  writeCubeObj(dir / "cube.obj");
  {
    std::ofstream y(dir / "scene.yaml");
    y << "objects:\n  - {name: crate, type: mesh, file: cube.obj, position_m: [10, 0, 1], scale: 2}\n";
  }
  const Scene s = loadScene((dir / "scene.yaml").string());
  const auto& m = s.items().at(0).parts.at(0).mesh;
  EXPECT_EQ(m.triangles.size(), 12u);
  const AlignedBox b = m.bounds();
  EXPECT_NEAR((b.min - Vec3(9, -1, 0)).norm(), 0, 1e-6);
  EXPECT_NEAR((b.max - Vec3(11, 1, 2)).norm(), 0, 1e-6);
  EXPECT_TRUE(s.insideSolid({10, 0, 1}));
  EXPECT_TRUE(s.insideSolid({10.9, 0.9, 1.9}));
  EXPECT_FALSE(s.insideSolid({11.1, 0, 1}));
  EXPECT_NEAR(s.distanceToSurface({13, 0, 1}), 2.0, 1e-9);
  EXPECT_NEAR(s.distanceToSurface({10, 0, 1}), 1.0, 1e-9);
  EXPECT_NEAR(s.distanceToSurface({12, 2, 1}), std::sqrt(2.0), 1e-9);
  const auto hit = s.intersect({0, 0, 1}, {1, 0, 0}, 0, 100);
  ASSERT_TRUE(hit);
  EXPECT_NEAR(hit->distance, 9.0, 1e-5);
  // Missing mesh files are errors naming the file.
  {
    std::ofstream y(dir / "bad.yaml");
    y << "objects:\n  - {name: crate, type: mesh, file: nowhere.obj}\n";
  }
  try {
    loadScene((dir / "bad.yaml").string());
    FAIL() << "expected an error";
  } catch (const std::exception& e) {
    EXPECT_NE(std::string(e.what()).find("nowhere.obj"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

constexpr const char* kFullScene = R"(world_frame: ENU
floor:
  type: height_field
  z_m: -1.0
  extent_m: [-5, 5, -4, 4]
  resolution_m: 0.2
  reflectivity: 0.4
  dunes: {seed: 5, amplitude_m: 0.1, wavelength_min_m: 1, wavelength_max_m: 3, components: 4, direction_spread_deg: 20}
  ridges: [{from_m: [0, -4], to_m: [0, 4], height_m: 0.5, width_m: 2}]
  grid_m: [[0, 0.1], [0.2, 0.3]]
objects:
  - {name: cube, type: box, centre_m: [1, 2, 0], size_m: [1, 1, 1], rpy_deg: [0, 0, 30], reflectivity: 0.9}
  - {name: pylon, type: cylinder, base_m: [3, 0, -2], height_m: 4, radius_m: 0.5}
  - {name: rod, type: bar, from_m: [0, 0, 0], to_m: [1, 0, 1], radius_m: 0.02, reference_m: [0.5, 0, 0.5]}
  - {name: ball, type: sphere, centre_m: [-2, -2, 0], radius_m: 0.3}
  - name: crate
    type: mesh
    file: cube.obj
    position_m: [-3, 2, 0]
    rpy_deg: [0, 0, 45]
    scale: 0.5
  - name: cage
    type: group
    reflectivity: 0.7
    parts:
      - {type: bar, from_m: [2, -2, 0], to_m: [2, -2, 1], radius_m: 0.02}
      - {type: box, centre_m: [2, -1.5, 1], size_m: [0.1, 1, 0.05]}
)";

TEST(SceneYaml, RoundTrip) {
  const fs::path dir = tempDir("roundtrip");
  writeCubeObj(dir / "cube.obj");
  { std::ofstream(dir / "scene.yaml") << kFullScene; }
  const Scene a = loadScene((dir / "scene.yaml").string());
  ASSERT_EQ(a.items().size(), 6u);
  const fs::path out = dir / "out" / "scene.yaml";
  fs::create_directories(out.parent_path());
  writeScene(a, out.string());
  EXPECT_TRUE(fs::exists(dir / "out" / "meshes" / "cube.obj"));
  const Scene b = loadScene(out.string());
  ASSERT_EQ(b.items().size(), a.items().size());
  for (size_t i = 0; i < a.items().size(); ++i) {
    const auto &oa = a.items()[i], &ob = b.items()[i];
    EXPECT_EQ(oa.name, ob.name);
    EXPECT_EQ(oa.group, ob.group);
    EXPECT_DOUBLE_EQ(oa.reflectivity, ob.reflectivity);
    EXPECT_EQ(oa.reference.has_value(), ob.reference.has_value());
    ASSERT_EQ(oa.parts.size(), ob.parts.size());
    for (size_t k = 0; k < oa.parts.size(); ++k) {
      const auto &pa = oa.parts[k], &pb = ob.parts[k];
      EXPECT_EQ(pa.type, pb.type);
      EXPECT_NEAR((pa.centre - pb.centre).norm(), 0, 1e-12);
      EXPECT_NEAR((pa.size - pb.size).norm(), 0, 1e-12);
      EXPECT_NEAR(pa.rotation.angularDistance(pb.rotation), 0, 1e-9);
      EXPECT_NEAR((pa.from - pb.from).norm(), 0, 1e-12);
      EXPECT_NEAR((pa.to - pb.to).norm(), 0, 1e-12);
      EXPECT_DOUBLE_EQ(pa.radius, pb.radius);
      ASSERT_EQ(pa.mesh.vertices.size(), pb.mesh.vertices.size());
      for (size_t v = 0; v < pa.mesh.vertices.size(); ++v) EXPECT_NEAR((pa.mesh.vertices[v] - pb.mesh.vertices[v]).norm(), 0, 1e-9);
    }
  }
  for (double x : {-4.3, -1.0, 0.0, 0.37, 2.9})
    for (double y : {-3.1, 0.0, 1.7}) EXPECT_NEAR(a.floorHeight(x, y), b.floorHeight(x, y), 1e-12);
  const auto ga = a.objects(), gb = b.objects();
  for (size_t i = 0; i < ga.size(); ++i) EXPECT_NEAR((ga[i].reference - gb[i].reference).norm(), 0, 1e-9);
  EXPECT_NEAR((ga[2].reference - Vec3(0.5, 0, 0.5)).norm(), 0, 1e-12);
  fs::remove_all(dir);
}

// The text forms of the public header: a scene read from text and written back as text reads again
// to the same scene, and the second write is the first one character for character.
TEST(SceneYaml, TextRoundTrip) {
  const fs::path dir = tempDir("text");
  writeCubeObj(dir / "cube.obj");
  Scene a = parseSceneYaml(kFullScene, "kFullScene", dir.string());
  const std::string text = sceneToYamlText(a, "");  // meshes by their own path
  EXPECT_EQ(text.find("meshes/"), std::string::npos) << text;
  Scene b = parseSceneYaml(text, "written", dir.string());
  EXPECT_EQ(sceneToYamlText(b, ""), text);
  ASSERT_EQ(b.items().size(), a.items().size());
  EXPECT_EQ(b.items()[4].parts.at(0).mesh.triangles.size(), 12u);
  a.commit();
  b.commit();
  for (double x : {-4.3, 0.37, 2.9})
    for (double y : {-3.1, 1.7}) EXPECT_EQ(b.floorHeight(x, y), a.floorHeight(x, y));
  try {
    parseSceneYaml("objects:\n  - {name: a, type: box, centre_m: [0, 0], size_m: [1, 1, 1]}\n", "inline scene", dir.string());
    ADD_FAILURE() << "no error for a 2-number centre";
  } catch (const io::YamlError& e) {
    EXPECT_NE(std::string(e.what()).find("inline scene"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("centre_m"), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(SceneYaml, UnknownKeysAndBadValuesNameFileAndLine) {
  const fs::path dir = tempDir("errors");
  auto expectError = [&](const std::string& text, const std::vector<std::string>& needles) {
    const fs::path p = dir / "s.yaml";
    { std::ofstream(p) << text; }
    try {
      loadScene(p.string());
      ADD_FAILURE() << "no error for:\n" << text;
    } catch (const io::YamlError& e) {
      const std::string msg = e.what();
      EXPECT_NE(msg.find(p.string()), std::string::npos) << msg;
      for (const auto& n : needles) EXPECT_NE(msg.find(n), std::string::npos) << "'" << n << "' not in: " << msg;
    }
  };
  expectError("objects:\n  - name: cube\n    type: box\n    center_m: [0, 0, 0]\n    size_m: [1, 1, 1]\n", {"line 4", "center_m", "unknown key"});
  expectError("floor:\n  type: plane\n  hieght: 3\n", {"line 3", "hieght"});
  expectError("objects:\n  - {name: a, type: cone, radius_m: 1}\n", {"line 2", "cone"});
  expectError("objects:\n  - {name: a, type: sphere, centre_m: [0, 0], radius_m: 1}\n", {"line 2", "3 numbers"});
  expectError("objects:\n  - {name: a, type: sphere, centre_m: [0, 0, 0], radius_m: -1}\n", {"line 2", "positive"});
  expectError("objects:\n  - {name: a, type: sphere, centre_m: [0, 0, 0], radius_m: 1}\n  - {name: a, type: sphere, centre_m: [0, 0, 0], radius_m: 1}\n",
              {"line 3", "duplicate"});
  expectError("floor: {type: plane, dunes: {seed: 1}}\n", {"line 1", "height_field"});
  expectError("world_frame: XYZ\n", {"line 1", "ENU or NED"});
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sonarmap::sim
