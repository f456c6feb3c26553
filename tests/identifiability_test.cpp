// Identifiability of water voxels (eval/identifiability.h, docs/detection.md §10) on hand-built
// scenes whose answer follows from the geometry by hand (the numbers in the comments).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <numbers>
#include <stdexcept>
#include <vector>

#include "sonarmap/eval/analytic_ground_truth.h"
#include "sonarmap/eval/identifiability.h"
#include "sonarmap/eval/metrics.h"
#include "sonarmap/eval/report.h"

namespace sonarmap::eval {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kS = 0.1;  // voxel edge, m

// 64 beams over 60°, 400 bins over 0.5–20 m (0.049 m), 20° aperture.
SonarDescription sideSonar() { return SonarDescription::Uniform("side", 64, 60 * kDeg, 400, 0.5, 20.0, 20 * kDeg); }

// The harbour's geometry: a sonar looking sideways (+y), pitched down, carried along x at constant
// height over a flat bed z = 0, one frame per metre from x = 0 to 10.
std::vector<FrameView> straightPass(const SonarDescription& sonar, double height, double pitch_deg) {
  std::vector<FrameView> frames;
  for (int x = 0; x <= 10; ++x)
    frames.push_back({sonar, Pose::FromRollPitchYaw(Vec3(x, 0.0, height), {0.0, pitch_deg * kDeg, 90 * kDeg})});
  return frames;
}

AnalyticGroundTruth flatBed() {
  AnalyticGroundTruth gt;
  gt.addPlane(Vec3::Zero(), Vec3::UnitZ());
  return gt;
}

IdentifiabilityConfig unpooled() {
  IdentifiabilityConfig c;
  c.pooling = 1;
  return c;
}

// Height 5 m, pitch 30°: the aperture spans depressions 20°–40°, so on the boresight the bed's first
// return is at 5 / sin 40° = 7.78 m. Water 1.5 m above the bed, 8 m out: depression atan(3.5 / 8) =
// 23.6° (in view), range 8.73 m > 7.78 m (behind the first return), and its arc meets the bed at
// depression asin(5 / 8.73) = 34.9° (in the aperture). Off the boresight its range only grows faster
// than the first return's (8.66 m at the 30° edge beam against ≥ 10 m), so every frame of the pass
// has a surface on its arc: unidentifiable.
TEST(Identifiability, StraightPassAtConstantHeightCannotTellTheSlabAboveTheBed) {
  const auto gt = flatBed();
  const auto frames = straightPass(sideSonar(), 5.0, 30.0);
  const ArcIdentifiability arcs(frames, gt, kS, unpooled());
  const Vec3 slab(5.0, 8.0, 1.5);
  EXPECT_EQ(arcs.classifyInFrame(5, slab), ArcVerdict::kShared);
  for (size_t f = 0; f < frames.size(); ++f) EXPECT_NE(arcs.classifyInFrame(f, slab), ArcVerdict::kFreeSpace) << "frame " << f;
  EXPECT_EQ(arcs.classify(slab), ArcVerdict::kShared);
  EXPECT_FALSE(identifiable(arcs.classify(slab)));
  // 5 m out: depression atan(3.5 / 5) = 35°, range 6.10 m < 7.78 m: in front of the first return.
  EXPECT_EQ(arcs.classify(Vec3(5.0, 5.0, 1.5)), ArcVerdict::kFreeSpace);
  // Behind the sonar: in no field of view.
  EXPECT_EQ(arcs.classify(Vec3(5.0, -8.0, 1.5)), ArcVerdict::kUnseen);
}

// The same pass flown again at pitch 15° (depressions 5°–25°: first return 5 / sin 25° = 11.8 m):
// the slab voxel (depression 23.6°, range 8.73 m) is now in front of the first return.
TEST(Identifiability, APitchChangeMakesTheSlabIdentifiable) {
  const auto gt = flatBed();
  auto frames = straightPass(sideSonar(), 5.0, 30.0);
  for (const auto& f : straightPass(sideSonar(), 5.0, 15.0)) frames.push_back(f);
  const ArcIdentifiability arcs(frames, gt, kS, unpooled());
  EXPECT_EQ(arcs.classifyInFrame(5, Vec3(5.0, 8.0, 1.5)), ArcVerdict::kShared);       // the first pass
  EXPECT_EQ(arcs.classifyInFrame(11 + 5, Vec3(5.0, 8.0, 1.5)), ArcVerdict::kFreeSpace);  // the second
  EXPECT_EQ(arcs.classify(Vec3(5.0, 8.0, 1.5)), ArcVerdict::kFreeSpace);
}

// A second pass at 8 m, pitch 30°: the slab voxel at depression atan(6.5 / 8) = 39.1° (in view),
// range 10.3 m, in front of that pass's first return 8 / sin 40° = 12.4 m.
TEST(Identifiability, ASecondPassAtAnotherHeightMakesTheSlabIdentifiable) {
  const auto gt = flatBed();
  auto frames = straightPass(sideSonar(), 5.0, 30.0);
  for (const auto& f : straightPass(sideSonar(), 8.0, 30.0)) frames.push_back(f);
  const ArcIdentifiability arcs(frames, gt, kS, unpooled());
  EXPECT_EQ(arcs.classifyInFrame(11 + 5, Vec3(5.0, 8.0, 1.5)), ArcVerdict::kFreeSpace);
  EXPECT_EQ(arcs.classify(Vec3(5.0, 8.0, 1.5)), ArcVerdict::kFreeSpace);
}

// No floor, one box 5–6 m ahead spanning elevations 5.7°–16.7° (z 0.5–1.5 m) of a level sonar with a
// 30° aperture: the beam's first return is the box at 5 m.
TEST(Identifiability, SilentArcsAndShadowsBehindAnObject) {
  AnalyticGroundTruth gt;
  AlignedBox b;
  b.extend(Vec3(5.0, -1.0, 0.5));
  b.extend(Vec3(6.0, 1.0, 1.5));
  gt.addBox(b);
  const std::vector<FrameView> frames = {
      {SonarDescription::Uniform("fwd", 64, 60 * kDeg, 400, 0.5, 20.0, 30 * kDeg), Pose::Identity()}};
  const ArcIdentifiability arcs(frames, gt, kS, unpooled());
  EXPECT_EQ(arcs.classify(Vec3(3.0, 0.0, 0.0)), ArcVerdict::kFreeSpace);   // in front of the box
  // 8 m, elevation −3.6°: in line of sight, behind the first return, and nothing else at 8 m: silent,
  // and beyond the beam's last surface (the box ends at 6.02 m).
  EXPECT_EQ(arcs.classify(Vec3(8.0, 0.0, -0.5)), ArcVerdict::kSilentBeyond);
  EXPECT_TRUE(identifiable(ArcVerdict::kSilentBeyond));
  // A wall at 12–13 m (z −3…3: elevations ±13–14°) puts a surface behind the silent arc: now it is
  // silent before the beam's last surface.
  AnalyticGroundTruth walled = gt;
  AlignedBox wall;
  wall.extend(Vec3(12.0, -5.0, -3.0));
  wall.extend(Vec3(13.0, 5.0, 3.0));
  walled.addBox(wall);
  EXPECT_EQ(ArcIdentifiability(frames, walled, kS, unpooled()).classify(Vec3(8.0, 0.0, -0.5)), ArcVerdict::kSilentArc);
  // 8 m, elevation 11.3°: its ray meets the box's face at z = 5 tan 11.3° = 1.0: in the shadow.
  EXPECT_EQ(arcs.classify(Vec3(8.0, 0.0, 1.6)), ArcVerdict::kHidden);
  // Under the box (elevation −5.2°): range 5.52 m, in the bins of the box's own returns (its front
  // face x = 5 spans 5.02–5.18 m; its underside z = 0.5, met between elevations 4.8° and 5.7°,
  // 5.02–6.02 m): shared.
  EXPECT_EQ(arcs.classify(Vec3(5.5, 0.0, -0.5)), ArcVerdict::kShared);
  EXPECT_EQ(arcs.classify(Vec3(-3.0, 0.0, 0.0)), ArcVerdict::kUnseen);
}

// Four elevation rays at grazing incidence leave bins between their hits unmarked: without
// refinement the slab voxel's arc looks silent (errs towards identifiable); bisection fills the bed's
// arcs and restores the answer of the dense rendering.
TEST(Identifiability, RefinementFillsTheBinsBetweenSparseRays) {
  const auto gt = flatBed();
  const auto frames = straightPass(sideSonar(), 5.0, 30.0);
  IdentifiabilityConfig sparse = unpooled();
  sparse.elevation_rays = 4;
  sparse.refinement_depth = 0;
  EXPECT_EQ(ArcIdentifiability(frames, gt, kS, sparse).classifyInFrame(5, Vec3(5.0, 8.0, 1.5)), ArcVerdict::kSilentArc);
  sparse.refinement_depth = 12;
  const ArcIdentifiability refined(frames, gt, kS, sparse);
  EXPECT_EQ(refined.classifyInFrame(5, Vec3(5.0, 8.0, 1.5)), ArcVerdict::kShared);
  EXPECT_GT(refined.raysCast(), frames.size() * 64 * static_cast<size_t>(sparse.azimuth_rays_per_beam) * 4);
}

// Arcs are the pooled image's: a point just in front of the native first-return bin but inside the
// pooled one is free space at pooling 1 and shares its arc with the bed at pooling 4.
TEST(Identifiability, PoolingUsesTheArcsOfTheDownsampledSonar) {
  const auto gt = flatBed();
  const auto frames = straightPass(sideSonar(), 5.0, 30.0);
  IdentifiabilityConfig pooled;
  pooled.pooling = 4;  // bins of 0.195 m
  const ArcIdentifiability arcs(frames, gt, kS, pooled);
  // On the boresight the lowest ray (depression 39.93°) meets the bed at 7.79 m: native bin
  // floor((7.79 − 0.5) / 0.04875) = 149 (7.764–7.813 m), pooled bin 37 (7.715–7.910 m). A point at
  // 7.74 m, depression 39.5° (its ray meets the bed at 7.86 m: in line of sight) is in native bin 148.
  const double r = 7.74, dep = 39.5 * kDeg;
  const Vec3 p(5.0, r * std::cos(dep), 5.0 - r * std::sin(dep));
  EXPECT_EQ(ArcIdentifiability(frames, gt, kS, unpooled()).classifyInFrame(5, p), ArcVerdict::kFreeSpace);
  EXPECT_EQ(arcs.classifyInFrame(5, p), ArcVerdict::kShared);
}

TEST(Identifiability, BadConfigNamesTheField) {
  IdentifiabilityConfig c;
  c.pooling = 0;
  try {
    c.validate();
    FAIL() << "pooling 0 accepted";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("identifiability.pooling"), std::string::npos) << e.what();
  }
  c = {};
  c.elevation_rays = 1;
  EXPECT_THROW(c.validate(), std::invalid_argument);
}

