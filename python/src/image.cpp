// sonarmap.image: preprocessing of polar images (k × k pooling, return detection: source A ch. 4, docs/detection.md), and the
// Cartesian fan ↔ polar resampling. After preprocessing every non-zero pixel is one return.
#include "bindings.h"
#include "sonarmap/image/fan_resample.h"
#include "sonarmap/image/preprocess.h"

namespace sonarmap::python {

void bindImage(py::module_& m) {
  py::enum_<PoolingMode>(m, "PoolingMode", "How a k × k block of pixels pools into one: average, max or a percentile.")
      .value("AVERAGE", PoolingMode::kAverage)
      .value("MAX", PoolingMode::kMax)
      .value("PERCENTILE", PoolingMode::kPercentile);

  py::enum_<DetectorKind>(m, "DetectorKind", "What counts as a return: NOISE_FLOOR (thresholds from the frame's noise) or FLOOR (raw units).")
      .value("NOISE_FLOOR", DetectorKind::kNoiseFloor)
      .value("FLOOR", DetectorKind::kFloor);

  py::class_<DetectionConfig>(m, "DetectionConfig", R"doc(Return detection (docs/detection.md): per range band, the
threshold is P50 + k·(P90 − P50)/1.2816 of the image the detector sees, under a lower envelope of
bounded log-slope; or source A's raw floor.)doc")
      .def(py::init<>(), "The documented defaults (`sonarmap config --defaults`).")
      .def_readwrite("detector", &DetectionConfig::detector, "DetectorKind")
      .def_readwrite("floor_threshold", &DetectionConfig::floor_threshold, "FLOOR: raw-unit threshold (bit-depth dependent)")
      .def_readwrite("threshold_sigmas", &DetectionConfig::threshold_sigmas, "NOISE_FLOOR: k, robust noise sigmas above the location")
      .def_readwrite("band_rows", &DetectionConfig::band_rows, "NOISE_FLOOR: rows per range band")
      .def_readwrite("max_band_ratio", &DetectionConfig::max_band_ratio, "NOISE_FLOOR: largest threshold ratio of adjacent bands")
      .def_readwrite("min_neighbours", &DetectionConfig::min_neighbours, "candidates among the 8 neighbours a return needs (0 = off)")
      .def_readwrite("envelope_from_farther_bands", &DetectionConfig::envelope_from_farther_bands,
                     "NOISE_FLOOR: farther bands bound a band's threshold too (false: only nearer ones)")
      .def_readwrite("echo_onset_fraction", &DetectionConfig::echo_onset_fraction,
                     "NOISE_FLOOR: fraction of an echo's peak excess at which it starts (0 = off)")
      .def_readwrite("echo_gap_rows", &DetectionConfig::echo_gap_rows, "NOISE_FLOOR: largest gap inside one echo along a beam")
      .def_readwrite("min_echo_pixels", &DetectionConfig::min_echo_pixels, "NOISE_FLOOR: smallest 8-connected group of returns kept (0 = off)")
      .def("validate", &DetectionConfig::validate, "Raises ValueError naming the field.");

  py::class_<PreprocessConfig>(m, "PreprocessConfig", R"doc(Image preprocessing: k × k pooling of the intensities
[A 4.2] and return detection (DetectionConfig), in the order detect_before_pooling says. Ragged edges
pool over the pixels that exist (the output has ceil(rows/k) × ceil(cols/k) pixels;
SonarDescription.downsampled(k) describes it).)doc")
      .def(py::init<>(), "The documented defaults (`sonarmap config --defaults`).")
      .def_readwrite("detection", &PreprocessConfig::detection, "DetectionConfig")
      .def_readwrite("detect_before_pooling", &PreprocessConfig::detect_before_pooling,
                     "True: detect at full resolution, then pool the mask; False: pool the intensities, then detect")
      .def_readwrite("downsample", &PreprocessConfig::downsample, "Pooling factor k; 1 = no pooling.")
      .def_readwrite("pooling", &PreprocessConfig::pooling, "Pooling mode.")
      .def_readwrite("percentile", &PreprocessConfig::percentile, "For percentile pooling, in [0, 100] (source A: 80).")
      .def("validate", &PreprocessConfig::validate, "Raises ValueError naming the field.");

  m.def("floor_image",
        [](const py::array& image, double threshold) { return arrayFromImage(floorImage(imageFromArray(image), threshold)); },
        py::arg("image"), py::arg("threshold"),
        "Flooring [A 4.1]: intensities below `threshold` become 0. Returns a float32 image.");
  m.def("pool_image",
        [](const py::array& image, int factor, PoolingMode mode, double percentile) {
          return arrayFromImage(poolImage(imageFromArray(image), factor, mode, percentile));
        },
        py::arg("image"), py::arg("factor"), py::arg("mode") = PoolingMode::kPercentile, py::arg("percentile") = 80.0,
        "k × k pooling [A 4.2] (percentiles interpolate linearly between order statistics, as NumPy's default). "
        "Returns a float32 image of ceil(rows/k) × ceil(cols/k).");
  m.def("preprocess_image",
        [](const py::array& image, const PreprocessConfig& config) {
          return arrayFromImage(preprocessImage(imageFromArray(image), config));
        },
        py::arg("image"), py::arg("config") = PreprocessConfig(),
        "Pooling and return detection of a raw polar image (uint8/uint16/float array, rows = range bins, columns = "
        "beams). Returns the float32 image whose non-zero pixels are the returns the sensor model uses.");
  m.def("detect_returns",
        [](const py::array& image, const PreprocessConfig& config) {
          const PolarImage pre = preprocessImage(imageFromArray(image), config);
          py::array_t<bool> out({static_cast<py::ssize_t>(pre.rows()), static_cast<py::ssize_t>(pre.cols())});
          bool* o = out.mutable_data();
          for (size_t i = 0; i < pre.data().size(); ++i) o[i] = pre.data()[i] != 0.0f;
          return out;
        },
        py::arg("image"), py::arg("config") = PreprocessConfig(),
        "The detections of a raw image: a boolean mask of the preprocessed image's returns (its non-zero pixels), "
        "at the preprocessed size.");

  py::class_<FanGeometry>(m, "FanGeometry", R"doc(Geometry of a Cartesian fan image: the sonar looks up the image;
pixel (row, col) is the sensor-frame point x = (apex_row - row)·m, y = (apex_col - col)·m in the
sonar's x-y plane (m = metres_per_pixel).)doc")
      .def(py::init<>())
      .def_readwrite("rows", &FanGeometry::rows, "image height, pixels")
      .def_readwrite("cols", &FanGeometry::cols, "image width, pixels")
      .def_readwrite("apex_row", &FanGeometry::apex_row, "fractional row of the sonar")
      .def_readwrite("apex_col", &FanGeometry::apex_col, "fractional column of the sonar")
      .def_readwrite("metres_per_pixel", &FanGeometry::metres_per_pixel, "isotropic pixel size, m")
      .def("validate", &FanGeometry::validate, "Raises ValueError naming the field.")
      .def_static("enclosing", &FanGeometry::enclosing, py::arg("sonar"), py::arg("metres_per_pixel"),
                  "The smallest image at this pixel size holding the whole fan of `sonar`.");
  m.def("fan_to_polar",
        [](const py::array& fan, const FanGeometry& g, const SonarDescription& sonar, float outside) {
          return arrayFromImage(fanToPolar(imageFromArray(fan), g, sonar, outside));
        },
        py::arg("fan"), py::arg("geometry"), py::arg("sonar"), py::arg("outside") = 0.0f,
        "Resamples a Cartesian fan image to the sonar's polar layout through its bearing table (bilinear).");
  m.def("polar_to_fan",
        [](const py::array& polar, const SonarDescription& sonar, const FanGeometry& g, float outside) {
          return arrayFromImage(polarToFan(imageFromArray(polar), sonar, g, outside));
        },
        py::arg("polar"), py::arg("sonar"), py::arg("geometry"), py::arg("outside") = 0.0f,
        "Resamples a polar image to a Cartesian fan image for display (bilinear; `outside` beyond the field of view).");
}

}  // namespace sonarmap::python
