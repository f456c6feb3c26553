// sonarmap.model: the inverse sensor model of source A (ch. 5) and its probability tensor (§6.2):
// the combined log-odds of one preprocessed image over (elevation level × range bin × beam).
#include "bindings.h"
#include "sonarmap/image/preprocess.h"
#include "sonarmap/model/probability_tensor.h"
#include "sonarmap/model/sensor_model.h"

namespace sonarmap::python {
namespace {

// A tensor together with the grid it lives on, so that Python sees its axes.
struct TensorWithAxes {
  model::ProbabilityTensor tensor;
  SonarDescription sonar;  // the (pooled) sonar describing the tensor's bins and beams
  model::TensorBuildStats stats;
};

TensorWithAxes buildTensor(const SonarDescription& sonar, const PolarImage& image, const model::SensorModelConfig& config,
                           model::TensorScheme scheme) {
  TensorWithAxes t{{}, sonar, {}};
  {
    py::gil_scoped_release release;
    t.tensor = model::buildProbabilityTensor(sonar, image, config, {scheme, true}, &t.stats);
  }
  return t;
}

}  // namespace

void bindModel(py::module_& m) {
  using model::SensorModelConfig;
  py::enum_<model::CarvingMode>(m, "CarvingMode", "Range factor of the sensor model: NO_CARVING keeps objects on the floor (A §5.4).")
      .value("NO_CARVING", model::CarvingMode::kNoCarving)
      .value("CARVING", model::CarvingMode::kCarving);
  py::enum_<model::TensorCombination>(m, "TensorCombination", "How overlapping returns combine: LOG_ODDS_SUM (A Fig. 5.4) or MAX.")
      .value("LOG_ODDS_SUM", model::TensorCombination::kLogOddsSum)
      .value("MAX", model::TensorCombination::kMax);
  py::enum_<model::TensorScheme>(m, "TensorScheme", "How the tensor is computed; all give the same tensor, with different Qcdf counts.")
      .value("SEPARABLE", model::TensorScheme::kSeparable)
      .value("SERIALIZED_PER_PIXEL", model::TensorScheme::kSerializedPerPixel)
      .value("DIRECT", model::TensorScheme::kDirect);

  py::enum_<model::SilentBeams>(m, "SilentBeams", "How far a beam with no return is free space: NONE, MEDIAN_LAST_RETURN, MAX_LAST_RETURN or MAX_RANGE.")
      .value("NONE", model::SilentBeams::kNone)
      .value("MEDIAN_LAST_RETURN", model::SilentBeams::kMedianLastReturn)
      .value("MAX_LAST_RETURN", model::SilentBeams::kMaxLastReturn)
      .value("MAX_RANGE", model::SilentBeams::kMaxRange);

  py::class_<SensorModelConfig>(m, "SensorModelConfig", R"doc(The inverse sensor model of source A (ch. 5) with
quadratic B-spline uncertainty in range, azimuth and elevation (SPEC §4):
  no carving: P = ½(1 + λ f g h);  carving: P = ½ + λ fc g h.
Every σ ≤ 0 is derived from the sonar (resolve_sigmas).)doc")
      .def(py::init<>(), "The documented defaults (`sonarmap config --defaults`).")
      .def_readwrite("mode", &SensorModelConfig::mode, "CarvingMode (default NO_CARVING)")
      .def_readwrite("lambda_", &SensorModelConfig::lambda, "probability scaling λ [A 5.26] (default 0.5: one return ±1.1 log-odds)")
      .def_readwrite("sigma_range", &SensorModelConfig::sigma_range, "m; ≤ 0: one range bin of the preprocessed image")
      .def_readwrite("sigma_azimuth", &SensorModelConfig::sigma_azimuth, "rad; ≤ 0: the mean beam spacing")
      .def_readwrite("sigma_elevation", &SensorModelConfig::sigma_elevation, "rad; ≤ 0: aperture / 6")
      .def_readwrite("elevation_levels", &SensorModelConfig::elevation_levels, "tensor layers over the aperture (default 11)")
      .def_readwrite("combination", &SensorModelConfig::combination, "TensorCombination (default LOG_ODDS_SUM)")
      .def_readwrite("probability_epsilon", &SensorModelConfig::probability_epsilon, "P is kept in [ε, 1 − ε] before log-odds")
      .def_readwrite("intensity_weighted", &SensorModelConfig::intensity_weighted, "λ_i = λ · min(1, I / I_ref) per return")
      .def_readwrite("intensity_reference", &SensorModelConfig::intensity_reference, "I_ref; ≤ 0: full scale of the bit depth")
      .def_readwrite("first_return_free_log_odds", &SensorModelConfig::first_return_free_log_odds,
                     "log-odds of free space in front of each beam's first return (default 4; 0 = source A's model)")
      .def_readwrite("silent_beams", &SensorModelConfig::silent_beams, "SilentBeams: how far a beam without a return is free")
      .def("validate", &SensorModelConfig::validate, "Raises ValueError naming the field.");

  py::class_<model::ModelSigmas>(m, "ModelSigmas", "The model's uncertainties: range (m), azimuth and elevation (rad).")
      .def_readonly("range", &model::ModelSigmas::range)
      .def_readonly("azimuth", &model::ModelSigmas::azimuth)
      .def_readonly("elevation", &model::ModelSigmas::elevation)
      .def("__repr__", [](const model::ModelSigmas& s) {
        return "ModelSigmas(range=" + std::to_string(s.range) + ", azimuth=" + std::to_string(s.azimuth) +
               ", elevation=" + std::to_string(s.elevation) + ")";
      });
  m.def("resolve_sigmas", &model::resolveSigmas, py::arg("config"), py::arg("sonar"),
        "Every σ the config leaves ≤ 0, derived from `sonar` (which must describe the preprocessed image).");

  m.def("logit", py::vectorize(&model::logit), py::arg("p"), "log(p / (1 - p)); vectorised.");
  m.def("logistic", py::vectorize(&model::logistic), py::arg("l"), "1 / (1 + exp(-l)); vectorised.");
  m.def("scaled_threshold_log_odds", &model::scaledThresholdLogOdds, py::arg("tau"), py::arg("lambda_"),
        "Occupancy threshold in log-odds for an occupancy-space τ under scaling λ [A 6.8]: logit(½ + λ(τ − ½)).");
  m.def("return_probability",
        py::vectorize([](model::CarvingMode mode, double lambda, double o, double n, double mm) {
          return model::returnProbability(mode, lambda, o, n, mm);
        }),
        py::arg("mode"), py::arg("lambda_"), py::arg("o"), py::arg("n"), py::arg("m"),
        "P of one return at normalised offsets o (range), n (azimuth), m (elevation) [A 5.20/5.25]; vectorised.");

  py::class_<TensorWithAxes>(m, "ProbabilityTensor", R"doc(The probability tensor of one preprocessed image (A §6.2):
the combined log-odds evidence of all its returns over (elevation level × range bin × beam).
`values` is a float32 NumPy view of shape (levels, range_bins, beams); its axes are `elevations`
(rad, uniform over the aperture), `ranges` (m, bin centres) and `azimuths` (rad, the bearing table).)doc")
      .def_property_readonly("values",
                             [](py::object self) {
                               auto& t = self.cast<TensorWithAxes&>().tensor;
                               return py::array_t<float>({t.levels(), t.rangeBins(), t.beams()}, t.data().data(), self);
                             },
                             "float32 log-odds, shape (levels, range_bins, beams): a view, not a copy.")
      .def_property_readonly("shape", [](const TensorWithAxes& t) { return py::make_tuple(t.tensor.levels(), t.tensor.rangeBins(), t.tensor.beams()); })
      .def_property_readonly("elevations", [](const TensorWithAxes& t) { return t.tensor.levelElevations(); }, "rad, one per level")
      .def_property_readonly("ranges",
                             [](const TensorWithAxes& t) {
                               std::vector<double> r;
                               for (int i = 0; i < t.sonar.range_bins; ++i) r.push_back(t.sonar.binCentre(i));
                               return r;
                             },
                             "m, the centre of every range bin")
      .def_property_readonly("azimuths", [](const TensorWithAxes& t) { return t.sonar.bearings; }, "rad, one per beam")
      .def_readonly("sonar", &TensorWithAxes::sonar, "the (pooled) sonar describing the tensor's grid")
      .def_property_readonly("returns", [](const TensorWithAxes& t) { return t.stats.returns; }, "non-zero pixels of the image")
      .def_property_readonly("qcdf_evaluations", [](const TensorWithAxes& t) { return t.stats.qcdf_evaluations; })
      .def("elevation_to_level", [](const TensorWithAxes& t, double e) { return t.tensor.elevationToLevel(e); }, py::arg("elevation"),
           "Fractional level index of an elevation (rad).")
      .def("interpolate",
           py::vectorize([](const TensorWithAxes* t, double level, double bin, double beam) {
             return t->tensor.interpolate(level, bin, beam);
           }),
           py::arg("level"), py::arg("bin"), py::arg("beam"),
           "Trilinear interpolation at fractional (level, bin, beam), indices clamped into the grid; vectorised.");

  m.def("build_probability_tensor",
        [](const SonarDescription& sonar, const py::array& image, const SensorModelConfig& config, model::TensorScheme scheme) {
          return buildTensor(sonar, imageFromArray(image), config, scheme);
        },
        py::arg("sonar"), py::arg("image"), py::arg("config") = SensorModelConfig(), py::arg("scheme") = model::TensorScheme::kSeparable,
        "The tensor of a PREPROCESSED image; `sonar` must describe it (same bins and beams, i.e. after any "
        "downsampling). ValueError on a size mismatch or a bad config.");
  m.def("image_tensor",
        [](const SonarDescription& sonar, const py::array& raw, const SensorModelConfig& config, const PreprocessConfig& pre) {
          const PolarImage image = preprocessImage(imageFromArray(raw), pre);
          return buildTensor(sonar.downsampled(pre.downsample), image, config, model::TensorScheme::kSeparable);
        },
        py::arg("sonar"), py::arg("raw_image"), py::arg("model") = SensorModelConfig(), py::arg("preprocess") = PreprocessConfig(),
        "What `sonarmap tensor` computes: preprocess a RAW image of `sonar`, then build the tensor on the pooled grid.");
}

}  // namespace sonarmap::python
