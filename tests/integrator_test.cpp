// The voxel-update integrator (source A, Algorithm 1): the fast block-parallel integrator against the
// straightforward reference, FOV containment, exactness at tensor nodes, free-space modes, clamping.
#include <gtest/gtest.h>
#include <tbb/global_control.h>

#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <sstream>

#include "sonarmap/integrate/tensor_integrator.h"
#include "sonarmap/model/probability_tensor.h"

namespace sonarmap::integrate {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

struct Scenario {
  SonarDescription sonar;
  Pose pose;
  PolarImage image;
  TensorIntegratorConfig config;
  map::OccupancyMapConfig map;
  std::string describe() const {
    std::ostringstream os;
    os << "beams " << sonar.beams << " bins " << sonar.range_bins << " r [" << sonar.range_min << ", " << sonar.range_max
       << "] fov " << sonar.fieldOfView() / kDeg << "° ap " << sonar.elevation_aperture / kDeg << "° k "
       << config.preprocess.downsample << " voxel " << map.voxel_size << " block " << map.block_size << " free "
       << toString(config.free_space) << " mode " << model::toString(config.model.mode);
    return os.str();
  }
};

SonarDescription randomSonar(std::mt19937& rng, int index) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const int beams = 8 + static_cast<int>(u(rng) * 40);
  const int bins = 10 + static_cast<int>(u(rng) * 60);
  // Every 5th sonar is wide (up to 200°) to exercise the atan2 fallback and the wide azimuth test.
  const double fov = (index % 5 == 4 ? 150.0 + 50.0 * u(rng) : 20.0 + 100.0 * u(rng)) * kDeg;
  const double range_max = 1.0 + 2.0 * u(rng);
  const double range_min = index % 2 ? range_max * 0.3 * u(rng) : 0.0;
  const double aperture = (4.0 + 40.0 * u(rng)) * kDeg;
  SonarDescription s = SonarDescription::Uniform("random", beams, fov, bins, range_min, range_max, aperture);
  if (index % 3 != 0) {  // non-uniform bearing table: narrower centre beams, random jitter
    std::vector<double> spacing(static_cast<size_t>(beams));
    double total = 0;
    for (int b = 0; b < beams; ++b) {
      const double centre = std::abs(b - 0.5 * (beams - 1)) / (0.5 * beams);
      spacing[static_cast<size_t>(b)] = (0.7 + 0.6 * centre) * (0.8 + 0.4 * u(rng));
      total += spacing[static_cast<size_t>(b)];
    }
    double acc = -0.5 * fov;
    for (int b = 0; b < beams; ++b) {
      const double w = spacing[static_cast<size_t>(b)] / total * fov;
      s.bearings[static_cast<size_t>(b)] = acc + 0.5 * w;
      acc += w;
    }
  }
  s.validate();
  return s;
}

PolarImage randomImage(std::mt19937& rng, int rows, int cols, double fraction) {
  PolarImage image(rows, cols);
  std::bernoulli_distribution hit(fraction);
  std::uniform_real_distribution<float> value(1.0f, 255.0f);
  for (float& v : image.data()) v = hit(rng) ? value(rng) : 0.0f;
  return image;
}

Pose randomPose(std::mt19937& rng) {
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  return Pose::FromRollPitchYaw(Vec3(3 * u(rng), 3 * u(rng), 2 * u(rng)),
                                {40 * kDeg * u(rng), 40 * kDeg * u(rng), std::numbers::pi * u(rng)});
}

