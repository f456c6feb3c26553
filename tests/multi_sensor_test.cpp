// Several sonars per vehicle: mounting composition, the independent opinion pool, shared map vs pooled
// per-sensor layers.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "sonarmap/integrate/multi_sensor.h"
#include "sonarmap/model/sensor_model.h"

namespace sonarmap::integrate {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(OpinionPool, MatchesEquation4_6AndLogOddsSum) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(0.001, 0.999);
  for (int i = 0; i < 200; ++i) {
    const double p1 = u(rng), p2 = u(rng), p3 = u(rng);
    const double two[] = {p1, p2};
    const double b46 = p1 * p2 / (p1 * p2 + (1 - p1) * (1 - p2));
    EXPECT_NEAR(independentOpinionPool(two), b46, 1e-12);
    // ½ prior: pooling = adding log-odds.
    EXPECT_NEAR(model::logit(independentOpinionPool(two)), model::logit(p1) + model::logit(p2), 1e-9);
    // N sensors = pairwise pooling, in any order.
    const double three[] = {p1, p2, p3};
    const double pair12[] = {p1, p2};
    const double nested[] = {independentOpinionPool(pair12), p3};
    EXPECT_NEAR(independentOpinionPool(three), independentOpinionPool(nested), 1e-12);
    EXPECT_NEAR(independentOpinionPool(three), p1 * p2 * p3 / (p1 * p2 * p3 + (1 - p1) * (1 - p2) * (1 - p3)), 1e-12);
  }
  const double half[] = {0.5, 0.73};
  EXPECT_NEAR(independentOpinionPool(half), 0.73, 1e-12);  // an uninformed layer changes nothing
  EXPECT_EQ(independentOpinionPool(std::span<const double>()), 0.5);
  const double certain[] = {1.0, 0.2};
  EXPECT_EQ(independentOpinionPool(certain), 1.0);
  const double contradiction[] = {1.0, 0.0};
  EXPECT_THROW(independentOpinionPool(contradiction), std::invalid_argument);
}

// A horizontal sonar tilted down and a "vertical" one (the same kind of sonar rolled 90° about its
// boresight), each with its own model settings.
std::vector<SensorSetup> twoSonars() {
  SensorSetup horizontal, vertical;
  horizontal.sonar = SonarDescription::Uniform("horizontal", 48, 90 * kDeg, 60, 0.2, 3.0, 15 * kDeg, 8,
                                               Pose::FromRollPitchYaw(Vec3(0.5, 0.0, -0.1), {0.0, 15 * kDeg, 0.0}));
  vertical.sonar = SonarDescription::Uniform("vertical", 32, 45 * kDeg, 50, 0.0, 2.5, 15 * kDeg, 8,
                                             Pose::FromRollPitchYaw(Vec3(0.4, 0.1, 0.1), {90 * kDeg, 5 * kDeg, 0.0}));
  horizontal.integrator.free_space = FreeSpaceMode::kUpToLastReturn;
  vertical.integrator.free_space = FreeSpaceMode::kWholeFieldOfView;
  vertical.integrator.model.mode = model::CarvingMode::kCarving;
  vertical.integrator.free_space_log_odds = 0.08;
  return {horizontal, vertical};
}

PolarImage sparseImage(std::mt19937& rng, const SonarDescription& s) {
  PolarImage image(s.range_bins, s.beams);
  std::bernoulli_distribution hit(0.03);
  for (float& v : image.data()) v = hit(rng) ? 150.0f : 0.0f;
  return image;
}

MultiSensorConfig wideClampConfig(FusionMode fusion) {
  MultiSensorConfig c;
  c.fusion = fusion;
  c.map.voxel_size = 0.05;
  c.map.block_size = 8;
  c.map.clamp_low = 1e-12;  // ±27.6: never reached in these tests
  c.map.clamp_high = 1 - 1e-12;
  return c;
}

TEST(MultiSensor, FrameUsesVehiclePoseTimesMounting) {
  auto sensors = twoSonars();
  MultiSensorIntegrator multi(wideClampConfig(FusionMode::kSharedMap), sensors);
  std::mt19937 rng(1);
  const PolarImage image = sparseImage(rng, sensors[1].sonar);
  const Pose vehicle = Pose::FromRollPitchYaw(Vec3(2, -1, -5), {0.05, -0.02, 1.2});
  multi.integrate(multi.sensorIndex("vertical"), vehicle, image);
  map::OccupancyMap direct(wideClampConfig(FusionMode::kSharedMap).map);
  TensorIntegrator(sensors[1].integrator).integrate(direct, sensors[1].sonar, vehicle * sensors[1].sonar.mounting, image);
  ASSERT_EQ(direct.layer().blockCount(), multi.sharedMap().layer().blockCount());
  for (const auto& [index, block] : direct.layer().blocks()) {
    const auto* other = multi.sharedMap().layer().findBlock(index);
    ASSERT_NE(other, nullptr);
    for (size_t i = 0; i < block->voxels().size(); ++i) ASSERT_EQ(block->voxels()[i].log_odds, other->voxels()[i].log_odds);
  }
}

