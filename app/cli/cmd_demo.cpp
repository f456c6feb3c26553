// sonarmap demo: the whole chain on a built-in scene (the lakebed by default; the bridge, source B's
// pylons and berm seen by a horizontal and a vertical sonar, with --scenario bridge): simulate → map at the defaults → ESDF → plan from the start of
// the vehicle's track to its end → evaluate against the ground truth → DIR/report.html. Each step is
// the sub-command a user would run, with its own checks.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <sstream>
#include <iostream>

#include "command.h"
#include "run_command.h"
#include "sonarmap/io/esdf_file.h"

namespace sonarmap::cli {
namespace {

struct DemoCommand {
  std::string output = "sonarmap_demo";
  // The lakebed: the bridge at its 0.1 m default voxels is 200 M observed voxels (a 60 m range), and
  // although the defaults no longer mark them occupied (7.5 % are), mapping it takes 2 min and 5.9 GB
  // and `evaluate` on it did not finish in 19 min (docs/report.md). `--scenario bridge` runs it anyway.
  std::string scenario = "lakebed";
  int frames = 30;  // 0 = the scenario's
  bool quiet = false;
};

constexpr int kExitNoPath = 3;        // `sonarmap plan`: no path (documented there); the demo reports it
constexpr double kVehicleRadius = 0.5;  // m, a REMUS-class vehicle (docs/esdf_planning.md)

// "x,y,z" of a point, for the plan command's --start/--goal.
std::string pointText(const Vec3& p) {
  std::ostringstream o;
  o.precision(10);
  o << p.x() << ',' << p.y() << ',' << p.z();
  return o.str();
}

int runStep(std::size_t i, std::size_t n, const std::string& what, const std::vector<std::string>& args, bool quiet) {
  if (!quiet) std::cerr << "[" << i << "/" << n << "] " << what << " …" << std::endl;
  return runCommand(args);
}

int run(const DemoCommand& c) {
  namespace fs = std::filesystem;
  const std::string dataset = c.output + "/dataset", map = c.output + "/map", report = c.output + "/report.html";
  fs::create_directories(c.output);
  const auto t0 = std::chrono::steady_clock::now();
  constexpr std::size_t kSteps = 6;
  std::vector<std::string> simulate = {"simulate", c.scenario, "-o", dataset, "-q"};
  if (c.frames > 0) simulate.insert(simulate.end(), {"--frames", std::to_string(c.frames)});
  if (int code = runStep(1, kSteps, "simulating the " + c.scenario + " scene", simulate, c.quiet)) return code;
  std::vector<std::string> mapping = {"map", dataset, "-o", map};
  if (c.quiet) mapping.push_back("-q");
  if (int code = runStep(2, kSteps, "mapping it with every sonar at the defaults", mapping, c.quiet)) return code;
  const std::vector<Vec3> track = io::readTrackCsv(map + "/track.csv");
  if (track.size() < 2) throw std::runtime_error(map + "/track.csv: fewer than two track points, nothing to plan");
  const std::string start = pointText(track.front()), goal = pointText(track.back());
  double z = 0;
  for (const Vec3& p : track) z += p.z() / static_cast<double>(track.size());
  std::ostringstream slice_z;
  slice_z << z;
  if (int code = runStep(3, kSteps, "building the ESDF (slice at the vehicle's mean depth)",
                         {"esdf", map + "/map.vdb", "-o", map + "/esdf.vdb", "--slice-z", slice_z.str(), "--png", map + "/esdf_slice.png"},
                         c.quiet))
    return code;
  std::ostringstream radius;
  radius << kVehicleRadius;
  const int plan = runStep(4, kSteps, "planning from the start of the track to its end (R = " + radius.str() + " m)",
                           {"plan", map + "/map.vdb", "--start", start, "--goal", goal, "--radius", radius.str(), "-o", map + "/path.json"},
                           c.quiet);
  if (plan != 0 && plan != kExitNoPath) return plan;  // no path is a result the report shows
  if (int code = runStep(5, kSteps, "evaluating the map against the ground truth",
                         {"evaluate", map, "--ground-truth", dataset, "--json", map + "/evaluation.json"}, c.quiet))
    return code;
  if (int code = runStep(6, kSteps, "writing the report", {"report", map, "--dataset", dataset, "-o", report}, c.quiet)) return code;
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "demo finished in " << s << " s → " << report << " (open it in a browser, or `sonarmap view " << c.output
            << "`)\n";
  return 0;
}

const bool registered = registerCommand(
    "demo", "Simulate a built-in scene (lakebed, 30 frames), map it at the defaults, build the ESDF, plan through it, evaluate, write DIR/report.html",
    [](CLI::App& sub) -> std::function<int()> {
      auto c = std::make_shared<DemoCommand>();
      sub.add_option("-o,--output", c->output, "Output folder (dataset/, map/, report.html)");
      sub.add_option("--scenario", c->scenario, "Built-in scenario or scenario YAML (lakebed; bridge: minutes and ~6 GB at 0.1 m, docs/report.md)");
      sub.add_option("--frames", c->frames, "Frames to simulate (0 = the scenario's own count)")->check(CLI::NonNegativeNumber);
      sub.add_flag("-q,--quiet", c->quiet, "Only the final line");
      return [c] { return run(*c); };
    });

}  // namespace
}  // namespace sonarmap::cli
