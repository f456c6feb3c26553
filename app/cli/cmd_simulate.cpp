// sonarmap simulate: a simulated dataset (SPEC §8) with ground truth, from a built-in scenario
// (bridge, harbour, lakebed) or a scenario YAML file (docs/simulator.md).
#include <chrono>
#include <iostream>
#include <memory>
#include <optional>

#include "command.h"
#include "progress.h"
#include "sonarmap/sim/scenario.h"

namespace sonarmap::cli {
namespace {

struct SimulateCommand {
  std::string scenario, output;
  int frames = 0;
  std::optional<long long> seed;
  bool print = false, quiet = false;
};

int run(SimulateCommand& c) {
  if (c.print) {
    std::cout << sim::builtinScenarioYaml(c.scenario);
    return 0;
  }
  if (c.output.empty()) throw std::invalid_argument("give the dataset directory with -o");
  if (c.frames < 0) throw std::invalid_argument("--frames must be positive");
  if (c.seed && (*c.seed < 0 || *c.seed > 2147483647)) throw std::invalid_argument("--seed must be in [0, 2147483647]");
  const auto t0 = std::chrono::steady_clock::now();
  sim::Scenario scenario = sim::loadScenario(c.scenario);
  sim::SimulationOptions options;
  options.frames = c.frames;
  if (c.seed) options.seed = static_cast<std::uint64_t>(*c.seed);
  ProgressBar bar("simulate", "images", effectiveVerbosity(c.quiet));
  if (bar.drawing())
    options.progress = [&bar](int done, int total) { bar.update(static_cast<std::size_t>(done), static_cast<std::size_t>(total)); };
  const sim::SimulationSummary s = sim::simulateDataset(scenario, c.output, options);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << "simulated '" << scenario.name << "': " << s.frames << " frames, " << s.images << " images, path "
            << s.path_length << " m over " << s.duration << " s, max navigation drift " << s.max_drift << " m, in "
            << seconds << " s → " << c.output << "\n";
  return 0;
}

const bool registered = registerCommand(
    "simulate", "Simulate a sonar dataset with ground truth (built-in scenario bridge/harbour/lakebed, or a scenario YAML)",
    [](CLI::App& sub) -> std::function<int()> {
      auto c = std::make_shared<SimulateCommand>();
      sub.add_option("scenario", c->scenario, "Built-in scenario name (bridge, harbour, lakebed) or scenario YAML file")->required();
      sub.add_option("-o,--output", c->output, "Dataset directory to write");
      sub.add_option("--frames", c->frames, "Number of frames, spread evenly over the whole trajectory (default: the scenario's)");
      sub.add_option("--seed", c->seed, "Random seed (default: the scenario's)");
      sub.add_flag("--print-scenario", c->print, "Print the built-in scenario's YAML (a starting point for your own) and exit");
      sub.add_flag("-q,--quiet", c->quiet, "No progress output");
      return [c] { return run(*c); };
    });

}  // namespace
}  // namespace sonarmap::cli
