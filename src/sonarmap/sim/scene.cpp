#include "sonarmap/sim/scene.h"

#include <assimp/postprocess.h>
#include <assimp/scene.h>
#include <embree3/rtcore.h>

#include <algorithm>
#include <assimp/Importer.hpp>
#include <cmath>
#include <filesystem>
#include <limits>
#include <numbers>
#include <set>
#include <stdexcept>

#include "sonarmap/sim/random.h"

namespace sonarmap::sim {
namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

// Closest point on triangle abc to p (Ericson, Real-Time Collision Detection, 5.1.5).
Vec3 closestPointOnTriangle(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0 && d2 <= 0) return a;
  const Vec3 bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0 && d4 <= d3) return b;
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0 && d1 >= 0 && d3 <= 0) return a + ab * (d1 / (d1 - d3));
  const Vec3 cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0 && d5 <= d6) return c;
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0 && d2 >= 0 && d6 <= 0) return a + ac * (d2 / (d2 - d6));
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) return b + (c - b) * ((d4 - d3) / ((d4 - d3) + (d5 - d6)));
  const double denom = 1.0 / (va + vb + vc);
  return a + ab * (vb * denom) + ac * (vc * denom);
}

double pointTriangleDistance(const Vec3& p, const Vec3& a, const Vec3& b, const Vec3& c) {
  return (p - closestPointOnTriangle(p, a, b, c)).norm();
}

// Möller–Trumbore; true if the ray o + t·d (t > 0) crosses triangle abc.
bool rayCrossesTriangle(const Vec3& o, const Vec3& d, const Vec3& a, const Vec3& b, const Vec3& c) {
  const Vec3 e1 = b - a, e2 = c - a;
  const Vec3 pv = d.cross(e2);
  const double det = e1.dot(pv);
  if (std::abs(det) < 1e-15) return false;
  const double inv = 1.0 / det;
  const Vec3 tv = o - a;
  const double u = tv.dot(pv) * inv;
  if (u < 0 || u > 1) return false;
  const Vec3 qv = tv.cross(e1);
  const double v = d.dot(qv) * inv;
  if (v < 0 || u + v > 1) return false;
  return e2.dot(qv) * inv > 0;
}

// Two unit vectors completing `axis` (unit) to an orthonormal basis.
void basis(const Vec3& axis, Vec3& u, Vec3& v) {
  const Vec3 helper = std::abs(axis.z()) < 0.9 ? Vec3::UnitZ() : Vec3::UnitX();
  u = axis.cross(helper).normalized();
  v = axis.cross(u);
}

struct Wave {
  double kx, ky, phase, amplitude;
};

std::vector<Wave> makeWaves(const DuneField& d) {
  std::vector<Wave> waves;
  if (d.components <= 0) return waves;
  Rng rng(deriveSeed(d.seed, 0xD00E));
  const double main_dir = rng.uniform(0.0, 2.0 * std::numbers::pi);
  const double amp = d.amplitude * std::sqrt(2.0 / d.components);  // Σ a²/2 = amplitude²
  for (int k = 0; k < d.components; ++k) {
    const double dir = main_dir + rng.uniform(-d.direction_spread, d.direction_spread);
    const double lmin = std::max(1e-3, d.wavelength_min), lmax = std::max(lmin, d.wavelength_max);
    const double lambda = std::exp(rng.uniform(std::log(lmin), std::log(lmax)));
    const double phase = rng.uniform(0.0, 2.0 * std::numbers::pi);
    const double kk = 2.0 * std::numbers::pi / lambda;
    waves.push_back({kk * std::cos(dir), kk * std::sin(dir), phase, amp});
  }
  return waves;
}

double wavesHeight(const std::vector<Wave>& waves, double x, double y) {
  double h = 0.0;
  for (const Wave& w : waves) h += w.amplitude * std::sin(w.kx * x + w.ky * y + w.phase);
  return h;
}

double gridHeight(const Floor& f, double x, double y) {
  if (f.grid_rows < 1 || f.grid_cols < 1) return 0.0;
  auto at = [&](int r, int c) { return f.grid[static_cast<size_t>(r) * static_cast<size_t>(f.grid_cols) + static_cast<size_t>(c)]; };
  const double fx = f.grid_cols == 1 ? 0.0 : std::clamp((x - f.x_min) / (f.x_max - f.x_min), 0.0, 1.0) * (f.grid_cols - 1);
  const double fy = f.grid_rows == 1 ? 0.0 : std::clamp((y - f.y_min) / (f.y_max - f.y_min), 0.0, 1.0) * (f.grid_rows - 1);
  const int c0 = std::min(static_cast<int>(fx), std::max(f.grid_cols - 2, 0)), r0 = std::min(static_cast<int>(fy), std::max(f.grid_rows - 2, 0));
  const int c1 = std::min(c0 + 1, f.grid_cols - 1), r1 = std::min(r0 + 1, f.grid_rows - 1);
  const double u = fx - c0, v = fy - r0;
  return (1 - u) * (1 - v) * at(r0, c0) + u * (1 - v) * at(r0, c1) + (1 - u) * v * at(r1, c0) + u * v * at(r1, c1);
}

}  // namespace

