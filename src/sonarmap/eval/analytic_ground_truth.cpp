#include "sonarmap/eval/analytic_ground_truth.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>

namespace sonarmap::eval {

namespace {
constexpr double kBuriedTolerance = 1e-9;  // m: a sample this close to another solid's boundary is not buried
}

std::vector<double> linspaceMaxStep(double lo, double hi, double max_step) {
  if (!(hi >= lo)) return {};
  const double len = hi - lo;
  if (len == 0.0) return {lo};
  const auto n = static_cast<long>(std::max(1.0, std::ceil(len / max_step - 1e-12)));
  std::vector<double> v;
  v.reserve(static_cast<size_t>(n) + 1);
  for (long i = 0; i < n; ++i) v.push_back(lo + len * static_cast<double>(i) / static_cast<double>(n));
  v.push_back(hi);
  return v;
}

AnalyticGroundTruth& AnalyticGroundTruth::addPlane(const Vec3& point, const Vec3& normal, bool solid_below) {
  if (!(normal.norm() > 0.0) || !normal.allFinite() || !point.allFinite())
    throw std::invalid_argument("AnalyticGroundTruth::addPlane: normal must be non-zero and finite");
  Primitive q;
  q.kind = Kind::kPlane;
  q.point = point;
  q.normal = normal.normalized();
  q.solid = solid_below;
  primitives_.push_back(q);
  return *this;
}

AnalyticGroundTruth& AnalyticGroundTruth::addBox(const AlignedBox& box, const std::string& name) {
  if (box.empty() || !box.min.allFinite() || !box.max.allFinite())
    throw std::invalid_argument("AnalyticGroundTruth::addBox: box must be non-empty and finite");
  Primitive q;
  q.kind = Kind::kBox;
  q.box = box;
  primitives_.push_back(q);
  if (!name.empty()) objects_.push_back({name, 0.5 * (box.min + box.max), box, false});
  return *this;
}

AnalyticGroundTruth& AnalyticGroundTruth::addVerticalCylinder(double x, double y, double radius, double z_min,
                                                              double z_max, const std::string& name) {
  if (!(radius > 0.0) || !(z_max >= z_min) || !std::isfinite(x) || !std::isfinite(y) || !std::isfinite(radius) ||
      !std::isfinite(z_min) || !std::isfinite(z_max))
    throw std::invalid_argument("AnalyticGroundTruth::addVerticalCylinder: need radius > 0, z_max ≥ z_min, finite values");
  Primitive q;
  q.kind = Kind::kCylinder;
  q.point = Vec3(x, y, 0.5 * (z_min + z_max));
  q.radius = radius;
  q.box.extend(Vec3(x - radius, y - radius, z_min));
  q.box.extend(Vec3(x + radius, y + radius, z_max));
  primitives_.push_back(q);
  if (!name.empty()) objects_.push_back({name, q.point, q.box, true});
  return *this;
}

double AnalyticGroundTruth::surfaceDistance(const Primitive& q, const Vec3& p) {
  switch (q.kind) {
    case Kind::kPlane:
      return std::abs(q.normal.dot(p - q.point));
    case Kind::kBox: {
      const Vec3 below = q.box.min - p, above = p - q.box.max;
      const Vec3 outside = below.cwiseMax(above).cwiseMax(Vec3::Zero());
      if (outside.squaredNorm() > 0.0) return outside.norm();
      return (-below).cwiseMin(-above).minCoeff();  // inside: nearest face
    }
    case Kind::kCylinder: {
      const double dr = std::hypot(p.x() - q.point.x(), p.y() - q.point.y()) - q.radius;
      const double dz = std::max(q.box.min.z() - p.z(), p.z() - q.box.max.z());
      if (dr <= 0.0 && dz <= 0.0) return std::min(-dr, -dz);
      return std::hypot(std::max(dr, 0.0), std::max(dz, 0.0));
    }
  }
  return std::numeric_limits<double>::infinity();
}

bool AnalyticGroundTruth::inside(const Primitive& q, const Vec3& p) {
  switch (q.kind) {
    case Kind::kPlane:
      return q.solid && q.normal.dot(p - q.point) <= 0.0;
    case Kind::kBox:
      return q.box.contains(p);
    case Kind::kCylinder:
      return p.z() >= q.box.min.z() && p.z() <= q.box.max.z() &&
             std::hypot(p.x() - q.point.x(), p.y() - q.point.y()) <= q.radius;
  }
  return false;
}

void AnalyticGroundTruth::sample(const Primitive& q, double spacing, const AlignedBox& region, std::vector<Vec3>& out) {
  switch (q.kind) {
    case Kind::kPlane: {
      int d = 0;
      q.normal.cwiseAbs().maxCoeff(&d);
      const int a = (d + 1) % 3, b = (d + 2) % 3;
      // A grid step of spacing·|n_d| in the projection is at most `spacing` on the plane.
      const double step = spacing * std::abs(q.normal[d]);
      for (double u : linspaceMaxStep(region.min[a], region.max[a], step))
        for (double v : linspaceMaxStep(region.min[b], region.max[b], step)) {
          Vec3 p;
          p[a] = u;
          p[b] = v;
          p[d] = q.point[d] - (q.normal[a] * (u - q.point[a]) + q.normal[b] * (v - q.point[b])) / q.normal[d];
          if (p[d] >= region.min[d] && p[d] <= region.max[d]) out.push_back(p);
        }
      return;
    }
    case Kind::kBox:
      for (int k = 0; k < 3; ++k) {
        const int a = (k + 1) % 3, b = (k + 2) % 3;
        for (double c : {q.box.min[k], q.box.max[k]}) {
          if (c < region.min[k] || c > region.max[k]) continue;
          for (double u : linspaceMaxStep(std::max(q.box.min[a], region.min[a]), std::min(q.box.max[a], region.max[a]), spacing))
            for (double v : linspaceMaxStep(std::max(q.box.min[b], region.min[b]), std::min(q.box.max[b], region.max[b]), spacing)) {
              Vec3 p;
              p[k] = c;
              p[a] = u;
              p[b] = v;
              out.push_back(p);
            }
          if (q.box.min[k] == q.box.max[k]) break;  // a flat box has one face per axis
        }
      }
      return;
    case Kind::kCylinder: {
      const double r = q.radius, cx = q.point.x(), cy = q.point.y();
      const auto ring = [&](double radius, double z) {
        if (radius == 0.0) {
          const Vec3 p(cx, cy, z);
          if (region.contains(p)) out.push_back(p);
          return;
        }
        const auto n = static_cast<long>(std::max(8.0, std::ceil(2.0 * std::numbers::pi * radius / spacing)));
        for (long i = 0; i < n; ++i) {
          const double t = 2.0 * std::numbers::pi * static_cast<double>(i) / static_cast<double>(n);
          const Vec3 p(cx + radius * std::cos(t), cy + radius * std::sin(t), z);
          if (region.contains(p)) out.push_back(p);
        }
      };
      for (double z : linspaceMaxStep(std::max(q.box.min.z(), region.min.z()), std::min(q.box.max.z(), region.max.z()), spacing))
        ring(r, z);
      for (double z : {q.box.min.z(), q.box.max.z()}) {
        if (z < region.min.z() || z > region.max.z()) continue;
        for (double rr : linspaceMaxStep(0.0, r, spacing)) ring(rr, z);
        if (q.box.min.z() == q.box.max.z()) break;
      }
      return;
    }
  }
}

std::optional<double> AnalyticGroundTruth::hit(const Primitive& q, const Vec3& o, const Vec3& d, double t_max) {
  std::optional<double> best;
  auto consider = [&](double t) {
    if (t > 0.0 && t <= t_max && (!best || t < *best)) best = t;
  };
  switch (q.kind) {
    case Kind::kPlane: {
      const double nd = q.normal.dot(d);
      if (nd != 0.0) consider(q.normal.dot(q.point - o) / nd);
      break;
    }
    case Kind::kBox: {  // slabs: the entry point, or the exit point for a ray starting inside
      double t0 = -std::numeric_limits<double>::infinity(), t1 = std::numeric_limits<double>::infinity();
      for (int k = 0; k < 3; ++k) {
        if (d[k] == 0.0) {
          if (o[k] < q.box.min[k] || o[k] > q.box.max[k]) return std::nullopt;
          continue;
        }
        double a = (q.box.min[k] - o[k]) / d[k], b = (q.box.max[k] - o[k]) / d[k];
        if (a > b) std::swap(a, b);
        t0 = std::max(t0, a);
        t1 = std::min(t1, b);
      }
      if (t0 <= t1) {
        consider(t0);
        if (!best) consider(t1);
      }
      break;
    }
    case Kind::kCylinder: {
      const double cx = q.point.x(), cy = q.point.y(), z0 = q.box.min.z(), z1 = q.box.max.z();
      // Lateral surface: |(o + t d − c).xy| = r.
      const double ox = o.x() - cx, oy = o.y() - cy;
      const double a = d.x() * d.x() + d.y() * d.y(), b = 2.0 * (ox * d.x() + oy * d.y()), c = ox * ox + oy * oy - q.radius * q.radius;
      if (a > 0.0) {
        const double disc = b * b - 4.0 * a * c;
        if (disc >= 0.0)
          for (double sgn : {-1.0, 1.0}) {
            const double t = (-b + sgn * std::sqrt(disc)) / (2.0 * a);
            const double z = o.z() + t * d.z();
            if (z >= z0 && z <= z1) consider(t);
          }
      }
      // Caps.
      if (d.z() != 0.0)
        for (double z : {z0, z1}) {
          const double t = (z - o.z()) / d.z();
          if (std::hypot(ox + t * d.x(), oy + t * d.y()) <= q.radius) consider(t);
        }
      break;
    }
  }
  return best;
}

std::optional<double> AnalyticGroundTruth::firstHit(const Vec3& origin, const Vec3& direction, double t_max) const {
  std::optional<double> best;
  for (const auto& q : primitives_) {
    const auto t = hit(q, origin, direction, t_max);
    if (t && (!best || *t < *best)) best = t;
  }
  return best;
}

double AnalyticGroundTruth::distanceToSurface(const Vec3& p) const {
  double d = std::numeric_limits<double>::infinity();
  for (const auto& q : primitives_) d = std::min(d, surfaceDistance(q, p));
  return d;
}

bool AnalyticGroundTruth::insideSolid(const Vec3& p) const {
  return std::any_of(primitives_.begin(), primitives_.end(), [&](const Primitive& q) { return inside(q, p); });
}

std::vector<Vec3> AnalyticGroundTruth::sampleSurfaces(double spacing, const AlignedBox& region) const {
  if (!(spacing > 0.0) || !std::isfinite(spacing))
    throw std::invalid_argument("AnalyticGroundTruth::sampleSurfaces: spacing must be positive and finite");
  if (region.empty()) return {};
  if (!region.min.allFinite() || !region.max.allFinite())
    throw std::invalid_argument("AnalyticGroundTruth::sampleSurfaces: region must be finite");
  std::vector<Vec3> all;
  for (size_t i = 0; i < primitives_.size(); ++i) {
    std::vector<Vec3> mine;
    sample(primitives_[i], spacing, region, mine);
    for (const Vec3& p : mine) {
      bool buried = false;
      for (size_t j = 0; j < primitives_.size() && !buried; ++j)
        buried = j != i && inside(primitives_[j], p) && surfaceDistance(primitives_[j], p) > kBuriedTolerance;
      if (!buried) all.push_back(p);
    }
  }
  return all;
}

}  // namespace sonarmap::eval