// The evaluation counts the phantoms by verdict and computes the best phantom rate by hand:
// occupied = 1 surface voxel + 2 phantoms (one free-space, one shared); removing the identifiable
// one leaves 1 phantom of 2 voxels.
TEST(Identifiability, EvaluationCountsPhantomsByVerdict) {
  const auto gt = flatBed();
  const auto frames = straightPass(sideSonar(), 5.0, 30.0);
  map::OccupancyMapConfig mc;
  mc.voxel_size = kS;
  mc.block_size = 8;
  map::OccupancyMap m(mc);
  auto set = [&](const Vec3& p) {
    auto& v = m.layer().allocateVoxel(map::Index3(static_cast<std::int64_t>(std::floor(p.x() / kS)),
                                                  static_cast<std::int64_t>(std::floor(p.y() / kS)),
                                                  static_cast<std::int64_t>(std::floor(p.z() / kS))));
    v.log_odds = 3.0f;
    v.observations = 1;
  };
  set(Vec3(5.05, 8.05, 0.05));  // surface
  set(Vec3(5.05, 8.05, 1.55));  // phantom, shared (the slab)
  set(Vec3(5.05, 5.05, 1.55));  // phantom, in front of the first return
  MetricsConfig config;
  config.identifiability = unpooled();
  const EvaluationResult r = evaluateMap(m, gt, frames, config);
  ASSERT_TRUE(r.identifiability.has_value());
  EXPECT_EQ(r.classes.phantom, 2u);
  const auto& a = r.identifiability->at_threshold;
  EXPECT_EQ(a.free_space, 1u);
  EXPECT_EQ(a.shared, 1u);
  EXPECT_EQ(a.identifiable() + a.unidentifiable(), 2u);
  EXPECT_DOUBLE_EQ(a.best_phantom_rate, 0.5);
  ASSERT_EQ(r.identifiability->sweep.size(), r.pr_curve.points.size());
  EXPECT_EQ(r.identifiability->sweep.front().free_space, 1u);  // log-odds 3 passes every sweep threshold
  const auto j = nlohmann::json::parse(toJsonText(r));
  EXPECT_EQ(j["identifiability"]["phantoms"]["shared"], 1);
  EXPECT_EQ(j["identifiability"]["phantoms"]["best_phantom_rate"], 0.5);
  // Without the option nothing is computed.
  EXPECT_FALSE(evaluateMap(m, gt, frames).identifiability.has_value());
}

}  // namespace
}  // namespace sonarmap::eval
