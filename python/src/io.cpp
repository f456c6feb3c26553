// sonarmap.io: the dataset format (SPEC §8), the mapping config, PNG images and sonar files, and the
// `sonarmap map` pipeline (run_mapping, write_mapping_outputs).
#include "bindings.h"
#include "sonarmap/io/config.h"
#include "sonarmap/io/dataset.h"
#include "sonarmap/io/mapping_pipeline.h"
#include "sonarmap/io/png_image.h"
#include "sonarmap/io/sonar_yaml.h"

namespace sonarmap::python {
namespace {

// JSON text → Python objects through the json module (reports are small).
py::object fromJsonText(const std::string& text) { return py::module_::import("json").attr("loads")(text); }

template <class T>
py::array_t<T> pixelsAs(const PolarImage& image) {
  py::array_t<T> out({static_cast<py::ssize_t>(image.rows()), static_cast<py::ssize_t>(image.cols())});
  T* o = out.mutable_data();
  for (size_t i = 0; i < image.data().size(); ++i) o[i] = static_cast<T>(image.data()[i]);
  return out;
}

}  // namespace

void bindIo(py::module_& m) {
  py::class_<io::FrameEntry>(m, "FrameEntry", "One line of frames.csv: time (s, sonar clock), sensor id, image path relative to the dataset.")
      .def_readonly("time", &io::FrameEntry::time)
      .def_readonly("sensor", &io::FrameEntry::sensor)
      .def_readonly("image", &io::FrameEntry::image)
      .def("__repr__", [](const io::FrameEntry& f) { return "FrameEntry(time=" + std::to_string(f.time) + ", sensor='" + f.sensor + "', image='" + f.image + "')"; });

  py::class_<io::Dataset>(m, "Dataset", R"doc(A sonarmap dataset directory, format sonarmap-dataset/1 (SPEC §8): dataset.yaml
(world frame, sensors), poses.csv (the vehicle's H_IR over time), frames.csv and polar PNG images.)doc")
      .def_readonly("directory", &io::Dataset::directory)
      .def_readonly("world_frame", &io::Dataset::world_frame)
      .def_readonly("sensors", &io::Dataset::sensors, "list of SonarDescription (with their mountings H_RS)")
      .def_readonly("poses", &io::Dataset::poses, "PoseRecord of the vehicle in the world")
      .def_readonly("frames", &io::Dataset::frames, "list of FrameEntry, in frames.csv order")
      .def("sensor", &io::Dataset::sensor, py::arg("id"), py::return_value_policy::reference_internal, "ValueError naming the id if unknown.")
      .def("image_path", &io::Dataset::imagePath, py::arg("frame"), "The image file of a FrameEntry.")
      .def("__repr__", [](const io::Dataset& d) {
        return "Dataset('" + d.directory + "', " + std::to_string(d.sensors.size()) + " sensors, " + std::to_string(d.frames.size()) + " frames)";
      });
  m.def("read_dataset", &io::readDataset, py::arg("directory"),
        "Reads and validates dataset.yaml, poses.csv and frames.csv (images are not opened); errors name the file, line and field.");

  py::class_<io::NavigationConfig>(m, "NavigationConfig", "How sonar frame times map to the navigation record.")
      .def(py::init<>())
      .def_readwrite("clock_offset_s", &io::NavigationConfig::clock_offset_s, "t_nav = t_sonar + offset (s)")
      .def_readwrite("max_pose_gap_s", &io::NavigationConfig::max_pose_gap_s, "largest interval between the pose samples around a frame (s, default 1)");

  py::enum_<engine::OverloadPolicy>(m, "OverloadPolicy", "What a full per-sensor queue of the Mapper does with one more frame.")
      .value("DROP_OLDEST", engine::OverloadPolicy::kDropOldest, "drop the oldest waiting frame and count it (online)")
      .value("BLOCK", engine::OverloadPolicy::kBlock, "push_frame waits for room; nothing is dropped (offline)");
  py::class_<engine::MapperConfig>(m, "MapperConfig", "Queues, pose wait and memory bound of the streaming Mapper (the YAML's mapper: section).")
      .def(py::init<>(), "The documented defaults.")
      .def_readwrite("queue_capacity", &engine::MapperConfig::queue_capacity, "frames per sensor that may wait (default 8)")
      .def_readwrite("overload", &engine::MapperConfig::overload, "OverloadPolicy (default DROP_OLDEST)")
      .def_readwrite("max_pose_wait_s", &engine::MapperConfig::max_pose_wait_s,
                     "stream time a frame waits for the pose after it before it is dropped (s, default 2)")
      .def_readwrite("pose_history_s", &engine::MapperConfig::pose_history_s, "poses older than newest − this are forgotten (s; 0 keeps all)")
      .def_readwrite("max_block_distance_from_vehicle_m", &engine::MapperConfig::max_block_distance_from_vehicle_m,
                     "evict blocks farther than this from the vehicle (m; 0 = no bound)")
      .def("validate", &engine::MapperConfig::validate, "Raises ValueError naming the field.");

  py::class_<io::MappingConfig>(m, "MappingConfig", R"doc(The one configuration of a mapping run: preprocessing, sensor
model, integrator, map, navigation and fusion, with optional per-sensor overrides (the YAML of
`sonarmap map -c`; `sonarmap config --defaults` documents every field).)doc")
      .def(py::init<>(), "The documented defaults.")
      .def_readwrite("integrator", &io::MappingConfig::integrator, "TensorIntegratorConfig for every sensor without an override")
      .def_readwrite("map", &io::MappingConfig::map, "OccupancyMapConfig")
      .def_readwrite("navigation", &io::MappingConfig::navigation, "NavigationConfig")
      .def_readwrite("fusion", &io::MappingConfig::fusion, "FusionMode")
      .def_readwrite("mapper", &io::MappingConfig::mapper, "MapperConfig (the streaming Mapper only)")
      .def_readwrite("esdf", &io::MappingConfig::esdf, "EsdfConfig (the ESDF of `sonarmap map --esdf`)")
      .def_readwrite("sensors", &io::MappingConfig::sensors, "per-sensor TensorIntegratorConfig overrides, by sensor id")
      .def("integrator_for", &io::MappingConfig::integratorFor, py::arg("id"), py::return_value_policy::reference_internal,
           "The config of sensor `id`: its override, or the global integrator config.")
      .def("validate", &io::MappingConfig::validate, "Raises ValueError naming the field.")
      .def("to_yaml", &io::mappingConfigToYaml, py::arg("comments") = true, "The YAML text (with one comment per field).")
      .def_static("from_yaml",
                  [](const std::string& text, const std::string& context) { return io::parseMappingConfig(text, context); },
                  py::arg("text"), py::arg("context") = "<string>",
                  "Parses YAML text; errors name `context` and the line (unknown keys, bad values).");
  m.def("load_mapping_config", &io::loadMappingConfig, py::arg("path"), "Loads a mapping config YAML; errors name the file and line.");

  m.def("read_png",
        [](const std::string& path) -> py::array {
          const io::GreyPng png = io::readGreyPng(path);
          if (png.bit_depth > 8) return pixelsAs<std::uint16_t>(png.image);
          return pixelsAs<std::uint8_t>(png.image);
        },
        py::arg("path"), "A grey PNG (8- or 16-bit) as a uint8 or uint16 array (colour is converted to grey); RuntimeError naming the file.");
  m.def("write_png",
        [](const std::string& path, const py::array& image, int bit_depth) { io::writeGreyPng(path, imageFromArray(image), bit_depth); },
        py::arg("path"), py::arg("image"), py::arg("bit_depth") = 8, "Writes a grey PNG atomically (values rounded and clamped to the bit depth).");
  m.def("load_sonar", &io::loadSonarFile, py::arg("path"), "A YAML file holding one sensor entry of the dataset schema.");
  m.def("sonar_to_yaml", &io::sonarToYamlText, py::arg("sonar"), "The sensor entry of the dataset schema, as YAML text.");

  py::class_<io::FrameRecord>(m, "FrameRecord", "One integrated frame of a run: time, sensor, image, read time and stage stats.")
      .def_readonly("time", &io::FrameRecord::time)
      .def_readonly("sensor", &io::FrameRecord::sensor)
      .def_readonly("image", &io::FrameRecord::image)
      .def_readonly("read_s", &io::FrameRecord::read_s);
  py::class_<io::MappingResult>(m, "MappingResult", "The result of run_mapping: the map, the frame records, the total time.")
      .def_readonly("map", &io::MappingResult::map, "OccupancyMap (the shared map, or the fused layers)")
      .def_readonly("frames", &io::MappingResult::frames)
      .def_readonly("total_s", &io::MappingResult::total_s);
  m.def("run_mapping",
        [](const io::Dataset& d, const io::MappingConfig& c) {
          py::gil_scoped_release release;
          return io::runMapping(d, c);
        },
        py::arg("dataset"), py::arg("config") = io::MappingConfig(),
        R"doc(What `sonarmap map` runs: every frame in frames.csv order, at H_IR(t + clock offset) · H_RS, through
the sensor's integrator. A bad frame raises RuntimeError naming frames.csv's line, the time and the image.
The GIL is released meanwhile.)doc");
  m.def("mapping_report", [](const io::MappingResult& r, const io::Dataset& d, const io::MappingConfig& c) { return fromJsonText(io::mappingReportJson(r, d, c)); },
        py::arg("result"), py::arg("dataset"), py::arg("config"), "run.json's content as a dict.");
  m.def("write_mapping_outputs",
        [](const io::MappingResult& r, const io::Dataset& d, const io::MappingConfig& c, const std::string& out, bool voxels_csv) {
          io::writeMappingOutputs(r, d, c, out, {voxels_csv});
        },
        py::arg("result"), py::arg("dataset"), py::arg("config"), py::arg("out_dir"), py::arg("voxels_csv") = io::MappingOutputOptions{}.voxels_csv,
        "Writes OUT/map.vdb, occupied.ply, run.json and, with voxels_csv=True (`sonarmap map --voxels-csv`), "
        "voxels.csv, each atomically.");
}

}  // namespace sonarmap::python
