// sonarmap.esdf and sonarmap.plan: the signed Euclidean distance field over an occupancy map and the
// A* + shortcut planner for a spherical vehicle through it (docs/esdf_planning.md).
#include "bindings.h"
#include "sonarmap/esdf/esdf_map.h"
#include "sonarmap/plan/planner.h"

namespace sonarmap::python {
namespace {

py::dict esdfStats(const esdf::EsdfUpdateStats& s) {
  py::dict d;
  d["blocks_checked"] = s.blocks_checked;
  d["blocks_deferred"] = s.blocks_deferred;
  d["pending_scanned"] = s.pending_scanned;
  d["changed_voxels"] = s.changed_voxels;
  d["raised_voxels"] = s.raised_voxels;
  d["lowered_voxels"] = s.lowered_voxels;
  return d;
}

template <class Fn>
py::array_t<double> perPointDistance(const PointsArray& points, Fn&& fn) {
  const PointView in(points);
  py::array_t<double> out(in.resultShape(0));
  double* o = out.mutable_data();
  py::gil_scoped_release release;
  for (py::ssize_t i = 0; i < in.size(); ++i) o[i] = fn(in[i]);
  return out;
}

py::array_t<double> pathArray(const std::vector<Vec3>& path) {
  std::vector<double> flat;
  for (const Vec3& p : path) flat.insert(flat.end(), {p.x(), p.y(), p.z()});
  return arrayFromVector(std::move(flat), {static_cast<py::ssize_t>(path.size()), 3});
}

}  // namespace

void bindEsdf(py::module_& m) {
  py::class_<esdf::EsdfConfig>(m, "EsdfConfig", "Parameters of the distance field (`sonarmap config --defaults`, section esdf).")
      .def(py::init<>())
      .def_readwrite("max_distance", &esdf::EsdfConfig::max_distance, "m; distances up to this, beyond ±max_distance (default 5)")
      .def_readwrite("max_negative_distance", &esdf::EsdfConfig::max_negative_distance,
                     "m; inside obstacles and unknown space distances only up to this (at most max_distance; beyond "
                     "-max_negative_distance, the sign is exact everywhere; default 0.5)")
      .def_readwrite("unknown_is_occupied", &esdf::EsdfConfig::unknown_is_occupied,
                     "unknown space counts as an obstacle (default True: never plan through water nobody saw)")
      .def_readwrite("track_radius", &esdf::EsdfConfig::track_radius, "m; voxels this close to the vehicle's track are free (default 1)")
      .def_readwrite("local_radius", &esdf::EsdfConfig::local_radius, "m; > 0: update() only near the vehicle (default 0 = everywhere)")
      .def("validate", &esdf::EsdfConfig::validate, "Raises ValueError naming the field.");

  py::class_<esdf::EsdfMap>(m, "EsdfMap", R"doc(A signed Euclidean distance field over an occupancy map, on its block hashing.
Obstacles: occupied voxels, and unknown ones when unknown_is_occupied; free: free voxels and the
vehicle's track. A free voxel holds +(D − ½ voxel), an obstacle −(D − ½ voxel), D the distance
between voxel centres to the nearest voxel of the other class (exact Euclidean, by parent
propagation over 26 neighbours), up to +max_distance and -max_negative_distance (outside the allocated
blocks: the unknown class's extreme). The EsdfMap keeps its OccupancyMap alive.)doc")
      .def(py::init<const map::OccupancyMap&, const esdf::EsdfConfig&>(), py::arg("occupancy"), py::arg("config") = esdf::EsdfConfig(),
           py::keep_alive<1, 2>())
      .def_property_readonly("config", &esdf::EsdfMap::config)
      .def_property_readonly("voxel_size", &esdf::EsdfMap::voxelSize, "m")
      .def_property_readonly("pending_blocks", &esdf::EsdfMap::pendingBlocks, "changed blocks not processed yet")
      .def("add_track_segment", &esdf::EsdfMap::addTrackSegment, py::arg("a"), py::arg("b"),
           "Marks the voxels within track_radius of the segment a–b (world, m) free; the next update or rebuild applies it.")
      .def("rebuild", [](esdf::EsdfMap& e) {
             esdf::EsdfUpdateStats s;
             {
               py::gil_scoped_release release;
               s = e.rebuild();
             }
             return esdfStats(s);
           },
           "Batch: every allocated block from scratch. Returns the update's counts.")
      .def("update",
           [](esdf::EsdfMap& e, const py::array_t<std::int64_t, py::array::c_style | py::array::forcecast>& blocks,
              std::optional<Vec3> vehicle) {
             if (blocks.size() != 0 && (blocks.ndim() != 2 || blocks.shape(1) != 3))
               throw py::value_error("touched_blocks: expected an (N, 3) array of block indices");
             std::vector<map::Index3> list;
             for (py::ssize_t i = 0; i < (blocks.size() ? blocks.shape(0) : 0); ++i)
               list.emplace_back(blocks.at(i, 0), blocks.at(i, 1), blocks.at(i, 2));
             esdf::EsdfUpdateStats s;
             {
               py::gil_scoped_release release;
               s = e.update(list, vehicle);
             }
             return esdfStats(s);
           },
           py::arg("touched_blocks"), py::arg("vehicle") = std::nullopt,
           "Incremental: rechecks the given blocks ((N, 3) indices, e.g. integrate()'s 'touched_blocks') plus the track's "
           "and deferred ones. `vehicle` (m) is needed when local_radius > 0.")
      .def("flush_pending", [](esdf::EsdfMap& e) { return esdfStats(e.flushPending()); }, "Processes every pending block.")
      .def("distance",
           [](const esdf::EsdfMap& e, const PointsArray& p) { return perPointDistance(p, [&](const Vec3& x) { return e.distance(x); }); },
           py::arg("points"), "Signed distance (m) of the voxel containing every point: (..., 3) → (...).")
      .def("interpolated_distance",
           [](const esdf::EsdfMap& e, const PointsArray& p) {
             return perPointDistance(p, [&](const Vec3& x) { return e.interpolatedDistance(x); });
           },
           py::arg("points"), "Trilinear interpolation of the voxel-centre distances at every point.")
      .def("gradient",
           [](const esdf::EsdfMap& e, const PointsArray& points) {
             const PointView in(points);
             py::array_t<double> out(in.resultShape(3));
             double* o = out.mutable_data();
             for (py::ssize_t i = 0; i < in.size(); ++i) {
               const Vec3 g = e.gradient(in[i]);
               o[3 * i] = g.x(), o[3 * i + 1] = g.y(), o[3 * i + 2] = g.z();
             }
             return out;
           },
           py::arg("points"), "Gradient of the interpolated field (central differences over one voxel) at every point.");

  py::class_<plan::PlannerConfig>(m, "PlannerConfig", "The planner's vehicle and search bounds (`sonarmap config --defaults`, section plan).")
      .def(py::init<>())
      .def_readwrite("radius", &plan::PlannerConfig::radius, "m, the vehicle's radius R (default 0.5)")
      .def_readwrite("margin", &plan::PlannerConfig::margin, "m added to R for validity (default 0.2 ≥ a 0.1 m voxel's diagonal)")
      .def_readwrite("max_expansions", &plan::PlannerConfig::max_expansions, "A* gives up after this many expanded voxels")
      .def_readwrite("smooth", &plan::PlannerConfig::smooth, "shortcut smoothing after A*")
      .def("validate", &plan::PlannerConfig::validate, "Raises ValueError naming the field.");
  m.def("check_endpoint", &plan::checkEndpoint, py::arg("esdf"), py::arg("point"), py::arg("config") = plan::PlannerConfig(),
        py::arg("what") = "point", "Why a start or goal cannot be used, or '' when it can.");
  m.def("plan_path",
        [](const esdf::EsdfMap& e, const Vec3& start, const Vec3& goal, const plan::PlannerConfig& config) {
          plan::PlanResult r;
          {
            py::gil_scoped_release release;
            r = plan::planPath(e, start, goal, config);
          }
          py::dict d;
          d["success"] = r.success();
          d["message"] = r.message;
          d["path"] = pathArray(r.path);
          d["length"] = r.length;
          d["straight_line_length"] = r.straight_line_length;
          d["clearance_min"] = r.clearance.min;
          d["clearance_mean"] = r.clearance.mean;
          d["planning_time_s"] = r.planning_time_s;
          d["expanded"] = r.expanded;
          d["raw_waypoints"] = r.raw_waypoints;
          return d;
        },
        py::arg("esdf"), py::arg("start"), py::arg("goal"), py::arg("config") = plan::PlannerConfig(),
        R"doc(Shortest collision-free path for a sphere of radius R: A* over the voxels whose ESDF value is
≥ R + margin (26-connected), then clearance-keeping shortcuts. Returns a dict: success, message,
path (N, 3) from start to goal, length, clearance_min/mean, … ValueError for an unusable start or goal.
The GIL is released meanwhile.)doc");
}

}  // namespace sonarmap::python