Scenario randomScenario(int index) {
  std::mt19937 rng(1000 + static_cast<unsigned>(index));
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Scenario sc;
  sc.sonar = randomSonar(rng, index);
  sc.pose = randomPose(rng);
  // Every 4th image is very sparse, so that whole blocks lie where the tensor is zero.
  const double fraction = index % 4 == 3 ? 0.002 : 0.01 + 0.05 * u(rng);
  sc.image = randomImage(rng, sc.sonar.range_bins, sc.sonar.beams, fraction);
  sc.image.at(sc.sonar.range_bins / 2, sc.sonar.beams / 3) = 99.0f;  // at least one return
  sc.config.free_space = static_cast<FreeSpaceMode>(index % 3);
  sc.config.model.mode = index % 4 < 2 ? model::CarvingMode::kNoCarving : model::CarvingMode::kCarving;
  sc.config.free_space_log_odds = 0.02 + 0.1 * u(rng);
  sc.config.preprocess.downsample = 1 + index % 3;
  sc.config.preprocess.pooling = PoolingMode::kMax;
  sc.config.model.elevation_levels = 1 + 2 * static_cast<int>(u(rng) * 7);
  const int block_sizes[] = {4, 8, 16};
  sc.map.block_size = block_sizes[index % 3 == 0 ? (index / 3) % 3 : (index + 1) % 3];
  sc.map.voxel_size = sc.sonar.range_max / (15.0 + 20.0 * u(rng));
  return sc;
}

void expectMapsEqual(const map::OccupancyMap& fast, const map::OccupancyMap& ref, const std::string& what) {
  ASSERT_EQ(fast.layer().blockCount(), ref.layer().blockCount()) << what;
  size_t compared = 0;
  for (const auto& [index, block] : ref.layer().blocks()) {
    const auto* other = fast.layer().findBlock(index);
    ASSERT_NE(other, nullptr) << what;
    for (size_t i = 0; i < block->voxels().size(); ++i) {
      const auto& a = other->voxels()[i];
      const auto& b = block->voxels()[i];
      ASSERT_EQ(a.observations, b.observations) << what << " block " << index.transpose() << " voxel " << i;
      ASSERT_NEAR(a.log_odds, b.log_odds, 1e-4) << what << " block " << index.transpose() << " voxel " << i;
      compared += b.observations > 0;
    }
  }
  EXPECT_GT(compared, 0u) << what;
}

TEST(TensorIntegrator, MatchesReferenceOnRandomConfigurations) {
  for (int index = 0; index < 24; ++index) {
    Scenario sc = randomScenario(index);
    SCOPED_TRACE(sc.describe());
    map::OccupancyMap fast(sc.map), ref(sc.map);
    const TensorIntegrator integrator(sc.config);
    // Two frames from different poses: the second runs over blocks that partly exist already.
    std::mt19937 rng(77 + static_cast<unsigned>(index));
    const Pose second = sc.pose * Pose::FromRollPitchYaw(Vec3(0.2, 0.1, -0.05), {0.05, -0.1, 0.3});
    const PolarImage image2 = randomImage(rng, sc.sonar.range_bins, sc.sonar.beams, 0.03);
    for (const auto& [pose, image] : {std::pair{sc.pose, sc.image}, std::pair{second, image2}}) {
      const FrameStats a = integrator.integrate(fast, sc.sonar, pose, image);
      const FrameStats b = integrateReference(sc.config, ref, sc.sonar, pose, image);
      EXPECT_EQ(a.voxels_updated, b.voxels_updated);
      EXPECT_EQ(a.blocks_touched, b.blocks_touched);
      EXPECT_EQ(a.touched_blocks, b.touched_blocks);  // the same blocks, in the same order
      EXPECT_EQ(a.touched_blocks.size(), a.blocks_touched);
      EXPECT_EQ(a.returns, b.returns);
      EXPECT_GT(a.voxels_updated, 0u);
    }
    expectMapsEqual(fast, ref, "scenario " + std::to_string(index));
  }
}

