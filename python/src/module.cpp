// The `sonarmap` Python module: build occupancy maps from forward-looking sonar images in NumPy.
// Every binding file covers one library module; errors keep the library's messages (the text the
// CLI prints after "sonarmap: error:"): std::invalid_argument → ValueError, std::runtime_error →
// RuntimeError, std::out_of_range → IndexError, PoseLookupError → sonarmap.PoseLookupError.
#include "bindings.h"
#include "sonarmap/geometry/pose_record.h"
#include "sonarmap/io/mapping_pipeline.h"

PYBIND11_MODULE(sonarmap, m) {
  namespace py = pybind11;
  using namespace sonarmap::python;
  m.doc() = R"doc(sonarmap: probabilistic 3-D occupancy maps from forward-looking imaging sonar.

Python bindings of the sonarmap C++ library (the same code as the `sonarmap` command line):

* geometry: Pose, PoseRecord, SonarDescription (bearing table, field of view, projection of points
  to range / azimuth / elevation);
* image: preprocessing (flooring, pooling) of NumPy images;
* model: SensorModelConfig, ProbabilityTensor (a NumPy view with its axes);
* map: OccupancyMap (vectorised queries, voxel arrays, save / load / export);
* integrate: TensorIntegrator, MultiSensorIntegrator (the GIL is released while integrating);
* io: datasets, mapping configs, PNG images, run_mapping (the `sonarmap map` pipeline);
* sim, eval: the simulator and the map-quality metrics;
* esdf, plan: EsdfMap (signed distance field) and plan_path (A* + shortcuts);
* engine: Mapper, the streaming occupancy server (timestamped poses and frames in, queries while
  it integrates on background threads).

Conventions: lengths in metres, angles in radians; polar images have rows = range bins (row 0
nearest) and columns = beams (column 0 = most negative azimuth); points are arrays whose last axis
is (x, y, z). Errors raise ValueError (bad input), RuntimeError (files, formats) or
sonarmap.PoseLookupError, with the messages the command line prints.)doc";
  m.attr("__version__") = sonarmap::io::kSoftwareVersion;
  py::register_exception<sonarmap::PoseLookupError>(m, "PoseLookupError", PyExc_RuntimeError)
      .doc() = "A time outside the pose record, or inside a gap of the navigation data (a RuntimeError).";
  bindGeometry(m);
  bindImage(m);
  bindModel(m);
  bindMap(m);
  bindIntegrate(m);
  bindIo(m);
  bindEval(m);  // before sim: Scene derives from GroundTruthGeometry
  bindSim(m);
  bindEsdf(m);
  bindEngine(m);
}