// ---------------------------------------------------------------------------------------------
void TriangleMesh::append(const TriangleMesh& other) {
  const auto offset = static_cast<std::uint32_t>(vertices.size());
  vertices.insert(vertices.end(), other.vertices.begin(), other.vertices.end());
  for (const auto& t : other.triangles) triangles.push_back({t[0] + offset, t[1] + offset, t[2] + offset});
}

AlignedBox TriangleMesh::bounds() const {
  AlignedBox b;
  for (const Vec3& v : vertices) b.extend(v);
  return b;
}

TriangleMesh loadMeshFile(const std::string& path) {
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error(path + ": no such mesh file");
  Assimp::Importer importer;
  const aiScene* s = importer.ReadFile(path, aiProcess_Triangulate | aiProcess_JoinIdenticalVertices |
                                                 aiProcess_PreTransformVertices | aiProcess_SortByPType);
  if (s == nullptr || s->mRootNode == nullptr) throw std::runtime_error(path + ": cannot read mesh: " + importer.GetErrorString());
  TriangleMesh out;
  for (unsigned m = 0; m < s->mNumMeshes; ++m) {
    const aiMesh* mesh = s->mMeshes[m];
    if (mesh == nullptr) continue;
    const auto offset = static_cast<std::uint32_t>(out.vertices.size());
    for (unsigned v = 0; v < mesh->mNumVertices; ++v)
      out.vertices.emplace_back(mesh->mVertices[v].x, mesh->mVertices[v].y, mesh->mVertices[v].z);
    for (unsigned f = 0; f < mesh->mNumFaces; ++f) {
      const aiFace& face = mesh->mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines
      out.triangles.push_back({offset + face.mIndices[0], offset + face.mIndices[1], offset + face.mIndices[2]});
    }
  }
  if (out.triangles.empty()) throw std::runtime_error(path + ": the mesh has no triangles");
  return out;
}

// ---------------------------------------------------------------------------------------------
double DuneField::height(double x, double y) const { return wavesHeight(makeWaves(*this), x, y); }

double Ridge::height_at(double x, double y) const {
  const Vec2 p(x, y), ab = to - from;
  const double len2 = ab.squaredNorm();
  const double s = len2 > 0 ? std::clamp((p - from).dot(ab) / len2, 0.0, 1.0) : 0.0;
  const double d = (p - (from + s * ab)).norm();
  if (d >= 0.5 * width) return 0.0;
  return height * 0.5 * (1.0 + std::cos(2.0 * std::numbers::pi * d / width));
}

double Floor::analyticHeight(double x, double y) const {
  double h = 0.0;
  if (type == Type::kHeightField) {
    if (dunes) h += dunes->height(x, y);
    for (const Ridge& r : ridges) h += r.height_at(x, y);
    h += gridHeight(*this, x, y);
  }
  return z + h;
}

// ---------------------------------------------------------------------------------------------
bool Primitive::isVerticalCylinder() const {
  if (type != Type::kCylinder && type != Type::kBar) return false;
  const Vec3 axis = to - from;
  return axis.norm() > 0 && std::abs(axis.normalized().z()) > 1.0 - 1e-9;
}

std::string Primitive::meshPath() const {
  if (mesh_file.empty() || std::filesystem::path(mesh_file).is_absolute() || mesh_base_dir.empty()) return mesh_file;
  return (std::filesystem::path(mesh_base_dir) / mesh_file).string();
}

double Primitive::signedDistance(const Vec3& p) const {
  switch (type) {
    case Type::kBox: {
      const Vec3 local = rotation.conjugate() * (p - centre);
      const Vec3 q = local.cwiseAbs() - 0.5 * size;
      return q.cwiseMax(0.0).norm() + std::min(q.maxCoeff(), 0.0);
    }
    case Type::kCylinder:
    case Type::kBar: {
      const Vec3 axis = to - from;
      const double len = axis.norm();
      const Vec3 u = axis / len;
      const Vec3 pa = p - from;
      const double h = pa.dot(u);
      const double radial = (pa - h * u).norm();
      const double dr = radial - radius, dh = std::abs(h - 0.5 * len) - 0.5 * len;
      return Vec2(std::max(dr, 0.0), std::max(dh, 0.0)).norm() + std::min(std::max(dr, dh), 0.0);
    }
    case Type::kSphere:
      return (p - centre).norm() - radius;
    case Type::kMesh: {
      double best = kInf;
      for (const auto& t : mesh.triangles)
        best = std::min(best, pointTriangleDistance(p, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]));
      return inside(p) ? -best : best;
    }
  }
  return kInf;
}

bool Primitive::inside(const Vec3& p) const {
  if (type != Type::kMesh) return signedDistance(p) < 0.0;
  // Parity of crossings along a direction unlikely to graze edges of axis-aligned meshes.
  const Vec3 d = Vec3(0.5772, 0.5776, 0.5774).normalized();
  int crossings = 0;
  for (const auto& t : mesh.triangles)
    crossings += rayCrossesTriangle(p, d, mesh.vertices[t[0]], mesh.vertices[t[1]], mesh.vertices[t[2]]);
  return (crossings % 2) == 1;
}

