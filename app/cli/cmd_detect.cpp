// sonarmap detect: the return mask `sonarmap map` would use for one image, at the image's own
// resolution (255 = return, 0 = none). Same code path as the mapper: preprocessImage with the
// config's preprocessing of that sensor (pooling, then detection), then each pooled pixel's decision
// is copied back to the k × k raw pixels it covers. With `model.kind: learned` for the sensor it is
// source B's chain instead (integrate/sensor_chain.h): the pixels whose Bayesian image exceeds ½,
// at the raw resolution (that chain neither pools nor thresholds).
#include <iostream>

#include "command.h"
#include "sonarmap/image/detection.h"
#include "sonarmap/image/preprocess.h"
#include "sonarmap/integrate/sensor_chain.h"
#include "sonarmap/io/config.h"
#include "sonarmap/io/png_image.h"
#include "sonarmap/io/sonar_yaml.h"

namespace sonarmap::cli {
namespace {

struct DetectCommand {
  std::string image_path, sonar_path, config_path, output, sensor_id;
};

// A sensor file, or a dataset.yaml (its sensors list; --sensor picks one when there are several).
SonarDescription loadSensor(const DetectCommand& c) {
  const std::vector<SonarDescription> all = io::loadSonarsFile(c.sonar_path);
  for (const auto& s : all)
    if (s.id == c.sensor_id || (c.sensor_id.empty() && all.size() == 1)) return s;
  std::string ids;
  for (const auto& s : all) ids += (ids.empty() ? "" : ", ") + s.id;
  throw std::invalid_argument(c.sonar_path + ": " +
                              (c.sensor_id.empty() ? "several sensors (" + ids + "): choose one with --sensor"
                                                   : "no sensor '" + c.sensor_id + "' (has " + ids + ")"));
}

int run(const DetectCommand& c) {
  const SonarDescription sonar = loadSensor(c);
  const io::MappingConfig config = c.config_path.empty() ? io::MappingConfig{} : io::loadMappingConfig(c.config_path);
  const PreprocessConfig& pre = config.integratorFor(sonar.id).preprocess;
  const io::GreyPng png = io::readGreyPng(c.image_path);
  if (png.image.rows() != sonar.range_bins || png.image.cols() != sonar.beams)
    throw std::invalid_argument(c.image_path + ": image is " + std::to_string(png.image.cols()) + " × " +
                                std::to_string(png.image.rows()) + " (beams × range bins) but " + c.sonar_path +
                                " describes " + std::to_string(sonar.beams) + " × " + std::to_string(sonar.range_bins));
  io::requireSensorBitDepth(png, c.image_path, sonar);
  const integrate::SensorChainConfig& chain = config.chainFor(sonar.id);
  PolarImage mask;
  std::string method;
  if (chain.kind == integrate::ModelKind::kLearned) {
    // The mapper's own chain, so the mask is exactly the pixels `map` counts as returns.
    const std::string field = c.config_path + ": " +
                              (config.sensor_chains.count(sonar.id) ? "sensors." + sonar.id + ".model.learned_model_file"
                                                                     : "model.learned_model_file");
    try {
      integrate::checkLearnedModelFits(*chain.learned_model, sonar, chain.learned_model_file);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(field + ": " + e.what());
    }
    const integrate::SensorChain learned(config.integratorFor(sonar.id), chain);
    mask = integrate::learnedReturnMask(learned.prepare(sonar, png.image));
    method = "learned model " + chain.learned_model_file + " (Bayesian image > 0.5, no pooling)";
  } else {
    const PolarImage detected = preprocessImage(png.image, pre);
    mask = upsampleMask(detected, pre.downsample, png.image.rows(), png.image.cols());
    method = "detector " + toString(pre.detection.detector) + ", pooling " + std::to_string(pre.downsample) + " × " +
             std::to_string(pre.downsample);
  }
  size_t kept = 0;
  for (float& v : mask.data()) {
    v = v != 0.0f ? 255.0f : 0.0f;
    kept += v != 0.0f;
  }
  io::writeGreyPng(c.output, mask, 8);
  const double fraction = mask.data().empty() ? 0.0 : static_cast<double>(kept) / static_cast<double>(mask.data().size());
  std::cout << c.output << ": " << kept << " of " << mask.data().size() << " pixels are returns (" << 100.0 * fraction
            << " %), " << method << "\n";
  return 0;
}

const bool registered = registerCommand(
    "detect", "Write the return mask the mapper uses for one image (255 = return, 0 = none)",
    [](CLI::App& sub) -> std::function<int()> {
      auto c = std::make_shared<DetectCommand>();
      sub.add_option("image", c->image_path, "Polar sonar image (PNG, rows = range bins, columns = beams)")->required();
      sub.add_option("--sonar", c->sonar_path,
                     "Sensor description YAML, or a dataset.yaml (its sensor's id selects its overrides in -c)")
          ->required();
      sub.add_option("--sensor", c->sensor_id, "Sensor id, when --sonar is a dataset.yaml with several sensors");
      sub.add_option("-c,--config", c->config_path, "Mapping config YAML (default: the built-in defaults)");
      sub.add_option("-o,--output", c->output, "Mask PNG to write (8-bit, the input's size)")->required();
      return [c] { return run(*c); };
    });

}  // namespace
}  // namespace sonarmap::cli
