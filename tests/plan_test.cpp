// The planner against closed-form geometry: a wall with a window (the path must go through it and
// keep R from the true wall), a closed wall (no path, reported, no crash), bad endpoints, and a
// track through unknown space.
#include <gtest/gtest.h>

#include <array>
#include <cmath>
#include <functional>
#include <queue>
#include <random>
#include <string>
#include <unordered_map>
#include <utility>
#include <vector>

#include "plan_wall_scene.h"
#include "sonarmap/plan/planner.h"

namespace sonarmap {
namespace {

using map::Index3;
using test::trueMinClearance;
using test::WallField;
using test::windowVehicle;
using test::WallScene;

TEST(Planner, GoesThroughTheWindowAndKeepsTheRadius) {
  const WallScene scene;
  const WallField wall(scene);
  const esdf::EsdfMap& field = wall.field;
  const plan::PlannerConfig pc = windowVehicle();
  const Vec3 start(1.0, 1.0, 1.0), goal(5.0, 1.2, 1.1);
  const plan::PlanResult r = plan::planPath(field, start, goal, pc);
  ASSERT_TRUE(r.success()) << r.message;
  EXPECT_EQ(r.path.front(), start);
  EXPECT_EQ(r.path.back(), goal);
  EXPECT_NEAR(r.length, plan::pathLength(r.path), 1e-9);
  EXPECT_NEAR(r.straight_line_length, (goal - start).norm(), 1e-12);
  EXPECT_GT(r.length, r.straight_line_length);  // the straight line hits the wall
  // True clearance ≥ R at every half voxel (the margin covers the voxelisation).
  const double true_min = trueMinClearance(scene, r.path);
  EXPECT_GE(true_min, pc.radius) << "true clearance";
  EXPECT_GE(r.clearance.min, pc.radius + pc.margin);
  EXPECT_GE(r.clearance.mean, r.clearance.min);
  // Short: through the window's reachable region the best path bends at the window's corner
  // region; any valid path is at least the straight line, and ours is within 5 % of a hand path
  // through the window's lower corner kept R + margin inside it.
  const Vec3 via1(2.8 - 0.05, 2.0 + 0.6, 1.4 + 0.6), via2(3.2 + 0.05, 2.0 + 0.6, 1.4 + 0.6);
  const double hand = (via1 - start).norm() + (via2 - via1).norm() + (goal - via2).norm();
  EXPECT_LT(r.length, 1.05 * hand) << "hand path " << hand;
  EXPECT_GT(r.raw_waypoints, r.path.size());  // smoothing removed waypoints
}

// Where the straight segment is valid it is the path (the shortest one), found without A*; it keeps
// R from the true wall and box faces at every half voxel. Through the window and beside the wall.
TEST(Planner, TheStraightLineWhenItIsValidNeedsNoSearch) {
  const WallScene scene;
  const WallField wall(scene);
  const esdf::EsdfMap& field = wall.field;
  const plan::PlannerConfig pc = windowVehicle();
  for (const auto& [start, goal] : {std::pair{Vec3(1.0, 1.0, 1.0), Vec3(1.5, 3.0, 3.0)}, std::pair{Vec3(1.0, 2.8, 2.2), Vec3(5.0, 2.8, 2.2)}}) {
    SCOPED_TRACE("start " + std::to_string(start.x()) + " goal " + std::to_string(goal.x()));
    ASSERT_TRUE(plan::isValidSegment(field, start, goal, pc.radius + pc.margin));
    const plan::PlanResult r = plan::planPath(field, start, goal, pc);
    ASSERT_TRUE(r.success()) << r.message;
    ASSERT_EQ(r.path.size(), 2u);
    EXPECT_EQ(r.path.front(), start);
    EXPECT_EQ(r.path.back(), goal);
    EXPECT_NEAR(r.length, (goal - start).norm(), 1e-12);
    EXPECT_EQ(r.expanded, 0u);
    EXPECT_GE(r.clearance.min, pc.radius + pc.margin);
    const double true_min = trueMinClearance(scene, r.path);
    EXPECT_GE(true_min, pc.radius);
  }
  // The window's straight line blocked (closed wall): A* runs and finds nothing.
  WallScene closed;
  closed.window = false;
  const WallField closed_wall(closed);
  const plan::PlanResult r = plan::planPath(closed_wall.field, Vec3(1.0, 2.8, 2.2), Vec3(5.0, 2.8, 2.2), pc);
  EXPECT_FALSE(r.success());
  EXPECT_GT(r.expanded, 0u);
}

TEST(Planner, ClosedWallMeansNoPathNotACrash) {
  WallScene scene;
  scene.window = false;
  const WallField wall(scene);
  const esdf::EsdfMap& field = wall.field;
  const plan::PlanResult r = plan::planPath(field, Vec3(1, 2, 2), Vec3(5, 2, 2), {});
  EXPECT_FALSE(r.success());
  EXPECT_EQ(r.status, plan::PlanStatus::kNoPath);
  EXPECT_TRUE(r.path.empty());
  EXPECT_GT(r.expanded, 0u);
}

TEST(Planner, RejectsBadEndpointsAndRadius) {
  const WallScene scene;
  const WallField wall(scene);
  const esdf::EsdfMap& field = wall.field;
  auto message = [&](const Vec3& s, const Vec3& g, plan::PlannerConfig pc = {}) {
    try {
      plan::planPath(field, s, g, pc);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_NE(message(Vec3(-20, 2, 2), Vec3(5, 2, 2)).find("start (-20,2,2): outside the map"), std::string::npos);
  EXPECT_NE(message(Vec3(1, 2, 2), Vec3(3.0, 0.5, 0.5)).find("goal (3,0.5,0.5): inside an obstacle"), std::string::npos);
  EXPECT_NE(message(Vec3(1, 2, 2), Vec3(5, 2, 3.95)).find("only"), std::string::npos);  // too near the box top
  plan::PlannerConfig bad;
  bad.radius = 0;
  EXPECT_NE(message(Vec3(1, 2, 2), Vec3(5, 2, 2), bad).find("plan.radius_m"), std::string::npos);
  // An allocated but unobserved voxel is unknown space.
  map::OccupancyMap m2 = scene.build();
  m2.layer().allocateVoxel(Index3(200, 0, 0));
  esdf::EsdfMap f2(m2, {});
  f2.rebuild();
  EXPECT_THROW(
      {
        try {
          plan::planPath(f2, Vec3(1, 2, 2), Vec3(20.05, 0.05, 0.05), {});
        } catch (const std::invalid_argument& e) {
          EXPECT_NE(std::string(e.what()).find("unknown space that is not on the vehicle's track"), std::string::npos) << e.what();
          throw;
        }
      },
      std::invalid_argument);
}

TEST(Planner, FollowsTheTrackThroughUnknownSpace) {
  map::OccupancyMapConfig mc;
  mc.voxel_size = 0.1;
  mc.block_size = 8;
  const map::OccupancyMap m(mc);  // nothing observed at all
  esdf::EsdfConfig ec;
  ec.track_radius = 1.0;
  esdf::EsdfMap field(m, ec);
  // An L-shaped track: the vehicle went 5 m east, then 4 m north.
  field.addTrackSegment(Vec3(0, 0, 0), Vec3(5, 0, 0));
  field.addTrackSegment(Vec3(5, 0, 0), Vec3(5, 4, 0));
  field.rebuild();
  const plan::PlanResult r = plan::planPath(field, Vec3(0, 0, 0), Vec3(5, 4, 0), {});
  ASSERT_TRUE(r.success()) << r.message;
  // The tube (1 m) minus R + margin (0.7 m) leaves 0.3 m: the corner can be cut by at most that much.
  EXPECT_GT(r.length, 9.0 - 2 * 0.3 * std::sqrt(2.0) - 0.2);
  EXPECT_LE(r.length, 9.05);
  auto segmentDistance = [](const Vec3& p, const Vec3& a, const Vec3& b) {
    const double t = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
    return (p - (a + t * (b - a))).norm();
  };
  plan::samplePolyline(r.path, 0.05, [&](const Vec3& p) {
    const double off = std::min(segmentDistance(p, Vec3(0, 0, 0), Vec3(5, 0, 0)), segmentDistance(p, Vec3(5, 0, 0), Vec3(5, 4, 0)));
    EXPECT_LE(off, 1.0 - 0.5) << "left the track's tube (1 m) minus R at " << p.transpose();
  });
}

// Cost, in voxels, of a path of grid cells: √(number of axes moved) per step.
double gridCost(const std::vector<Index3>& cells) {
  double c = 0;
  for (size_t i = 1; i < cells.size(); ++i) c += (cells[i] - cells[i - 1]).cast<double>().norm();
  return c;
}

// Plain Dijkstra over the 26-connected valid voxels (the planner's rule: an allocated block and an
// ESDF value >= R + margin): the optimal grid cost from start to goal, or -1 without a path.
double dijkstraCost(const esdf::EsdfMap& field, const Index3& start, const Index3& goal, double required) {
  std::unordered_map<Index3, double, map::Index3Hash> dist;
  using Item = std::pair<double, std::array<map::Index3::Scalar, 3>>;
  std::priority_queue<Item, std::vector<Item>, std::greater<>> open;
  dist[start] = 0;
  open.push({0.0, {start.x(), start.y(), start.z()}});
  while (!open.empty()) {
    const auto [d, a] = open.top();
    open.pop();
    const Index3 v(a[0], a[1], a[2]);
    if (d > dist[v]) continue;
    if (v == goal) return d;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const Index3 n = v + Index3(dx, dy, dz);
          const auto valid = [&](const Index3& u) { return plan::isValidPoint(field, field.layer().voxelCentre(u), required); };
          if (n == v || !valid(n)) continue;
          // A diagonal step needs the other voxels of the box it spans valid (the planner's rule).
          bool passable = true;
          for (int i = 0; i <= std::abs(dx); ++i)
            for (int j = 0; j <= std::abs(dy); ++j)
              for (int k = 0; k <= std::abs(dz); ++k) passable = passable && valid(v + Index3(i * dx, j * dy, k * dz));
          if (!passable) continue;
          const double nd = d + Index3(dx, dy, dz).cast<double>().norm();
          auto it = dist.find(n);
          if (it != dist.end() && it->second <= nd) continue;
          dist[n] = nd;
          open.push({nd, {n.x(), n.y(), n.z()}});
        }
  }
  return -1;
}

// The grid search alone (no smoothing) is optimal: its path costs what a brute-force Dijkstra over
// the same valid voxels and steps finds, on the window scene and on random boxes of obstacles; the
// path is a chain of valid, 26-connected voxels, valid at every half-voxel sample. (The heuristic is the grid's own distance; a heuristic
// that overestimates would give longer paths here.)
TEST(Planner, GridSearchIsAsShortAsDijkstra) {
  std::mt19937 rng(7);
  int compared = 0;
  for (int scene = 0; scene < 10; ++scene) {
    map::OccupancyMap m = WallScene{}.build();
    if (scene > 0) {  // random solid boxes scattered through the volume
      std::uniform_int_distribution<int> x(5, 55), yz(0, 39), size(2, 7);
      for (int b = 0; b < 15; ++b) {
        const Index3 lo(x(rng), yz(rng), yz(rng)), ext(size(rng), size(rng), size(rng));
        for (int i = 0; i < ext.x(); ++i)
          for (int j = 0; j < ext.y(); ++j)
            for (int k = 0; k < ext.z(); ++k)
              if (map::OccupancyVoxel* v = m.layer().findVoxel(Index3(lo + Index3(i, j, k)))) *v = map::OccupancyVoxel{4.0f, 3};
      }
    }
    esdf::EsdfMap field(m, {});
    field.rebuild();
    plan::PlannerConfig pc;
    pc.radius = 0.3;
    pc.margin = 0.1;
    pc.smooth = false;
    // Ends drawn at either side of the wall until both are usable.
    std::uniform_real_distribution<double> near_x(0.5, 1.5), far_x(4.5, 5.5), across(0.5, 3.5);
    const auto usableEnd = [&](std::uniform_real_distribution<double>& along) {
      for (;;)
        if (const Vec3 p(along(rng), across(rng), across(rng)); plan::checkEndpoint(field, p, pc, "end").empty()) return p;
    };
    const Vec3 start = usableEnd(near_x), goal = usableEnd(far_x);
    const plan::PlanResult r = plan::planPath(field, start, goal, pc);
    const double reference = dijkstraCost(field, field.layer().pointToVoxel(start), field.layer().pointToVoxel(goal), pc.radius + pc.margin);
    ASSERT_EQ(r.success(), reference >= 0) << "scene " << scene << ": " << r.message;
    if (!r.success()) continue;
    std::vector<Index3> cells;
    for (const Vec3& p : r.path) cells.push_back(field.layer().pointToVoxel(p));
    for (size_t i = 1; i < cells.size(); ++i) {
      ASSERT_LE((cells[i] - cells[i - 1]).cwiseAbs().maxCoeff(), 1) << "scene " << scene << ", not 26-connected at " << i;
      ASSERT_TRUE(plan::isValidPoint(field, field.layer().voxelCentre(cells[i]), pc.radius + pc.margin)) << "scene " << scene;
    }
    EXPECT_NEAR(gridCost(cells), reference, 1e-9) << "scene " << scene;
    // Valid at every half-voxel sample, not only at the voxel centres.
    EXPECT_GE(r.clearance.min, pc.radius + pc.margin) << "scene " << scene;
    EXPECT_GT(r.expanded, 0u);
    ++compared;
  }
  EXPECT_GE(compared, 6);  // most scenes leave a path through the window
}

// Without smoothing the caller asked for the grid path: it is searched even where the straight line
// is valid (which, with smoothing, is the path without search: TheStraightLineWhenItIsValidNeedsNoSearch).
TEST(Planner, WithoutSmoothingTheGridPathIsSearched) {
  const WallField wall(WallScene{});
  const esdf::EsdfMap& field = wall.field;
  plan::PlannerConfig pc;
  pc.radius = 0.3;
  pc.margin = 0.1;
  const Vec3 a(0.8, 0.8, 0.8), b(2.1, 3.1, 3.0);  // both in front of the wall, the line between them clear
  ASSERT_TRUE(plan::isValidSegment(field, a, b, pc.radius + pc.margin));
  pc.smooth = false;
  const plan::PlanResult grid = plan::planPath(field, a, b, pc);
  ASSERT_TRUE(grid.success()) << grid.message;
  EXPECT_GT(grid.expanded, 0u);
  EXPECT_GT(grid.path.size(), 2u);
  EXPECT_GE(grid.length, (b - a).norm() - 1e-9);
  EXPECT_GE(grid.clearance.min, pc.radius + pc.margin);
}

}  // namespace
}  // namespace sonarmap
