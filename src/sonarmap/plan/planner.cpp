#include "sonarmap/plan/planner.h"

#include <array>
#include <chrono>
#include <queue>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

namespace sonarmap::plan {

void PlannerConfig::validate() const {
  if (!(radius > 0.0) || !std::isfinite(radius)) throw std::invalid_argument("plan.radius_m: must be positive and finite");
  if (!(margin >= 0.0) || !std::isfinite(margin)) throw std::invalid_argument("plan.margin_m: must be finite and >= 0");
  if (max_expansions == 0) throw std::invalid_argument("plan.max_expansions: must be positive");
}

double pathLength(const std::vector<Vec3>& path) {
  double l = 0;
  for (size_t i = 1; i < path.size(); ++i) l += (path[i] - path[i - 1]).norm();
  return l;
}

Clearance pathClearance(const esdf::EsdfMap& esdf, const std::vector<Vec3>& path, double step) {
  Clearance c;
  c.min = std::numeric_limits<double>::infinity();
  double sum = 0;
  samplePolyline(path, step, [&](const Vec3& p) {
    const double d = esdf.distance(p);
    c.min = std::min(c.min, d);
    sum += d;
    ++c.samples;
  });
  if (c.samples) c.mean = sum / static_cast<double>(c.samples);
  else c.min = 0;
  return c;
}

namespace {

std::string fmt(const Vec3& p) {
  std::ostringstream o;
  o << p.x() << "," << p.y() << "," << p.z();
  return o.str();
}

class Validity {
 public:
  Validity(const esdf::EsdfMap& esdf, double required) : esdf_(esdf), required_(required) {}
  bool voxel(const map::Index3& v) const { return validVoxel(esdf_, v, required_); }
  bool segment(const Vec3& a, const Vec3& b) const { return isValidSegment(esdf_, a, b, required_); }
  // A diagonal step from v passes through the other voxels of the box it spans (its segment between
  // the two centres lies in their union, and its half-voxel samples on their shared faces and
  // edges); it is allowed only where they are all valid, so that the path keeps R + margin at every
  // sample, as isValidSegment checks it, and not only at the voxel centres.
  bool diagonalStep(const map::Index3& v, int dx, int dy, int dz) const {
    for (int a = 0; a <= std::abs(dx); ++a)
      for (int b = 0; b <= std::abs(dy); ++b)
        for (int c = 0; c <= std::abs(dz); ++c) {
          const int moved = a + b + c;
          if (moved == 0 || moved == std::abs(dx) + std::abs(dy) + std::abs(dz)) continue;  // the two ends
          if (!voxel(v + map::Index3(a * dx, b * dy, c * dz))) return false;
        }
    return true;
  }

  // Only inside allocated blocks: outside them nothing is known (and the search stays bounded).
  static bool validVoxel(const esdf::EsdfMap& esdf, const map::Index3& v, double required) {
    const auto& layer = esdf.layer();
    if (!layer.findBlock(layer.voxelToBlock(v))) return false;
    return esdf.distance(v) >= required;
  }

 private:
  const esdf::EsdfMap& esdf_;
  double required_;
};

struct Node {
  double g = std::numeric_limits<double>::infinity();
  map::Index3 parent = map::Index3::Zero();
  bool closed = false;
};

// Cost of a grid step by the number of axes it moves along.
const double kStep[4] = {0.0, 1.0, std::sqrt(2.0), std::sqrt(3.0)};

std::vector<map::Index3> astar(const Validity& valid, const map::Index3& start, const map::Index3& goal, const PlannerConfig& config,
                               std::uint64_t& expanded) {
  struct Open {
    double f, g;
    map::Index3 v;
    // Min-heap on f; among equal f the deeper node (larger g) first, so that on a plateau of
    // equally short grid paths the search runs down one of them instead of widening over all.
    bool operator<(const Open& o) const { return f > o.f || (f == o.f && g < o.g); }
  };
  // The 26-connected grid's own distance in free space (the cost of the cheapest grid path with no
  // obstacle: √3 per diagonal step while all three axes differ, then √2, then 1). It is admissible
  // and consistent for these step costs, and exact where nothing is in the way. The Euclidean
  // distance is admissible too, but a free grid path is up to 12.8 % longer than it, so A* expanded
  // every voxel of the ellipsoid within that slack of the optimum.
  auto h = [&](const map::Index3& v) {
    std::array<double, 3> d{std::abs(static_cast<double>(v.x() - goal.x())), std::abs(static_cast<double>(v.y() - goal.y())),
                            std::abs(static_cast<double>(v.z() - goal.z()))};
    std::sort(d.begin(), d.end());  // d[0] ≤ d[1] ≤ d[2]
    return kStep[3] * d[0] + kStep[2] * (d[1] - d[0]) + (d[2] - d[1]);
  };
  std::unordered_map<map::Index3, Node, map::Index3Hash> nodes;
  nodes.reserve(1 << 16);
  std::priority_queue<Open> open;
  nodes[start].g = 0;
  nodes[start].parent = start;
  open.push({h(start), 0.0, start});
  while (!open.empty()) {
    const Open top = open.top();
    open.pop();
    Node& node = nodes[top.v];
    if (node.closed || top.g > node.g) continue;
    node.closed = true;
    if (top.v == goal) {
      std::vector<map::Index3> path{goal};
      while (path.back() != start) path.push_back(nodes[path.back()].parent);
      std::reverse(path.begin(), path.end());
      return path;
    }
    if (++expanded > config.max_expansions) return {};
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          if (!dx && !dy && !dz) continue;
          const map::Index3 n(top.v.x() + dx, top.v.y() + dy, top.v.z() + dz);
          const double g = top.g + kStep[dx * dx + dy * dy + dz * dz];
          auto it = nodes.find(n);
          if (it != nodes.end() && (it->second.closed || g >= it->second.g)) continue;
          if (it == nodes.end()) {
            if (!valid.voxel(n)) {
              nodes[n].closed = true;  // remembered as invalid
              continue;
            }
            it = nodes.emplace(n, Node{}).first;
          }
          if (dx * dx + dy * dy + dz * dz > 1 && !valid.diagonalStep(top.v, dx, dy, dz)) continue;
          it->second.g = g;
          it->second.parent = top.v;
          open.push({g + h(n), g, n});
        }
  }
  return {};
}

// Joins every waypoint to the farthest following one reachable by a valid straight segment
// (scanning forward until the first invalid one), until a pass changes nothing.
std::vector<Vec3> shortcut(const Validity& valid, std::vector<Vec3> path) {
  for (int pass = 0; pass < 4; ++pass) {
    std::vector<Vec3> out{path.front()};
    size_t i = 0;
    while (i + 1 < path.size()) {
      size_t best = i + 1;
      for (size_t j = i + 2; j < path.size(); ++j) {
        if (!valid.segment(path[i], path[j])) break;
        best = j;
      }
      out.push_back(path[best]);
      i = best;
    }
    const bool same = out.size() == path.size();
    path = std::move(out);
    if (same) break;
  }
  return path;
}

}  // namespace

