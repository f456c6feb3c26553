// Source B's chain in the mapper (model.kind learned, integrate/sensor_chain.h): the learned model's
// likelihood images fed to forward projection, through the streaming Mapper and the batch
// MultiSensorIntegrator (bit-identical), in both fusion modes and mixed with source A's tensor; the
// config keys, model loading and the errors for a missing or mismatched model file.
#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <memory>
#include <random>
#include <set>
#include <tuple>

#include "engine_fixtures.h"
#include "sonarmap/engine/mapper.h"
#include "sonarmap/integrate/multi_sensor.h"
#include "sonarmap/integrate/sensor_chain.h"
#include "sonarmap/io/config.h"
#include "sonarmap/io/learned_model_file.h"

namespace sonarmap::integrate {
namespace {

using test::kDeg;

// Noise: low values everywhere. Objects: test::randomFrame (bright floor echoes, speckle) over that noise.
PolarImage noiseFrame(const SonarDescription& s, std::mt19937& rng) {
  PolarImage image(s.range_bins, s.beams);
  std::uniform_real_distribution<float> value(0.0f, 30.0f);
  for (float& v : image.data()) v = value(rng);
  return image;
}

PolarImage objectFrame(const SonarDescription& s, std::mt19937& rng) {
  PolarImage image = test::randomFrame(s, rng);
  PolarImage noise = noiseFrame(s, rng);
  for (size_t i = 0; i < image.data().size(); ++i) image.data()[i] = std::max(image.data()[i], noise.data()[i]);
  return image;
}

// A model for `sonar`'s images calibrated by the library's own code (histograms, B's eight steps).
std::shared_ptr<const model::LearnedModel> calibratedModel(const SonarDescription& sonar, bool object_bins_outside_noise = false) {
  const unsigned seed = 3;
  model::CellGrid grid{sonar.range_bins, sonar.beams, 4, 4};
  model::HistogramAccumulator noise(grid, model::IntensityBinning::uniform8Bit()), objects(grid, model::IntensityBinning::uniform8Bit());
  std::mt19937 rng(seed);
  for (int i = 0; i < 20; ++i) noise.add(noiseFrame(sonar, rng));
  for (int i = 0; i < 20; ++i) objects.add(objectFrame(sonar, rng));
  model::NoiseModel n = model::buildNoiseModel(noise);
  model::DetectionConfig dc;
  dc.object_bins_outside_noise = object_bins_outside_noise;
  model::DetectionModel d = model::buildDetectionModel(objects, n, dc);
  return std::make_shared<const model::LearnedModel>(std::move(n), std::move(d));
}

SensorChainConfig learnedChain(std::shared_ptr<const model::LearnedModel> m, const std::string& file = "model.json") {
  SensorChainConfig c;
  c.kind = ModelKind::kLearned;
  c.learned_model_file = file;
  c.learned_model = std::move(m);
  return c;
}

TEST(SensorChain, LearnedChainIsForwardProjectionOfTheModelsLikelihoodImages) {
  const SonarDescription sonar = test::smallSonar("s");
  const auto m = calibratedModel(sonar);
  std::mt19937 rng(11);
  const PolarImage image = objectFrame(sonar, rng);
  const Pose pose = Pose::FromRollPitchYaw(Vec3(1, 0.5, 2), {0, 30 * kDeg, 0.2});
  map::OccupancyMapConfig mc;
  mc.voxel_size = 0.1;
  mc.block_size = 8;

  map::OccupancyMap via_chain(mc), reference(mc);
  const SensorChain chain(TensorIntegratorConfig{}, learnedChain(m));
  const FrameStats stats = chain.integrate(via_chain, sonar, pose, image);
  // Reference: the two lookups and the projection by hand, the half-width = half the aperture (6°).
  ForwardProjectionConfig fp;
  fp.unresolved_half_width = 6 * kDeg;
  const ForwardProjectionStats ref =
      ForwardProjectionIntegrator(fp).integrate(reference, sonar, pose, m->detectionProbability(image), m->noiseProbability(image));
  std::string why;
  EXPECT_TRUE(test::sameMap(via_chain, reference, &why)) << why;
  EXPECT_EQ(stats.voxels_updated, ref.cells_updated);
  EXPECT_GT(stats.voxels_updated, 1000u);
  // The touched blocks are exactly the blocks holding an observed voxel (the map was empty), sorted (z, y, x).
  std::set<std::tuple<std::int64_t, std::int64_t, std::int64_t>> observed;
  for (const auto& [index, block] : reference.layer().blocks()) observed.insert({index.z(), index.y(), index.x()});
  std::vector<std::tuple<std::int64_t, std::int64_t, std::int64_t>> touched;
  for (const auto& b : stats.touched_blocks) touched.emplace_back(b.z(), b.y(), b.x());
  EXPECT_TRUE(std::is_sorted(touched.begin(), touched.end()));
  EXPECT_EQ(std::set(touched.begin(), touched.end()), observed);
  EXPECT_EQ(stats.blocks_touched, observed.size());
  // returns = pixels whose Bayesian image exceeds ½.
  const PolarImage bayes = m->bayesianImage(image);
  EXPECT_EQ(stats.returns, static_cast<std::uint64_t>(std::count_if(bayes.data().begin(), bayes.data().end(), [](float v) { return v > 0.5f; })));
  EXPECT_GT(stats.returns, 0u);
}

TEST(SensorChain, ObjectEvidenceRaisesAndNoiseLowersTheCells) {
  // B's update on its own terms: with objects never in the noise bins (P(v|obj) = floor there), a
  // frame of pure noise only lowers cells; a bright echo raises the cells at its range. (With B's
  // default step 6, sampling noise in the object images leaves some detection mass in the noise
  // bins, and separate maxima can then raise a cell.)
  const SonarDescription sonar = test::smallSonar("s");
  const auto m = calibratedModel(sonar, /*object_bins_outside_noise=*/true);
  const SensorChain chain(TensorIntegratorConfig{}, learnedChain(m));
  map::OccupancyMapConfig mc;
  mc.voxel_size = 0.1;
  mc.block_size = 8;
  std::mt19937 rng(5);
  map::OccupancyMap quiet(mc);
  chain.integrate(quiet, sonar, Pose(), noiseFrame(sonar, rng));
  std::size_t raised = 0;
  for (const auto& [i, block] : quiet.layer().blocks())
    for (const auto& v : block->voxels()) raised += v.observations > 0 && v.log_odds > 0;
  EXPECT_EQ(raised, 0u);
  EXPECT_GT(quiet.countObserved(), 1000u);

  PolarImage echo = noiseFrame(sonar, rng);
  const int bin = 30;
  for (int b = 0; b < sonar.beams; ++b) echo.at(bin, b) = 200.0f;
  map::OccupancyMap lit(mc);
  chain.integrate(lit, sonar, Pose(), echo);
  const double r = sonar.binCentre(bin);
  const map::OccupancyVoxel* v = lit.layer().findVoxel(Vec3(r, 0, 0));
  ASSERT_NE(v, nullptr);
  EXPECT_GT(v->log_odds, 0.0f);
  const map::OccupancyVoxel* front = lit.layer().findVoxel(Vec3(0.5 * r, 0, 0));
  ASSERT_NE(front, nullptr);
  EXPECT_LT(front->log_odds, 0.0f);
}

struct Stream {
  std::vector<SonarDescription> sensors;
  PoseRecord poses;
  std::vector<std::tuple<size_t, double, PolarImage>> frames;
};

Stream stream(int frames) {
  Stream s;
  s.sensors = {test::smallSonar("ahead"), test::smallSonar("side", 70.0)};
  s.poses = test::straightTrack(0.0, 0.25 * frames + 2.0, 0.1);
  std::mt19937 rng(17);
  for (int i = 0; i < frames; ++i) {
    const size_t sensor = static_cast<size_t>(i % 2);
    s.frames.emplace_back(sensor, 0.5 + 0.25 * i, objectFrame(s.sensors[sensor], rng));
  }
  return s;
}

TEST(SensorChain, MapperAndBatchPathGiveBitIdenticalMapsInBothFusionModes) {
  const Stream s = stream(16);
  const auto m = calibratedModel(s.sensors[0]);  // both sensors have the same image size
  for (auto fusion : {FusionMode::kSharedMap, FusionMode::kPerSensorLayers})
    for (bool mixed : {false, true}) {  // mixed: "side" keeps source A's tensor
      engine::MappingConfig c;
      c.map.voxel_size = 0.1;
      c.map.block_size = 8;
      c.fusion = fusion;
      c.mapper.overload = engine::OverloadPolicy::kBlock;
      c.mapper.pose_history_s = 0.0;
      c.mapper.queue_capacity = 2;
      c.chain = learnedChain(m);
      if (mixed) {
        c.sensors["side"] = c.integrator;
        c.sensor_chains["side"] = SensorChainConfig{};
      }
      std::vector<SensorSetup> setups;
      for (const auto& sonar : s.sensors) setups.push_back({sonar, c.integratorFor(sonar.id), c.chainFor(sonar.id)});
      MultiSensorIntegrator batch({c.fusion, c.map}, setups);
      for (const auto& [sensor, t, image] : s.frames) batch.integrate(sensor, s.poses.at(t, 1.0), image);
      const map::OccupancyMap expected = batch.fusedMap();

      engine::Mapper mapper(c, s.sensors);
      for (const auto& p : s.poses.samples()) mapper.pushPose(p.time, p.pose);
      for (const auto& [sensor, t, image] : s.frames) mapper.pushFrame(sensor, t, image);
      mapper.finish();
      for (const auto& st : mapper.stats().sensors) EXPECT_EQ(st.applied, st.pushed);
      std::string why;
      EXPECT_GT(expected.countObserved(), 1000u);
      EXPECT_TRUE(test::sameMap(mapper.snapshot(), expected, &why)) << toString(fusion) << " mixed " << mixed << ": " << why;
      // The fused map holds evidence of both kinds: occupied and free voxels.
      std::size_t free = 0;
      for (const auto& [i, block] : expected.layer().blocks())
        for (const auto& v : block->voxels()) free += expected.classify(v) == map::Occupancy::kFree;
      EXPECT_GT(expected.countOccupied(), 0u);
      EXPECT_GT(free, 0u);
    }
}

TEST(SensorChain, RefusesAModelOfAnotherImageSizeOrNoModel) {
  const SonarDescription sonar = test::smallSonar("ahead");
  const SonarDescription other = SonarDescription::Uniform("other", 32, 60 * kDeg, 40, 0.5, 4.5, 12 * kDeg);
  engine::MappingConfig c;
  c.chain = learnedChain(calibratedModel(other), "other_model.json");
  try {
    engine::Mapper mapper(c, {sonar});
    ADD_FAILURE() << "a model for 32 beams was accepted for a 24-beam sonar";
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("other_model.json"), std::string::npos) << what;
    EXPECT_NE(what.find("32 beams × 40 range bins"), std::string::npos) << what;
    EXPECT_NE(what.find("'ahead' has 24 beams × 40 range bins"), std::string::npos) << what;
  }
  c.chain.learned_model.reset();
  EXPECT_THROW(engine::Mapper(c, {sonar}), std::invalid_argument);
  c.chain.learned_model_file.clear();
  try {
    c.validate();
    ADD_FAILURE() << "kind learned without a file was accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("model.learned_model_file"), std::string::npos) << e.what();
  }
}

// --- the config file ------------------------------------------------------------------------------

struct TempDir {
  std::filesystem::path path = std::filesystem::temp_directory_path() / ("sonarmap_chain_" + std::to_string(::getpid()));
  TempDir() { std::filesystem::create_directories(path / "models"); }
  ~TempDir() { std::filesystem::remove_all(path); }
  std::string write(const std::string& name, const std::string& text) const {
    const auto p = path / name;
    std::ofstream(p) << text;
    return p.string();
  }
};

TEST(LearnedChainConfig, LoadsTheModelRelativeToTheConfigAndRoundTrips) {
  const TempDir dir;
  const auto m = calibratedModel(test::smallSonar("ahead"));
  io::writeLearnedModel((dir.path / "models" / "b.json").string(), *m);
  const std::string path = dir.write("learned.yaml",
                                     "model:\n  kind: learned\n  learned_model_file: models/b.json\n"
                                     "forward_projection:\n  unresolved_half_width_deg: 7\n  selection: max_likelihood_ratio\n"
                                     "sensors:\n  side:\n    model: {kind: tensor}\n");
  const io::MappingConfig c = io::loadMappingConfig(path);
  EXPECT_EQ(c.chain.kind, ModelKind::kLearned);
  ASSERT_TRUE(c.chain.learned_model);
  EXPECT_EQ(c.chain.learned_model->noise().distribution.probabilities(), m->noise().distribution.probabilities());
  EXPECT_NEAR(c.chain.forward_projection.unresolved_half_width, 7 * kDeg, 1e-12);
  EXPECT_EQ(c.chain.forward_projection.selection, CellSelection::kMaxLikelihoodRatio);
  EXPECT_EQ(c.chainFor("side").kind, ModelKind::kTensor);
  EXPECT_EQ(c.chainFor("ahead").kind, ModelKind::kLearned);
  // YAML and JSON round trips keep every chain field (paths as written).
  const io::MappingConfig back = io::parseMappingConfig(io::mappingConfigToYaml(c), "<yaml>");
  EXPECT_EQ(io::mappingConfigToJson(back), io::mappingConfigToJson(c));
  EXPECT_EQ(back.chain.learned_model_file, "models/b.json");
  EXPECT_FALSE(back.chain.learned_model);  // text is parsed without reading files
  EXPECT_EQ(io::mappingConfigToJson(io::parseMappingConfig(io::mappingConfigToJson(c), "<json>")), io::mappingConfigToJson(c));
  // The defaults keep source A's tensor.
  EXPECT_EQ(io::MappingConfig{}.chain.kind, ModelKind::kTensor);
  io::MappingConfig text = io::parseMappingConfig("model: {kind: learned, learned_model_file: b.json}\n", "<text>");
  io::loadLearnedModels(text, (dir.path / "models").string());
  EXPECT_TRUE(text.chain.learned_model);
}

TEST(LearnedChainConfig, ErrorsNameTheConfigFieldLineAndModelFile) {
  const TempDir dir;
  const auto expectError = [](const std::string& path, std::initializer_list<std::string> needles) {
    try {
      io::loadMappingConfig(path);
      ADD_FAILURE() << path << " was accepted";
    } catch (const std::exception& e) {
      for (const auto& n : needles) EXPECT_NE(std::string(e.what()).find(n), std::string::npos) << e.what() << " lacks " << n;
    }
  };
  expectError(dir.write("missing.yaml", "model:\n  kind: learned\n  learned_model_file: nowhere.json\n"),
              {"missing.yaml", "model.learned_model_file (line 3)", "nowhere.json", "cannot open"});
  expectError(dir.write("nofile.yaml", "model:\n  kind: learned\n"), {"nofile.yaml", "model.learned_model_file"});
  expectError(dir.write("kind.yaml", "model:\n  kind: lerned\n"), {"kind.yaml", "model.kind", "lerned"});
  dir.write("models/broken.json", "{\"format\": \"sonarmap-learned-model\", \"version\": 1");
  expectError(dir.write("broken.yaml", "sensors:\n  side:\n    model: {kind: learned, learned_model_file: models/broken.json}\n"),
              {"broken.yaml", "sensors.side.model.learned_model_file (line 3)", "broken.json", "not valid JSON"});
  expectError(dir.write("fp.yaml", "forward_projection:\n  unresolved_step_deg: -1\n"), {"fp.yaml", "forward_projection.unresolved_step"});
}

}  // namespace
}  // namespace sonarmap::integrate
