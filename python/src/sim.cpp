// sonarmap.sim: the sonar simulator (ray casting through Embree, docs/simulator.md), its scenes and
// scenarios, and the writer of simulated datasets with ground truth (`sonarmap simulate`).
#include "bindings.h"
#include "sonarmap/sim/example_image.h"
#include "sonarmap/sim/scenario.h"
#include "sonarmap/sim/scene.h"
#include "sonarmap/sim/scene_yaml.h"
#include "sonarmap/sim/sonar_simulator.h"

namespace sonarmap::python {
namespace {

py::dict summaryDict(const sim::SimulationSummary& s) {
  py::dict d;
  d["frames"] = s.frames;
  d["images"] = s.images;
  d["path_length"] = s.path_length;
  d["duration"] = s.duration;
  d["max_drift"] = s.max_drift;
  return d;
}

py::dict simulate(sim::Scenario& scenario, const std::string& directory, int frames, std::optional<std::uint64_t> seed) {
  if (frames < 0) throw py::value_error("frames must be positive");
  sim::SimulationOptions options;
  options.frames = frames;
  options.seed = seed;
  sim::SimulationSummary s;
  {
    py::gil_scoped_release release;
    s = sim::simulateDataset(scenario, directory, options);
  }
  return summaryDict(s);
}

}  // namespace

void bindSim(py::module_& m) {
  py::class_<sim::Scene, eval::GroundTruthGeometry>(m, "Scene", R"doc(A scene with known geometry for the simulator: a sea
floor (plane or height field) and named objects; also a GroundTruthGeometry for the metrics.)doc")
      .def_readonly("world_frame", &sim::Scene::world_frame)
      .def_property_readonly("committed", &sim::Scene::committed)
      .def_property_readonly("triangle_count", &sim::Scene::triangleCount)
      .def("floor_height", py::vectorize([](const sim::Scene* s, double x, double y) { return s->floorHeight(x, y); }),
           py::arg("x"), py::arg("y"), "The floor's true surface height at (x, y) (m); vectorised.");
  m.def("load_scene", &sim::loadScene, py::arg("path"), "Loads and commits a scene file (ground_truth/scene.yaml); errors name the file and line.");

  py::enum_<sim::ElevationPattern>(m, "ElevationPattern", "Beam pattern in elevation: UNIFORM or GAUSSIAN.")
      .value("UNIFORM", sim::ElevationPattern::kUniform)
      .value("GAUSSIAN", sim::ElevationPattern::kGaussian);
  py::class_<sim::SimulatorConfig>(m, "SimulatorConfig", "The image model of the simulator (docs/simulator.md, 'Image model').")
      .def(py::init<>())
      .def_readwrite("rays_azimuth", &sim::SimulatorConfig::rays_azimuth, "rays across each beam's width")
      .def_readwrite("rays_elevation", &sim::SimulatorConfig::rays_elevation, "rays over the aperture; 0 = 4 per degree (≥ 16)")
      .def_readwrite("beam_width_scale", &sim::SimulatorConfig::beam_width_scale)
      .def_readwrite("elevation_pattern", &sim::SimulatorConfig::elevation_pattern)
      .def_readwrite("lambert_exponent", &sim::SimulatorConfig::lambert_exponent)
      .def_readwrite("spreading_exponent", &sim::SimulatorConfig::spreading_exponent)
      .def_readwrite("absorption_db_per_m", &sim::SimulatorConfig::absorption_db_per_m)
      .def_readwrite("side_lobe_fraction", &sim::SimulatorConfig::side_lobe_fraction)
      .def_readwrite("gain_db", &sim::SimulatorConfig::gain_db)
      .def_readwrite("tvg_exponent", &sim::SimulatorConfig::tvg_exponent)
      .def_readwrite("saturation", &sim::SimulatorConfig::saturation, "linear intensity that maps to full scale")
      .def_readwrite("gamma", &sim::SimulatorConfig::gamma, "compression exponent")
      .def_readwrite("speckle", &sim::SimulatorConfig::speckle, "multiplicative Rayleigh speckle")
      .def_readwrite("noise_floor", &sim::SimulatorConfig::noise_floor, "mean additive Rayleigh noise, fraction of full scale")
      .def_readwrite("seed", &sim::SimulatorConfig::seed)
      .def("validate", &sim::SimulatorConfig::validate, "Raises ValueError naming the field.");

  py::class_<sim::SonarSimulator>(m, "SonarSimulator", "Forms sonar images of a committed scene by ray casting (keeps the scene alive).")
      .def(py::init<const sim::Scene&, sim::SimulatorConfig>(), py::arg("scene"), py::arg("config") = sim::SimulatorConfig(),
           py::keep_alive<1, 2>())
      .def("render",
           [](const sim::SonarSimulator& s, const SonarDescription& sonar, const Pose& world_from_sonar, std::uint64_t frame_key) {
             PolarImage image;
             {
               py::gil_scoped_release release;
               image = s.render(sonar, world_from_sonar, frame_key);
             }
             return arrayFromImage(std::move(image));
           },
           py::arg("sonar"), py::arg("world_from_sonar"), py::arg("frame_key") = 0,
           "The quantised image (float32 counts, rows = range bins) of `sonar` at world pose H_IS; deterministic in frame_key.")
      .def("render_intensity",
           [](const sim::SonarSimulator& s, const SonarDescription& sonar, const Pose& world_from_sonar) {
             PolarImage image;
             {
               py::gil_scoped_release release;
               image = s.renderIntensity(sonar, world_from_sonar);
             }
             return arrayFromImage(std::move(image));
           },
           py::arg("sonar"), py::arg("world_from_sonar"), "The noise-free linear intensity per pixel (before leakage, gain, compression).");

  py::class_<sim::Scenario>(m, "Scenario", "A simulation scenario: scene, sonars, trajectory, drift and image model.")
      .def_readonly("name", &sim::Scenario::name)
      .def_readwrite("seed", &sim::Scenario::seed)
      .def_readwrite("frames", &sim::Scenario::frames, "0: from the trajectory's frame rate")
      .def_readwrite("sensors", &sim::Scenario::sensors)
      .def_readwrite("simulator", &sim::Scenario::simulator)
      .def_property_readonly("scene", [](sim::Scenario& s) -> sim::Scene& { return s.scene; }, py::return_value_policy::reference_internal)
      .def("simulate", &simulate, py::arg("directory"), py::arg("frames") = 0, py::arg("seed") = std::nullopt,
           "Writes the dataset with ground truth into `directory` (as `sonarmap simulate`); returns a summary dict.");
  m.def("builtin_scenario_names", &sim::builtinScenarioNames, "The built-in scenarios ('bridge', 'lakebed').");
  m.def("builtin_scenario_yaml", &sim::builtinScenarioYaml, py::arg("name"), "The YAML of a built-in scenario (ValueError if unknown).");
  m.def("load_scenario", &sim::loadScenario, py::arg("name_or_path"), "A built-in scenario name, or a path to a scenario YAML.");
  m.def("simulate_dataset",
        [](const std::string& name_or_path, const std::string& directory, int frames, std::optional<std::uint64_t> seed) {
          sim::Scenario scenario = sim::loadScenario(name_or_path);
          return simulate(scenario, directory, frames, seed);
        },
        py::arg("scenario"), py::arg("directory"), py::arg("frames") = 0, py::arg("seed") = std::nullopt,
        R"doc(What `sonarmap simulate SCENARIO -o DIRECTORY [--frames N] [--seed S]` does: writes dataset.yaml,
poses.csv (with drift), frames.csv, images/ and ground_truth/. Returns a summary dict.)doc");
  m.def("example_image",
        []() {
          sim::ExampleImage ex = sim::makeExampleImage();
          py::array_t<std::uint8_t> img({static_cast<py::ssize_t>(ex.image.rows()), static_cast<py::ssize_t>(ex.image.cols())});
          for (size_t i = 0; i < ex.image.data().size(); ++i) img.mutable_data()[i] = static_cast<std::uint8_t>(ex.image.data()[i]);
          return py::make_tuple(ex.sonar, img, ex.sonar_height);
        },
        "The built-in example (`sonarmap tensor --example`): (sonar, uint8 image, sonar height above the floor in m).");
}

}  // namespace sonarmap::python
