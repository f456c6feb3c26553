#pragma once
// Command-line options shared by the commands that run the sensor model.
#include <CLI/CLI.hpp>

#include "sonarmap/image/preprocess.h"
#include "sonarmap/model/sensor_model.h"

namespace sonarmap::cli {

struct ModelOptions {
  model::SensorModelConfig model;
  PreprocessConfig preprocess;
  // The string options start at the library's defaults, so that the CLI cannot drift from them.
  std::string mode = model::toString(model.mode);
  std::string combination = model::toString(model.combination);
  std::string pooling = toString(preprocess.pooling);
  std::string detector = toString(preprocess.detection.detector);
  double sigma_azimuth_deg = 0.0;
  double sigma_elevation_deg = 0.0;

  void addTo(CLI::App& app);
  // Turns the string and degree options into the configs; throws on bad values.
  void resolve();
};

}  // namespace sonarmap::cli