// Sparse scenes with small blocks against a long FOV: many blocks lie where the tensor is zero, in
// front of or behind the last returns, which the fast integrator evaluates per block.
TEST(TensorIntegrator, MatchesReferenceOnSparseScenes) {
  int scene = 0;
  for (const FreeSpaceMode mode : {FreeSpaceMode::kNone, FreeSpaceMode::kWholeFieldOfView, FreeSpaceMode::kUpToLastReturn})
    for (const int block : {4, 8, 16}) {
      std::mt19937 rng(500 + static_cast<unsigned>(scene++));
      SonarDescription sonar = randomSonar(rng, 1);  // non-uniform, range_min > 0
      sonar.range_max = 4.0;
      sonar.range_min = 0.3;
      PolarImage image = randomImage(rng, sonar.range_bins, sonar.beams, 0.002);
      for (int b = 0; b < sonar.beams; ++b)  // an arc whose range varies across the beams
        if (b % 7 != 3) image.at(sonar.range_bins / 2 + (b * 5) % (sonar.range_bins / 3), b) = 120.0f;
      TensorIntegratorConfig config;
      config.free_space = mode;
      config.model.mode = block == 8 ? model::CarvingMode::kCarving : model::CarvingMode::kNoCarving;
      map::OccupancyMapConfig mc;
      mc.voxel_size = 0.04;
      mc.block_size = block;
      map::OccupancyMap fast(mc), ref(mc);
      const Pose pose = randomPose(rng);
      SCOPED_TRACE("mode " + toString(mode) + " block " + std::to_string(block));
      const FrameStats a = TensorIntegrator(config).integrate(fast, sonar, pose, image);
      const FrameStats b = integrateReference(config, ref, sonar, pose, image);
      EXPECT_EQ(a.voxels_updated, b.voxels_updated);
      expectMapsEqual(fast, ref, "sparse scene");
    }
}

// Every observed voxel is inside the FOV, every FOV voxel of an allocated block is observed, and no
// allocated block lacks an FOV voxel.
TEST(TensorIntegrator, TouchesOnlyTheFieldOfView) {
  for (int index = 0; index < 12; ++index) {
    Scenario sc = randomScenario(100 + index);
    SCOPED_TRACE(sc.describe());
    map::OccupancyMap m(sc.map);
    TensorIntegrator(sc.config).integrate(m, sc.sonar, sc.pose, sc.image);
    const Pose sensor_from_world = sc.pose.inverse();
    std::map<std::tuple<std::int64_t, std::int64_t, std::int64_t>, int> fov_voxels_per_block;
    size_t inside = 0;
    m.layer().forEachVoxel([&](const map::Index3& v, const map::OccupancyVoxel& voxel) {
      const bool in_fov = sc.sonar.inFieldOfView(toSpherical(sensor_from_world * m.layer().voxelCentre(v)));
      ASSERT_EQ(voxel.observations, in_fov ? 1u : 0u) << v.transpose();
      if (!in_fov) {
        ASSERT_EQ(voxel.log_odds, 0.0f);
      }
      const map::Index3 b = m.layer().voxelToBlock(v);
      fov_voxels_per_block[{b.x(), b.y(), b.z()}] += in_fov;
      inside += in_fov;
    });
    EXPECT_GT(inside, 0u);
    for (const auto& [block, count] : fov_voxels_per_block) EXPECT_GT(count, 0) << "block allocated without an FOV voxel";
    // And the culling is not so conservative that whole-box allocation would be the same: the FOV
    // box holds more blocks than were allocated for narrow sonars (checked loosely).
    EXPECT_EQ(fov_voxels_per_block.size(), m.layer().blockCount());
  }
}

// Culling: the allocated blocks are far fewer than A's bounding-box blocks for a thin sector.
TEST(TensorIntegrator, AllocatesFewerBlocksThanTheBoundingBox) {
  const SonarDescription sonar = SonarDescription::Uniform("s", 64, 60 * kDeg, 100, 0.5, 10.0, 12 * kDeg);
  map::OccupancyMapConfig mc;
  mc.voxel_size = 0.1;
  mc.block_size = 8;
  map::OccupancyMap m(mc);
  const Pose pose = Pose::FromRollPitchYaw(Vec3(0.3, -0.2, 0.1), {0.2, 0.3, 0.7});
  TensorIntegratorConfig config;
  const FrameStats stats = TensorIntegrator(config).integrate(m, sonar, pose, PolarImage(100, 64));
  const AlignedBox box = sonar.fieldOfViewBox(pose);
  const map::Index3 lo = m.layer().pointToBlock(box.min), hi = m.layer().pointToBlock(box.max);
  const auto box_blocks = static_cast<size_t>((hi - lo + map::Index3::Ones()).prod());
  EXPECT_EQ(stats.blocks_touched, m.layer().blockCount());
  EXPECT_LT(m.layer().blockCount() * 2, box_blocks) << m.layer().blockCount() << " of " << box_blocks;
}