TriangleMesh Primitive::triangulate() const {
  TriangleMesh m;
  switch (type) {
    case Type::kBox: {
      for (int c = 0; c < 8; ++c) {
        const Vec3 local(((c & 1) ? 0.5 : -0.5) * size.x(), ((c & 2) ? 0.5 : -0.5) * size.y(), ((c & 4) ? 0.5 : -0.5) * size.z());
        m.vertices.push_back(centre + rotation * local);
      }
      // Two triangles per face (outward winding).
      const std::array<std::array<std::uint32_t, 4>, 6> faces{{{0, 2, 3, 1}, {4, 5, 7, 6}, {0, 1, 5, 4},
                                                                {2, 6, 7, 3}, {0, 4, 6, 2}, {1, 3, 7, 5}}};
      for (const auto& f : faces) {
        m.triangles.push_back({f[0], f[1], f[2]});
        m.triangles.push_back({f[0], f[2], f[3]});
      }
      break;
    }
    case Type::kCylinder:
    case Type::kBar: {
      const int segments = type == Type::kBar ? 8 : 32;
      const Vec3 axis = (to - from).normalized();
      Vec3 u, v;
      basis(axis, u, v);
      for (int s = 0; s < segments; ++s) {
        const double a = 2.0 * std::numbers::pi * s / segments;
        const Vec3 off = radius * (std::cos(a) * u + std::sin(a) * v);
        m.vertices.push_back(from + off);
        m.vertices.push_back(to + off);
      }
      const auto cb = static_cast<std::uint32_t>(m.vertices.size());
      m.vertices.push_back(from);
      m.vertices.push_back(to);
      for (int s = 0; s < segments; ++s) {
        const auto i0 = static_cast<std::uint32_t>(2 * s), i1 = static_cast<std::uint32_t>(2 * ((s + 1) % segments));
        m.triangles.push_back({i0, i1, i0 + 1});
        m.triangles.push_back({i1, i1 + 1, i0 + 1});
        m.triangles.push_back({cb, i1, i0});
        m.triangles.push_back({cb + 1, i0 + 1, i1 + 1});
      }
      break;
    }
    case Type::kSphere: {
      const int lat = 16, lon = 32;
      m.vertices.push_back(centre + Vec3(0, 0, -radius));
      for (int i = 1; i < lat; ++i) {
        const double th = -0.5 * std::numbers::pi + std::numbers::pi * i / lat;
        for (int j = 0; j < lon; ++j) {
          const double ph = 2.0 * std::numbers::pi * j / lon;
          m.vertices.push_back(centre + radius * Vec3(std::cos(th) * std::cos(ph), std::cos(th) * std::sin(ph), std::sin(th)));
        }
      }
      m.vertices.push_back(centre + Vec3(0, 0, radius));
      auto ring = [&](int i, int j) { return static_cast<std::uint32_t>(1 + (i - 1) * lon + (j % lon)); };
      const auto top = static_cast<std::uint32_t>(m.vertices.size() - 1);
      for (int j = 0; j < lon; ++j) {
        m.triangles.push_back({0, ring(1, j + 1), ring(1, j)});
        m.triangles.push_back({top, ring(lat - 1, j), ring(lat - 1, j + 1)});
        for (int i = 1; i < lat - 1; ++i) {
          m.triangles.push_back({ring(i, j), ring(i, j + 1), ring(i + 1, j + 1)});
          m.triangles.push_back({ring(i, j), ring(i + 1, j + 1), ring(i + 1, j)});
        }
      }
      break;
    }
    case Type::kMesh:
      m = mesh;
      break;
  }
  return m;
}

// ---------------------------------------------------------------------------------------------
struct Scene::Embree {
  RTCDevice device = nullptr;
  RTCScene scene = nullptr;
  std::vector<int> geom_object;
  std::vector<double> geom_reflectivity;
  size_t triangles = 0;
  ~Embree() {
    if (scene) rtcReleaseScene(scene);
    if (device) rtcReleaseDevice(device);
  }
};

Scene::Scene() = default;
Scene::~Scene() = default;
Scene::Scene(Scene&&) noexcept = default;
Scene& Scene::operator=(Scene&&) noexcept = default;

void Scene::uncommit() { rt_.reset(); }

void Scene::setFloor(Floor f) {
  if (!(f.x_max > f.x_min) || !(f.y_max > f.y_min)) throw std::invalid_argument("floor: extent must have x_max > x_min and y_max > y_min");
  if (f.type == Floor::Type::kHeightField && !(f.resolution > 0)) throw std::invalid_argument("floor: resolution must be positive");
  if (f.grid_rows * f.grid_cols != static_cast<int>(f.grid.size())) throw std::invalid_argument("floor: grid size mismatch");
  floor_ = std::move(f);
  uncommit();
  buildFloorGrid();
}