bool isValidPoint(const esdf::EsdfMap& esdf, const Vec3& p, double required) {
  return Validity::validVoxel(esdf, esdf.layer().pointToVoxel(p), required);
}

bool isValidSegment(const esdf::EsdfMap& esdf, const Vec3& a, const Vec3& b, double required) {
  const double step = 0.5 * esdf.voxelSize();
  const Vec3 d = b - a;
  const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / step)));
  for (int k = 0; k <= n; ++k)
    if (!isValidPoint(esdf, a + d * (static_cast<double>(k) / n), required)) return false;
  return true;
}

std::string checkEndpoint(const esdf::EsdfMap& esdf, const Vec3& p, const PlannerConfig& config, const std::string& what) {
  if (!p.allFinite()) return what + " (" + fmt(p) + "): not a finite point";
  const auto& layer = esdf.layer();
  const map::Index3 v = layer.pointToVoxel(p);
  const double required = config.radius + config.margin;
  if (!layer.findBlock(layer.voxelToBlock(v)))
    return what + " (" + fmt(p) + "): outside the map (no block of the map or of the track there)";
  const map::OccupancyMap& occ = esdf.occupancy();
  const map::OccupancyVoxel* o = occ.layer().findVoxel(v);
  const map::Occupancy cls = o ? occ.classify(*o) : map::Occupancy::kUnknown;
  if (!esdf.onTrack(v)) {
    if (cls == map::Occupancy::kOccupied) return what + " (" + fmt(p) + "): inside an obstacle (an occupied voxel)";
    if (cls == map::Occupancy::kUnknown && esdf.config().unknown_is_occupied)
      return what + " (" + fmt(p) + "): in unknown space that is not on the vehicle's track";
  }
  const double d = esdf.distance(v);
  if (d < required) {
    std::ostringstream o2;
    o2 << what << " (" << fmt(p) << "): only " << d << " m from the nearest obstacle or unknown voxel; radius + margin = " << required
       << " m";
    return o2.str();
  }
  return "";
}

PlanResult planPath(const esdf::EsdfMap& esdf, const Vec3& start, const Vec3& goal, const PlannerConfig& config) {
  config.validate();
  for (const auto& [p, what] : {std::pair{start, "start"}, std::pair{goal, "goal"}})
    if (std::string why = checkEndpoint(esdf, p, config, what); !why.empty()) throw std::invalid_argument(why);
  const auto t0 = std::chrono::steady_clock::now();
  PlanResult r;
  r.straight_line_length = (goal - start).norm();
  const Validity valid(esdf, config.radius + config.margin);
  const auto& layer = esdf.layer();
  const auto succeed = [&](std::vector<Vec3> path, std::size_t raw_waypoints, const char* message) {
    r.path = std::move(path);
    r.raw_waypoints = raw_waypoints;
    r.status = PlanStatus::kSuccess;
    r.message = message;
    r.length = pathLength(r.path);
    r.clearance = pathClearance(esdf, r.path, 0.5 * esdf.voxelSize());
  };
  // No path is shorter than the straight line: where it is valid, smoothing would end there anyway
  // (its first pass joins the start to the farthest reachable waypoint, the goal), so the grid
  // search is skipped. Without smoothing the caller asked for the grid path, so it is searched.
  if (config.smooth && valid.segment(start, goal)) {
    succeed({start, goal}, 2, "path found (the straight line is valid)");
  } else if (const std::vector<map::Index3> cells =
                 astar(valid, layer.pointToVoxel(start), layer.pointToVoxel(goal), config, r.expanded);
             cells.empty()) {
    r.status = PlanStatus::kNoPath;
    r.message = r.expanded > config.max_expansions ? "no path found within plan.max_expansions = " + std::to_string(config.max_expansions)
                                                   : "no path: the valid space around the start does not reach the goal";
  } else {
    std::vector<Vec3> path;
    path.reserve(cells.size() + 2);
    path.push_back(start);
    for (size_t i = 1; i + 1 < cells.size(); ++i) path.push_back(layer.voxelCentre(cells[i]));
    path.push_back(goal);
    const std::size_t raw = path.size();
    succeed(config.smooth ? shortcut(valid, std::move(path)) : std::move(path), raw, "path found");
  }
  r.planning_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace sonarmap::plan