// A sonar whose tensor nodes coincide with voxel centres: along the boresight (azimuth 0, elevation 0,
// Δr = voxel) and along a 45° elevation ray (Δr = √2·voxel, a level at 45°). At those voxels the
// integrator must return the tensor value itself.
TEST(TensorIntegrator, ExactAtTensorNodes) {
  const double v = 0.1;
  struct Case {
    double bin_size, aperture;
    int levels, level_index;
    Vec3 direction;  // sensor-frame voxel step along the ray (in voxels)
  };
  for (const Case& c : {Case{v, 12 * kDeg, 11, 5, Vec3(1, 0, 0)}, Case{std::sqrt(2.0) * v, 120 * kDeg, 9, 7, Vec3(1, 0, 1)}}) {
    const int bins = 40, beams = 21;  // odd: the centre beam is at azimuth 0
    const SonarDescription sonar = SonarDescription::Uniform("n", beams, 40 * kDeg, bins, 0.0, bins * c.bin_size, c.aperture);
    std::mt19937 rng(5);
    PolarImage image = randomImage(rng, bins, beams, 0.08);
    image.at(20, 10) = 100.0f;  // surely something on the ray
    TensorIntegratorConfig config;
    config.free_space = FreeSpaceMode::kNone;
    config.preprocess.downsample = 1;  // the tensor at the sonar's own resolution
    config.preprocess.detection = {DetectorKind::kFloor, 0.0};  // every pixel of the raw image is a return
    config.model.elevation_levels = c.levels;
    map::OccupancyMapConfig mc;
    mc.voxel_size = v;
    mc.block_size = 8;
    map::OccupancyMap m(mc);
    // The sonar sits at a voxel corner offset so the ray from it passes through voxel centres.
    const Pose pose(Vec3(0.0, 0.5 * v, c.direction.z() > 0 ? 0.0 : 0.5 * v), Quat::Identity());
    TensorIntegrator(config).integrate(m, sonar, pose, image);
    const model::ProbabilityTensor tensor = model::buildProbabilityTensor(sonar, image, config.model);
    int checked = 0;
    double max_value = 0;
    for (int i = 0; i < bins; ++i) {
      const Vec3 centre = pose.position() + c.direction * ((i + 0.5) * v);
      const map::OccupancyVoxel* voxel = m.layer().findVoxel(centre);
      if (!voxel || voxel->observations == 0) continue;  // beyond the last range bin
      const float expected = tensor.at(c.level_index, i, beams / 2);
      EXPECT_NEAR(voxel->log_odds, expected, 1e-5) << "bin " << i;
      max_value = std::max(max_value, std::abs(static_cast<double>(expected)));
      ++checked;
    }
    EXPECT_GE(checked, bins - 1);
    EXPECT_GT(max_value, 0.1);  // the test would be vacuous on an all-zero tensor
  }
}