void Scene::addObject(SceneObject object) {
  for (const auto& o : objects_)
    if (o.name == object.name) throw std::invalid_argument("scene: duplicate object name '" + object.name + "'");
  if (object.parts.empty()) throw std::invalid_argument("scene: object '" + object.name + "' has no parts");
  for (Primitive& p : object.parts) {
    if (p.type == Primitive::Type::kMesh && p.mesh.triangles.empty()) {
      TriangleMesh raw = loadMeshFile(p.meshPath());
      for (Vec3& v : raw.vertices) v = p.centre + p.rotation * (p.scale * v);
      p.mesh = std::move(raw);
    }
    if ((p.type == Primitive::Type::kCylinder || p.type == Primitive::Type::kBar) && !((p.to - p.from).norm() > 0))
      throw std::invalid_argument("scene: object '" + object.name + "': cylinder axis has zero length");
    if (p.type != Primitive::Type::kBox && p.type != Primitive::Type::kMesh && !(p.radius > 0))
      throw std::invalid_argument("scene: object '" + object.name + "': radius must be positive");
    if (p.type == Primitive::Type::kBox && !(p.size.minCoeff() > 0))
      throw std::invalid_argument("scene: object '" + object.name + "': box size must be positive");
  }
  objects_.push_back(std::move(object));
  uncommit();
}

void Scene::buildFloorGrid() {
  heights_.clear();
  nx_ = ny_ = 0;
  if (!floor_ || floor_->type != Floor::Type::kHeightField) return;
  const Floor& f = *floor_;
  nx_ = std::max(2, static_cast<int>(std::ceil((f.x_max - f.x_min) / f.resolution)) + 1);
  ny_ = std::max(2, static_cast<int>(std::ceil((f.y_max - f.y_min) / f.resolution)) + 1);
  if (static_cast<double>(nx_) * ny_ > 5e7) throw std::invalid_argument("floor: height field too fine (more than 5e7 samples)");
  dx_ = (f.x_max - f.x_min) / (nx_ - 1);
  dy_ = (f.y_max - f.y_min) / (ny_ - 1);
  const std::vector<Wave> waves = f.dunes ? makeWaves(*f.dunes) : std::vector<Wave>{};
  const double up = world_frame == WorldFrame::kENU ? 1.0 : -1.0;  // ridges rise towards the surface
  heights_.resize(static_cast<size_t>(nx_) * static_cast<size_t>(ny_));
  height_min_ = kInf;
  height_max_ = -kInf;
  for (int j = 0; j < ny_; ++j)
    for (int i = 0; i < nx_; ++i) {
      const double x = f.x_min + i * dx_, y = f.y_min + j * dy_;
      double h = wavesHeight(waves, x, y) + gridHeight(f, x, y);
      for (const Ridge& r : f.ridges) h += r.height_at(x, y);
      h = f.z + up * h;
      heights_[static_cast<size_t>(j) * static_cast<size_t>(nx_) + static_cast<size_t>(i)] = h;
      height_min_ = std::min(height_min_, h);
      height_max_ = std::max(height_max_, h);
    }
  // Height range of every tile of kFloorTile × kFloorTile cells (floorDistance's pruning).
  tiles_x_ = (nx_ - 1 + kFloorTile - 1) / kFloorTile;
  tiles_y_ = (ny_ - 1 + kFloorTile - 1) / kFloorTile;
  tile_min_.assign(static_cast<size_t>(tiles_x_) * static_cast<size_t>(tiles_y_), kInf);
  tile_max_.assign(tile_min_.size(), -kInf);
  for (int j = 0; j + 1 < ny_; ++j)
    for (int i = 0; i + 1 < nx_; ++i) {
      const size_t t = static_cast<size_t>(j / kFloorTile) * static_cast<size_t>(tiles_x_) + static_cast<size_t>(i / kFloorTile);
      for (int b = j; b <= j + 1; ++b)
        for (int a = i; a <= i + 1; ++a) {
          const double h = heights_[static_cast<size_t>(b) * static_cast<size_t>(nx_) + static_cast<size_t>(a)];
          tile_min_[t] = std::min(tile_min_[t], h);
          tile_max_[t] = std::max(tile_max_[t], h);
        }
    }
}

double Scene::floorHeight(double x, double y) const {
  if (!floor_) return world_frame == WorldFrame::kENU ? -kInf : kInf;
  if (floor_->type == Floor::Type::kPlane) return floor_->z;
  const Floor& f = *floor_;
  const double fx = std::clamp((x - f.x_min) / dx_, 0.0, static_cast<double>(nx_ - 1));
  const double fy = std::clamp((y - f.y_min) / dy_, 0.0, static_cast<double>(ny_ - 1));
  const int i = std::min(static_cast<int>(fx), nx_ - 2), j = std::min(static_cast<int>(fy), ny_ - 2);
  const double u = fx - i, v = fy - j;
  auto h = [&](int a, int b) { return heights_[static_cast<size_t>(b) * static_cast<size_t>(nx_) + static_cast<size_t>(a)]; };
  const double h00 = h(i, j), h10 = h(i + 1, j), h01 = h(i, j + 1), h11 = h(i + 1, j + 1);
  // Triangles (00, 10, 11) and (00, 11, 01), as triangulated in commit().
  if (u >= v) return h00 + u * (h10 - h00) + v * (h11 - h10);
  return h00 + v * (h01 - h00) + u * (h11 - h01);
}

