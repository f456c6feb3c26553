#pragma once
// Simulation scenarios: a scene, sonars, a trajectory, navigation drift and the image model; and
// the writer that turns one into a SPEC §8 dataset with ground truth. Built-in scenarios
// ("lakebed", "bridge") are YAML documents like user scenarios (docs/simulator.md, "Scenario format").
// Text and paths only: the parser (yaml-cpp) stays in scenario.cpp.
#include <cstdint>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "sonarmap/geometry/sonar.h"
#include "sonarmap/sim/scene.h"
#include "sonarmap/sim/sonar_simulator.h"
#include "sonarmap/sim/trajectory.h"

namespace sonarmap::sim {

struct Scenario {
  std::string name;
  std::uint64_t seed = 1;
  int frames = 0;  // 0: from the trajectory's frame rate
  Scene scene;
  std::vector<SonarDescription> sensors;
  TrajectorySpec trajectory;
  DriftConfig drift;
  SimulatorConfig simulator;
  std::map<std::string, SimulatorConfig> sensor_simulator;  // per-sensor overrides (by sensor id)
  std::string source_yaml;  // the scenario document as YAML text (rewritten as ground_truth/scenario.yaml)

  const SimulatorConfig& simulatorFor(const std::string& sensor_id) const;
};

std::vector<std::string> builtinScenarioNames();
// The YAML text of a built-in scenario; throws std::invalid_argument for an unknown name.
std::string builtinScenarioYaml(const std::string& name);

// A scenario document as YAML text; `context` names the source in errors; `base_dir` resolves
// relative scene and mesh files.
Scenario parseScenarioYaml(const std::string& yaml_text, const std::string& context, const std::string& base_dir);
// A built-in name, or a path to a scenario YAML file.
Scenario loadScenario(const std::string& name_or_path);

struct SimulationOptions {
  int frames = 0;                      // > 0 overrides the scenario
  std::optional<std::uint64_t> seed;   // overrides the scenario's seed
  std::function<void(int done, int total)> progress;
};

struct SimulationSummary {
  int frames = 0;
  int images = 0;
  double path_length = 0.0;   // m
  double duration = 0.0;      // s of simulated time
  double max_drift = 0.0;     // m, largest |measured − true| position
};

// Writes the dataset into `directory` (created if needed; existing files of the same names are
// replaced): dataset.yaml, poses.csv (measured poses, with drift), frames.csv,
// images/<sensor>/<frame>.png, ground_truth/{scene.yaml, objects.csv, true_poses.csv, scenario.yaml}.
SimulationSummary simulateDataset(Scenario& scenario, const std::string& directory, const SimulationOptions& options = {});

}  // namespace sonarmap::sim
