// Learned noise/detection models of source B (III.D) on synthetic data with known answers.
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>

#include <unistd.h>

#include "sonarmap/eval/first_return_score.h"
#include "sonarmap/io/learned_model_file.h"
#include "sonarmap/model/learned_model.h"

namespace sonarmap::model {
namespace {

using eval::FirstReturnScore;
using eval::firstNonZeroRowPerColumn;
using eval::scoreFirstReturns;

// Binning with bins [0,10), [10,20), … so that value 10·b + 5 falls in bin b.
IntensityBinning tens(int bins) { return IntensityBinning::uniform(0.0, 10.0 * bins, bins); }
float inBin(int b) { return static_cast<float>(10 * b + 5); }

TEST(IntensityBinning, SourceB16BitLayoutHasExactEdges) {
  const auto b = IntensityBinning::sourceB16Bit();
  ASSERT_EQ(b.bins(), 25);
  const auto& e = b.edges();
  ASSERT_EQ(e.size(), 26u);
  EXPECT_EQ(e[0], 0.0);
  EXPECT_EQ(e[1], 80.0);
  EXPECT_EQ(e[24], 3920.0);
  EXPECT_EQ(e[25], 65535.0);
  for (int k = 1; k <= 23; ++k) EXPECT_NEAR(e[static_cast<size_t>(k) + 1] - e[static_cast<size_t>(k)], 3840.0 / 23.0, 1e-9) << k;
  EXPECT_EQ(b.binOf(0), 0);
  EXPECT_EQ(b.binOf(79.999), 0);
  EXPECT_EQ(b.binOf(80), 1);
  EXPECT_EQ(b.binOf(3919.99), 23);
  EXPECT_EQ(b.binOf(3920), 24);
  EXPECT_EQ(b.binOf(3958), 24);  // B's largest noise value lands in the last bin
  EXPECT_EQ(b.binOf(65535), 24);
  EXPECT_EQ(b.binOf(65536), -1);
  EXPECT_EQ(b.binOf(-1), -1);
  EXPECT_EQ(b.binOf(std::nan("")), -1);
}

TEST(IntensityBinning, FromCentresReproducesMatlabHistOfSourceBCode) {
  std::vector<double> centres;
  for (int i = 0; i < 25; ++i) centres.push_back(4000.0 * i / 24.0);  // linspace(0, 4000, 25)
  const auto b = IntensityBinning::fromCentres(centres, 0.0, 65535.0);
  ASSERT_EQ(b.bins(), 25);
  EXPECT_NEAR(b.edges()[1], 83.333333, 1e-5);
  EXPECT_NEAR(b.edges()[24], 3916.666667, 1e-5);
  EXPECT_EQ(b.binOf(83.0), 0);
  EXPECT_EQ(b.binOf(84.0), 1);
}

TEST(IntensityBinning, EightBitDefaultAndValidation) {
  const auto b = IntensityBinning::uniform8Bit();
  ASSERT_EQ(b.bins(), 16);
  EXPECT_EQ(b.binOf(0), 0);
  EXPECT_EQ(b.binOf(15), 0);
  EXPECT_EQ(b.binOf(16), 1);
  EXPECT_EQ(b.binOf(255), 15);
  EXPECT_EQ(b.binOf(256), 15);  // the top edge is inclusive
  EXPECT_THROW(IntensityBinning({1.0}), std::invalid_argument);
  EXPECT_THROW(IntensityBinning({0.0, 2.0, 2.0}), std::invalid_argument);
  EXPECT_THROW(IntensityBinning::uniform(0, 1, 0), std::invalid_argument);
}

TEST(CellGrid, RaggedEdgesPoolIntoPartialCells) {
  const CellGrid g{5, 7, 2, 3};
  EXPECT_EQ(g.cellRows(), 3);
  EXPECT_EQ(g.cellCols(), 3);
  EXPECT_EQ(g.cellOf(0, 0), 0);
  EXPECT_EQ(g.cellOf(1, 2), 0);
  EXPECT_EQ(g.cellOf(4, 6), 8);
  EXPECT_EQ(g.cellOf(2, 3), 4);
  EXPECT_THROW((CellGrid{0, 1, 1, 1}.validate()), std::invalid_argument);
  EXPECT_THROW((CellGrid{1, 1, 0, 1}.validate()), std::invalid_argument);
}

// Exact per-pixel histograms: pixel (r, c) cycles through a pattern whose bin frequencies we know.
TEST(NoiseModel, DeterministicImagesGiveTheirExactHistogram) {
  const CellGrid grid{2, 3, 1, 1};
  HistogramAccumulator acc(grid, tens(6));
  // Pixel p (= r·3 + c) takes bin p % 3 in 3 of 4 images and bin 5 in the 4th.
  for (int i = 0; i < 40; ++i) {
    PolarImage im(2, 3);
    for (int r = 0; r < 2; ++r)
      for (int c = 0; c < 3; ++c) im.at(r, c) = inBin(i % 4 == 3 ? 5 : (r * 3 + c) % 3);
    acc.add(im);
  }
  const NoiseModel m = buildNoiseModel(acc);
  for (int p = 0; p < 6; ++p) {
    EXPECT_DOUBLE_EQ(m.samples[static_cast<size_t>(p)], 40.0);
    for (int b = 0; b < 6; ++b) {
      const double expected = (b == p % 3 ? 0.75 : 0.0) + (b == 5 ? 0.25 : 0.0);
      EXPECT_DOUBLE_EQ(m.distribution.probability(p, b), expected) << "pixel " << p << " bin " << b;
    }
  }
}

// Random draws from a known per-pixel distribution converge to it; cells pool their pixels.
TEST(NoiseModel, RandomDrawsConvergeToTheDistributionPerPixelAndPerCell) {
  const CellGrid pixels{4, 4, 1, 1};
  const CellGrid cells{4, 4, 2, 4};  // two cells: rows 0–1, rows 2–3
  HistogramAccumulator per_pixel(pixels, IntensityBinning::uniform8Bit());
  HistogramAccumulator per_cell(cells, IntensityBinning::uniform8Bit());
  std::mt19937 rng(7);
  // Near rows: bins 0/1/2 with 0.5/0.3/0.2; far rows: a Gaussian in value, mean 8, sd 4 (bins 0/1).
  std::discrete_distribution<int> near_bins{0.5, 0.3, 0.2};
  std::normal_distribution<double> far(8.0, 4.0);
  const int n = 20000;
  for (int i = 0; i < n; ++i) {
    PolarImage im(4, 4);
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c)
        im.at(r, c) = r < 2 ? static_cast<float>(16 * near_bins(rng) + 3) : static_cast<float>(std::clamp(std::round(far(rng)), 0.0, 255.0));
    per_pixel.add(im);
    per_cell.add(im);
  }
  const auto mp = buildNoiseModel(per_pixel);
  const auto mc = buildNoiseModel(per_cell);
  // P(bin 0) for the far rows: P(round(x) < 16) with the clamp at 0, x ~ N(8, 4) → Φ((15.5 − 8)/4).
  const double far0 = 0.5 * std::erfc(-(15.5 - 8.0) / 4.0 / std::sqrt(2.0));
  for (int c = 0; c < 4; ++c) {
    EXPECT_NEAR(mp.distribution.probability(pixels.cellOf(0, c), 0), 0.5, 0.015);
    EXPECT_NEAR(mp.distribution.probability(pixels.cellOf(1, c), 1), 0.3, 0.015);
    EXPECT_NEAR(mp.distribution.probability(pixels.cellOf(1, c), 2), 0.2, 0.015);
    EXPECT_EQ(mp.distribution.probability(pixels.cellOf(1, c), 3), 0.0);
    EXPECT_NEAR(mp.distribution.probability(pixels.cellOf(3, c), 0), far0, 0.015);
  }
  EXPECT_NEAR(mc.distribution.probability(0, 0), 0.5, 0.005);
  EXPECT_NEAR(mc.distribution.probability(1, 0), far0, 0.005);
  EXPECT_DOUBLE_EQ(mc.samples[0], 8.0 * n);
}

// Object images that are an exact mixture 0.6·noise + 0.4·object with disjoint supports: the
// eight steps recover P(value|obj), P(no object) = 0.6 and k = 0.4/0.6 exactly.
TEST(DetectionModel, EightStepsRecoverTheObjectDistributionOfAKnownMixture) {
  const CellGrid grid{1, 2, 1, 1};
  const auto bins = tens(8);
  HistogramAccumulator noise(grid, bins), objects(grid, bins);
  // Noise: bins 0/1/2 with 0.5/0.3/0.2 (10 images repeat the pattern 5, 3, 2).
  const int noise_pattern[10] = {0, 0, 0, 0, 0, 1, 1, 1, 2, 2};
  for (int i = 0; i < 100; ++i) {
    PolarImage im(1, 2, inBin(noise_pattern[i % 10]));
    noise.add(im);
  }
  // Object images: 60 noise draws with the noise pattern, 40 object draws: bin 5 (25 %), bin 6 (75 %).
  for (int i = 0; i < 100; ++i) {
    PolarImage im(1, 2);
    const float v = i < 60 ? inBin(noise_pattern[i % 10]) : inBin((i - 60) % 4 == 0 ? 5 : 6);
    im.at(0, 0) = v;
    im.at(0, 1) = inBin(noise_pattern[i % 10]);  // pixel 1 never sees an object
    objects.add(im);
  }
  const NoiseModel nm = buildNoiseModel(noise);
  const DetectionModel dm = buildDetectionModel(objects, nm);
  const auto& info = dm.info[0];
  EXPECT_FALSE(info.fallback);
  EXPECT_NEAR(info.p_no_object, 0.6, 1e-12);
  EXPECT_NEAR(info.object_weight, 0.4 / 0.6, 1e-12);
  EXPECT_NEAR(info.step8_l1, 0.0, 1e-12);
  const double expected[8] = {0, 0, 0, 0, 0, 0.25, 0.75, 0};
  for (int b = 0; b < 8; ++b) EXPECT_NEAR(dm.distribution.probability(0, b), expected[b], 1e-12) << b;
  // Pixel 1: P(value) equals the noise histogram → no evidence → the pooled histogram (= pixel 0's).
  EXPECT_TRUE(dm.info[1].fallback);
  EXPECT_EQ(dm.cells_with_evidence, 1);
  for (int b = 0; b < 8; ++b) EXPECT_NEAR(dm.distribution.probability(1, b), expected[b], 1e-12) << b;
  // With the uniform fallback pixel 1 gets 1/8 everywhere.
  DetectionConfig uniform;
  uniform.fallback = DetectionFallback::kUniform;
  const DetectionModel du = buildDetectionModel(objects, nm, uniform);
  for (int b = 0; b < 8; ++b) EXPECT_DOUBLE_EQ(du.distribution.probability(1, b), 1.0 / 8);
}

// A mixture whose object part overlaps the noise bins: step 4 over-estimates P(no object) and
// step 6 meets negative values. Hand-computed: n = (½, ½, 0, 0), P(value) = (0.3, 0.2, 0.5, 0)
// → P(no obj) = 0.5, P(v|obj)·k = (0.1, −0.1, 1, 0); clamp → (0.1, 0, 1, 0)/1.1;
// B's shift → (0.2, 0, 1.1, 0.1)/1.4.
TEST(DetectionModel, StepSixClampAndShiftOnAHandComputedCell) {
  const CellGrid grid{1, 1, 1, 1};
  const auto bins = tens(4);
  HistogramAccumulator noise(grid, bins), objects(grid, bins);
  noise.add(PolarImage(1, 1, inBin(0)));
  noise.add(PolarImage(1, 1, inBin(1)));
  const int pattern[10] = {0, 0, 0, 1, 1, 2, 2, 2, 2, 2};
  for (int b : pattern) objects.add(PolarImage(1, 1, inBin(b)));
  const NoiseModel nm = buildNoiseModel(noise);
  const DetectionModel clamp = buildDetectionModel(objects, nm);
  EXPECT_NEAR(clamp.info[0].p_no_object, 0.5, 1e-12);
  EXPECT_NEAR(clamp.info[0].object_weight, 1.1, 1e-12);
  const double c[4] = {0.1 / 1.1, 0, 1 / 1.1, 0};
  for (int b = 0; b < 4; ++b) EXPECT_NEAR(clamp.distribution.probability(0, b), c[b], 1e-12) << b;
  DetectionConfig shift;
  shift.negatives = NegativeHandling::kShift;
  const DetectionModel sh = buildDetectionModel(objects, nm, shift);
  const double s[4] = {0.2 / 1.4, 0, 1.1 / 1.4, 0.1 / 1.4};
  for (int b = 0; b < 4; ++b) EXPECT_NEAR(sh.distribution.probability(0, b), s[b], 1e-12) << b;
  // Step 8 diagnostic: P(value) vs 0.5·n + 0.5·d (clamp): |0.3−(0.25+0.05/1.1)| + |0.2−0.25| + |0.5−0.5/1.1| = 0.1.
  EXPECT_NEAR(clamp.info[0].step8_l1, (0.05 - 0.05 / 1.1) + 0.05 + (0.5 - 0.5 / 1.1), 1e-12);
}

TEST(DetectionModel, AllObjectSamplesOutsideTheNoiseBinsMeanNoNoise) {
  const CellGrid grid{1, 1, 1, 1};
  const auto bins = tens(4);
  HistogramAccumulator noise(grid, bins), objects(grid, bins);
  noise.add(PolarImage(1, 1, inBin(0)));
  objects.add(PolarImage(1, 1, inBin(3)));
  const auto dm = buildDetectionModel(objects, buildNoiseModel(noise));
  EXPECT_EQ(dm.info[0].p_no_object, 0.0);
  EXPECT_DOUBLE_EQ(dm.distribution.probability(0, 3), 1.0);
}

TEST(DetectionModel, PriorWeightMixesThePooledHistogram) {
  const CellGrid grid{1, 2, 1, 1};
  const auto bins = tens(4);
  HistogramAccumulator noise(grid, bins), objects(grid, bins);
  noise.add(PolarImage(1, 2, inBin(0)));
  PolarImage a(1, 2);
  a.at(0, 0) = inBin(2);
  a.at(0, 1) = inBin(3);
  objects.add(a);
  DetectionConfig cfg;
  cfg.prior_weight = 1.0;
  const auto dm = buildDetectionModel(objects, buildNoiseModel(noise), cfg);
  // Pooled = (½ bin 2, ½ bin 3); each cell has 1 object sample: (1·own + 1·pooled)/2.
  EXPECT_NEAR(dm.distribution.probability(0, 2), 0.75, 1e-12);
  EXPECT_NEAR(dm.distribution.probability(0, 3), 0.25, 1e-12);
  EXPECT_NEAR(dm.distribution.probability(1, 3), 0.75, 1e-12);
}

TEST(DetectionModel, MismatchedInputsAreRejected) {
  HistogramAccumulator noise(CellGrid{2, 2, 1, 1}, tens(4)), objects(CellGrid{2, 2, 2, 1}, tens(4)), other_bins(CellGrid{2, 2, 1, 1}, tens(5));
  EXPECT_THROW(buildDetectionModel(objects, buildNoiseModel(noise)), std::invalid_argument);
  EXPECT_THROW(buildDetectionModel(other_bins, buildNoiseModel(noise)), std::invalid_argument);
  EXPECT_THROW(noise.add(PolarImage(3, 2)), std::invalid_argument);
}

// A small model: cell 0 noise = bins 0/1 (½, ½), objects put bin 1 at ½ too and bin 3 at ½.
LearnedModel smallModel() {
  const CellGrid grid{1, 1, 1, 1};
  const auto bins = tens(5);
  HistogramAccumulator noise(grid, bins), objects(grid, bins);
  noise.add(PolarImage(1, 1, inBin(0)));
  noise.add(PolarImage(1, 1, inBin(1)));
  // P(value) = (¼ bin 0, ½ bin 1, ¼ bin 3) → P(no obj) = ¾, r = (⅓−½, ⅔−½, 0, ⅓) → clamp (0, ⅙, 0, ⅓) → (0, ⅓, 0, ⅔).
  for (int b : {0, 1, 1, 3}) objects.add(PolarImage(1, 1, inBin(b)));
  auto nm = buildNoiseModel(noise);
  auto dm = buildDetectionModel(objects, nm);
  return LearnedModel(std::move(nm), std::move(dm), 1e-4);
}

TEST(LearnedModel, LookupFloorAndBayesianImage) {
  const LearnedModel m = smallModel();
  EXPECT_NEAR(m.detectionProbabilityAt(0, 0, inBin(1)), 1.0 / 3, 1e-7);
  EXPECT_NEAR(m.detectionProbabilityAt(0, 0, inBin(3)), 2.0 / 3, 1e-7);
  EXPECT_DOUBLE_EQ(m.detectionProbabilityAt(0, 0, inBin(0)), 1e-4);  // zero bin → floor
  EXPECT_DOUBLE_EQ(m.noiseProbabilityAt(0, 0, 1000.0), 1e-4);        // outside every bin → floor
  EXPECT_DOUBLE_EQ(m.noiseProbabilityAt(0, 0, inBin(0)), 0.5);

  // Values: bin 0 (noise only), bin 1 (both), bin 3 (object only), bin 4 (neither), out of range.
  PolarImage im(1, 1);
  auto bayes = [&](float v) {
    im.at(0, 0) = v;
    return m.bayesianImage(im).at(0, 0);
  };
  EXPECT_NEAR(bayes(inBin(0)), 1e-4 / (1e-4 + 0.5), 1e-7);
  EXPECT_NEAR(bayes(inBin(1)), (1.0 / 3) / (1.0 / 3 + 0.5), 1e-6);
  EXPECT_NEAR(bayes(inBin(3)), (2.0 / 3) / (2.0 / 3 + 1e-4), 1e-6);
  EXPECT_FLOAT_EQ(bayes(inBin(4)), 0.5f);  // both floored → ½
  EXPECT_FLOAT_EQ(bayes(-5.0f), 0.5f);
  EXPECT_THROW(m.bayesianImage(PolarImage(2, 1)), std::invalid_argument);
}

TEST(LearnedModel, BayesianImageIsHalfWhereBothLikelihoodsAreEqual) {
  PolarImage d(2, 2, 0.25f), n(2, 2, 0.25f);
  d.at(1, 1) = 0.75f;
  n.at(1, 1) = 0.25f;
  const auto b = bayesianImage(d, n);
  EXPECT_FLOAT_EQ(b.at(0, 0), 0.5f);
  EXPECT_FLOAT_EQ(b.at(0, 1), 0.5f);
  EXPECT_FLOAT_EQ(b.at(1, 1), 0.75f);
  EXPECT_FLOAT_EQ(bayesianImage(PolarImage(1, 1), PolarImage(1, 1)).at(0, 0), 0.5f);  // 0/0 → ½
}

TEST(FirstReturnScore, DetectedEarlyMissedAndFrontPixels) {
  // 4 beams, 20 range bins, annotated return at row 10 on beams 0–2, beam 3 not annotated.
  PolarImage d(20, 4);
  d.at(12, 0) = 1;  // within ±3 → detected
  d.at(5, 1) = 1;   // 5 before → early; also one front false alarm (rows < 7)
  d.at(10, 1) = 1;
  d.at(15, 2) = 1;  // 5 after → missed
  d.at(3, 3) = 1;   // unannotated beam with a detection
  const auto s = scoreFirstReturns(d, 0.5, {10, 10, 10, -1});
  EXPECT_EQ(s.annotated_beams, 3);
  EXPECT_EQ(s.detected, 1);
  EXPECT_EQ(s.early, 1);
  EXPECT_EQ(s.missed, 1);
  EXPECT_EQ(s.front_pixels, 3 * 7);
  EXPECT_EQ(s.front_false_alarms, 1);
  EXPECT_EQ(s.unannotated_beams, 1);
  EXPECT_EQ(s.unannotated_with_detection, 1);
  EXPECT_THROW(scoreFirstReturns(d, 0.5, {1, 2}), std::invalid_argument);
  PolarImage mask(5, 3);
  mask.at(2, 0) = 255;
  mask.at(4, 0) = 255;
  mask.at(1, 2) = 255;
  EXPECT_EQ(firstNonZeroRowPerColumn(mask), (std::vector<int>{2, -1, 1}));
}

// Found by learned_model_fuzz: a number beyond a double's range made the JSON parser throw
// out_of_range, which escaped as an exception that is not std::runtime_error (abort in the fuzzer).
TEST(LearnedModelFile, NumberBeyondADoubleIsAnErrorNamingTheFile) {
  for (const std::string text : {"9999e999999000001018821448", "{\"version\": 1e99999}"}) {
    try {
      (void)io::learnedModelFromText(text, "model.json");
      ADD_FAILURE() << "accepted " << text;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("model.json"), std::string::npos) << e.what();
    }
  }
}