// One return on the boresight: exactly the voxels within its finite support around its range rise.
TEST(TensorIntegrator, SingleBoresightReturnRaisesOnlyItsNeighbourhood) {
  const int bins = 100, beams = 31;
  const SonarDescription sonar = SonarDescription::Uniform("b", beams, 30 * kDeg, bins, 0.0, 5.0, 10 * kDeg);
  PolarImage image(bins, beams);
  const int bin = 60;
  image.at(bin, beams / 2) = 200.0f;
  TensorIntegratorConfig config;
  config.free_space = FreeSpaceMode::kNone;
  config.model.first_return_free_log_odds = 0.0;  // source A's model: no negative evidence at all
  config.preprocess.downsample = 1;  // the tensor at the sonar's own resolution
  config.preprocess.detection = {DetectorKind::kFloor, 0.0};  // every pixel of the raw image is a return
  const model::ModelSigmas sigma = model::resolveSigmas(config.model, sonar);
  map::OccupancyMapConfig mc;
  mc.voxel_size = 0.025;
  mc.block_size = 8;
  map::OccupancyMap m(mc);
  const Pose pose = Pose::FromRollPitchYaw(Vec3(1.0, 2.0, -3.0), {0.3, -0.2, 1.0});
  TensorIntegrator(config).integrate(m, sonar, pose, image);
  const Pose sensor_from_world = pose.inverse();
  const double r_m = sonar.binCentre(bin);
  float best = 0;
  Vec3 best_point;
  size_t raised = 0;
  m.layer().forEachVoxel([&](const map::Index3& v, const map::OccupancyVoxel& voxel) {
    ASSERT_GE(voxel.log_odds, 0.0f);  // no carving, no free space: nothing decreases
    if (voxel.log_odds == 0.0f) return;
    ++raised;
    const Spherical s = toSpherical(sensor_from_world * m.layer().voxelCentre(v));
    // Support ±6σ plus one node of interpolation blur.
    EXPECT_LT(std::abs(s.range - r_m), 6 * sigma.range + sonar.binSize()) << s.range;
    EXPECT_LT(std::abs(s.azimuth), 6 * sigma.azimuth + sonar.meanBeamSpacing()) << s.azimuth;
    if (voxel.log_odds > best) {
      best = voxel.log_odds;
      best_point = fromSpherical(s);
    }
  });
  EXPECT_GT(raised, 10u);
  EXPECT_NEAR(best_point.x(), r_m, mc.voxel_size);
  EXPECT_NEAR(best_point.y(), 0.0, mc.voxel_size);
  EXPECT_NEAR(best_point.z(), 0.0, 3 * mc.voxel_size);
  // On the boresight near the return the evidence is positive.
  for (double dr : {-sigma.range, 0.0, sigma.range}) {
    const map::OccupancyVoxel* voxel = m.layer().findVoxel(pose * Vec3(r_m + dr, 0, 0));
    ASSERT_NE(voxel, nullptr);
    EXPECT_GT(voxel->log_odds, 0.1f);
  }
}

// A wall at one range in every beam: in front of it the compensation applies, behind it
// up_to_last_return leaves the voxels alone while whole_fov subtracts ΔP.
TEST(TensorIntegrator, UpToLastReturnLeavesOccludedSpaceAlone) {
  const int bins = 80, beams = 24;
  const SonarDescription sonar = SonarDescription::Uniform("w", beams, 40 * kDeg, bins, 0.2, 4.0, 10 * kDeg);
  PolarImage image(bins, beams);
  for (int b = 0; b < beams; ++b) image.at(30 + b % 3, b) = 150.0f;  // a slightly uneven wall
  image.at(10, 5) = 90.0f;                                           // and something in front of it
  const model::ModelSigmas sigma = model::resolveSigmas(model::SensorModelConfig{}, sonar);
  const double support = 6 * sigma.range + sonar.binSize();
  for (const FreeSpaceMode mode : {FreeSpaceMode::kUpToLastReturn, FreeSpaceMode::kWholeFieldOfView}) {
    TensorIntegratorConfig config;
    config.free_space = mode;
    config.free_space_log_odds = 0.1;
    config.model.first_return_free_log_odds = 0.0;  // only the compensation in front of the wall
    config.preprocess.downsample = 1;  // the supports below are those of the unpooled image
    map::OccupancyMapConfig mc;
    mc.voxel_size = 0.05;
    mc.block_size = 8;
    map::OccupancyMap m(mc);
    const Pose pose = Pose::FromRollPitchYaw(Vec3(0, 0, 0), {0.1, 0.2, 0.3});
    TensorIntegrator(config).integrate(m, sonar, pose, image);
    const Pose sensor_from_world = pose.inverse();
    size_t behind = 0, front = 0;
    m.layer().forEachVoxel([&](const map::Index3& v, const map::OccupancyVoxel& voxel) {
      if (voxel.observations == 0) return;
      const Spherical s = toSpherical(sensor_from_world * m.layer().voxelCentre(v));
      const double wall_far = sonar.binCentre(32), wall_near = sonar.binCentre(30);
      if (s.range > wall_far + support) {
        ++behind;
        if (mode == FreeSpaceMode::kUpToLastReturn)
          EXPECT_EQ(voxel.log_odds, 0.0f) << "occluded voxel at r = " << s.range;
        else
          EXPECT_NEAR(voxel.log_odds, -0.1f, 1e-6);
      } else if (s.range < wall_near - support && s.range > sonar.binCentre(10) + support) {
        ++front;
        EXPECT_NEAR(voxel.log_odds, -0.1f, 1e-6) << "free voxel at r = " << s.range;
      }
    });
    EXPECT_GT(behind, 100u);
    EXPECT_GT(front, 100u);
  }
}

