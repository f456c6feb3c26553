// sonarmap learned-eval: evaluate source B's learned noise/detection models and plain flooring on
// the real data (DIDSON: tests/data/didson_hull; the ARIS water-tank images are not redistributable
// and come from the user) — docs/learned_models.md has the method, the tables and caveats.
//
// DIDSON (didson_hull/): noise model from background/ (noise only); detection model from the
//   frames of test/ leaving one out (5 folds); on the frame left out, the Bayesian image [B 3-7]
//   and the floored raw image are scored as first-return detectors against test/annotated/
//   (see eval::scoreFirstReturns for the exact definitions).
// ARIS (aris_watertank/): for flooring thresholds, the fraction of object / wall pixels kept and
//   of background pixels removed, over all images.
#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <iostream>
#include <sstream>

#include "command.h"
#include "sonarmap/eval/first_return_score.h"
#include "sonarmap/image/detection.h"
#include "sonarmap/image/preprocess.h"
#include "sonarmap/io/atomic_file.h"
#include "sonarmap/io/learned_model_file.h"
#include "sonarmap/io/png_image.h"
#include "sonarmap/model/learned_model.h"

namespace sonarmap::cli {
namespace {
namespace fs = std::filesystem;

struct EvalCommand {
  std::string didson_dir, aris_dir, json_out;
  std::vector<std::string> cells{"1,1", "8,4", "32,8"};
  std::string bins = "auto";
  double floor = 1e-4;
  double prior_weight = 0.0;
  bool outside_noise = false;
  int tolerance = 3;
  std::vector<double> floor_thresholds{10, 20, 30, 40, 50, 60, 70, 80};
  std::vector<double> bayes_thresholds{0.6, 0.9, 0.99, 0.999};
  std::vector<double> aris_thresholds{10, 20, 30, 40, 50};
  // The mapper's return detector (image/detection.h) at these threshold_sigmas, with the default
  // pooling; the default itself is always included.
  std::vector<double> detector_sigmas{3.0, 3.5, 4.0, 5.0, 6.0};
  // The leave-one-frame-out grid of the detector's optional steps (both envelopes are always tried).
  std::vector<double> lofo_sigmas{3.0, 4.0};
  std::vector<double> lofo_onset_fractions{0.0, 0.5, 0.6, 0.7, 0.8, 0.9};
  std::vector<int> lofo_gap_rows{0, 2};
  std::vector<int> lofo_min_pixels{0, 4, 8, 16};
};

// The return mask of `sonarmap map`'s front end at the image's own resolution (sonarmap detect).
PolarImage detectorMask(const PolarImage& image, const PreprocessConfig& pre) {
  return upsampleMask(preprocessImage(image, pre), pre.downsample, image.rows(), image.cols());
}

// The default first, then the other sigmas of the sweep.
std::vector<double> sigmaSweep(const std::vector<double>& extra) {
  std::vector<double> out{PreprocessConfig{}.detection.threshold_sigmas};
  for (double k : extra)
    if (k != out.front()) out.push_back(k);
  return out;
}

std::string pct(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.1f %%", 100.0 * v);
  return buf;
}
std::string pct2(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f %%", 100.0 * v);
  return buf;
}

nlohmann::json scoreJson(const eval::FirstReturnScore& s) {
  return {{"annotated_beams", s.annotated_beams},     {"detected", s.detected},
          {"early", s.early},                         {"missed", s.missed},
          {"front_pixels", s.front_pixels},           {"front_false_alarms", s.front_false_alarms},
          {"unannotated_beams", s.unannotated_beams}, {"unannotated_with_detection", s.unannotated_with_detection},
          {"detection_rate", s.detectionRate()},      {"early_rate", s.earlyRate()},
          {"pixel_false_alarm_rate", s.pixelFalseAlarmRate()}};
}

struct Frame {
  std::string raw_path, annotation_path;
  PolarImage image;
  std::vector<int> first_return;  // per beam, -1 = not annotated
  long annotated_pixels = 0;
  bool alpha_constant = true;
};

std::vector<Frame> loadDidsonTest(const std::string& dir) {
  std::vector<Frame> frames;
  for (const auto& raw : io::listPngFiles(dir + "/test")) {
    Frame f;
    f.raw_path = raw;
    std::string stem = fs::path(raw).stem().string();
    if (stem.size() > 4 && stem.substr(stem.size() - 4) == "_raw") stem.resize(stem.size() - 4);
    f.annotation_path = dir + "/test/annotated/" + stem + "_annotated.png";
    f.image = io::readGreyPng(raw).image;
    // The annotation is in the grey channel (255 = first return); the alpha channel of these files
    // is 255 everywhere (or absent), although the data README says "non-zero alpha".
    const PolarImage mask = io::readGreyPng(f.annotation_path).image;
    if (mask.rows() != f.image.rows() || mask.cols() != f.image.cols())
      throw std::runtime_error(f.annotation_path + ": annotation size differs from " + raw);
    const PolarImage alpha = io::readPngAlpha(f.annotation_path);
    for (float v : alpha.data()) f.alpha_constant = f.alpha_constant && v == alpha.data().front();
    f.annotated_pixels = static_cast<long>(mask.countNonZero());
    f.first_return = eval::firstNonZeroRowPerColumn(mask);
    frames.push_back(std::move(f));
  }
  return frames;
}

// One setting of the noise-floor detector's optional steps (image/detection.h step 6, envelope).
struct EchoSetting {
  double sigmas;
  bool farther_bands;
  double onset_fraction;
  int gap_rows;
  int min_pixels;
};

std::string describe(const EchoSetting& e) {
  std::ostringstream o;
  o << "k " << e.sigmas << ", envelope " << (e.farther_bands ? "both ways" : "outward") << ", onset " << e.onset_fraction
    << ", gap " << e.gap_rows << ", min pixels " << e.min_pixels;
  return o.str();
}

PreprocessConfig preprocessFor(const EchoSetting& e) {
  PreprocessConfig pre;
  pre.detection.detector = DetectorKind::kNoiseFloor;
  pre.detection.threshold_sigmas = e.sigmas;
  pre.detection.envelope_from_farther_bands = e.farther_bands;
  pre.detection.echo_onset_fraction = e.onset_fraction;
  pre.detection.echo_gap_rows = e.gap_rows;
  pre.detection.min_echo_pixels = e.min_pixels;
  return pre;
}

// Leave-one-frame-out choice of the detector's optional steps: for each frame, the setting of the grid
// with the largest (detected − early) rate on the OTHER frames is scored on it. The grid is ordered
// from the simplest setting on and ties keep the earlier one (fewer steps switched on).
nlohmann::json echoDetectorLeaveOneOut(const std::vector<Frame>& frames, const EvalCommand& c, std::ostream& md) {
  std::vector<EchoSetting> grid;
  for (double k : c.lofo_sigmas)
    for (bool farther : {true, false})
      for (double f : c.lofo_onset_fractions)
        for (int gap : c.lofo_gap_rows)
          for (int n : c.lofo_min_pixels) {
            if (f == 0.0 && gap != c.lofo_gap_rows.front()) continue;  // the gap matters only with the onset step
            grid.push_back({k, farther, f, gap, n});
          }
  // score[g][i]: setting g on frame i.
  std::vector<std::vector<eval::FirstReturnScore>> score(grid.size());
  for (size_t g = 0; g < grid.size(); ++g) {
    const PreprocessConfig pre = preprocessFor(grid[g]);
    for (const auto& f : frames) score[g].push_back(eval::scoreFirstReturns(detectorMask(f.image, pre), 1e-9, f.first_return, c.tolerance));
  }
  auto objective = [](const eval::FirstReturnScore& s) { return s.detectionRate() - s.earlyRate(); };
  auto trainingScore = [&](size_t g, size_t left_out) {
    eval::FirstReturnScore t;
    for (size_t i = 0; i < frames.size(); ++i)
      if (i != left_out) t += score[g][i];
    return t;
  };
  nlohmann::json out;
  md << "Return detector's optional steps chosen leave-one-frame-out (grid: threshold_sigmas × envelope × "
        "echo_onset_fraction × echo_gap_rows × min_echo_pixels, "
     << grid.size()
     << " settings; chosen by detected − early on the other frames):\n\n"
     << "| left out | annotated beams | chosen on the others | others: detected / early | left out: detected / early / missed |\n"
     << "|---|---|---|---|---|\n";
  eval::FirstReturnScore held;
  for (size_t i = 0; i < frames.size(); ++i) {
    size_t best = 0;
    for (size_t g = 1; g < grid.size(); ++g)
      if (objective(trainingScore(g, i)) > objective(trainingScore(best, i))) best = g;
    const eval::FirstReturnScore train = trainingScore(best, i), s = score[best][i];
    held += s;
    md << "| " << fs::path(frames[i].raw_path).filename().string() << " | " << s.annotated_beams << " | " << describe(grid[best])
       << " | " << pct(train.detectionRate()) << " / " << pct(train.earlyRate()) << " | " << s.detected << " / " << s.early
       << " / " << s.missed << " |\n";
    out["folds"].push_back({{"left_out", frames[i].raw_path},
                            {"chosen", {{"threshold_sigmas", grid[best].sigmas},
                                        {"envelope_from_farther_bands", grid[best].farther_bands},
                                        {"echo_onset_fraction", grid[best].onset_fraction},
                                        {"echo_gap_rows", grid[best].gap_rows},
                                        {"min_echo_pixels", grid[best].min_pixels}}},
                            {"training", scoreJson(train)},
                            {"left_out_score", scoreJson(s)}});
  }
  md << "\nLeft-out frames pooled: " << held.detected << " of " << held.annotated_beams << " beams detected ("
     << pct(held.detectionRate()) << "), " << held.early << " early (" << pct(held.earlyRate()) << "), " << held.missed
     << " missed.\n\n";
  out["held_out"] = scoreJson(held);
  // Every frame, the best five settings of the grid (an in-sample view, for comparison only).
  std::vector<size_t> order(grid.size());
  for (size_t g = 0; g < grid.size(); ++g) order[g] = g;
  auto all = [&](size_t g) { return trainingScore(g, frames.size()); };
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) { return objective(all(a)) > objective(all(b)); });
  md << "In-sample (every frame, not a held-out figure), the best settings of the grid:\n\n"
     << "| setting | detected | early | missed | pixel false-alarm rate in front |\n|---|---|---|---|---|\n";
  for (size_t n = 0; n < std::min<size_t>(5, order.size()); ++n) {
    const eval::FirstReturnScore t = all(order[n]);
    md << "| " << describe(grid[order[n]]) << " | " << pct(t.detectionRate()) << " | " << pct(t.earlyRate()) << " | "
       << pct(static_cast<double>(t.missed) / static_cast<double>(std::max(t.annotated_beams, 1L))) << " | "
       << pct2(t.pixelFalseAlarmRate()) << " |\n";
  }
  md << "\n";
  return out;
}