TEST(LearnedModelFile, RoundTripAndCorruptionDetection) {
  const LearnedModel m = smallModel();
  const auto dir = std::filesystem::temp_directory_path() / ("sonarmap_learned_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::string path = (dir / "model.json").string();
  io::writeLearnedModel(path, m, R"({"note":"test"})");
  const auto back = io::readLearnedModel(path);
  EXPECT_EQ(back.provenance_json, R"({"note":"test"})");
  EXPECT_THROW(io::writeLearnedModel(path + ".bad", m, "[1, 2]"), std::invalid_argument);  // provenance must be an object
  EXPECT_EQ(back.model.grid(), m.grid());
  EXPECT_EQ(back.model.binning(), m.binning());
  EXPECT_EQ(back.model.floor(), m.floor());
  EXPECT_EQ(back.model.noise().distribution.probabilities(), m.noise().distribution.probabilities());
  EXPECT_EQ(back.model.detection().distribution.probabilities(), m.detection().distribution.probabilities());
  EXPECT_EQ(back.model.detection().info[0].p_no_object, m.detection().info[0].p_no_object);

  std::string text;
  {
    std::ifstream in(path, std::ios::binary | std::ios::ate);
    text.resize(static_cast<size_t>(in.tellg()));
    in.seekg(0);
    in.read(text.data(), static_cast<std::streamsize>(text.size()));
  }
  auto writeText = [&](const std::string& t) {
    std::ofstream out(path, std::ios::trunc);
    out << t;
  };
  auto expectError = [&](const std::string& needle) {
    try {
      io::readLearnedModel(path);
      ADD_FAILURE() << "no error, expected one containing " << needle;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find(needle), std::string::npos) << e.what();
      EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
    }
  };
  // A changed number: checksum mismatch.
  std::string edited = text;
  const auto pos = edited.find("\"floor\":0.0001");
  ASSERT_NE(pos, std::string::npos);
  edited.replace(pos, 14, "\"floor\":0.0002");
  writeText(edited);
  expectError("checksum mismatch");
  // Truncated file: not valid JSON.
  writeText(text.substr(0, text.size() / 2));
  expectError("not valid JSON");
  // Future version.
  std::string future = text;
  future.replace(future.find("\"version\":1"), 11, "\"version\":9");
  writeText(future);
  expectError("unsupported learned-model version 9");
  // A number where an integer belongs: 4.2e48 reached nlohmann's plain float-to-int cast, undefined
  // behaviour (found by learned_model_fuzz); now each is an error naming the field.
  for (const std::string bad : {"4.2e48", "1.5", "-99999999999", "4294967296"}) {
    std::string t = text;
    t.replace(t.find("\"version\":1"), 11, "\"version\":" + bad);
    writeText(t);
    expectError("field \"version\" must be an integer from -2147483648 to 2147483647");
  }
  EXPECT_THROW(io::readLearnedModel((dir / "missing.json").string()), std::runtime_error);
  std::filesystem::remove_all(dir);
}

}  // namespace
}  // namespace sonarmap::model