TEST(TensorIntegrator, EmptyImageCarvesOnlyWhenSilenceIsTrusted) {
  const SonarDescription sonar = SonarDescription::Uniform("e", 16, 30 * kDeg, 20, 0.0, 2.0, 10 * kDeg);
  // median_last_return and max_last_return (the default since issue 9): a frame without any return
  // carves nothing (no beam with a return to take the median or maximum of): every voxel of the FOV is
  // observed and stays at 0.
  // max_range (the default before): the compensation (−ΔP) and the first-return free space (−4) everywhere
  // (max_free_log_odds_per_frame limits only voxels that were occupied: none here); source A's
  // model: −ΔP only.
  struct Case {
    model::SilentBeams silent;
    double first_return_free, cap, expected;
  };
  const TensorIntegratorConfig defaults;
  const double dp = defaults.free_space_log_odds;
  for (const Case& c : {Case{model::SilentBeams::kMedianLastReturn, 4.0, 2.0, 0.0}, Case{model::SilentBeams::kMaxLastReturn, 4.0, 2.0, 0.0},
                        Case{model::SilentBeams::kNone, 4.0, 2.0, 0.0},
                        Case{model::SilentBeams::kMaxRange, 4.0, 0.0, -(4.0 + dp)}, Case{model::SilentBeams::kMaxRange, 4.0, 2.0, -(4.0 + dp)},
                        Case{model::SilentBeams::kMaxRange, 0.0, 2.0, -dp}}) {
    TensorIntegratorConfig config;
    EXPECT_EQ(config.model.silent_beams, model::SilentBeams::kMaxLastReturn);
    EXPECT_EQ(config.max_free_log_odds_per_frame, 4.0);
    config.model.silent_beams = c.silent;
    config.model.first_return_free_log_odds = c.first_return_free;
    config.max_free_log_odds_per_frame = c.cap;
    map::OccupancyMapConfig mc;
    mc.voxel_size = 0.1;
    mc.block_size = 4;
    map::OccupancyMap m(mc);
    const FrameStats stats = TensorIntegrator(config).integrate(m, sonar, Pose(), PolarImage(20, 16));
    EXPECT_EQ(stats.returns, 0u);
    EXPECT_GT(stats.voxels_updated, 0u);
    size_t observed = 0;
    m.layer().forEachVoxel([&](const map::Index3&, const map::OccupancyVoxel& voxel) {
      if (voxel.observations == 0) return;
      ++observed;
      EXPECT_NEAR(voxel.log_odds, c.expected, 1e-6) << model::toString(c.silent) << " cap " << c.cap;
    });
    EXPECT_EQ(observed, stats.voxels_updated);
  }
}