nlohmann::json evalDidson(const EvalCommand& c, std::ostream& md) {
  const std::string& dir = c.didson_dir;
  const auto background = io::listPngFiles(dir + "/background");
  const auto frames = loadDidsonTest(dir);
  const io::GreyPng first = io::readGreyPng(background.front());
  const model::IntensityBinning binning = io::parseBinning(c.bins, first.bit_depth);
  nlohmann::json out;
  out["background_images"] = background.size();
  out["bit_depth"] = first.bit_depth;
  out["rows"] = first.image.rows();
  out["cols"] = first.image.cols();
  out["bin_edges"] = binning.edges();
  md << "### DIDSON hull: first-return detection, leave-one-frame-out\n\n"
     << background.size() << " noise frames (" << first.bit_depth << "-bit, " << first.image.rows() << " range bins × "
     << first.image.cols() << " beams), " << frames.size() << " test frames, " << binning.bins()
     << " bins, floor " << c.floor << ", prior weight " << c.prior_weight << ", object bins outside noise "
     << (c.outside_noise ? "on" : "off") << ", tolerance ±" << c.tolerance << " range bins.\n\n";
  md << "| frame | annotated pixels | annotated beams | alpha constant |\n|---|---|---|---|\n";
  for (const auto& f : frames) {
    long beams = 0;
    for (int r : f.first_return) beams += r >= 0;
    md << "| " << fs::path(f.raw_path).filename().string() << " | " << f.annotated_pixels << " | " << beams << " | "
       << (f.alpha_constant ? "yes" : "no") << " |\n";
    out["frames"].push_back({{"file", f.raw_path}, {"annotated_pixels", f.annotated_pixels}, {"annotated_beams", beams},
                             {"alpha_constant", f.alpha_constant}});
  }
  md << "\n";

  // The floored image does not depend on the model.
  md << "Floored raw image (detection = intensity ≥ T), all folds pooled:\n\n"
     << "| T | detected | early (false alarm before return) | missed | pixel false-alarm rate in front | unannotated beams with a detection |\n"
     << "|---|---|---|---|---|---|\n";
  for (double t : c.floor_thresholds) {
    eval::FirstReturnScore total;
    for (const auto& f : frames) total += eval::scoreFirstReturns(floorImage(f.image, t), t > 0 ? 1e-9 : 0.0, f.first_return, c.tolerance);
    md << "| " << t << " | " << pct(total.detectionRate()) << " | " << pct(total.earlyRate()) << " | "
       << pct(static_cast<double>(total.missed) / static_cast<double>(std::max(total.annotated_beams, 1L))) << " | "
       << pct2(total.pixelFalseAlarmRate()) << " | " << total.unannotated_with_detection << " / " << total.unannotated_beams << " |\n";
    out["floor"].push_back({{"threshold", t}, {"score", scoreJson(total)}});
  }
  md << "\n";

  md << "Return detector of `sonarmap map` (default pooling " << PreprocessConfig{}.downsample << " × "
     << PreprocessConfig{}.downsample << ", noise_floor; first row = the defaults), all frames:\n\n"
     << "| threshold_sigmas | detected | early (false alarm before return) | missed | pixel false-alarm rate in front | unannotated beams with a detection |\n"
     << "|---|---|---|---|---|---|\n";
  for (double k : sigmaSweep(c.detector_sigmas)) {
    PreprocessConfig pre;
    pre.detection.detector = DetectorKind::kNoiseFloor;  // these rows are the noise-floor detector, whatever the default
    pre.detection.threshold_sigmas = k;
    eval::FirstReturnScore total;
    for (const auto& f : frames) total += eval::scoreFirstReturns(detectorMask(f.image, pre), 1e-9, f.first_return, c.tolerance);
    md << "| " << k << (k == PreprocessConfig{}.detection.threshold_sigmas ? " (default)" : "") << " | "
       << pct(total.detectionRate()) << " | " << pct(total.earlyRate()) << " | "
       << pct(static_cast<double>(total.missed) / static_cast<double>(std::max(total.annotated_beams, 1L))) << " | "
       << pct2(total.pixelFalseAlarmRate()) << " | " << total.unannotated_with_detection << " / " << total.unannotated_beams << " |\n";
    out["detector"].push_back({{"threshold_sigmas", k}, {"score", scoreJson(total)}});
  }
  md << "\n";

  out["echo_detector_lofo"] = echoDetectorLeaveOneOut(frames, c, md);

  for (const auto& cell_spec : c.cells) {
    model::CellGrid grid{first.image.rows(), first.image.cols(), 1, 1};
    std::tie(grid.cell_range_bins, grid.cell_beams) = io::parseCellSize(cell_spec);
    grid.validate();
    model::HistogramAccumulator noise_counts(grid, binning);
    io::addImageFiles(noise_counts, background, first.bit_depth);
    const model::NoiseModel noise = model::buildNoiseModel(noise_counts);
    std::vector<eval::FirstReturnScore> totals(c.bayes_thresholds.size());
    nlohmann::json folds = nlohmann::json::array();
    double evidence = 0;
    for (size_t k = 0; k < frames.size(); ++k) {
      model::HistogramAccumulator objects(grid, binning);
      for (size_t i = 0; i < frames.size(); ++i)
        if (i != k) objects.add(frames[i].image);
      model::DetectionConfig cfg;
      cfg.prior_weight = c.prior_weight;
      cfg.object_bins_outside_noise = c.outside_noise;
      model::DetectionModel det = model::buildDetectionModel(objects, noise, cfg);
      evidence += static_cast<double>(det.cells_with_evidence) / grid.cells();
      const model::LearnedModel m(noise, std::move(det), c.floor);
      const PolarImage bayes = m.bayesianImage(frames[k].image);
      nlohmann::json fold{{"left_out", frames[k].raw_path}};
      for (size_t t = 0; t < c.bayes_thresholds.size(); ++t) {
        const auto s = eval::scoreFirstReturns(bayes, c.bayes_thresholds[t], frames[k].first_return, c.tolerance);
        totals[t] += s;
        fold["bayes"].push_back({{"threshold", c.bayes_thresholds[t]}, {"score", scoreJson(s)}});
      }
      folds.push_back(fold);
    }
    md << "Bayesian image, cells " << grid.cell_range_bins << " × " << grid.cell_beams
       << " (range bins × beams), detection = Bayesian probability ≥ t; cells with object evidence: "
       << pct(evidence / static_cast<double>(frames.size())) << " (mean over folds):\n\n"
       << "| t | detected | early (false alarm before return) | missed | pixel false-alarm rate in front | unannotated beams with a detection |\n"
       << "|---|---|---|---|---|---|\n";
    nlohmann::json rows = nlohmann::json::array();
    for (size_t t = 0; t < c.bayes_thresholds.size(); ++t) {
      const auto& s = totals[t];
      md << "| " << c.bayes_thresholds[t] << " | " << pct(s.detectionRate()) << " | " << pct(s.earlyRate()) << " | "
         << pct(static_cast<double>(s.missed) / static_cast<double>(std::max(s.annotated_beams, 1L))) << " | "
         << pct2(s.pixelFalseAlarmRate()) << " | " << s.unannotated_with_detection << " / " << s.unannotated_beams << " |\n";
      rows.push_back({{"threshold", c.bayes_thresholds[t]}, {"score", scoreJson(s)}});
    }
    md << "\n";
    out["bayes"].push_back({{"cell", {grid.cell_range_bins, grid.cell_beams}}, {"totals", rows}, {"folds", folds}});
  }
  return out;
}