// Exact distance to the triangulated height field, searched outwards from p's tile. Every tile and
// every cell has a lower bound (its horizontal distance from p, with p's height outside the tile's or
// cell's range of heights), and the triangles of a cell are only tested when its bound can still beat
// the best distance so far. A point above a bed needs a few cells' triangles instead of every cell
// within its distance: `sonarmap evaluate` classifies every occupied voxel of a map this way.
double Scene::floorDistance(const Vec3& p) const {
  if (!floor_) return kInf;
  if (floor_->type == Floor::Type::kPlane) return std::abs(p.z() - floor_->z);
  const Floor& f = *floor_;
  auto height = [&](int a, int b) { return heights_[static_cast<size_t>(b) * static_cast<size_t>(nx_) + static_cast<size_t>(a)]; };
  auto vertex = [&](int a, int b) { return Vec3(f.x_min + a * dx_, f.y_min + b * dy_, height(a, b)); };
  // Lower bounds are compared squared (std::hypot dominated the search's time).
  auto square = [](double v) { return v * v; };
  auto verticalGap = [&](double lo, double hi) { return std::max({0.0, p.z() - hi, lo - p.z()}); };
  // Squared horizontal distance from p to the cells [i0, i1] × [j0, j1] (inclusive cell indices).
  auto horizontalGap2 = [&](int i0, int i1, int j0, int j1) {
    const double x0 = f.x_min + i0 * dx_, x1 = f.x_min + (i1 + 1) * dx_;
    const double y0 = f.y_min + j0 * dy_, y1 = f.y_min + (j1 + 1) * dy_;
    return square(std::max({0.0, x0 - p.x(), p.x() - x1})) + square(std::max({0.0, y0 - p.y(), p.y() - y1}));
  };
  double best = kInf;
  auto testCell = [&](int i, int j) {
    const double h00 = height(i, j), h10 = height(i + 1, j), h11 = height(i + 1, j + 1), h01 = height(i, j + 1);
    const double lower2 = horizontalGap2(i, i, j, j) +
                          square(verticalGap(std::min({h00, h10, h11, h01}), std::max({h00, h10, h11, h01})));
    if (lower2 >= best * best) return;
    const Vec3 a = vertex(i, j), b = vertex(i + 1, j), c = vertex(i + 1, j + 1), d = vertex(i, j + 1);
    best = std::min({best, pointTriangleDistance(p, a, b, c), pointTriangleDistance(p, a, c, d)});
  };
  const int cells_x = nx_ - 1, cells_y = ny_ - 1;
  const int ci = std::clamp(static_cast<int>(std::floor((p.x() - f.x_min) / dx_)), 0, cells_x - 1);
  const int cj = std::clamp(static_cast<int>(std::floor((p.y() - f.y_min) / dy_)), 0, cells_y - 1);
  testCell(ci, cj);  // a first, usually tight, bound
  const int ti = ci / kFloorTile, tj = cj / kFloorTile;
  const double gap = verticalGap(height_min_, height_max_);
  const double tile_side = kFloorTile * std::min(dx_, dy_);
  for (int k = 0;; ++k) {
    // Tiles of ring k (Chebyshev distance k from p's tile) are at least (k − 1) tiles away.
    if (k > 0 && square((k - 1) * tile_side) + square(gap) >= best * best) break;
    if (ti - k < 0 && tj - k < 0 && ti + k >= tiles_x_ && tj + k >= tiles_y_) break;
    for (int b = tj - k; b <= tj + k; ++b) {
      if (b < 0 || b >= tiles_y_) continue;
      const bool edge_row = b == tj - k || b == tj + k;
      for (int a = ti - k; a <= ti + k; a += (edge_row ? 1 : 2 * std::max(k, 1))) {
        if (a < 0 || a >= tiles_x_) continue;
        const int i0 = a * kFloorTile, i1 = std::min(i0 + kFloorTile, cells_x) - 1;
        const int j0 = b * kFloorTile, j1 = std::min(j0 + kFloorTile, cells_y) - 1;
        const size_t t = static_cast<size_t>(b) * static_cast<size_t>(tiles_x_) + static_cast<size_t>(a);
        if (horizontalGap2(i0, i1, j0, j1) + square(verticalGap(tile_min_[t], tile_max_[t])) >= best * best) continue;
        for (int j = j0; j <= j1; ++j)
          for (int i = i0; i <= i1; ++i) testCell(i, j);
      }
    }
  }
  return best;
}

