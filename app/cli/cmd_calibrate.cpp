// sonarmap calibrate: learn source B's per-pixel noise and detection models [B III.D] from a
// directory of noise-only images and a directory of images with objects.
#include <nlohmann/json.hpp>

#include <filesystem>
#include <iostream>
#include <sstream>

#include "command.h"
#include "progress.h"
#include "sonarmap/io/learned_model_file.h"
#include "sonarmap/io/png_image.h"
#include "sonarmap/model/learned_model.h"

namespace sonarmap::cli {
namespace {

struct CalibrateCommand {
  std::string noise_dir, objects_dir, output;
  std::string bins = "auto";
  std::string cell = "1,1";
  double floor = 1e-4;
  std::string negatives = "clamp";
  std::string fallback = "pooled";
  double prior_weight = 0.0;
  bool outside_noise = false;
};

int run(const CalibrateCommand& c) {
  const auto noise_files = io::listPngFiles(c.noise_dir);
  const auto object_files = io::listPngFiles(c.objects_dir);
  const io::GreyPng first = io::readGreyPng(noise_files.front());
  model::CellGrid grid;
  grid.image_rows = first.image.rows();
  grid.image_cols = first.image.cols();
  std::tie(grid.cell_range_bins, grid.cell_beams) = io::parseCellSize(c.cell);
  grid.validate();
  const model::IntensityBinning binning = io::parseBinning(c.bins, first.bit_depth);
  model::DetectionConfig config;
  config.negatives = model::negativeHandlingFromString(c.negatives);
  config.fallback = model::detectionFallbackFromString(c.fallback);
  config.prior_weight = c.prior_weight;
  config.object_bins_outside_noise = c.outside_noise;
  config.validate();

  model::HistogramAccumulator noise(grid, binning), objects(grid, binning);
  {
    // One file at a time, so the bar can follow the histograms' reading (the long part).
    ProgressBar bar("calibrate", "images", effectiveVerbosity(false));
    const std::size_t total = noise_files.size() + object_files.size();
    std::size_t done = 0;
    for (const auto* files : {&noise_files, &object_files})
      for (const std::string& f : *files) {
        io::addImageFiles(files == &noise_files ? noise : objects, {f}, first.bit_depth);
        bar.update(++done, total);
      }
  }
  model::NoiseModel noise_model = model::buildNoiseModel(noise);
  model::DetectionModel detection = model::buildDetectionModel(objects, noise_model, config);
  const int cells_with_evidence = detection.cells_with_evidence;
  const model::LearnedModel m(std::move(noise_model), std::move(detection), c.floor);

  nlohmann::json provenance;
  provenance["tool"] = "sonarmap calibrate";
  provenance["noise_dir"] = c.noise_dir;
  provenance["objects_dir"] = c.objects_dir;
  provenance["noise_images"] = noise.images();
  provenance["object_images"] = objects.images();
  provenance["bit_depth"] = first.bit_depth;
  provenance["bins"] = c.bins;
  provenance["negatives"] = c.negatives;
  provenance["fallback"] = c.fallback;
  provenance["prior_weight"] = c.prior_weight;
  provenance["object_bins_outside_noise"] = c.outside_noise;
  provenance["noise_samples_outside_bins"] = noise.outOfRange();
  provenance["object_samples_outside_bins"] = objects.outOfRange();
  const std::filesystem::path out(c.output);
  if (out.has_parent_path()) std::filesystem::create_directories(out.parent_path());
  io::writeLearnedModel(c.output, m, provenance.dump());
  std::cout << "learned model: " << grid.image_rows << " × " << grid.image_cols << " pixels (range bins × beams), cells "
            << grid.cell_range_bins << " × " << grid.cell_beams << " → " << grid.cells() << " cells × " << binning.bins()
            << " bins; " << noise.images() << " noise images, " << objects.images() << " object images; "
            << cells_with_evidence << " cells with object evidence (the rest use the " << c.fallback
            << " fallback) → " << c.output << "\n";
  return 0;
}

const bool registered = registerCommand(
    "calibrate", "Learn per-pixel noise and detection models (source B III.D) from image directories",
    [](CLI::App& sub) -> std::function<int()> {
      auto c = std::make_shared<CalibrateCommand>();
      sub.add_option("--noise", c->noise_dir, "Directory of noise-only polar PNG images (rows = range bins)")->required();
      sub.add_option("--objects", c->objects_dir, "Directory of polar PNG images with objects in view")->required();
      sub.add_option("-o,--output", c->output, "Model file to write (JSON, see io/learned_model_file.h)")->required();
      sub.add_option("--bins", c->bins, "Bins: auto (8-bit: 16 × 16; 16-bit: source B's 25), 8bit[:N], b16, uniform:LO,HI,N, edges:E0,E1,...")
          ->capture_default_str();
      sub.add_option("--cell", c->cell, "Cell size R,B: range bins × beams sharing one histogram (1,1 = per pixel)")
          ->capture_default_str();
      sub.add_option("--floor", c->floor, "Smallest probability a lookup returns (source B: 1e-4)")->capture_default_str();
      sub.add_option("--negatives", c->negatives, "Step 6: clamp (SPEC) or shift (source B's code)")->capture_default_str();
      sub.add_option("--fallback", c->fallback, "Detection histogram of cells without object evidence: pooled or uniform")
          ->capture_default_str();
      sub.add_option("--prior-weight", c->prior_weight, "Pseudo-samples of the pooled histogram mixed into every cell (0 = source B)")
          ->capture_default_str();
      sub.add_flag("--object-bins-outside-noise", c->outside_noise,
                   "Zero the detection histogram in bins the noise histogram has (not in source B)");
      return [c] { return run(*c); };
    });

}  // namespace
}  // namespace sonarmap::cli