nlohmann::json evalAris(const EvalCommand& c, std::ostream& md) {
  const auto images = io::listPngFiles(c.aris_dir + "/Images");
  std::vector<PolarImage> im, mask;
  for (const auto& path : images) {
    const std::string mpath = c.aris_dir + "/Masks/" + fs::path(path).filename().string();
    im.push_back(io::readGreyPng(path).image);
    mask.push_back(io::readGreyPng(mpath).image);
    if (mask.back().rows() != im.back().rows() || mask.back().cols() != im.back().cols())
      throw std::runtime_error(mpath + ": mask size differs from " + path);
    if (im.back().rows() != im.front().rows() || im.back().cols() != im.front().cols())
      throw std::runtime_error(path + ": image size differs from " + images.front());
    for (float v : mask.back().data())
      if (v < 0 || v > 11 || v != std::floor(v)) throw std::runtime_error(mpath + ": label " + std::to_string(v) + " outside 0…11");
  }
  // The fan: pixels non-zero in at least one image (outside it the Cartesian image is always 0).
  std::vector<bool> fan(im.front().data().size(), false);
  for (const auto& x : im)
    for (size_t i = 0; i < fan.size(); ++i) fan[i] = fan[i] || x.data()[i] != 0.0f;
  long fan_pixels = 0;
  for (bool f : fan) fan_pixels += f;
  nlohmann::json out;
  out["images"] = images.size();
  out["fan_pixels"] = fan_pixels;
  out["image_pixels"] = im.front().data().size();
  long objects = 0, walls = 0, bg = 0, bg_fan = 0;
  for (const auto& m : mask)
    for (size_t i = 0; i < m.data().size(); ++i) {
      const float l = m.data()[i];
      objects += l >= 1 && l <= 10;
      walls += l == 11;
      bg += l == 0;
      bg_fan += l == 0 && fan[i];
    }
  out["pixels"] = {{"object", objects}, {"wall", walls}, {"background", bg}, {"background_in_fan", bg_fan}};
  md << "### ARIS water tank: flooring\n\n" << images.size() << " images " << im.front().cols() << " × " << im.front().rows()
     << "; object pixels (labels 1–10) " << objects << ", wall pixels (11) " << walls << ", background pixels (0) " << bg
     << ", of which inside the fan " << bg_fan << " (fan = pixels non-zero in at least one image: " << fan_pixels << " of "
     << im.front().data().size() << ").\n\n"
     << "| T | object pixels kept | wall pixels kept | background removed (all) | background removed (inside fan) |\n"
     << "|---|---|---|---|---|\n";
  for (double t : c.aris_thresholds) {
    long ok = 0, wk = 0, br = 0, bfr = 0;
    for (size_t k = 0; k < im.size(); ++k)
      for (size_t i = 0; i < im[k].data().size(); ++i) {
        const float l = mask[k].data()[i];
        const bool kept = im[k].data()[i] >= t;  // flooring [A 4.1]: below T becomes 0
        ok += kept && l >= 1 && l <= 10;
        wk += kept && l == 11;
        br += !kept && l == 0;
        bfr += !kept && l == 0 && fan[i];
      }
    auto frac = [](long a, long b) { return b ? static_cast<double>(a) / static_cast<double>(b) : 0.0; };
    md << "| " << t << " | " << pct(frac(ok, objects)) << " | " << pct(frac(wk, walls)) << " | " << pct(frac(br, bg)) << " | "
       << pct(frac(bfr, bg_fan)) << " |\n";
    out["floor"].push_back({{"threshold", t},
                            {"object_kept", frac(ok, objects)},
                            {"wall_kept", frac(wk, walls)},
                            {"background_removed", frac(br, bg)},
                            {"background_in_fan_removed", frac(bfr, bg_fan)}});
  }
  md << "\n";
  md << "Return detector of `sonarmap map` on the Cartesian images (rows as range bands; default pooling; first row = the defaults):\n\n"
     << "| threshold_sigmas (or setting) | object pixels kept | wall pixels kept | background removed (all) | background removed (inside fan) |\n"
     << "|---|---|---|---|---|\n";
  // The sigma sweep, then the optional steps (docs/detection.md §9): the outward envelope alone and
  // the setting chosen on the DIDSON frames (configs/didson_first_return.yaml).
  std::vector<std::pair<std::string, PreprocessConfig>> rows;
  for (double k : sigmaSweep(c.detector_sigmas)) {
    PreprocessConfig pre;
    pre.detection.detector = DetectorKind::kNoiseFloor;  // these rows are the noise-floor detector, whatever the default
    pre.detection.threshold_sigmas = k;
    std::ostringstream name;
    name << k << (k == PreprocessConfig{}.detection.threshold_sigmas ? " (default)" : "");
    rows.emplace_back(name.str(), pre);
  }
  const double k0 = PreprocessConfig{}.detection.threshold_sigmas;
  const EchoSetting outward{k0, false, 0.0, DetectionConfig{}.echo_gap_rows, 0}, didson{4.0, false, 0.9, 2, 8};
  rows.emplace_back(describe(outward), preprocessFor(outward));
  rows.emplace_back(describe(didson) + " (configs/didson_first_return.yaml)", preprocessFor(didson));
  for (const auto& [row_name, pre] : rows) {
    long ok = 0, wk = 0, br = 0, bfr = 0;
    for (size_t n = 0; n < im.size(); ++n) {
      const PolarImage det = detectorMask(im[n], pre);
      for (size_t i = 0; i < im[n].data().size(); ++i) {
        const float l = mask[n].data()[i];
        const bool kept = det.data()[i] != 0.0f;
        ok += kept && l >= 1 && l <= 10;
        wk += kept && l == 11;
        br += !kept && l == 0;
        bfr += !kept && l == 0 && fan[i];
      }
    }
    auto frac = [](long a, long b) { return b ? static_cast<double>(a) / static_cast<double>(b) : 0.0; };
    md << "| " << row_name << " | " << pct(frac(ok, objects))
       << " | " << pct(frac(wk, walls)) << " | " << pct(frac(br, bg)) << " | " << pct(frac(bfr, bg_fan)) << " |\n";
    out["detector"].push_back({{"setting", row_name},
                               {"threshold_sigmas", pre.detection.threshold_sigmas},
                               {"object_kept", frac(ok, objects)},
                               {"wall_kept", frac(wk, walls)},
                               {"background_removed", frac(br, bg)},
                               {"background_in_fan_removed", frac(bfr, bg_fan)}});
  }
  md << "\n";
  return out;
}