void Scene::commit() {
  auto rt = std::make_unique<Embree>();
  rt->device = rtcNewDevice("threads=1");
  if (!rt->device) throw std::runtime_error("Embree: cannot create a device (error " + std::to_string(rtcGetDeviceError(nullptr)) + ")");
  rt->scene = rtcNewScene(rt->device);
  auto add = [&](const TriangleMesh& m, int object, double reflectivity) {
    if (m.triangles.empty()) return;
    RTCGeometry g = rtcNewGeometry(rt->device, RTC_GEOMETRY_TYPE_TRIANGLE);
    auto* v = static_cast<float*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_VERTEX, 0, RTC_FORMAT_FLOAT3, 3 * sizeof(float), m.vertices.size()));
    auto* t = static_cast<unsigned*>(rtcSetNewGeometryBuffer(g, RTC_BUFFER_TYPE_INDEX, 0, RTC_FORMAT_UINT3, 3 * sizeof(unsigned), m.triangles.size()));
    if (v == nullptr || t == nullptr) {
      rtcReleaseGeometry(g);
      throw std::runtime_error("Embree: cannot allocate geometry buffers");
    }
    for (size_t i = 0; i < m.vertices.size(); ++i)
      for (int k = 0; k < 3; ++k) v[3 * i + static_cast<size_t>(k)] = static_cast<float>(m.vertices[i][k]);
    for (size_t i = 0; i < m.triangles.size(); ++i)
      for (int k = 0; k < 3; ++k) t[3 * i + static_cast<size_t>(k)] = m.triangles[i][static_cast<size_t>(k)];
    rtcCommitGeometry(g);
    const unsigned id = rtcAttachGeometry(rt->scene, g);
    rtcReleaseGeometry(g);
    if (rt->geom_object.size() <= id) {
      rt->geom_object.resize(id + 1, -1);
      rt->geom_reflectivity.resize(id + 1, 1.0);
    }
    rt->geom_object[id] = object;
    rt->geom_reflectivity[id] = reflectivity;
    rt->triangles += m.triangles.size();
  };
  if (floor_) {
    TriangleMesh fm;
    const Floor& f = *floor_;
    if (f.type == Floor::Type::kPlane) {
      fm.vertices = {{f.x_min, f.y_min, f.z}, {f.x_max, f.y_min, f.z}, {f.x_max, f.y_max, f.z}, {f.x_min, f.y_max, f.z}};
      fm.triangles = {{0, 1, 2}, {0, 2, 3}};
    } else {
      fm.vertices.reserve(heights_.size());
      for (int j = 0; j < ny_; ++j)
        for (int i = 0; i < nx_; ++i)
          fm.vertices.emplace_back(f.x_min + i * dx_, f.y_min + j * dy_, heights_[static_cast<size_t>(j) * static_cast<size_t>(nx_) + static_cast<size_t>(i)]);
      fm.triangles.reserve(2 * static_cast<size_t>(nx_ - 1) * static_cast<size_t>(ny_ - 1));
      for (int j = 0; j + 1 < ny_; ++j)
        for (int i = 0; i + 1 < nx_; ++i) {
          const auto a = static_cast<std::uint32_t>(j * nx_ + i), b = a + 1, d = static_cast<std::uint32_t>((j + 1) * nx_ + i), c = d + 1;
          fm.triangles.push_back({a, b, c});
          fm.triangles.push_back({a, c, d});
        }
    }
    add(fm, -1, f.reflectivity);
  }
  for (size_t o = 0; o < objects_.size(); ++o)
    for (const Primitive& p : objects_[o].parts) add(p.triangulate(), static_cast<int>(o), objects_[o].reflectivity);
  rtcCommitScene(rt->scene);
  const RTCError err = rtcGetDeviceError(rt->device);
  if (err != RTC_ERROR_NONE) throw std::runtime_error("Embree: scene build failed (error " + std::to_string(static_cast<int>(err)) + ")");
  rt_ = std::move(rt);
}

size_t Scene::triangleCount() const { return rt_ ? rt_->triangles : 0; }

namespace {
RayHit makeHit(double t, float ngx, float ngy, float ngz, const Vec3& dir, int object, double reflectivity) {
  RayHit h;
  h.distance = t;
  Vec3 n(ngx, ngy, ngz);
  const double len = n.norm();
  n = len > 0 ? Vec3(n / len) : Vec3(-dir);
  if (n.dot(dir) > 0) n = -n;
  h.normal = n;
  h.object = object;
  h.reflectivity = reflectivity;
  return h;
}
}  // namespace

std::optional<double> Scene::firstHit(const Vec3& origin, const Vec3& direction, double t_max) const {
  const auto hit = intersect(origin, direction, 0.0, t_max);
  if (!hit) return std::nullopt;
  return hit->distance;
}

std::optional<RayHit> Scene::intersect(const Vec3& origin, const Vec3& direction, double t_min, double t_max) const {
  if (!rt_) throw std::logic_error("Scene::intersect: call commit() first");
  const double len = direction.norm();
  if (!(len > 0)) return std::nullopt;
  const Vec3 d = direction / len;
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  RTCRayHit rh{};
  rh.ray.org_x = static_cast<float>(origin.x());
  rh.ray.org_y = static_cast<float>(origin.y());
  rh.ray.org_z = static_cast<float>(origin.z());
  rh.ray.dir_x = static_cast<float>(d.x());
  rh.ray.dir_y = static_cast<float>(d.y());
  rh.ray.dir_z = static_cast<float>(d.z());
  rh.ray.tnear = static_cast<float>(t_min);
  rh.ray.tfar = static_cast<float>(t_max);
  rh.ray.mask = 0xFFFFFFFFu;
  rh.ray.flags = 0;
  rh.ray.time = 0.0f;
  rh.hit.geomID = RTC_INVALID_GEOMETRY_ID;
  rh.hit.instID[0] = RTC_INVALID_GEOMETRY_ID;
  rtcIntersect1(rt_->scene, &ctx, &rh);
  if (rh.hit.geomID == RTC_INVALID_GEOMETRY_ID) return std::nullopt;
  const unsigned id = rh.hit.geomID;
  return makeHit(rh.ray.tfar, rh.hit.Ng_x, rh.hit.Ng_y, rh.hit.Ng_z, d, rt_->geom_object[id], rt_->geom_reflectivity[id]);
}

