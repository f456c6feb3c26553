// Source B's learned models on the real DIDSON hull data (tests/data/didson_hull): the files
// are what we think they are, and the leave-one-frame-out pipeline of `sonarmap learned-eval`
// gives the numbers docs/learned_models.md reports.
#include <gtest/gtest.h>

#include <filesystem>

#include "sonarmap/eval/first_return_score.h"
#include "sonarmap/image/preprocess.h"
#include "sonarmap/io/learned_model_file.h"
#include "sonarmap/io/png_image.h"
#include "sonarmap/model/learned_model.h"
#include "test_data.h"

namespace sonarmap::model {
namespace {

using eval::FirstReturnScore;
using eval::firstNonZeroRowPerColumn;
using eval::scoreFirstReturns;

const std::string kDir = std::string(SONARMAP_TEST_DATA_DIR) + "/didson_hull";

struct Frame {
  PolarImage image;
  std::vector<int> first_return;
  long annotated_pixels = 0;
};

class DidsonHull : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    if (!std::filesystem::is_directory(kDir)) return;  // SetUp() fails every test with the reason
    background_ = io::listPngFiles(kDir + "/background");
    for (const auto& raw : io::listPngFiles(kDir + "/test")) {
      std::string stem = std::filesystem::path(raw).stem().string();
      stem.resize(stem.size() - 4);  // "_raw"
      const std::string ann = kDir + "/test/annotated/" + stem + "_annotated.png";
      Frame f;
      f.image = io::readGreyPng(raw).image;
      const PolarImage mask = io::readGreyPng(ann).image;
      f.annotated_pixels = static_cast<long>(mask.countNonZero());
      f.first_return = firstNonZeroRowPerColumn(mask);
      frames_.push_back(std::move(f));
    }
  }
  void SetUp() override {
    // The data is part of the checkout: its absence is a failure, never a skip.
    ASSERT_TRUE(std::filesystem::is_directory(kDir)) << "test data missing: " << kDir << " (see tests/data/README.md)";
    ASSERT_EQ(background_.size(), 116u) << kDir;
    ASSERT_EQ(frames_.size(), 5u) << kDir;
  }

  // Leave-one-frame-out Bayesian-image score, as `sonarmap learned-eval` computes it.
  static FirstReturnScore leaveOneOut(CellGrid grid, double threshold, DetectionConfig cfg = {}) {
    const auto binning = IntensityBinning::uniform8Bit();
    HistogramAccumulator noise_counts(grid, binning);
    io::addImageFiles(noise_counts, background_, 8);
    const NoiseModel noise = buildNoiseModel(noise_counts);
    FirstReturnScore total;
    for (size_t k = 0; k < frames_.size(); ++k) {
      HistogramAccumulator objects(grid, binning);
      for (size_t i = 0; i < frames_.size(); ++i)
        if (i != k) objects.add(frames_[i].image);
      const LearnedModel m(noise, buildDetectionModel(objects, noise, cfg), 1e-4);
      total += scoreFirstReturns(m.bayesianImage(frames_[k].image), threshold, frames_[k].first_return);
    }
    return total;
  }
  static FirstReturnScore floored(double t) {
    FirstReturnScore total;
    for (const auto& f : frames_) total += scoreFirstReturns(floorImage(f.image, t), 1e-9, f.first_return);
    return total;
  }

  static inline std::vector<std::string> background_;
  static inline std::vector<Frame> frames_;
};

TEST_F(DidsonHull, FilesAreWhatTheEvaluationAssumes) {
  ASSERT_EQ(background_.size(), 116u);
  ASSERT_EQ(frames_.size(), 5u);
  // 8-bit, 512 range bins (rows) × 96 beams (columns).
  const auto png = io::readGreyPng(background_.front());
  EXPECT_EQ(png.bit_depth, 8);
  EXPECT_EQ(png.image.rows(), 512);
  EXPECT_EQ(png.image.cols(), 96);
  // Exactly one annotated pixel per annotated beam; the second frame has no annotation at all.
  const long expected[5] = {29, 0, 94, 53, 96};
  for (size_t k = 0; k < 5; ++k) {
    long beams = 0;
    for (int r : frames_[k].first_return) beams += r >= 0;
    EXPECT_EQ(frames_[k].annotated_pixels, expected[k]) << k;
    EXPECT_EQ(beams, expected[k]) << k;
  }
  // The annotation is in the grey channel: alpha is 255 everywhere (the data README says alpha).
  const PolarImage alpha = io::readPngAlpha(test::testData("didson_hull/test/annotated/1468970745714629_annotated.png"));
  EXPECT_EQ(alpha.countNonZero(), alpha.data().size());
}

TEST_F(DidsonHull, RowZeroIsTheNearestRangeBin) {
  // Searching from row 0, a fixed threshold finds the annotated first return on most beams;
  // searching from the last row it would not. 150 of 272 at T = 50 (docs/learned_models.md).
  const auto s = floored(50);
  EXPECT_EQ(s.annotated_beams, 272);
  EXPECT_EQ(s.detected, 150);
  // Noise is brighter near the sonar (near field): mean of rows 0–63 above rows 448–511.
  const auto png = io::readGreyPng(background_.front());
  double near = 0, far = 0;
  for (int r = 0; r < 64; ++r)
    for (int c = 0; c < 96; ++c) {
      near += png.image.at(r, c);
      far += png.image.at(511 - r, c);
    }
  EXPECT_GT(near, 2.0 * far);
}

TEST_F(DidsonHull, BackgroundNoiseStaysInTheLowBins) {
  // Of 5.7 million background values, 90 are in 48…63 and one in 64…79, none higher: the noise
  // model gives bright values (≥ 80) only the floor everywhere.
  HistogramAccumulator acc(CellGrid{512, 96, 512, 96}, IntensityBinning::uniform8Bit());
  io::addImageFiles(acc, background_, 8);
  EXPECT_EQ(acc.count(0, 3), 90.0);
  EXPECT_EQ(acc.count(0, 4), 1.0);
  for (int b = 5; b < 16; ++b) EXPECT_EQ(acc.count(0, b), 0.0) << b;
  EXPECT_EQ(acc.cellTotal(0), 116.0 * 512 * 96);
}

TEST_F(DidsonHull, BayesianDetectorBeatsTrivialDetectorsButNotTheBestFloor) {
  // Source B's defaults, 32 × 8 cells, t = 0.99: 87 of 272 first returns (32 %).
  const auto bayes = leaveOneOut(CellGrid{512, 96, 32, 8}, 0.99);
  EXPECT_EQ(bayes.annotated_beams, 272);
  EXPECT_EQ(bayes.detected, 87);
  // Trivial detectors: everything above the lowest floor (T = 10) finds no first return (the water
  // column is full of noise ≥ 10); the Bayesian image does better and has far fewer false alarms.
  const auto trivial = floored(10);
  EXPECT_EQ(trivial.detected, 0);
  EXPECT_GT(bayes.detectionRate(), 0.25);
  EXPECT_LT(bayes.pixelFalseAlarmRate(), 0.15 * trivial.pixelFalseAlarmRate());  // 1.5 % vs 14.4 %
  // …but a plain floor at T = 80 finds twice as many (180 of 272): the noise of the test frames
  // is brighter than that of background/, so the noise model calls their water column "object".
  EXPECT_GT(floored(80).detected, 2 * bayes.detected);
}

}  // namespace
}  // namespace sonarmap::model
