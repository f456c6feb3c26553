// sonarmap.map: the block-hashed log-odds occupancy map (SPEC §2): vectorised queries at many points,
// its voxels as arrays, and its file (save / load / export through sonarmap::io).
#include <algorithm>

#include "bindings.h"
#include "sonarmap/io/map_export.h"
#include "sonarmap/io/map_file.h"
#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::python {
namespace {

using map::Occupancy;
using map::OccupancyMap;
using map::OccupancyVoxel;

// One value per point, computed with the GIL released (the points are a read-only view).
template <class T, class Fn>
py::array_t<T> perPoint(const PointsArray& points, Fn&& fn) {
  const PointView in(points);
  py::array_t<T> out(in.resultShape(0));
  T* o = out.mutable_data();
  py::gil_scoped_release release;
  for (py::ssize_t i = 0; i < in.size(); ++i) o[i] = fn(in[i]);
  return out;
}

// The voxels of a map as arrays, in the deterministic export order (blocks sorted by index, voxels
// in block order, x fastest): the order of `sonarmap export --format csv`.
py::dict voxelArrays(const OccupancyMap& m, bool occupied_only) {
  const auto& layer = m.layer();
  std::vector<const map::Block<OccupancyVoxel>*> blocks;
  for (const auto& [index, block] : layer.blocks()) blocks.push_back(block.get());
  std::sort(blocks.begin(), blocks.end(), [](const auto* a, const auto* b) {
    return std::lexicographical_compare(a->index().data(), a->index().data() + 3, b->index().data(), b->index().data() + 3);
  });
  std::vector<std::int64_t> index;
  std::vector<double> centre;
  std::vector<float> log_odds;
  std::vector<std::uint32_t> observations;
  const int n = layer.blockSize();
  for (const auto* block : blocks) {
    const map::Index3 origin = layer.blockOrigin(block->index());
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          const OccupancyVoxel& v = block->at(x, y, z);
          if (v.observations == 0 || (occupied_only && m.classify(v) != Occupancy::kOccupied)) continue;
          const map::Index3 g(origin.x() + x, origin.y() + y, origin.z() + z);
          const Vec3 c = layer.voxelCentre(g);
          index.insert(index.end(), {g.x(), g.y(), g.z()});
          centre.insert(centre.end(), {c.x(), c.y(), c.z()});
          log_odds.push_back(v.log_odds);
          observations.push_back(v.observations);
        }
  }
  const auto count = static_cast<py::ssize_t>(log_odds.size());
  py::dict d;
  d["index"] = arrayFromVector(std::move(index), {count, 3});
  d["centre"] = arrayFromVector(std::move(centre), {count, 3});
  d["log_odds"] = arrayFromVector(std::move(log_odds), {count});
  d["observations"] = arrayFromVector(std::move(observations), {count});
  return d;
}

py::dict summaryDict(const OccupancyMap& m) {
  const io::MapSummary s = io::summarizeMap(m);
  py::dict d;
  d["blocks"] = s.blocks;
  d["allocated_voxels"] = s.allocated_voxels;
  d["observed"] = s.observed;
  d["occupied"] = s.occupied;
  d["free"] = s.free;
  d["unknown_observed"] = s.unknown_observed;
  d["memory_bytes"] = s.memory_bytes;
  d["observed_box"] = s.observed_box.empty() ? py::object(py::none()) : py::object(py::make_tuple(s.observed_box.min, s.observed_box.max));
  return d;
}

}  // namespace

