// sonarmap tensor: the probability tensor of one image, for inspecting the sensor model.
#include <nlohmann/json.hpp>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <iostream>

#include "command.h"
#include "model_options.h"
#include "sonarmap/io/atomic_file.h"
#include "sonarmap/io/colormap.h"
#include "sonarmap/io/npy.h"
#include "sonarmap/io/png_image.h"
#include "sonarmap/io/sonar_yaml.h"
#include "sonarmap/model/probability_tensor.h"
#include "sonarmap/sim/example_image.h"

namespace sonarmap::cli {
namespace {

struct TensorCommand {
  std::string sonar_path, image_path, output, png_dir;
  bool example = false;
  ModelOptions options;
};

void writeSlices(const std::string& dir, const model::ProbabilityTensor& t, const PolarImage& input) {
  std::filesystem::create_directories(dir);
  const double limit = io::tensorColourLimit(t);
  for (int l = 0; l < t.levels(); ++l) {
    char name[64];
    std::snprintf(name, sizeof name, "level_%02d.png", l);
    io::writeRgbPng(dir + "/" + name, t.rangeBins(), t.beams(), io::tensorLevelRgb(t, l, limit));
  }
  // The detected input in grey, in the levels' orientation (nearest bin at the bottom).
  float peak = 0.0f;
  for (float v : input.data()) peak = std::max(peak, v);
  std::vector<std::uint8_t> rgb(static_cast<size_t>(t.rangeBins()) * static_cast<size_t>(t.beams()) * 3);
  for (int i = 0; i < t.rangeBins(); ++i)
    for (int j = 0; j < t.beams(); ++j) {
      const auto g = static_cast<std::uint8_t>(peak > 0 ? std::lround(255.0 * input.at(i, j) / peak) : 0);
      const auto pixel = (static_cast<size_t>(t.rangeBins() - 1 - i) * static_cast<size_t>(t.beams()) + static_cast<size_t>(j)) * 3;
      std::fill_n(rgb.begin() + static_cast<std::ptrdiff_t>(pixel), 3, g);
    }
  io::writeRgbPng(dir + "/input.png", t.rangeBins(), t.beams(), rgb);
}

int run(TensorCommand& c) {
  c.options.resolve();
  SonarDescription sonar;
  PolarImage raw;
  if (c.example) {
    auto ex = sim::makeExampleImage();
    sonar = ex.sonar;
    raw = ex.image;
  } else {
    if (c.sonar_path.empty() || c.image_path.empty())
      throw std::invalid_argument("give --sonar and --image, or --example");
    sonar = io::loadSonarFile(c.sonar_path);
    raw = io::readGreyPng(c.image_path).image;
    if (raw.rows() != sonar.range_bins || raw.cols() != sonar.beams)
      throw std::invalid_argument(c.image_path + ": image is " + std::to_string(raw.cols()) + " × " +
                                  std::to_string(raw.rows()) + " (beams × range bins) but " + c.sonar_path +
                                  " describes " + std::to_string(sonar.beams) + " × " + std::to_string(sonar.range_bins));
  }
  const PolarImage image = preprocessImage(raw, c.options.preprocess);
  const SonarDescription model_sonar = sonar.downsampled(c.options.preprocess.downsample);
  model::TensorBuildStats stats;
  const auto tensor = model::buildProbabilityTensor(model_sonar, image, c.options.model, {}, &stats);

  std::filesystem::path out(c.output);
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  io::writeNpyFloat32(c.output, tensor.data(),
                      {static_cast<size_t>(tensor.levels()), static_cast<size_t>(tensor.rangeBins()), static_cast<size_t>(tensor.beams())});

  const model::ModelSigmas sigma = model::resolveSigmas(c.options.model, model_sonar);
  nlohmann::json j;
  j["shape"] = {tensor.levels(), tensor.rangeBins(), tensor.beams()};
  j["layout"] = "levels × range_bins × beams, float32 log-odds";
  std::vector<double> ranges, azimuths;
  for (int i = 0; i < model_sonar.range_bins; ++i) ranges.push_back(model_sonar.binCentre(i));
  azimuths = model_sonar.bearings;
  j["axes"] = {{"range_bin_centres_m", ranges}, {"beam_azimuths_rad", azimuths}, {"elevation_levels_rad", tensor.levelElevations()}};
  j["parameters"] = {{"mode", model::toString(c.options.model.mode)},
                     {"lambda", c.options.model.lambda},
                     {"sigma_range_m", sigma.range},
                     {"sigma_azimuth_rad", sigma.azimuth},
                     {"sigma_elevation_rad", sigma.elevation},
                     {"elevation_levels", c.options.model.elevation_levels},
                     {"combination", model::toString(c.options.model.combination)},
                     {"probability_epsilon", c.options.model.probability_epsilon},
                     {"intensity_weighted", c.options.model.intensity_weighted},
                     {"first_return_free_log_odds", c.options.model.first_return_free_log_odds},
                     {"detector", toString(c.options.preprocess.detection.detector)},
                     {"threshold_sigmas", c.options.preprocess.detection.threshold_sigmas},
                     {"floor_threshold", c.options.preprocess.detection.floor_threshold},
                     {"downsample", c.options.preprocess.downsample},
                     {"pooling", toString(c.options.preprocess.pooling)},
                     {"percentile", c.options.preprocess.percentile}};
  j["input"] = {{"sonar", c.example ? "built-in example" : c.sonar_path},
                {"image", c.example ? "built-in example" : c.image_path},
                {"image_rows", raw.rows()},
                {"image_cols", raw.cols()}};
  j["returns"] = stats.returns;
  j["qcdf_evaluations"] = stats.qcdf_evaluations;
  const std::string json_path = (out.parent_path() / out.stem()).string() + ".json";
  io::writeFileAtomically(json_path, [&](std::ostream& o) { o << j.dump(2) << "\n"; });
  if (!c.png_dir.empty()) writeSlices(c.png_dir, tensor, image);
  std::cout << "tensor " << tensor.levels() << " × " << tensor.rangeBins() << " × " << tensor.beams() << " from "
            << stats.returns << " returns (" << stats.qcdf_evaluations << " Qcdf evaluations) → " << c.output << ", "
            << json_path << (c.png_dir.empty() ? "" : ", " + c.png_dir + "/") << "\n";
  return 0;
}

const bool registered = registerCommand(
    "tensor", "Write the probability tensor of one sonar image (.npy + .json, optional PNG slices)",
    [](CLI::App& sub) -> std::function<int()> {
      auto c = std::make_shared<TensorCommand>();
      sub.add_option("--sonar", c->sonar_path, "YAML file with one sensor entry of the dataset schema");
      sub.add_option("--image", c->image_path, "Polar PNG image (rows = range bins, columns = beams)");
      sub.add_flag("--example", c->example, "Use the built-in example (flat floor and a box) instead of files");
      sub.add_option("-o,--output", c->output, "Output .npy file (its axes go to the .json beside it)")->required();
      sub.add_option("--png", c->png_dir, "Directory for colour-mapped slices, one per elevation level");
      c->options.addTo(sub);
      return [c] { return run(*c); };
    });

}  // namespace
}  // namespace sonarmap::cli
