// NumPy conversions shared by every binding file (see bindings.h).
#include <string>

#include "bindings.h"

namespace sonarmap::python {
namespace {

template <class T>
void copyPixels(const py::array& a, PolarImage& out) {
  const auto view = a.unchecked<T, 2>();  // strided access: no contiguous copy of the input
  for (py::ssize_t r = 0; r < view.shape(0); ++r) {
    float* row = out.rowData(static_cast<int>(r));
    for (py::ssize_t c = 0; c < view.shape(1); ++c) row[c] = static_cast<float>(view(r, c));
  }
}

}  // namespace

PolarImage imageFromArray(const py::array& image) {
  if (image.ndim() != 2)
    throw py::value_error("image: expected a 2-D array (rows = range bins, columns = beams), got " +
                          std::to_string(image.ndim()) + " dimensions");
  PolarImage out(static_cast<int>(image.shape(0)), static_cast<int>(image.shape(1)));
  if (py::isinstance<py::array_t<std::uint8_t>>(image)) {
    copyPixels<std::uint8_t>(image, out);
  } else if (py::isinstance<py::array_t<std::uint16_t>>(image)) {
    copyPixels<std::uint16_t>(image, out);
  } else if (py::isinstance<py::array_t<float>>(image)) {
    copyPixels<float>(image, out);
  } else if (py::isinstance<py::array_t<double>>(image)) {
    copyPixels<double>(image, out);
  } else {
    throw py::type_error("image: dtype " + py::str(image.dtype()).cast<std::string>() +
                         " is not supported (use uint8, uint16, float32 or float64)");
  }
  return out;
}

py::array_t<float> arrayFromImage(PolarImage&& image) {
  const py::ssize_t rows = image.rows(), cols = image.cols();
  return arrayFromVector(std::move(image.data()), {rows, cols});
}

PointView::PointView(const PointsArray& points) : data_(points.data()) {
  if (points.ndim() < 1 || points.shape(points.ndim() - 1) != 3)
    throw py::value_error("points: expected an array whose last axis has length 3 (x, y, z), got shape " +
                          py::str(py::tuple(points.attr("shape"))).cast<std::string>());
  n_ = 1;
  for (py::ssize_t d = 0; d + 1 < points.ndim(); ++d) {
    value_shape_.push_back(points.shape(d));
    n_ *= points.shape(d);
  }
}

std::vector<py::ssize_t> PointView::resultShape(py::ssize_t k) const {
  std::vector<py::ssize_t> shape = value_shape_;
  if (k > 0) shape.push_back(k);
  return shape;
}

}  // namespace sonarmap::python