int run(const EvalCommand& c) {
  if (c.didson_dir.empty() && c.aris_dir.empty()) throw std::invalid_argument("give --didson DIR and/or --aris DIR");
  nlohmann::json report;
  std::ostringstream md;
  if (!c.didson_dir.empty()) report["didson"] = evalDidson(c, md);
  if (!c.aris_dir.empty()) report["aris"] = evalAris(c, md);
  std::cout << md.str();
  if (!c.json_out.empty()) {
    const fs::path p(c.json_out);
    if (p.has_parent_path()) fs::create_directories(p.parent_path());
    io::writeFileAtomically(c.json_out, [&](std::ostream& o) { o << report.dump(2) << "\n"; });
  }
  return 0;
}

const bool registered = registerCommand(
    "learned-eval", "Evaluate learned noise/detection models and flooring on the real DIDSON and ARIS data",
    [](CLI::App& sub) -> std::function<int()> {
      auto c = std::make_shared<EvalCommand>();
      sub.add_option("--didson", c->didson_dir, "didson_hull directory (background/, test/, test/annotated/)");
      sub.add_option("--aris", c->aris_dir, "aris_watertank directory (Images/, Masks/)");
      sub.add_option("--json", c->json_out, "Also write every number (per fold) as JSON");
      sub.add_option("--cell", c->cells, "Cell sizes R,B to evaluate (repeatable)")->capture_default_str();
      sub.add_option("--bins", c->bins, "Bins (see `sonarmap calibrate --help`)")->capture_default_str();
      sub.add_option("--floor", c->floor, "Probability floor of the lookup")->capture_default_str();
      sub.add_option("--prior-weight", c->prior_weight, "Pooled-histogram pseudo-samples per cell (0 = source B)")
          ->capture_default_str();
      sub.add_flag("--object-bins-outside-noise", c->outside_noise,
                   "Zero the detection histogram in bins the noise histogram has (not in source B)");
      sub.add_option("--tolerance", c->tolerance, "Range bins either side of the annotated return that count as detected")
          ->capture_default_str();
      sub.add_option("--floor-thresholds", c->floor_thresholds, "DIDSON flooring thresholds")->capture_default_str();
      sub.add_option("--bayes-thresholds", c->bayes_thresholds, "Bayesian-image thresholds")->capture_default_str();
      sub.add_option("--aris-thresholds", c->aris_thresholds, "ARIS flooring thresholds")->capture_default_str();
      sub.add_option("--detector-sigmas", c->detector_sigmas, "threshold_sigmas of the return detector to evaluate besides the default")
          ->capture_default_str();
      sub.add_option("--lofo-sigmas", c->lofo_sigmas, "Leave-one-frame-out grid: threshold_sigmas")->capture_default_str();
      sub.add_option("--lofo-onset-fractions", c->lofo_onset_fractions, "Leave-one-frame-out grid: echo_onset_fraction")
          ->capture_default_str();
      sub.add_option("--lofo-gap-rows", c->lofo_gap_rows, "Leave-one-frame-out grid: echo_gap_rows")->capture_default_str();
      sub.add_option("--lofo-min-pixels", c->lofo_min_pixels, "Leave-one-frame-out grid: min_echo_pixels")->capture_default_str();
      return [c] { return run(*c); };
    });

}  // namespace
}  // namespace sonarmap::cli