void Scene::intersect16(const Vec3& origin, const std::array<Vec3, 16>& directions, const std::array<bool, 16>& valid,
                        double t_min, double t_max, std::array<std::optional<RayHit>, 16>& hits) const {
  if (!rt_) throw std::logic_error("Scene::intersect16: call commit() first");
  alignas(64) RTCRayHit16 rh;
  alignas(64) int mask[16];
  std::array<Vec3, 16> unit;
  for (int i = 0; i < 16; ++i) {
    const auto k = static_cast<size_t>(i);
    const double len = directions[k].norm();
    mask[i] = (valid[k] && len > 0) ? -1 : 0;
    unit[k] = len > 0 ? Vec3(directions[k] / len) : Vec3::UnitX();
    rh.ray.org_x[i] = static_cast<float>(origin.x());
    rh.ray.org_y[i] = static_cast<float>(origin.y());
    rh.ray.org_z[i] = static_cast<float>(origin.z());
    rh.ray.dir_x[i] = static_cast<float>(unit[k].x());
    rh.ray.dir_y[i] = static_cast<float>(unit[k].y());
    rh.ray.dir_z[i] = static_cast<float>(unit[k].z());
    rh.ray.tnear[i] = static_cast<float>(t_min);
    rh.ray.tfar[i] = static_cast<float>(t_max);
    rh.ray.mask[i] = 0xFFFFFFFFu;
    rh.ray.flags[i] = 0;
    rh.ray.time[i] = 0.0f;
    rh.ray.id[i] = static_cast<unsigned>(i);
    rh.hit.geomID[i] = RTC_INVALID_GEOMETRY_ID;
    rh.hit.instID[0][i] = RTC_INVALID_GEOMETRY_ID;
  }
  RTCIntersectContext ctx;
  rtcInitIntersectContext(&ctx);
  rtcIntersect16(mask, rt_->scene, &ctx, &rh);
  for (int i = 0; i < 16; ++i) {
    const auto k = static_cast<size_t>(i);
    if (mask[i] == 0 || rh.hit.geomID[i] == RTC_INVALID_GEOMETRY_ID) {
      hits[k].reset();
      continue;
    }
    const unsigned id = rh.hit.geomID[i];
    hits[k] = makeHit(rh.ray.tfar[i], rh.hit.Ng_x[i], rh.hit.Ng_y[i], rh.hit.Ng_z[i], unit[k], rt_->geom_object[id],
                      rt_->geom_reflectivity[id]);
  }
}

// ---------------------------------------------------------------------------------------------
double Scene::distanceToSurface(const Vec3& p) const {
  double best = floorDistance(p);
  for (const auto& o : objects_)
    for (const Primitive& prim : o.parts) best = std::min(best, std::abs(prim.signedDistance(p)));
  return best;
}

bool Scene::insideSolid(const Vec3& p) const {
  if (floor_) {
    const double h = floorHeight(p.x(), p.y());
    if (world_frame == WorldFrame::kENU ? p.z() < h : p.z() > h) return true;
  }
  for (const auto& o : objects_)
    for (const Primitive& prim : o.parts)
      if (prim.inside(p)) return true;
  return false;
}