TEST(TensorIntegrator, ClampingHolds) {
  const SonarDescription sonar = SonarDescription::Uniform("c", 16, 30 * kDeg, 40, 0.0, 2.0, 10 * kDeg);
  PolarImage image(40, 16);
  for (int b = 0; b < 16; ++b) image.at(25, b) = 200.0f;
  TensorIntegratorConfig config;
  config.free_space = FreeSpaceMode::kWholeFieldOfView;
  map::OccupancyMapConfig mc;
  mc.voxel_size = 0.05;
  mc.block_size = 8;
  map::OccupancyMap m(mc);
  const TensorIntegrator integrator(config);
  for (int frame = 0; frame < 150; ++frame) integrator.integrate(m, sonar, Pose(), image);
  size_t at_low = 0, at_high = 0;
  m.layer().forEachVoxel([&](const map::Index3&, const map::OccupancyVoxel& voxel) {
    if (voxel.observations == 0) return;
    EXPECT_EQ(voxel.observations, 150u);
    EXPECT_GE(voxel.log_odds, m.clampLow());
    EXPECT_LE(voxel.log_odds, m.clampHigh());
    at_low += voxel.log_odds == m.clampLow();
    at_high += voxel.log_odds == m.clampHigh();
  });
  EXPECT_GT(at_low, 100u);
  EXPECT_GT(at_high, 10u);
  EXPECT_NEAR(m.clampHigh(), 4.59512, 1e-4);
}

TEST(TensorIntegrator, ResultDoesNotDependOnThreadCount) {
  // Many blocks, so that the parallel run really splits the work.
  std::mt19937 rng(21);
  const SonarDescription sonar = randomSonar(rng, 2);
  const PolarImage image = randomImage(rng, sonar.range_bins, sonar.beams, 0.02);
  const Pose pose = randomPose(rng);
  map::OccupancyMapConfig mc;
  mc.voxel_size = sonar.range_max / 60.0;
  mc.block_size = 4;
  map::OccupancyMap a(mc), b(mc);
  const TensorIntegrator integrator;
  const FrameStats stats = integrator.integrate(a, sonar, pose, image);
  EXPECT_GT(stats.blocks_touched, 200u);
  {
    tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
    integrator.integrate(b, sonar, pose, image);
  }
  ASSERT_EQ(a.layer().blockCount(), b.layer().blockCount());
  for (const auto& [index, block] : a.layer().blocks()) {
    const auto* other = b.layer().findBlock(index);
    ASSERT_TRUE(other != nullptr);
    ASSERT_TRUE(block->voxels().size() == other->voxels().size());
    for (size_t i = 0; i < block->voxels().size(); ++i) {
      ASSERT_EQ(block->voxels().at(i).log_odds, other->voxels().at(i).log_odds);
      ASSERT_EQ(block->voxels().at(i).observations, other->voxels().at(i).observations);
    }
  }
}