void bindMap(py::module_& m) {
  py::enum_<Occupancy>(m, "Occupancy", "Classification of a voxel: UNKNOWN (never observed, or between the thresholds), FREE, OCCUPIED.")
      .value("UNKNOWN", Occupancy::kUnknown)
      .value("FREE", Occupancy::kFree)
      .value("OCCUPIED", Occupancy::kOccupied);

  py::class_<map::OccupancyMapConfig>(m, "OccupancyMapConfig", "Grid, clamping limits and occupancy threshold of a map (SPEC §2).")
      .def(py::init<>(), "The documented defaults (`sonarmap config --defaults`).")
      .def_readwrite("voxel_size", &map::OccupancyMapConfig::voxel_size, "m (default 0.1)")
      .def_readwrite("block_size", &map::OccupancyMapConfig::block_size, "voxels per block edge, a power of two (default 16)")
      .def_readwrite("clamp_low", &map::OccupancyMapConfig::clamp_low, "ω_low [A 6.1] (default 0.01 → log-odds −4.595)")
      .def_readwrite("clamp_high", &map::OccupancyMapConfig::clamp_high, "ω_high [A 6.1] (default 0.99 → +4.595)")
      .def_readwrite("occupancy_threshold", &map::OccupancyMapConfig::occupancy_threshold,
                     "τ in occupancy space, scaled by threshold_lambda [A 6.8]: occupied when l ≥ logit(½ + λ(τ − ½))")
      .def_readwrite("threshold_lambda", &map::OccupancyMapConfig::threshold_lambda, "λ of the threshold (default 0.5, the model's)")
      .def("validate", &map::OccupancyMapConfig::validate, "Raises ValueError naming the field.");

  py::class_<OccupancyMap>(m, "OccupancyMap", R"doc(The occupancy map: a Voxblox-style block-hashed layer of log-odds
voxels (float log-odds + uint32 observation count, 8 bytes) with clamping and an occupancy threshold.
A voxel never observed is unknown (probability 0.5). Queries take arrays of points (last axis 3)
and return one value per point, the voxel containing each point (no interpolation).)doc")
      .def(py::init<const map::OccupancyMapConfig&>(), py::arg("config") = map::OccupancyMapConfig(),
           "An empty map; ValueError naming the field of a bad config.")
      .def_property_readonly("config", &OccupancyMap::config, "the OccupancyMapConfig")
      .def_property_readonly("voxel_size", [](const OccupancyMap& o) { return o.layer().voxelSize(); }, "m")
      .def_property_readonly("block_size", [](const OccupancyMap& o) { return o.layer().blockSize(); }, "voxels per block edge")
      .def_property_readonly("block_count", [](const OccupancyMap& o) { return o.layer().blockCount(); }, "allocated blocks")
      .def_property_readonly("clamp_low", &OccupancyMap::clampLow, "lower clamp, log-odds")
      .def_property_readonly("clamp_high", &OccupancyMap::clampHigh, "upper clamp, log-odds")
      .def_property_readonly("occupied_log_odds", &OccupancyMap::occupiedLogOdds, "occupied when l ≥ this; free when l ≤ −this")
      .def("count_observed", &OccupancyMap::countObserved, "voxels with observations > 0")
      .def("count_occupied", &OccupancyMap::countOccupied, "voxels classified OCCUPIED")
      .def("probability",
           [](const OccupancyMap& o, const PointsArray& p) { return perPoint<double>(p, [&](const Vec3& x) { return o.probability(x); }); },
           py::arg("points"), "Occupancy probability at every point (..., 3) → (...); 0.5 where nothing is known.")
      .def("log_odds",
           [](const OccupancyMap& o, const PointsArray& p) {
             return perPoint<float>(p, [&](const Vec3& x) {
               const OccupancyVoxel* v = o.layer().findVoxel(x);
               return v && v->observations > 0 ? v->log_odds : 0.0f;
             });
           },
           py::arg("points"), "Log-odds of the voxel at every point (0 where never observed).")
      .def("observations",
           [](const OccupancyMap& o, const PointsArray& p) {
             return perPoint<std::uint32_t>(p, [&](const Vec3& x) {
               const OccupancyVoxel* v = o.layer().findVoxel(x);
               return v ? v->observations : 0u;
             });
           },
           py::arg("points"), "How many frames updated the voxel at every point (0 = never observed).")
      .def("classify",
           [](const OccupancyMap& o, const PointsArray& p) {
             return perPoint<std::uint8_t>(p, [&](const Vec3& x) { return static_cast<std::uint8_t>(o.classify(x)); });
           },
           py::arg("points"), "Occupancy of every point as uint8 codes: int(Occupancy.UNKNOWN) = 0, FREE = 1, OCCUPIED = 2.")
      .def("probability_at", [](const OccupancyMap& o, double x, double y, double z) { return o.probability(Vec3(x, y, z)); },
           py::arg("x"), py::arg("y"), py::arg("z"), "The probability at one point (the C++ point query).")
      .def("voxel_index",
           [](const OccupancyMap& o, const PointsArray& points) {
             const PointView in(points);
             py::array_t<std::int64_t> out(in.resultShape(3));
             std::int64_t* d = out.mutable_data();
             for (py::ssize_t i = 0; i < in.size(); ++i) {
               const map::Index3 v = o.layer().pointToVoxel(in[i]);
               d[3 * i] = v.x(), d[3 * i + 1] = v.y(), d[3 * i + 2] = v.z();
             }
             return out;
           },
           py::arg("points"), "Global voxel index floor(p / voxel_size) of every point: (..., 3) int64.")
      .def("voxels", [](const OccupancyMap& o) { return voxelArrays(o, false); },
           R"doc(Every observed voxel as arrays: a dict of 'index' (N, 3) int64, 'centre' (N, 3) float64 (m),
'log_odds' (N,) float32 and 'observations' (N,) uint32, in the order of `sonarmap export --format csv`
(blocks sorted by index, voxels in block order, x fastest).)doc")
      .def("occupied_voxels", [](const OccupancyMap& o) { return voxelArrays(o, true); },
           "The voxels classified OCCUPIED, as voxels() returns them.")
      .def("summary", &summaryDict, "Counts and extents (what `sonarmap info` prints) as a dict.")
      .def("checksum", &io::mapChecksum,
           "XXH3-64 over the map parameters, the sorted block indices and every voxel (what save writes and load verifies in a version-2 file).")
      .def("save", [](const OccupancyMap& o, const std::string& path, bool probability_grid) { io::saveMap(o, path, {probability_grid}); },
           py::arg("path"), py::arg("probability_grid") = false,
           "Writes the map file (OpenVDB, format sonarmap-map/2) atomically; RuntimeError naming the file on failure.")
      .def_static("load", [](const std::string& path) { return io::loadMap(path); }, py::arg("path"),
                  "Reads a map file; RuntimeError naming the file when it is missing, not a sonarmap map, or fails its checksum.")
      .def("export", [](const OccupancyMap& o, const std::string& path, const std::string& format) {
             io::exportMap(o, io::exportFormatFromString(format), path);
           },
           py::arg("path"), py::arg("format"), "Exports as `sonarmap export`: format 'csv', 'ply', 'octomap' (.bt/.ot by extension) or 'vdb'.")
      .def("__repr__", [](const OccupancyMap& o) {
        return "OccupancyMap(voxel_size=" + std::to_string(o.layer().voxelSize()) + ", blocks=" + std::to_string(o.layer().blockCount()) + ")";
      });
  m.def("load_map", [](const std::string& path) { return io::loadMap(path); }, py::arg("path"), "OccupancyMap.load(path).");
}

}  // namespace sonarmap::python
