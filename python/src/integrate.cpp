// sonarmap.integrate: the voxel update of source A (Algorithm 1): one raw image at a pose into a map,
// and several sonars on one vehicle (shared map or per-sensor layers fused by the opinion pool).
// The GIL is released while a frame is integrated (the image is converted first, with it held).
#include "bindings.h"
#include "sonarmap/integrate/multi_sensor.h"
#include "sonarmap/integrate/tensor_integrator.h"

namespace sonarmap::python {

using integrate::FrameStats;
using integrate::TensorIntegratorConfig;

py::dict frameStatsDict(const FrameStats& s) {
  py::dict d;
  d["preprocess_s"] = s.preprocess_s;
  d["tensor_s"] = s.tensor_s;
  d["allocate_s"] = s.allocate_s;
  d["update_s"] = s.update_s;
  d["returns"] = s.returns;
  d["blocks_touched"] = s.blocks_touched;
  d["voxels_updated"] = s.voxels_updated;
  std::vector<std::int64_t> blocks;
  for (const auto& b : s.touched_blocks) blocks.insert(blocks.end(), {b.x(), b.y(), b.z()});
  const auto n = static_cast<py::ssize_t>(s.touched_blocks.size());
  d["touched_blocks"] = arrayFromVector(std::move(blocks), {n, 3});  // for EsdfMap.update
  return d;
}

void bindIntegrate(py::module_& m) {
  py::enum_<integrate::FreeSpaceMode>(m, "FreeSpaceMode", R"doc(Which voxels of the field of view get the free-space
compensation −ΔP: NONE, WHOLE_FOV (A §6.4), or UP_TO_LAST_RETURN (default: only in front of each
beam's last return, so occluded space stays unknown).)doc")
      .value("NONE", integrate::FreeSpaceMode::kNone)
      .value("WHOLE_FOV", integrate::FreeSpaceMode::kWholeFieldOfView)
      .value("UP_TO_LAST_RETURN", integrate::FreeSpaceMode::kUpToLastReturn);

  py::class_<integrate::ElevationAttributionConfig>(m, "ElevationAttributionConfig",
                                                    "Share each return's evidence along its elevation arc by the map's belief (on by default).")
      .def(py::init<>())
      .def_readwrite("enabled", &integrate::ElevationAttributionConfig::enabled)
      .def_readwrite("exponent", &integrate::ElevationAttributionConfig::exponent, "γ: how sharply the belief shares the evidence out")
      .def_readwrite("max_weight", &integrate::ElevationAttributionConfig::max_weight, "w_max, multiple of A's evidence a voxel may get")
      .def_readwrite("detection_probability", &integrate::ElevationAttributionConfig::detection_probability,
                     "P_d of explaining away (0 = off): voxels whose arc-mates are believed occupied get less")
      .def("validate", &integrate::ElevationAttributionConfig::validate);

  py::class_<TensorIntegratorConfig>(m, "TensorIntegratorConfig", "Sensor model, preprocessing and free-space settings of one sonar.")
      .def(py::init<>(), "The documented defaults (`sonarmap config --defaults`).")
      .def_readwrite("model", &TensorIntegratorConfig::model, "SensorModelConfig")
      .def_readwrite("preprocess", &TensorIntegratorConfig::preprocess, "PreprocessConfig, applied to the raw image first")
      .def_readwrite("free_space", &TensorIntegratorConfig::free_space, "FreeSpaceMode (default UP_TO_LAST_RETURN)")
      .def_readwrite("free_space_log_odds", &TensorIntegratorConfig::free_space_log_odds, "ΔP per frame [A 6.4] (default 0.3)")
      .def_readwrite("max_free_log_odds_per_frame", &TensorIntegratorConfig::max_free_log_odds_per_frame,
                     "largest loss of an occupied voxel in one frame (0 = no limit)")
      .def_readwrite("elevation_attribution", &TensorIntegratorConfig::elevation_attribution, "ElevationAttributionConfig")
      .def("validate", &TensorIntegratorConfig::validate, "Raises ValueError naming the field.");

  py::class_<integrate::TensorIntegrator>(m, "TensorIntegrator", R"doc(Integrates raw sonar images into a map (source A,
Algorithm 1): preprocess, build the probability tensor, add its trilinearly interpolated log-odds
to every voxel whose centre lies in the field of view, minus ΔP, clamped by the map. Parallel over
blocks (TBB); the result does not depend on the number of threads.)doc")
      .def(py::init<const TensorIntegratorConfig&>(), py::arg("config") = TensorIntegratorConfig())
      .def_property_readonly("config", &integrate::TensorIntegrator::config)
      .def("integrate",
           [](const integrate::TensorIntegrator& t, map::OccupancyMap& map, const SonarDescription& sonar, const Pose& world_from_sonar,
              const py::array& raw_image) {
             const PolarImage image = imageFromArray(raw_image);
             FrameStats stats;
             {
               py::gil_scoped_release release;
               stats = t.integrate(map, sonar, world_from_sonar, image);
             }
             return frameStatsDict(stats);
           },
           py::arg("map"), py::arg("sonar"), py::arg("world_from_sonar"), py::arg("raw_image"),
           R"doc(Integrates one RAW image (before preprocessing; uint8/uint16 array, rows = range bins,
columns = beams; it must match `sonar`, else ValueError) taken at world pose H_IS. Returns the
frame's stage times and counts as a dict. The GIL is released meanwhile.)doc");
  m.def("integrate_reference",
        [](const TensorIntegratorConfig& c, map::OccupancyMap& map, const SonarDescription& sonar, const Pose& pose, const py::array& raw) {
          const PolarImage image = imageFromArray(raw);
          py::gil_scoped_release release;
          return integrate::integrateReference(c, map, sonar, pose, image).voxels_updated;
        },
        py::arg("config"), py::arg("map"), py::arg("sonar"), py::arg("world_from_sonar"), py::arg("raw_image"),
        "The straightforward single-threaded reference of TensorIntegrator.integrate (for checks); returns the voxels updated.");

  py::enum_<integrate::FusionMode>(m, "FusionMode", "SHARED_MAP: one map for every sensor; PER_SENSOR_LAYERS: one per sensor, fused by the opinion pool.")
      .value("SHARED_MAP", integrate::FusionMode::kSharedMap)
      .value("PER_SENSOR_LAYERS", integrate::FusionMode::kPerSensorLayers);
  py::class_<integrate::SensorSetup>(m, "SensorSetup", "One sonar of the vehicle (with its mounting) and its integrator config.")
      .def(py::init([](const SonarDescription& s, const TensorIntegratorConfig& c) { return integrate::SensorSetup{s, c, {}}; }),
           py::arg("sonar"), py::arg("integrator") = TensorIntegratorConfig())
      .def_readwrite("sonar", &integrate::SensorSetup::sonar)
      .def_readwrite("integrator", &integrate::SensorSetup::integrator);
  py::class_<integrate::MultiSensorConfig>(m, "MultiSensorConfig", "Fusion mode and the map (grid) of every layer.")
      .def(py::init<>())
      .def_readwrite("fusion", &integrate::MultiSensorConfig::fusion)
      .def_readwrite("map", &integrate::MultiSensorConfig::map);
  py::class_<integrate::MultiSensorIntegrator>(m, "MultiSensorIntegrator", R"doc(Several sonars on one vehicle: a frame of
sensor s taken at vehicle pose H_IR is integrated at H_IR · H_RS (the sensor's mounting), into one
shared map or into the sensor's layer. This is what `sonarmap map` runs frame by frame.)doc")
      .def(py::init<const integrate::MultiSensorConfig&, std::vector<integrate::SensorSetup>>(), py::arg("config"), py::arg("sensors"))
      .def_property_readonly("sensor_count", &integrate::MultiSensorIntegrator::sensorCount)
      .def("sensor", &integrate::MultiSensorIntegrator::sensor, py::arg("index"), py::return_value_policy::reference_internal)
      .def("sensor_index", &integrate::MultiSensorIntegrator::sensorIndex, py::arg("id"), "ValueError for an unknown id.")
      .def("integrate",
           [](integrate::MultiSensorIntegrator& t, size_t index, const Pose& world_from_robot, const py::array& raw_image) {
             const PolarImage image = imageFromArray(raw_image);
             FrameStats stats;
             {
               py::gil_scoped_release release;
               stats = t.integrate(index, world_from_robot, image);
             }
             return frameStatsDict(stats);
           },
           py::arg("sensor"), py::arg("world_from_robot"), py::arg("raw_image"),
           "One raw image of sensor index `sensor` taken at vehicle pose H_IR (GIL released). Returns the frame's stats.")
      .def("shared_map", &integrate::MultiSensorIntegrator::sharedMap, py::return_value_policy::reference_internal,
           "SHARED_MAP: the map (a reference into the integrator). Otherwise RuntimeError.")
      .def("layer", &integrate::MultiSensorIntegrator::layer, py::arg("index"), py::return_value_policy::reference_internal,
           "PER_SENSOR_LAYERS: sensor `index`'s layer. Otherwise RuntimeError.")
      .def("fused_map", &integrate::MultiSensorIntegrator::fusedMap, "The map to export: a copy of the shared map, or the fused layers.")
      .def("fused_probability",
           [](const integrate::MultiSensorIntegrator& t, const PointsArray& points) {
             const PointView in(points);
             py::array_t<double> out(in.resultShape(0));
             double* o = out.mutable_data();
             py::gil_scoped_release release;
             for (py::ssize_t i = 0; i < in.size(); ++i) o[i] = t.fusedProbability(in[i]);
             return out;
           },
           py::arg("points"), "Fused occupancy probability at every point (0.5 where nothing is known).");
}

}  // namespace sonarmap::python
