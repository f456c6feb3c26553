// sonarmap.eval: map-quality metrics of an occupancy map against a ground truth (docs/evaluation.md):
// precision / recall / F1, artefacts, pylon localisation, vertical extent, PR curve, open water.
#include <optional>

#include "bindings.h"
#include "sonarmap/eval/analytic_ground_truth.h"
#include "sonarmap/eval/metrics.h"
#include "sonarmap/eval/report.h"

namespace sonarmap::python {
namespace {

AlignedBox boxFrom(const Vec3& a, const Vec3& b) {
  AlignedBox box;
  box.extend(a);
  box.extend(b);
  return box;
}

template <class Fn>
py::array_t<double> perPointD(const PointsArray& points, Fn&& fn) {
  const PointView in(points);
  py::array_t<double> out(in.resultShape(0));
  double* o = out.mutable_data();
  for (py::ssize_t i = 0; i < in.size(); ++i) o[i] = fn(in[i]);
  return out;
}

}  // namespace

void bindEval(py::module_& m) {
  py::class_<eval::GroundTruthObject>(m, "GroundTruthObject", "A named object of the ground truth: reference point, bounds, vertical_axis (pylons).")
      .def_readonly("name", &eval::GroundTruthObject::name)
      .def_readonly("reference", &eval::GroundTruthObject::reference)
      .def_property_readonly("bounds", [](const eval::GroundTruthObject& o) { return py::make_tuple(o.bounds.min, o.bounds.max); })
      .def_readonly("vertical_axis", &eval::GroundTruthObject::vertical_axis);

  py::class_<eval::GroundTruthGeometry>(m, "GroundTruthGeometry", R"doc(The ground truth the metrics compare a map
against: distances to surfaces, inside tests, surface samples and named objects (world metres).
Implemented by the simulator's Scene and by AnalyticGroundTruth.)doc")
      .def("distance_to_surface",
           [](const eval::GroundTruthGeometry& g, const PointsArray& p) { return perPointD(p, [&](const Vec3& x) { return g.distanceToSurface(x); }); },
           py::arg("points"), "Unsigned distance (m) from every point to the nearest surface.")
      .def("inside_solid",
           [](const eval::GroundTruthGeometry& g, const PointsArray& points) {
             const PointView in(points);
             py::array_t<bool> out(in.resultShape(0));
             bool* o = out.mutable_data();
             for (py::ssize_t i = 0; i < in.size(); ++i) o[i] = g.insideSolid(in[i]);
             return out;
           },
           py::arg("points"), "Whether every point is inside a closed solid (or below a height-field floor).")
      .def("sample_surfaces",
           [](const eval::GroundTruthGeometry& g, double spacing, const Vec3& lo, const Vec3& hi) {
             std::vector<Vec3> s = g.sampleSurfaces(spacing, boxFrom(lo, hi));
             std::vector<double> flat;
             flat.reserve(3 * s.size());
             for (const Vec3& p : s) flat.insert(flat.end(), {p.x(), p.y(), p.z()});
             return arrayFromVector(std::move(flat), {static_cast<py::ssize_t>(s.size()), 3});
           },
           py::arg("spacing"), py::arg("region_min"), py::arg("region_max"), "Surface points about `spacing` apart inside the box, (N, 3).")
      .def("objects", &eval::GroundTruthGeometry::objects, "The named objects.");

  py::class_<eval::AnalyticGroundTruth, eval::GroundTruthGeometry>(m, "AnalyticGroundTruth", R"doc(An analytic ground truth of
planes (optionally solid below), solid boxes and solid vertical cylinders, with exact distances.)doc")
      .def(py::init<>())
      .def("add_plane", &eval::AnalyticGroundTruth::addPlane, py::arg("point"), py::arg("normal"), py::arg("solid_below") = true,
           py::return_value_policy::reference_internal, "Infinite plane through `point`; solid_below makes the far side of the normal solid.")
      .def("add_box", [](eval::AnalyticGroundTruth& g, const Vec3& lo, const Vec3& hi, const std::string& name) -> eval::AnalyticGroundTruth& {
             return g.addBox(boxFrom(lo, hi), name);
           },
           py::arg("min"), py::arg("max"), py::arg("name") = "", py::return_value_policy::reference_internal,
           "Solid box; a non-empty name makes it an object.")
      .def("add_vertical_cylinder", &eval::AnalyticGroundTruth::addVerticalCylinder, py::arg("x"), py::arg("y"), py::arg("radius"),
           py::arg("z_min"), py::arg("z_max"), py::arg("name") = "", py::return_value_policy::reference_internal,
           "Solid vertical cylinder (a pylon); a non-empty name makes it a vertical_axis object.");

  py::class_<eval::FrameView>(m, "FrameView", "One frame that went into the map: its sonar and where it was (H_IS = H_IR · H_RS).")
      .def(py::init([](const SonarDescription& s, const Pose& p) { return eval::FrameView{s, p}; }), py::arg("sonar"), py::arg("world_from_sonar"))
      .def_readwrite("sonar", &eval::FrameView::sonar)
      .def_readwrite("world_from_sonar", &eval::FrameView::world_from_sonar);

  py::class_<eval::MetricsConfig>(m, "MetricsConfig", "Parameters of the metrics (docs/evaluation.md); the defaults are `sonarmap evaluate`'s.")
      .def(py::init<>())
      .def_readwrite("probability_threshold", &eval::MetricsConfig::probability_threshold,
                     "P in (0.5, 1); None: the map's own classify() threshold")
      .def_readwrite("surface_sample_fraction", &eval::MetricsConfig::surface_sample_fraction, "surface sample spacing / voxel edge (≤ 0.5)")
      .def_readwrite("surface_band", &eval::MetricsConfig::surface_band, "m; occupied voxels this close to a surface are 'surface' (default 0.3)")
      .def_readwrite("near_band", &eval::MetricsConfig::near_band, "m; beyond it: 'phantom' outside solids, 'buried' inside (default 1)")
      .def_readwrite("line_of_sight", &eval::MetricsConfig::line_of_sight, "recall counts only surface some frame had in line of sight")
      .def_readwrite("occlusion_tolerance_voxels", &eval::MetricsConfig::occlusion_tolerance_voxels)
      .def_readwrite("match_radius", &eval::MetricsConfig::match_radius, "m; a segment belongs to the nearest true object within this")
      .def_readwrite("structure_extent", &eval::MetricsConfig::structure_extent, "m; wider objects are structures (no position error)")
      .def_readwrite("sweep_thresholds", &eval::MetricsConfig::sweep_thresholds, "probability thresholds of the PR sweep")
      .def("add_open_water", [](eval::MetricsConfig& c, const std::string& name, const Vec3& lo, const Vec3& hi) {
             c.open_water.push_back({name, boxFrom(lo, hi)});
           },
           py::arg("name"), py::arg("min"), py::arg("max"), "A box known to be free water (false-occupancy metric).")
      .def("set_region", [](eval::MetricsConfig& c, const Vec3& lo, const Vec3& hi) { c.region = boxFrom(lo, hi); },
           py::arg("min"), py::arg("max"), "Evaluate only inside this box.")
      .def("validate", &eval::MetricsConfig::validate, "Raises ValueError naming the field.");

  m.def("evaluate_map",
        [](const map::OccupancyMap& map, const eval::GroundTruthGeometry& truth, const std::vector<eval::FrameView>& frames,
           const eval::MetricsConfig& config) {
          eval::EvaluationResult r;
          {
            py::gil_scoped_release release;
            r = eval::evaluateMap(map, truth, frames, config);
          }
          return py::module_::import("json").attr("loads")(eval::toJsonText(r, -1));
        },
        py::arg("map"), py::arg("truth"), py::arg("frames"), py::arg("config") = eval::MetricsConfig(),
        R"doc(Every metric of `sonarmap evaluate --json` as a dict (undefined values are None). `frames` are the
frames integrated into the map (recall counts only surfaces some frame saw; with none, recall is None).)doc");
  m.def("format_report",
        [](const map::OccupancyMap& map, const eval::GroundTruthGeometry& truth, const std::vector<eval::FrameView>& frames,
           const eval::MetricsConfig& config) { return eval::formatReport(eval::evaluateMap(map, truth, frames, config)); },
        py::arg("map"), py::arg("truth"), py::arg("frames"), py::arg("config") = eval::MetricsConfig(),
        "The readable report `sonarmap evaluate` prints.");
  m.def("truly_occupied",
        [](const eval::GroundTruthGeometry& truth, const PointsArray& centres, double voxel_size) {
          const PointView in(centres);
          py::array_t<bool> out(in.resultShape(0));
          bool* o = out.mutable_data();
          for (py::ssize_t i = 0; i < in.size(); ++i) o[i] = eval::trulyOccupied(truth, in[i], voxel_size);
          return out;
        },
        py::arg("truth"), py::arg("centres"), py::arg("voxel_size"),
        "Whether a voxel of this edge at every centre is truly occupied (a surface within half its diagonal, or inside a solid).");
}

}  // namespace sonarmap::python