// The vector path of the voxel update (tensor_integrator_lanes.h: whole 8-voxel x-runs on AVX2) and
// the lanes it hands back to the scalar code, against the reference: elevations with |sin| ≥ 0.25
// (a 60° aperture), beams so coarse that a voxel lies more than 0.05 rad from its beam's bearing,
// a voxel centre at the sonar's origin (range_min 0), non-uniform bearings, and a second frame whose
// nearer returns put occupied voxels of the first into first-return free space (the per-frame loss
// limit). Blocks of 16, so that the x-runs are whole lane groups.
TEST(TensorIntegrator, VectorLanesAndTheirScalarFallbacksMatchTheReference) {
  struct Case {
    int beams;
    double fov_deg, aperture_deg;
    bool jitter;
    model::TensorCombination combination;
    FreeSpaceMode free_space;
  };
  const Case cases[] = {
      {96, 50.0, 60.0, true, model::TensorCombination::kMax, FreeSpaceMode::kUpToLastReturn},
      {10, 100.0, 20.0, false, model::TensorCombination::kLogOddsSum, FreeSpaceMode::kWholeFieldOfView},
      {64, 40.0, 12.0, true, model::TensorCombination::kMax, FreeSpaceMode::kNone},
  };
  int index = 0;
  for (const Case& c : cases) {
    std::mt19937 rng(900 + static_cast<unsigned>(index++));
    std::uniform_real_distribution<double> u(0.0, 1.0);
    SonarDescription sonar =
        SonarDescription::Uniform("lanes", c.beams, c.fov_deg * kDeg, 80, 0.0, 2.4, c.aperture_deg * kDeg);
    if (c.jitter)
      for (int b = 1; b + 1 < c.beams; ++b)
        sonar.bearings[static_cast<size_t>(b)] += 0.3 * (u(rng) - 0.5) * (sonar.bearings[1] - sonar.bearings[0]);
    sonar.validate();
    TensorIntegratorConfig config;
    config.model.combination = c.combination;
    config.free_space = c.free_space;
    config.preprocess.downsample = 1;
    config.preprocess.detection.detector = DetectorKind::kFloor;
    map::OccupancyMapConfig mc;
    mc.voxel_size = 0.05;
    mc.block_size = 16;
    map::OccupancyMap fast(mc), ref(mc);
    // The sonar's origin is a voxel centre; a small rotation keeps the runs off the axes.
    const Pose pose = Pose::FromRollPitchYaw(Vec3(0.025, 0.025, 0.025), {0.0, 0.0, 0.0});
    const Pose tilted = Pose::FromRollPitchYaw(Vec3(0.125, -0.075, 0.025), {0.1, -0.15, 0.2});
    PolarImage far_image(sonar.range_bins, sonar.beams), near_image(sonar.range_bins, sonar.beams);
    for (int b = 0; b < sonar.beams; ++b) {
      far_image.at(60 + b % 7, b) = 200.0f;
      if (b % 3 != 1) near_image.at(30 + b % 5, b) = 200.0f;
    }
    SCOPED_TRACE("case " + std::to_string(index));
    const TensorIntegrator integrator(config);
    for (const auto& [p, image] : {std::pair{pose, far_image}, std::pair{pose, far_image}, std::pair{pose, near_image},
                                   std::pair{tilted, far_image}}) {
      const FrameStats a = integrator.integrate(fast, sonar, p, image);
      const FrameStats b = integrateReference(config, ref, sonar, p, image);
      EXPECT_EQ(a.voxels_updated, b.voxels_updated);
      EXPECT_EQ(a.touched_blocks, b.touched_blocks);
    }
    expectMapsEqual(fast, ref, "lanes case " + std::to_string(index));
    EXPECT_GT(fast.countOccupied(), 0u);
  }
}

TEST(TensorIntegrator, ConfigValidationAndNames) {
  for (FreeSpaceMode mode : {FreeSpaceMode::kNone, FreeSpaceMode::kWholeFieldOfView, FreeSpaceMode::kUpToLastReturn})
    EXPECT_EQ(freeSpaceModeFromString(toString(mode)), mode);
  EXPECT_EQ(toString(FreeSpaceMode::kWholeFieldOfView), "whole_fov");
  EXPECT_THROW(freeSpaceModeFromString("all"), std::invalid_argument);
  TensorIntegratorConfig config;
  config.free_space_log_odds = -0.1;
  try {
    config.validate();
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("integrator.free_space_log_odds"), std::string::npos) << e.what();
  }
  EXPECT_THROW(TensorIntegrator{config}, std::invalid_argument);
  const SonarDescription sonar = SonarDescription::Uniform("v", 16, 30 * kDeg, 20, 0.0, 2.0, 10 * kDeg);
  map::OccupancyMap m;
  EXPECT_THROW(TensorIntegrator().integrate(m, sonar, Pose(), PolarImage(16, 20)), std::invalid_argument);
}

}  // namespace
}  // namespace sonarmap::integrate
