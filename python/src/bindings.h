#pragma once
// Shared glue of the sonarmap Python module: one bind*() per library module (one .cpp each), and
// the NumPy conversions they share. Conventions:
//   * images go in as 2-D uint8/uint16 (or float32/float64) arrays, rows = range bins, columns =
//     beams; they are read through their strides (no contiguous copy first) straight into the one
//     float PolarImage the core needs;
//   * images and tensors come out as NumPy arrays that VIEW the C++ result (owned by a capsule),
//     never a copy;
//   * points go in as (N, 3) float arrays (or one 3-vector) and results come back with N rows.
// GCC's -O3 null-dereference analysis fires inside pybind11's own numpy.h (py::vectorize).
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wnull-dereference"
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#pragma GCC diagnostic pop

#include <memory>
#include <utility>
#include <vector>

#include "sonarmap/geometry/pose.h"
#include "sonarmap/image/polar_image.h"
#include "sonarmap/integrate/tensor_integrator.h"
#include "sonarmap/io/mapping_pipeline.h"
#include "sonarmap/map/occupancy_map.h"

// The map holds its blocks through unique_ptr: move-only, though std::is_copy_constructible says
// otherwise for the unordered_map inside. Tell pybind11 (so it moves results instead of copying).
template <>
struct pybind11::detail::is_copy_constructible<sonarmap::map::OccupancyMap> : std::false_type {};
template <>
struct pybind11::detail::is_copy_constructible<sonarmap::io::MappingResult> : std::false_type {};

namespace sonarmap::python {

namespace py = pybind11;

void bindGeometry(py::module_& m);
void bindImage(py::module_& m);
void bindModel(py::module_& m);
void bindMap(py::module_& m);
void bindIntegrate(py::module_& m);
void bindIo(py::module_& m);
void bindSim(py::module_& m);
void bindEval(py::module_& m);
void bindEsdf(py::module_& m);
void bindEngine(py::module_& m);

// A frame's stage times and counts (and its touched blocks as an (N, 3) int64 array) as a dict.
py::dict frameStatsDict(const integrate::FrameStats& stats);

// A 2-D NumPy image → PolarImage (one conversion to float). Accepts uint8, uint16, float32 and
// float64; anything else is a TypeError naming the dtype. Must be called with the GIL held.
PolarImage imageFromArray(const py::array& image);

// Moves a C++ vector into a NumPy array of `shape` without copying (a capsule owns the vector).
template <class T>
py::array_t<T> arrayFromVector(std::vector<T>&& values, std::vector<py::ssize_t> shape) {
  auto* owned = new std::vector<T>(std::move(values));
  py::capsule owner(owned, [](void* p) { delete static_cast<std::vector<T>*>(p); });
  return py::array_t<T>(shape, owned->data(), owner);
}

// A PolarImage → a (rows, cols) float32 array viewing its pixels (the image is moved, not copied).
py::array_t<float> arrayFromImage(PolarImage&& image);

// Points as any float array whose last axis has length 3: (3,), (N, 3), (H, W, 3), …. A C-contiguous
// float64 array is read in place; other dtypes or layouts are converted once.
using PointsArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
class PointView {
 public:
  explicit PointView(const PointsArray& points);  // ValueError unless the last axis has length 3
  py::ssize_t size() const { return n_; }
  Vec3 operator[](py::ssize_t i) const { return {data_[3 * i], data_[3 * i + 1], data_[3 * i + 2]}; }
  // The input's shape without its last axis: the shape of one value per point.
  const std::vector<py::ssize_t>& valueShape() const { return value_shape_; }
  // Shape of a result with `k` components per point (k = 0: one scalar per point).
  std::vector<py::ssize_t> resultShape(py::ssize_t k) const;

 private:
  const double* data_;
  py::ssize_t n_ = 0;
  std::vector<py::ssize_t> value_shape_;
};

}  // namespace sonarmap::python
