// sonarmap demo: the whole chain on a built-in scene (by default the bridge: source B's pylons and
// berm seen by a horizontal and a vertical sonar; `--scenario lakebed` for source A's): simulate → map
// at the defaults → ESDF → plan from the start of the vehicle's track to its end (the passage under
// the bridge) → evaluate against the ground truth → DIR/report.html. Each step is the sub-command a
// user would run, with its own checks.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <sstream>
#include <iostream>

#include "command.h"
#include "run_command.h"
#include "sonarmap/io/atomic_file.h"
#include "sonarmap/io/esdf_file.h"

namespace sonarmap::cli {
namespace {

struct DemoCommand {
  std::string output = "sonarmap_demo";
  std::string scenario = "bridge";
  int frames = 0;  // 0 = the scenario's own (the bridge: 62 pings of each sonar)
  // Voxel edge of the demo's map; 0 = kBridgeDemoVoxel for the bridge, the mapping default otherwise.
  // Why not the 0.1 m default on the bridge: its 60 m range makes 200 M observed voxels, 5.9 GB and
  // ~2 min to map plus ~12 min to evaluate (docs/report.md); at 0.25 m the whole demo takes about a
  // minute and ~0.5 GB, with the same pylons in view.
  double voxel_size_m = 0;
  bool quiet = false;
};

constexpr double kBridgeDemoVoxel = 0.25;  // m

// The demo's only departure from the mapping defaults, written where the user sees it and can reuse it.
std::string demoMapConfig(double voxel_size_m) {
  std::ostringstream o;
  o.precision(10);
  o << "# Written by `sonarmap demo`: the mapping defaults except the voxel edge\n"
       "# (`sonarmap config --defaults` lists every key).\n"
       "map:\n  voxel_size_m: "
    << voxel_size_m << "\n";
  return o.str();
}

constexpr int kExitNoPath = 3;        // `sonarmap plan`: no path (documented there); the demo reports it
constexpr double kVehicleRadius = 0.5;  // m, a REMUS-class vehicle (docs/esdf_planning.md)

// "x,y,z" of a point, for the plan command's --start/--goal.
std::string pointText(const Vec3& p) {
  std::ostringstream o;
  o.precision(10);
  o << p.x() << ',' << p.y() << ',' << p.z();
  return o.str();
}

// With --quiet the steps' own summaries (each sub-command's stdout) are dropped too, so that only
// the demo's final line is printed; their errors still reach stderr.
int runStep(std::size_t i, std::size_t n, const std::string& what, const std::vector<std::string>& args, bool quiet) {
  if (!quiet) {
    std::cerr << "[" << i << "/" << n << "] " << what << " …" << std::endl;
    return runCommand(args);
  }
  std::ostringstream dropped;
  std::streambuf* const stdout_buffer = std::cout.rdbuf(dropped.rdbuf());
  struct Restore {
    std::streambuf* buffer;
    ~Restore() { std::cout.rdbuf(buffer); }
  } restore{stdout_buffer};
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
  double voxel = c.voxel_size_m;
  if (voxel <= 0 && fs::path(c.scenario).filename() == "bridge") voxel = kBridgeDemoVoxel;
  std::string what = "mapping it with every sonar at the defaults";
  if (voxel > 0) {
    const std::string config = c.output + "/map_config.yaml";
    const std::string text = demoMapConfig(voxel);
    io::writeFileAtomically(config, [&](std::ostream& out) { out << text; });
    mapping.insert(mapping.end(), {"-c", config});
    std::ostringstream v;
    v << voxel;
    what += " (voxels " + v.str() + " m: " + config + ")";
  }
  if (c.quiet) mapping.push_back("-q");
  if (int code = runStep(2, kSteps, what, mapping, c.quiet)) return code;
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
    "demo", "Simulate a built-in scene (the bridge; --scenario lakebed), map it at the defaults, build the ESDF, plan through it, evaluate, write DIR/report.html",
    [](CLI::App& sub) -> std::function<int()> {
      auto c = std::make_shared<DemoCommand>();
      sub.add_option("-o,--output", c->output, "Output folder (dataset/, map/, report.html)");
      sub.add_option("--scenario", c->scenario, "Built-in scenario (bridge, lakebed, harbour) or scenario YAML");
      sub.add_option("--frames", c->frames, "Frames to simulate (0 = the scenario's own count)")->check(CLI::NonNegativeNumber);
      sub.add_option("--voxel", c->voxel_size_m,
                     "Voxel edge of the map, m (0 = 0.25 for the bridge, whose 0.1 m default needs ~6 GB; the default otherwise)")
          ->check(CLI::Range(0.0, 100.0));
      sub.add_flag("-q,--quiet", c->quiet, "Only the final line");
      return [c] { return run(*c); };
    });

}  // namespace
}  // namespace sonarmap::cli
