// sonarmap demo: the whole chain on the built-in bridge scene (source B's pylons and berm, a
// horizontal and a vertical sonar): simulate → map at the defaults → evaluate against the ground
// truth → DIR/report.html. Each step is the sub-command a user would run, with its own checks.
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <iostream>

#include "command.h"
#include "run_command.h"

namespace sonarmap::cli {
namespace {

struct DemoCommand {
  std::string output = "sonarmap_demo";
  std::string scenario = "bridge";
  int frames = 0;  // 0 = the scenario's
  bool quiet = false;
};

int run(const DemoCommand& c) {
  namespace fs = std::filesystem;
  const std::string dataset = c.output + "/dataset", map = c.output + "/map", report = c.output + "/report.html";
  fs::create_directories(c.output);
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::pair<std::string, std::vector<std::string>>> steps;
  std::vector<std::string> simulate = {"simulate", c.scenario, "-o", dataset, "-q"};
  if (c.frames > 0) simulate.insert(simulate.end(), {"--frames", std::to_string(c.frames)});
  steps.push_back({"simulating the " + c.scenario + " scene", simulate});
  std::vector<std::string> mapping = {"map", dataset, "-o", map};
  if (c.quiet) mapping.push_back("-q");
  steps.push_back({"mapping it with every sonar at the defaults", mapping});
  steps.push_back({"evaluating the map against the ground truth",
                   {"evaluate", map, "--ground-truth", dataset, "--json", map + "/evaluation.json"}});
  steps.push_back({"writing the report", {"report", map, "--dataset", dataset, "-o", report}});
  for (std::size_t i = 0; i < steps.size(); ++i) {
    if (!c.quiet) std::cerr << "[" << i + 1 << "/" << steps.size() << "] " << steps[i].first << " …" << std::endl;
    if (const int code = runCommand(steps[i].second); code != 0) return code;
  }
  const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::cout << "demo finished in " << s << " s → " << report << " (open it in a browser, or `sonarmap view " << c.output
            << "`)\n";
  return 0;
}

const bool registered = registerCommand(
    "demo", "Simulate the bridge scene, map it at the defaults, evaluate it and write DIR/report.html",
    [](CLI::App& sub) -> std::function<int()> {
      auto c = std::make_shared<DemoCommand>();
      sub.add_option("-o,--output", c->output, "Output folder (dataset/, map/, report.html)");
      sub.add_option("--scenario", c->scenario, "Built-in scenario or scenario YAML (default bridge)");
      sub.add_option("--frames", c->frames, "Frames to simulate (default: the scenario's)")->check(CLI::NonNegativeNumber);
      sub.add_flag("-q,--quiet", c->quiet, "Only the final line");
      return [c] { return run(*c); };
    });

}  // namespace
}  // namespace sonarmap::cli
