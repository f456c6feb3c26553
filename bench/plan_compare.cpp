// sonarmap_plan_compare: the grid planner (plan::planPath, A* + shortcuts) against OMPL's
// sampling-based planners (RRT-Connect, RRT*, Informed RRT*, BIT*) on the same ESDF, start, goal,
// radius and validity rule, so that the choice of planner rests on a measurement
// (docs/esdf_planning.md). Built where OMPL is found (sonarmap::plan_ompl).
//
//   sonarmap_plan_compare MAP --start x,y,z --goal x,y,z --radius R [--margin M]
//                         [--time-limits 0.5,2] [--runs 5] [--json OUT.json]
//
// Prints one markdown row per planner and time budget: solved runs, median and worst path length,
// median minimum clearance, median wall time. Every path is re-checked against the validity rule.
#include <CLI/CLI.hpp>
#include <algorithm>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <iostream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "sonarmap/io/esdf_file.h"
#include "sonarmap/io/map_file.h"
#include "sonarmap/plan/ompl/ompl_planner.h"

namespace {

using namespace sonarmap;

Vec3 parsePoint(const std::string& text, const std::string& option) {
  std::istringstream in(text);
  Vec3 p;
  char c1 = 0, c2 = 0;
  if (!(in >> p.x() >> c1 >> p.y() >> c2 >> p.z()) || c1 != ',' || c2 != ',' || !p.allFinite())
    throw std::invalid_argument(option + " '" + text + "': expected x,y,z in metres");
  return p;
}

double median(std::vector<double> v) {
  if (v.empty()) return std::nan("");
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

// Every segment valid at every half voxel: the rule both planners promise.
bool pathValid(const esdf::EsdfMap& field, const plan::PlanResult& r, double required) {
  for (size_t i = 1; i < r.path.size(); ++i)
    if (!plan::isValidSegment(field, r.path[i - 1], r.path[i], required)) return false;
  return !r.path.empty();
}

struct Row {
  Row(std::string name, double budget, int n) : planner(std::move(name)), budget_s(budget), runs(n) {}
  std::string planner;
  double budget_s = 0;
  int runs = 0, solved = 0, invalid = 0;
  std::vector<double> length, clearance, time;
};

void print(const Row& r, double straight) {
  std::cout << "| " << r.planner << " | " << (r.budget_s > 0 ? std::to_string(r.budget_s).substr(0, 4) + " s" : "–") << " | " << r.solved
            << "/" << r.runs << " | ";
  if (r.solved) {
    std::cout << std::fixed << std::setprecision(2) << median(r.length) << " (" << *std::max_element(r.length.begin(), r.length.end())
              << ") | " << std::setprecision(1) << 100.0 * (median(r.length) / straight - 1.0) << " % | " << std::setprecision(2)
              << median(r.clearance) << " | " << std::setprecision(3) << median(r.time) << " |";
  } else {
    std::cout << "– | – | – | " << std::setprecision(3) << median(r.time) << " |";
  }
  if (r.invalid) std::cout << " **" << r.invalid << " invalid paths**";
  std::cout << std::defaultfloat << "\n";
}

nlohmann::json toJson(const Row& r) {
  return {{"planner", r.planner}, {"time_limit_s", r.budget_s}, {"runs", r.runs}, {"solved", r.solved}, {"invalid_paths", r.invalid},
          {"length_m", r.length}, {"min_clearance_m", r.clearance}, {"time_s", r.time}};
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"Compare the grid planner with OMPL's planners on one map (docs/esdf_planning.md)"};
  std::string map_path, start_text, goal_text, json_path, limits_text = "0.5,2";
  plan::PlannerConfig pc;
  int runs = 5;
  app.add_option("map", map_path, "map.vdb (its track.csv beside it is used, as by `sonarmap plan`)")->required();
  app.add_option("--start", start_text, "x,y,z")->required();
  app.add_option("--goal", goal_text, "x,y,z")->required();
  app.add_option("--radius", pc.radius, "vehicle radius R (m)")->required();
  app.add_option("--margin", pc.margin, "clearance beyond R (m)")->capture_default_str();
  app.add_option("--time-limits", limits_text, "OMPL time budgets (s), comma-separated")->capture_default_str();
  app.add_option("--runs", runs, "OMPL runs per planner and budget")->capture_default_str();
  app.add_option("--json", json_path, "also write every run's figures as JSON");
  CLI11_PARSE(app, argc, argv);
  try {
    const Vec3 start = parsePoint(start_text, "--start"), goal = parsePoint(goal_text, "--goal");
    std::vector<double> limits;
    std::stringstream ls(limits_text);
    for (std::string item; std::getline(ls, item, ',');) limits.push_back(std::stod(item));
    const map::OccupancyMap m = io::loadMap(map_path);
    esdf::EsdfMap field(m);
    const auto track_path = std::filesystem::path(map_path).parent_path() / "track.csv";
    if (std::filesystem::is_regular_file(track_path)) {
      const std::vector<Vec3> track = io::readTrackCsv(track_path.string());
      for (size_t i = 1; i < track.size(); ++i) field.addTrackSegment(track[i - 1], track[i]);
    }
    field.rebuild();
    plan::setOmplSeed(1);  // once per process: the runs differ, the whole table is repeatable up to timing
    const double required = pc.radius + pc.margin, straight = (goal - start).norm();
    std::cout << "straight line " << straight << " m, R + margin = " << required << " m, voxel " << field.voxelSize() << " m\n\n"
              << "| planner | budget | solved | length m: median (worst) | above straight line | min clearance m | time s |\n"
              << "|---|---|---|---|---|---|---|\n";
    std::vector<Row> rows;
    Row grid("A* + shortcuts (grid)", 0, 3);
    for (int i = 0; i < grid.runs; ++i) {
      const plan::PlanResult r = plan::planPath(field, start, goal, pc);
      grid.time.push_back(r.planning_time_s);
      if (!r.success()) continue;
      ++grid.solved;
      grid.invalid += !pathValid(field, r, required);
      grid.length.push_back(r.length);
      grid.clearance.push_back(r.clearance.min);
    }
    print(grid, straight);
    rows.push_back(grid);
    for (plan::OmplAlgorithm a : {plan::OmplAlgorithm::kRrtConnect, plan::OmplAlgorithm::kRrtStar, plan::OmplAlgorithm::kInformedRrtStar,
                                  plan::OmplAlgorithm::kBitStar}) {
      for (double limit : limits) {
        Row row("OMPL " + plan::toString(a), limit, runs);
        for (int run = 0; run < runs; ++run) {
          plan::OmplPlannerConfig oc;
          oc.algorithm = a;
          oc.time_limit_s = limit;
          const plan::PlanResult r = plan::planPathOmpl(field, start, goal, pc, oc);
          row.time.push_back(r.planning_time_s);
          if (!r.success()) continue;
          ++row.solved;
          row.invalid += !pathValid(field, r, required);
          row.length.push_back(r.length);
          row.clearance.push_back(r.clearance.min);
        }
        print(row, straight);
        rows.push_back(row);
      }
    }
    if (!json_path.empty()) {
      nlohmann::json j = {{"map", map_path}, {"start", {start.x(), start.y(), start.z()}}, {"goal", {goal.x(), goal.y(), goal.z()}},
                          {"radius_m", pc.radius}, {"margin_m", pc.margin}, {"straight_line_m", straight}, {"rows", nlohmann::json::array()}};
      for (const Row& r : rows) j["rows"].push_back(toJson(r));
      std::ofstream(json_path) << j.dump(2) << "\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "sonarmap_plan_compare: error: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
