// sonarmap plan: the shortest collision-free path of a vehicle of radius R through a map
// (docs/esdf_planning.md). Exit codes: 0 path found, 3 no path (PATH.json says why), 1 bad input.
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>

#include "command.h"
#include "esdf_options.h"
#include "sonarmap/io/atomic_file.h"
#include "sonarmap/io/map_file.h"
#include "sonarmap/plan/planner.h"
#include "sonarmap/sim/scene_yaml.h"

namespace sonarmap::cli {
namespace {

constexpr int kExitNoPath = 3;

struct PlanCommand {
  std::string map, start, goal, output, csv, ground_truth;
  plan::PlannerConfig planner;
  double radius = 0;
  EsdfOptions esdf;
};

nlohmann::json point(const Vec3& p) { return {p.x(), p.y(), p.z()}; }

int run(const PlanCommand& c) {
  plan::PlannerConfig pc = c.planner;
  pc.radius = c.radius;
  if (!(c.radius > 0.0)) throw std::invalid_argument("--radius " + std::to_string(c.radius) + ": the vehicle radius must be > 0 m");
  pc.validate();
  const Vec3 start = parsePoint(c.start, "--start"), goal = parsePoint(c.goal, "--goal");
  const esdf::EsdfConfig config = c.esdf.resolved();
  const map::OccupancyMap m = io::loadMap(c.map);
  esdf::EsdfMap field(m, config);
  addTrack(field, c.esdf.loadTrack(c.map));
  field.rebuild();
  const plan::PlanResult r = plan::planPath(field, start, goal, pc);  // throws for a bad start or goal
  nlohmann::json j;
  j["success"] = r.success();
  j["message"] = r.message;
  j["map"] = c.map;
  j["start"] = point(start);
  j["goal"] = point(goal);
  j["radius_m"] = pc.radius;
  j["margin_m"] = pc.margin;
  j["required_clearance_m"] = pc.radius + pc.margin;
  j["esdf"] = {{"max_distance_m", config.max_distance}, {"unknown_is_occupied", config.unknown_is_occupied},
               {"track_radius_m", config.track_radius}, {"voxel_size_m", field.voxelSize()}};
  j["path_length_m"] = r.length;
  j["straight_line_length_m"] = r.straight_line_length;
  j["clearance_m"] = {{"min", r.clearance.min}, {"mean", r.clearance.mean}, {"samples", r.clearance.samples},
                      {"sample_step_m", 0.5 * field.voxelSize()}};
  j["planning_time_s"] = r.planning_time_s;
  j["expanded_voxels"] = r.expanded;
  j["raw_waypoints"] = r.raw_waypoints;
  j["waypoints"] = nlohmann::json::array();
  for (const Vec3& p : r.path) j["waypoints"].push_back(point(p));
  if (!c.ground_truth.empty() && r.success()) {
    // The simulator's true geometry: distance to the nearest true surface, every half voxel.
    const sim::Scene scene = sim::loadScene(c.ground_truth + "/ground_truth/scene.yaml");
    double lo = std::numeric_limits<double>::infinity(), sum = 0;
    std::size_t n = 0, inside = 0;
    plan::samplePolyline(r.path, 0.5 * field.voxelSize(), [&](const Vec3& p) {
      const bool solid = scene.insideSolid(p);
      const double d = solid ? -scene.distanceToSurface(p) : scene.distanceToSurface(p);
      lo = std::min(lo, d);
      sum += d;
      ++n;
      inside += solid;
    });
    j["true_clearance_m"] = {{"min", lo}, {"mean", n ? sum / static_cast<double>(n) : 0.0}, {"samples", n}, {"inside_solid", inside},
                             {"at_least_radius", lo >= pc.radius}, {"scene", c.ground_truth + "/ground_truth/scene.yaml"}};
    std::cout << "true clearance (ground truth): min " << lo << " m, mean " << (n ? sum / static_cast<double>(n) : 0.0) << " m"
              << (lo >= pc.radius ? " (>= R)" : " (BELOW R)") << "\n";
  }
  if (!c.csv.empty())
    io::writeFileAtomically(c.csv, [&](std::ostream& o) {
      o << "x,y,z\n" << std::setprecision(10);
      for (const Vec3& p : r.path) o << p.x() << ',' << p.y() << ',' << p.z() << '\n';
    });
  io::writeFileAtomically(c.output, [&](std::ostream& o) { o << j.dump(2) << "\n"; });
  if (!r.success()) {
    std::cerr << "sonarmap: no path: " << r.message << " (" << r.expanded << " voxels expanded); report → " << c.output << "\n";
    return kExitNoPath;
  }
  std::cout << std::setprecision(4) << "path of " << r.length << " m (straight line " << r.straight_line_length << " m), "
            << r.path.size() << " waypoints, clearance min " << r.clearance.min << " m mean " << r.clearance.mean << " m, planned in "
            << r.planning_time_s << " s → " << c.output << "\n";
  return 0;
}

const bool registered = registerCommand(
    "plan", "Shortest collision-free path for a vehicle of radius R (exit 3: no path)", [](CLI::App& sub) -> std::function<int()> {
      auto c = std::make_shared<PlanCommand>();
      sub.add_option("map", c->map, "Map file (map.vdb of `sonarmap map`)")->required();
      sub.add_option("--start", c->start, "Start x,y,z (m, world frame)")->required();
      sub.add_option("--goal", c->goal, "Goal x,y,z (m, world frame)")->required();
      sub.add_option("--radius", c->radius, "Vehicle radius R (m), > 0")->required();
      sub.add_option("--margin", c->planner.margin, "Clearance kept beyond R (m): valid where ESDF >= R + margin")->capture_default_str();
      sub.add_option("-o,--output", c->output, "PATH.json: success, length, straight-line length, clearance, time, waypoints")->required();
      sub.add_option("--csv", c->csv, "Also write the waypoints as CSV (x,y,z)");
      sub.add_option("--ground-truth", c->ground_truth,
                     "Simulated DATASET: also report the path's true clearance to its ground_truth/scene.yaml (every half voxel)");
      sub.add_flag_function("--no-smoothing", [c](std::int64_t) { c->planner.smooth = false; }, "Keep the raw A* voxel path");
      c->esdf.add(sub, true);
      return [c] { return run(*c); };
    });

}  // namespace
}  // namespace sonarmap::cli