TEST(MultiSensor, SharedMapEqualsPooledLayersWithoutClamping) {
  auto sensors = twoSonars();
  // The equality needs a linear update. The loss limit (max_free_log_odds_per_frame) depends on whether
  // the voxel is occupied before the frame, i.e. on the other sensor's evidence in the shared map but
  // not in a per-sensor layer: like the clamp, it is switched off here. So is elevation attribution,
  // which shares each return out by the map's belief before the frame (the shared map's, or the layer's).
  for (auto& s : sensors) {
    s.integrator.max_free_log_odds_per_frame = 0.0;
    s.integrator.elevation_attribution.enabled = false;
  }
  MultiSensorIntegrator shared(wideClampConfig(FusionMode::kSharedMap), sensors);
  MultiSensorIntegrator layered(wideClampConfig(FusionMode::kPerSensorLayers), sensors);
  std::mt19937 rng(2);
  for (int frame = 0; frame < 6; ++frame) {
    const Pose vehicle = Pose::FromRollPitchYaw(Vec3(0.1 * frame, 0.05 * frame, 0.0), {0.02 * frame, 0.0, 0.1 * frame});
    const size_t sensor = static_cast<size_t>(frame % 2);
    const PolarImage image = sparseImage(rng, sensors[sensor].sonar);
    shared.integrate(sensor, vehicle, image);
    layered.integrate(sensor, vehicle, image);
  }
  // The layers overlap (otherwise the test proves little).
  size_t overlap = 0;
  layered.layer(0).layer().forEachVoxel([&](const map::Index3& v, const map::OccupancyVoxel& a) {
    const auto* b = layered.layer(1).layer().findVoxel(v);
    overlap += a.observations > 0 && b && b->observations > 0;
  });
  EXPECT_GT(overlap, 100u);

  const map::OccupancyMap fused = layered.fusedMap();
  const map::OccupancyMap& single = shared.sharedMap();
  size_t compared = 0;
  single.layer().forEachVoxel([&](const map::Index3& v, const map::OccupancyVoxel& a) {
    const auto* b = fused.layer().findVoxel(v);
    if (a.observations == 0) {
      ASSERT_TRUE(b == nullptr || b->observations == 0);
      return;
    }
    ASSERT_NE(b, nullptr);
    ASSERT_EQ(a.observations, b->observations);
    ASSERT_NEAR(a.log_odds, b->log_odds, 1e-4);
    const Vec3 c = single.layer().voxelCentre(v);
    ASSERT_NEAR(layered.fusedLogOdds(c), a.log_odds, 1e-4);
    ASSERT_NEAR(shared.fusedLogOdds(c), a.log_odds, 0.0);
    ++compared;
  });
  EXPECT_EQ(compared, fused.countObserved());
  EXPECT_GT(compared, 1000u);
  // The shared map's export is a faithful copy.
  const map::OccupancyMap copy = shared.fusedMap();
  EXPECT_EQ(copy.countObserved(), single.countObserved());
}

TEST(MultiSensor, FusedLayersAreClampedAndModesAreExclusive) {
  auto sensors = twoSonars();
  MultiSensorConfig config;
  config.fusion = FusionMode::kPerSensorLayers;
  config.map.voxel_size = 0.05;
  config.map.block_size = 8;
  MultiSensorIntegrator layered(config, sensors);
  std::mt19937 rng(3);
  const PolarImage h = sparseImage(rng, sensors[0].sonar), v = sparseImage(rng, sensors[1].sonar);
  for (int i = 0; i < 60; ++i) {
    layered.integrate(0, Pose(), h);
    layered.integrate(1, Pose(), v);
  }
  const map::OccupancyMap fused = layered.fusedMap();
  size_t at_limit = 0;
  fused.layer().forEachVoxel([&](const map::Index3&, const map::OccupancyVoxel& voxel) {
    if (voxel.observations == 0) return;
    ASSERT_GE(voxel.log_odds, fused.clampLow());
    ASSERT_LE(voxel.log_odds, fused.clampHigh());
    at_limit += voxel.log_odds == fused.clampLow() || voxel.log_odds == fused.clampHigh();
  });
  EXPECT_GT(at_limit, 0u);
  EXPECT_THROW(layered.sharedMap(), std::logic_error);
  EXPECT_THROW(layered.sensorIndex("sidescan"), std::invalid_argument);
  EXPECT_NO_THROW(layered.layer(1));
  MultiSensorIntegrator shared(MultiSensorConfig{}, sensors);
  EXPECT_THROW(shared.layer(0), std::logic_error);
  auto duplicate = sensors;
  duplicate[1].sonar.id = "horizontal";
  EXPECT_THROW(MultiSensorIntegrator(MultiSensorConfig{}, duplicate), std::invalid_argument);
  EXPECT_EQ(fusionModeFromString(toString(FusionMode::kPerSensorLayers)), FusionMode::kPerSensorLayers);
  EXPECT_THROW(fusionModeFromString("pool"), std::invalid_argument);
}

}  // namespace
}  // namespace sonarmap::integrate