std::vector<Vec3> Scene::sampleSurfaces(double spacing, const AlignedBox& region) const {
  if (!(spacing > 0)) throw std::invalid_argument("sampleSurfaces: spacing must be positive");
  std::vector<Vec3> out;
  const bool all = region.empty();
  // Surfaces buried inside another solid (a pylon below the floor, a bar inside a box) can never be
  // seen: leave them out. `owner` is the object whose surface p is on (−1: the floor).
  const double eps = 1e-6;
  int owner = -1;
  auto buried = [&](const Vec3& p) {
    if (owner >= 0 && floor_) {
      const double h = floorHeight(p.x(), p.y());
      if (world_frame == WorldFrame::kENU ? p.z() < h - eps : p.z() > h + eps) return true;
    }
    for (size_t k = 0; k < objects_.size(); ++k) {
      if (static_cast<int>(k) == owner) continue;
      for (const Primitive& q : objects_[k].parts) {
        if (q.type == Primitive::Type::kMesh) {
          const AlignedBox b = q.mesh.bounds();
          if (!b.contains(p)) continue;
        }
        if (q.signedDistance(p) < -eps) return true;
      }
    }
    return false;
  };
  auto keep = [&](const Vec3& p) {
    if ((all || region.contains(p)) && !buried(p)) out.push_back(p);
  };
  if (floor_) {
    const Floor& f = *floor_;
    double x0 = f.x_min, x1 = f.x_max, y0 = f.y_min, y1 = f.y_max;
    if (!all) {
      x0 = std::max(x0, region.min.x());
      x1 = std::min(x1, region.max.x());
      y0 = std::max(y0, region.min.y());
      y1 = std::min(y1, region.max.y());
    }
    if (x1 >= x0 && y1 >= y0) {
      const double n_points = ((x1 - x0) / spacing + 1) * ((y1 - y0) / spacing + 1);
      if (n_points > 1e8) throw std::invalid_argument("sampleSurfaces: more than 1e8 floor samples; use a larger spacing or a smaller region");
      for (double y = y0; y <= y1 + 1e-9; y += spacing)
        for (double x = x0; x <= x1 + 1e-9; x += spacing) keep(Vec3(x, y, floorHeight(x, y)));
    }
  }
  for (size_t oi = 0; oi < objects_.size(); ++oi)
    for (const Primitive& prim : objects_[oi].parts) {
      owner = static_cast<int>(oi);
      const TriangleMesh m = prim.triangulate();
      if (!all) {
        const AlignedBox b = m.bounds();
        if ((b.max.array() < region.min.array()).any() || (b.min.array() > region.max.array()).any()) continue;
      }
      for (const auto& t : m.triangles) {
        // Grid samples at `spacing` over the triangle, aligned with its longest edge (base a→b).
        std::array<Vec3, 3> v{m.vertices[t[0]], m.vertices[t[1]], m.vertices[t[2]]};
        int longest = 0;
        for (int e = 1; e < 3; ++e)
          if ((v[static_cast<size_t>((e + 1) % 3)] - v[static_cast<size_t>(e)]).norm() >
              (v[static_cast<size_t>((longest + 1) % 3)] - v[static_cast<size_t>(longest)]).norm())
            longest = e;
        const Vec3 a = v[static_cast<size_t>(longest)], b = v[static_cast<size_t>((longest + 1) % 3)],
                   c = v[static_cast<size_t>((longest + 2) % 3)];
        const double base = (b - a).norm();
        if (!(base > 0)) continue;
        const Vec3 ex = (b - a) / base;
        const Vec3 hv = (c - a) - (c - a).dot(ex) * ex;
        const double height = hv.norm();
        if (!(height > 0)) continue;
        const Vec3 ey = hv / height;
        const double cx = (c - a).dot(ex);  // apex position along the base
        // Rows and columns at most `spacing` apart, at least one of each: a facet narrower than the
        // spacing (a pylon's 32 facets at coarse spacing) still gets its line of samples.
        const int rows = std::max(1, static_cast<int>(std::ceil(height / spacing)));
        for (int iy = 0; iy < rows; ++iy) {
          const double y = (iy + 0.5) * height / rows;
          // The triangle's cross-section at height y spans [y·cx/H, L − y·(L − cx)/H].
          const double x0 = y * cx / height, x1 = base - y * (base - cx) / height;
          const int cols = std::max(1, static_cast<int>(std::ceil((x1 - x0) / spacing)));
          for (int ix = 0; ix < cols; ++ix) {
            const double x = x0 + (ix + 0.5) * (x1 - x0) / cols;
            Vec3 p = a + x * ex + y * ey;
            // Put facet samples back on the analytic surface.
            if (prim.type == Primitive::Type::kSphere) {
              p = prim.centre + prim.radius * (p - prim.centre).normalized();
            } else if (prim.type == Primitive::Type::kCylinder || prim.type == Primitive::Type::kBar) {
              const Vec3 axis = (prim.to - prim.from).normalized();
              const double h = (p - prim.from).dot(axis);
              const Vec3 radial = p - prim.from - h * axis;
              const double len = (prim.to - prim.from).norm();
              if (h > 1e-9 && h < len - 1e-9 && radial.norm() > 0.5 * prim.radius)
                p = prim.from + h * axis + prim.radius * radial.normalized();
            }
            keep(p);
          }
        }
      }
    }
  return out;
}

std::vector<eval::GroundTruthObject> Scene::objects() const {
  std::vector<eval::GroundTruthObject> out;
  for (const auto& o : objects_) {
    eval::GroundTruthObject g;
    g.name = o.name;
    for (const Primitive& p : o.parts) g.bounds.extend(p.triangulate().bounds());
    // The part above the floor (what a sonar can see), as eval::GroundTruthObject asks.
    if (floor_ && !g.bounds.empty()) {
      double lowest = kInf, highest = -kInf;
      for (double x : {g.bounds.min.x(), 0.5 * (g.bounds.min.x() + g.bounds.max.x()), g.bounds.max.x()})
        for (double y : {g.bounds.min.y(), 0.5 * (g.bounds.min.y() + g.bounds.max.y()), g.bounds.max.y()}) {
          lowest = std::min(lowest, floorHeight(x, y));
          highest = std::max(highest, floorHeight(x, y));
        }
      if (world_frame == WorldFrame::kENU) g.bounds.min.z() = std::clamp(lowest, g.bounds.min.z(), g.bounds.max.z());
      else g.bounds.max.z() = std::clamp(highest, g.bounds.min.z(), g.bounds.max.z());
    }
    g.vertical_axis = std::all_of(o.parts.begin(), o.parts.end(), [](const Primitive& p) { return p.isVerticalCylinder(); });
    if (o.reference) {
      g.reference = *o.reference;
    } else if (g.vertical_axis) {
      const Primitive& p = o.parts.front();
      const double lo = std::min(p.from.z(), p.to.z()), hi = std::max(p.from.z(), p.to.z());
      const double z = floor_ ? std::clamp(floorHeight(p.from.x(), p.from.y()), lo, hi) : lo;
      g.reference = Vec3(p.from.x(), p.from.y(), z);
    } else {
      g.reference = 0.5 * (g.bounds.min + g.bounds.max);
    }
    out.push_back(g);
  }
  return out;
}

}  // namespace sonarmap::sim
