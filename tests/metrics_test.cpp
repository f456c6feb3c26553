// Map-quality metrics on hand-computable cases (docs/evaluation.md has the definitions).
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <cmath>
#include <numbers>

#include "sonarmap/eval/analytic_ground_truth.h"
#include "sonarmap/eval/metrics.h"
#include "sonarmap/eval/report.h"
#include "sonarmap/eval/segmentation.h"
#include "sonarmap/model/sensor_model.h"
#include "sonarmap/sim/scene.h"

namespace sonarmap::eval {
namespace {

using map::Index3;
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr double kS = 0.1;  // voxel edge of every test map, m

map::OccupancyMap makeMap() {
  map::OccupancyMapConfig c;
  c.voxel_size = kS;
  c.block_size = 8;
  return map::OccupancyMap(c);  // occupied when l ≥ logit(0.625) = 0.511
}

void setVoxel(map::OccupancyMap& m, const Index3& i, float log_odds) {
  auto& v = m.layer().allocateVoxel(i);
  v.log_odds = log_odds;
  v.observations = 1;
}

float logOdds(double p) { return static_cast<float>(model::logit(p)); }

// A sonar 1 m above the floor plane z = 0.03, looking straight down (positive pitch = boresight
// down), its 90° × 60° field of view covering the whole patch x ∈ [0.01, 0.39], y ∈ [0.01, 0.29].
FrameView downwardFrame() {
  return {SonarDescription::Uniform("down", 64, 90 * kDeg, 100, 0.5, 3.0, 60 * kDeg),
          Pose::FromRollPitchYaw(Vec3(0.2, 0.15, 1.03), {0.0, 90 * kDeg, 0.0})};
}

AlignedBox box(const Vec3& lo, const Vec3& hi) {
  AlignedBox b;
  b.extend(lo);
  b.extend(hi);
  return b;
}

// --- the analytic ground truth itself ---------------------------------------------------------------

TEST(AnalyticGroundTruth, DistancesAndInsideTests) {
  AnalyticGroundTruth gt;
  gt.addPlane(Vec3(0, 0, 0.03), Vec3(0, 0, 2));
  EXPECT_NEAR(gt.distanceToSurface(Vec3(5, -3, 1.03)), 1.0, 1e-12);
  EXPECT_TRUE(gt.insideSolid(Vec3(0, 0, -1)));
  EXPECT_FALSE(gt.insideSolid(Vec3(0, 0, 1)));

  AnalyticGroundTruth b;
  b.addBox(box(Vec3(0, 0, 0), Vec3(1, 2, 3)), "crate");
  EXPECT_NEAR(b.distanceToSurface(Vec3(0.5, 1.0, 1.0)), 0.5, 1e-12);   // inside: nearest face x = 0
  EXPECT_NEAR(b.distanceToSurface(Vec3(2.0, 3.0, 1.0)), std::sqrt(2.0), 1e-12);  // outside an edge
  EXPECT_TRUE(b.insideSolid(Vec3(0.5, 1.0, 1.0)));
  ASSERT_EQ(b.objects().size(), 1u);
  EXPECT_EQ(b.objects()[0].name, "crate");
  EXPECT_FALSE(b.objects()[0].vertical_axis);
  EXPECT_TRUE(b.objects()[0].reference.isApprox(Vec3(0.5, 1.0, 1.5)));

  AnalyticGroundTruth c;
  c.addVerticalCylinder(2.0, 3.0, 0.5, 0.0, 4.0, "P1");
  EXPECT_NEAR(c.distanceToSurface(Vec3(4.0, 3.0, 2.0)), 1.5, 1e-12);  // beside the side
  EXPECT_NEAR(c.distanceToSurface(Vec3(2.0, 3.1, 3.9)), 0.1, 1e-12);  // inside, near the top cap
  EXPECT_NEAR(c.distanceToSurface(Vec3(2.0, 6.5, 8.0)), 5.0, 1e-12);  // off the rim: hypot(3, 4)
  EXPECT_TRUE(c.insideSolid(Vec3(2.2, 3.2, 1.0)));
  EXPECT_FALSE(c.insideSolid(Vec3(2.2, 3.2, 4.1)));
  ASSERT_EQ(c.objects().size(), 1u);
  EXPECT_TRUE(c.objects()[0].vertical_axis);
}

TEST(AnalyticGroundTruth, SamplesLieOnSurfacesDenselyAndBuriedPartsAreLeftOut) {
  AnalyticGroundTruth gt;
  gt.addPlane(Vec3(0, 0, 0.0), Vec3(0, 0, 1));
  gt.addVerticalCylinder(0.0, 0.0, 0.4, -2.0, 2.0, "pylon");  // half buried
  const AlignedBox region = box(Vec3(-1, -1, -3), Vec3(1, 1, 3));
  const double spacing = 0.05;
  const auto samples = gt.sampleSurfaces(spacing, region);
  ASSERT_FALSE(samples.empty());
  size_t on_pylon = 0;
  for (const Vec3& p : samples) {
    EXPECT_NEAR(gt.distanceToSurface(p), 0.0, 1e-9);
    EXPECT_TRUE(region.contains(p));
    EXPECT_GE(p.z(), -1e-9) << "buried sample " << p.transpose();
    on_pylon += std::abs(std::hypot(p.x(), p.y()) - 0.4) < 1e-9 && p.z() > 1e-9;
  }
  EXPECT_GT(on_pylon, 0u);
  // Dense enough: every point of the floor patch is within spacing of a sample.
  for (double x = -0.95; x < 0.95; x += 0.173)
    for (double y = -0.95; y < 0.95; y += 0.131) {
      if (std::hypot(x, y) <= 0.4) continue;
      double best = 1e9;
      for (const Vec3& p : samples) best = std::min(best, (p - Vec3(x, y, 0)).norm());
      EXPECT_LE(best, spacing);
    }
}

TEST(AnalyticGroundTruth, TiltedPlaneSamplesStayWithinSpacing) {
  AnalyticGroundTruth gt;
  gt.addPlane(Vec3(0, 0, 0), Vec3(1, 0.5, 1), false);
  const auto samples = gt.sampleSurfaces(0.1, box(Vec3(-1, -1, -1), Vec3(1, 1, 1)));
  ASSERT_GT(samples.size(), 10u);
  for (const Vec3& p : samples) EXPECT_NEAR(gt.distanceToSurface(p), 0.0, 1e-9);
  EXPECT_FALSE(gt.insideSolid(Vec3(0, 0, -0.5)));  // a wall, not a floor
}


TEST(AnalyticGroundTruth, FirstHitOfPlaneBoxAndCylinder) {
  AnalyticGroundTruth plane;
  plane.addPlane(Vec3(0, 0, 0.5), Vec3::UnitZ());
  EXPECT_NEAR(*plane.firstHit(Vec3(0, 0, 3), -Vec3::UnitZ(), 10.0), 2.5, 1e-12);
  EXPECT_FALSE(plane.firstHit(Vec3(0, 0, 3), -Vec3::UnitZ(), 2.0));  // beyond t_max
  EXPECT_FALSE(plane.firstHit(Vec3(0, 0, 3), Vec3::UnitZ(), 10.0));  // pointing away
  AnalyticGroundTruth cube;
  cube.addBox(box(Vec3(1, -1, -1), Vec3(3, 1, 1)));
  EXPECT_NEAR(*cube.firstHit(Vec3::Zero(), Vec3::UnitX(), 10.0), 1.0, 1e-12);
  EXPECT_NEAR(*cube.firstHit(Vec3(2, 0, 0), Vec3::UnitX(), 10.0), 1.0, 1e-12);  // from inside: the exit face
  EXPECT_FALSE(cube.firstHit(Vec3(0, 2, 0), Vec3::UnitX(), 10.0));
  AnalyticGroundTruth pile;
  pile.addVerticalCylinder(5, 0, 0.5, -2, 2);
  EXPECT_NEAR(*pile.firstHit(Vec3::Zero(), Vec3::UnitX(), 10.0), 4.5, 1e-12);
  EXPECT_NEAR(*pile.firstHit(Vec3(5, 0, 4), -Vec3::UnitZ(), 10.0), 2.0, 1e-12);  // the top cap
  const Vec3 d = Vec3(1, 0, 1).normalized();  // passes over the top
  EXPECT_FALSE(pile.firstHit(Vec3(0, 0, 0), d, 20.0));
}

TEST(SimScene, FirstHitIsTheRayCastersDistance) {
  sim::Scene scene;
  sim::Floor floor;
  floor.z = -2.0;
  scene.setFloor(floor);
  scene.commit();
  EXPECT_NEAR(*scene.firstHit(Vec3(1, 1, 0), -Vec3::UnitZ(), 10.0), 2.0, 1e-5);
  EXPECT_FALSE(scene.firstHit(Vec3(1, 1, 0), -Vec3::UnitZ(), 1.5));
}

// --- the four classes ---------------------------------------------------------------------------------

TEST(Metrics, EveryOccupiedVoxelFallsInExactlyOneClassByItsDistanceToTheFloor) {
  AnalyticGroundTruth gt;
  gt.addPlane(Vec3(0, 0, 0.03), Vec3::UnitZ());  // the floor, solid below
  auto m = makeMap();
  // Centre z = (k + 0.5)·0.1; distance to the floor |z − 0.03|.
  for (int k : {0, 2, -3}) setVoxel(m, Index3(0, 0, k), 2.0f);      // 0.02, 0.22, 0.28 (inside): surface
  for (int k : {3, 9, -10}) setVoxel(m, Index3(1, 0, k), 2.0f);     // 0.32, 0.92, 0.98 (inside): near
  for (int k : {10, 20}) setVoxel(m, Index3(2, 0, k), 2.0f);        // 1.02, 2.02 above: phantom
  for (int k : {-11, -30, -31}) setVoxel(m, Index3(3, 0, k), 2.0f); // 1.08, 2.98, 3.08 below: buried
  setVoxel(m, Index3(4, 0, 0), -2.0f);  // free
  setVoxel(m, Index3(5, 0, 0), 0.4f);   // observed, below the occupancy threshold
  const auto r = evaluateMap(m, gt, {}, {});
  const auto& c = r.classes;
  EXPECT_EQ(r.observed_voxels, 13u);
  EXPECT_EQ(c.occupied, 11u);
  EXPECT_EQ(c.surface, 3u);
  EXPECT_EQ(c.near, 3u);
  EXPECT_EQ(c.phantom, 2u);
  EXPECT_EQ(c.buried, 3u);
  EXPECT_EQ(c.surface + c.near + c.phantom + c.buried, c.occupied);
  EXPECT_DOUBLE_EQ(c.phantom_rate, 2.0 / 8.0);  // buried voxels do not dilute it
  EXPECT_DOUBLE_EQ(c.surface_precision, 3.0 / 11.0);
  EXPECT_DOUBLE_EQ(c.buried_fraction, 3.0 / 11.0);
  // The old precision counts every voxel inside the floor as correct: the one within √3·s/2 =
  // 0.087 m of the floor (z 0.05) plus the five inside it (z −0.25, −0.95, −1.05, −2.95, −3.05).
  EXPECT_EQ(r.solid_inclusive.true_positive, 6u);
  EXPECT_EQ(r.solid_inclusive.interior_true_positive, 5u);
  EXPECT_DOUBLE_EQ(r.solid_inclusive.precision_solids_correct, 6.0 / 11.0);
  // Without frames there is no surface to recall.
  EXPECT_TRUE(std::isnan(r.recall.recall));
  EXPECT_TRUE(std::isnan(r.solid_inclusive.f1_solids_correct));
}

TEST(Metrics, TheInsideOfABoxIsNearOrBuriedByItsDepth) {
  AnalyticGroundTruth gt;
  gt.addBox(box(Vec3(0, 0, 0), Vec3(4, 4, 4)));  // a 4 m solid cube
  auto m = makeMap();
  setVoxel(m, Index3(20, 20, 20), 2.0f);  // centre (2.05, 2.05, 2.05): 1.95 m deep → buried
  setVoxel(m, Index3(20, 20, 34), 2.0f);  // z 3.45: 0.55 m below the top → near
  setVoxel(m, Index3(20, 20, 38), 2.0f);  // z 3.85: 0.15 m → surface
  setVoxel(m, Index3(20, 20, 42), 2.0f);  // z 4.25 above: 0.25 m → surface
  setVoxel(m, Index3(20, 20, 48), 2.0f);  // z 4.85: 0.85 m → near
  setVoxel(m, Index3(20, 20, 60), 2.0f);  // z 6.05: 2.05 m above → phantom
  setVoxel(m, Index3(-30, 20, 20), 2.0f); // x −2.95: beside it, 2.95 m → phantom
  const auto c = evaluateMap(m, gt, {}, {}).classes;
  EXPECT_EQ(c.occupied, 7u);
  EXPECT_EQ(c.surface, 2u);
  EXPECT_EQ(c.near, 2u);
  EXPECT_EQ(c.phantom, 2u);
  EXPECT_EQ(c.buried, 1u);
  EXPECT_DOUBLE_EQ(c.phantom_rate, 2.0 / 6.0);
  EXPECT_EQ(classifyVoxel(gt, Vec3(2, 2, 2)), VoxelClass::kBuried);
  EXPECT_EQ(classifyVoxel(gt, Vec3(2, 2, 4.3)), VoxelClass::kSurface);  // exactly at the band's edge
  MetricsConfig wide;
  wide.near_band = 2.5;
  EXPECT_EQ(classifyVoxel(gt, Vec3(2, 2, 2), wide), VoxelClass::kNear);
}

// --- recall: field of view and line of sight ------------------------------------------------------------

TEST(Metrics, RecallOnAFloorPatch) {
  AnalyticGroundTruth gt;
  gt.addPlane(Vec3(0, 0, 0.03), Vec3::UnitZ());
  auto m = makeMap();
  for (int x = 0; x < 3; ++x) setVoxel(m, Index3(x, 0, 0), 2.0f);
  setVoxel(m, Index3(0, 0, 1), 2.0f);   // 0.12 m above: surface class, not a surface voxel
  MetricsConfig cfg;
  cfg.region = box(Vec3(0.01, 0.01, -0.5), Vec3(0.39, 0.29, 2.5));
  const auto r = evaluateMap(m, gt, {downwardFrame()}, cfg);
  // The clipped floor patch covers voxels x 0..3, y 0..2 at z index 0: 12 surface voxels, 3 occupied.
  EXPECT_EQ(r.recall.surface_voxels, 12u);
  EXPECT_EQ(r.recall.surface_voxels_in_fov, 12u);
  EXPECT_EQ(r.recall.hits, 3u);
  EXPECT_DOUBLE_EQ(r.recall.recall, 0.25);
  EXPECT_EQ(r.classes.surface, 4u);
  EXPECT_EQ(r.surface_samples, r.surface_samples_in_view);
}

TEST(Metrics, RecallCountsOnlySurfacesInSomeFieldOfView) {
  AnalyticGroundTruth gt;
  gt.addBox(box(Vec3(0.02, 0.02, 0.02), Vec3(0.18, 0.18, 0.18)));     // voxels (0..1)³
  gt.addBox(box(Vec3(20.02, 0.02, 0.02), Vec3(20.18, 0.18, 0.18)));   // voxels (200..201, 0..1, 0..1)
  auto m = makeMap();
  for (int x = 0; x < 2; ++x)
    for (int y = 0; y < 2; ++y)
      for (int z = 0; z < 2; ++z) {
        if (!(y == 1 && z == 1)) setVoxel(m, Index3(x, y, z), 2.0f);  // 6 of the near box's 8
        setVoxel(m, Index3(200 + x, y, z), 2.0f);                     // all 8 of the far box's
      }
  const auto sonar = SonarDescription::Uniform("fwd", 32, 60 * kDeg, 100, 0.5, 5.0, 60 * kDeg);
  const FrameView near_frame{sonar, Pose(Vec3(-2.0, 0.1, 0.1), Quat::Identity())};
  const FrameView far_frame{sonar, Pose(Vec3(18.0, 0.1, 0.1), Quat::Identity())};
  MetricsConfig fov_only;
  fov_only.line_of_sight = false;  // the boxes' far faces are hidden by their near faces

  auto r = evaluateMap(m, gt, {near_frame}, fov_only);
  EXPECT_EQ(r.recall.surface_voxels, 8u);  // the far box is 22 m away: out of range
  EXPECT_EQ(r.recall.hits, 6u);
  EXPECT_DOUBLE_EQ(r.recall.recall, 0.75);
  r = evaluateMap(m, gt, {near_frame, far_frame}, fov_only);
  EXPECT_EQ(r.recall.surface_voxels, 16u);
  EXPECT_EQ(r.recall.hits, 14u);
  // Turned away (yaw 180°) the near sonar sees nothing.
  const FrameView away{sonar, Pose::FromRollPitchYaw(Vec3(-2.0, 0.1, 0.1), {0, 0, 180 * kDeg})};
  r = evaluateMap(m, gt, {away}, fov_only);
  EXPECT_EQ(r.recall.surface_voxels, 0u);
  EXPECT_TRUE(std::isnan(r.recall.recall));
}

TEST(Metrics, RecallLeavesOutTheSurfaceHiddenBehindAnother) {
  // The floor patch of RecallOnAFloorPatch under a thin plate at z 0.6–0.62 that covers x ≥ 0.2:
  // seen from (0.2, 0.15, 1.03) the plate hides every floor point with x > 0.2, i.e. voxel columns
  // x 2 and 3 (their samples nearest the centre, x 0.25 and 0.35); the plate is 0.57 m above the
  // floor, far beyond the one-voxel occlusion tolerance.
  AnalyticGroundTruth gt;
  gt.addPlane(Vec3(0, 0, 0.03), Vec3::UnitZ());
  gt.addBox(box(Vec3(0.2, -1.0, 0.6), Vec3(1.0, 1.0, 0.62)));
  MetricsConfig cfg;
  cfg.region = box(Vec3(0.01, 0.01, -0.5), Vec3(0.39, 0.29, 0.3));  // the floor only
  auto m = makeMap();
  for (int x = 0; x < 4; ++x)
    for (int y = 0; y < 3; ++y) setVoxel(m, Index3(x, y, 0), 2.0f);
  auto r = evaluateMap(m, gt, {downwardFrame()}, cfg);
  EXPECT_EQ(r.recall.surface_voxels_in_fov, 12u);
  EXPECT_EQ(r.recall.surface_voxels, 6u);  // x 0 and 1, three rows each
  EXPECT_EQ(r.recall.hits, 6u);
  EXPECT_DOUBLE_EQ(r.recall.recall, 1.0);
  // A map holding only the hidden part recalls nothing of what could be seen.
  auto hidden = makeMap();
  for (int x = 2; x < 4; ++x)
    for (int y = 0; y < 3; ++y) setVoxel(hidden, Index3(x, y, 0), 2.0f);
  r = evaluateMap(hidden, gt, {downwardFrame()}, cfg);
  EXPECT_EQ(r.recall.hits, 0u);
  EXPECT_DOUBLE_EQ(r.recall.recall, 0.0);
  cfg.line_of_sight = false;
  r = evaluateMap(hidden, gt, {downwardFrame()}, cfg);
  EXPECT_DOUBLE_EQ(r.recall.recall, 0.5);
}

TEST(Metrics, ExplicitProbabilityThresholdReplacesTheMapsOwn) {
  AnalyticGroundTruth gt;
  gt.addPlane(Vec3(0, 0, 0.03), Vec3::UnitZ());
  auto m = makeMap();
  setVoxel(m, Index3(0, 0, 0), logOdds(0.7));   // occupied by the map's 0.625 rule, not at P = 0.9
  setVoxel(m, Index3(1, 0, 0), logOdds(0.99));  // clamped value: still occupied at P = 0.99
  setVoxel(m, Index3(0, 0, 13), logOdds(0.95)); // a phantom at both (1.32 m up)
  MetricsConfig cfg;
  EXPECT_EQ(evaluateMap(m, gt, {}, cfg).classes.occupied, 3u);
  cfg.probability_threshold = 0.9;
  auto r = evaluateMap(m, gt, {}, cfg);
  EXPECT_EQ(r.classes.occupied, 2u);
  EXPECT_DOUBLE_EQ(r.classes.phantom_rate, 0.5);
  cfg.probability_threshold = 0.99;
  r = evaluateMap(m, gt, {}, cfg);
  EXPECT_EQ(r.classes.occupied, 1u);
  EXPECT_DOUBLE_EQ(r.classes.surface_precision, 1.0);
}

// --- segmentation ------------------------------------------------------------------------------------

TEST(Segmentation, ConeOpeningKeepsGentleSlopesAndCutsSteepSpikes) {
  const int n = 21;
  std::vector<double> ramp(n * n), spiky(n * n);
  for (int y = 0; y < n; ++y)
    for (int x = 0; x < n; ++x) {
      ramp[y * n + x] = 0.1 * x + 0.05 * y;  // slope 1 and 0.5 per cell of 0.1 m: below 1.5
      spiky[y * n + x] = 1.0;
    }
  spiky[10 * n + 10] = 3.0;        // a one-cell pile, 2 m tall
  spiky[0] = std::nan("");         // no data: stays no data
  const auto r = coneOpening(ramp, n, n, 0.1, 1.5);
  for (int i = 0; i < n * n; ++i) EXPECT_NEAR(r[i], ramp[i], 1e-12) << i;
  const auto s = coneOpening(spiky, n, n, 0.1, 1.5);
  EXPECT_TRUE(std::isnan(s[0]));
  // Erosion brings the spike down to its neighbours + 1.5·0.1; dilation of that leaves it there.
  EXPECT_NEAR(s[10 * n + 10], 1.15, 1e-12);
  EXPECT_NEAR(s[10 * n + 11], 1.0, 1e-12);
}

// A flat floor band (two voxel layers, z index −1 and 0, over 60 × 60 columns) with what stands on it.
std::vector<Index3> floorBand() {
  std::vector<Index3> v;
  for (int x = 0; x < 60; ++x)
    for (int y = 0; y < 60; ++y)
      for (int z = -1; z <= 0; ++z) v.emplace_back(x, y, z);
  return v;
}

OccupiedVoxelPass passOver(const std::vector<Index3>& voxels) {
  return [&voxels](const std::function<void(const Index3&)>& visit) {
    for (const auto& v : voxels) visit(v);
  };
}

TEST(Segmentation, APileAndAFloatingBlobAboveAFlatFloorAreTwoSegments) {
  auto voxels = floorBand();
  for (int x = 20; x < 23; ++x)  // a 3 × 3 pile 2 m tall: 3·3·20 = 180 voxels above the band
    for (int y = 30; y < 33; ++y)
      for (int z = 1; z <= 20; ++z) voxels.emplace_back(x, y, z);
  for (int x = 45; x < 48; ++x)  // a 3³ blob 1 m above the floor: 27 voxels = 0.027 m³
    for (int y = 10; y < 13; ++y)
      for (int z = 10; z < 13; ++z) voxels.emplace_back(x, y, z);
  voxels.emplace_back(5, 5, 6);  // one voxel of speckle 0.6 m up: 0.001 m³, below the volume cut
  const auto r = segmentObjects(passOver(voxels), kS);
  ASSERT_EQ(r.segments.size(), 2u);
  // The pile: the floor estimate under it rises by at most 1.5 × (1.5 cells) ≈ 0.2 m + the band, so
  // its voxels from 0.3 m above the estimate up are kept; its centroid is on its axis.
  const Segment& pile = r.segments[0];
  EXPECT_NEAR(pile.centroid.x(), 2.15, 1e-9);
  EXPECT_NEAR(pile.centroid.y(), 3.15, 1e-9);
  EXPECT_NEAR(pile.box.max.z(), 2.1, 1e-9);
  const Segment& blob = r.segments[1];
  EXPECT_EQ(blob.voxels, 27u);
  EXPECT_NEAR(blob.centroid.x(), 4.65, 1e-9);
  EXPECT_NEAR(blob.centroid.z(), 1.15, 1e-9);
  EXPECT_EQ(r.object_voxels, pile.voxels + 27u + 1u);
}

TEST(Segmentation, ASlopingBedAloneHasNoSegments) {
  std::vector<Index3> voxels;
  for (int x = 0; x < 80; ++x)  // slope 1:2 along x (one voxel up every two columns), 3 layers thick
    for (int y = 0; y < 20; ++y)
      for (int z = x / 2 - 2; z <= x / 2; ++z) voxels.emplace_back(x, y, z);
  const auto r = segmentObjects(passOver(voxels), kS);
  EXPECT_TRUE(r.segments.empty());
  EXPECT_EQ(r.object_voxels, 0u);
}

// --- objects: segments matched to the truth ----------------------------------------------------------------

// The floor plane z = 0.03 with a pylon P1 (axis (2.2, 3.2), radius 0.3, to 3 m) and a box B, and a
// map holding the floor band, a column beside the pylon's axis and a blob in open water.
struct ObjectScene {
  AnalyticGroundTruth gt;
  map::OccupancyMap m = makeMap();
  ObjectScene() {
    gt.addPlane(Vec3(0, 0, 0.03), Vec3::UnitZ());
    gt.addVerticalCylinder(2.2, 3.2, 0.3, 0.0, 3.0, "P1");
    gt.addBox(box(Vec3(4.0, 0.5, 0.03), Vec3(4.8, 1.3, 0.8)), "B");  // no voxels: missed
    for (const auto& v : floorBand()) setVoxel(m, v, 2.0f);
    for (int x = 24; x < 27; ++x)  // a 3 × 3 column centred on (2.55, 3.35): 0.35, 0.15 off the axis
      for (int y = 32; y < 35; ++y)
        for (int z = 1; z <= 25; ++z) setVoxel(m, Index3(x, y, z), 2.0f);
    for (int x = 10; x < 13; ++x)  // a blob over open water, 1.1 m up, far from every object
      for (int y = 50; y < 53; ++y)
        for (int z = 11; z < 14; ++z) setVoxel(m, Index3(x, y, z), 2.0f);
  }
};

TEST(Metrics, ObjectsAreSegmentedWithoutTheTruthThenMatched) {
  ObjectScene s;
  const auto r = evaluateMap(s.m, s.gt, {}, {});
  const auto& loc = r.localisation;
  EXPECT_EQ(loc.segments, 2u);
  ASSERT_EQ(loc.objects.size(), 2u);
  const auto& p1 = loc.objects[0];
  EXPECT_EQ(p1.name, "P1");
  EXPECT_TRUE(p1.found);
  EXPECT_TRUE(p1.vertical_axis);
  EXPECT_NEAR(p1.centroid.x(), 2.55, 1e-9);
  EXPECT_NEAR(p1.centroid.y(), 3.35, 1e-9);
  EXPECT_NEAR(p1.horizontal_error, std::hypot(0.35, 0.15), 1e-9);
  EXPECT_NEAR(loc.mean_error, std::hypot(0.35, 0.15), 1e-9);
  EXPECT_NEAR(p1.map_top, 2.6, 1e-9);
  EXPECT_NEAR(p1.true_top, 3.0, 1e-9);
  EXPECT_FALSE(loc.objects[1].found);
  // Without frames every object is expected: B is a miss, the blob a false object.
  EXPECT_EQ(loc.in_view, 2u);
  ASSERT_EQ(loc.missing_in_view.size(), 1u);
  EXPECT_EQ(loc.missing_in_view[0], "B");
  ASSERT_EQ(loc.false_objects.size(), 1u);
  EXPECT_EQ(loc.false_objects[0].voxels, 27u);
  EXPECT_NEAR(loc.false_objects[0].centroid.z(), 1.25, 1e-9);

  MetricsConfig tight;
  tight.match_radius = 0.3;  // the column is 0.38 m off the axis: now a false object, P1 missed
  const auto t = evaluateMap(s.m, s.gt, {}, tight).localisation;
  EXPECT_FALSE(t.objects[0].found);
  EXPECT_EQ(t.false_objects.size(), 2u);
}

TEST(Metrics, OnlyObjectsInLineOfSightAreExpected) {
  ObjectScene s;
  // A sonar at (2.2, 0, 1) looking along +y, 60° × 60°, 5 m: P1 (3.2 m ahead) is in view; B
  // (at x 4–4.8, y 0.5–1.3) is more than 50° off the boresight: outside the 30° half-width.
  const auto sonar = SonarDescription::Uniform("fwd", 32, 60 * kDeg, 100, 0.5, 5.0, 60 * kDeg);
  const FrameView frame{sonar, Pose::FromRollPitchYaw(Vec3(2.2, 0.0, 1.0), {0, 0, 90 * kDeg})};
  auto loc = evaluateMap(s.m, s.gt, {frame}, {}).localisation;
  EXPECT_TRUE(loc.objects[0].in_view);
  EXPECT_FALSE(loc.objects[1].in_view);
  EXPECT_EQ(loc.in_view, 1u);
  EXPECT_TRUE(loc.missing_in_view.empty());
  // Seen from (4.4, −1, 0.5) looking along +y, B is 1.5 m ahead but a wall at y −0.5 hides it.
  const FrameView at_b{sonar, Pose::FromRollPitchYaw(Vec3(4.4, -1.0, 0.5), {0, 0, 90 * kDeg})};
  EXPECT_TRUE(evaluateMap(s.m, s.gt, {at_b}, {}).localisation.objects[1].in_view);
  s.gt.addBox(box(Vec3(3.0, -0.55, 0.0), Vec3(6.0, -0.5, 3.0)));
  EXPECT_FALSE(evaluateMap(s.m, s.gt, {at_b}, {}).localisation.objects[1].in_view);
}

TEST(Metrics, WideObjectsAreStructuresWithoutAPositionError) {
  AnalyticGroundTruth gt;
  gt.addPlane(Vec3(0, 0, 0.03), Vec3::UnitZ());
  gt.addBox(box(Vec3(5.0, -10.0, 0.0), Vec3(6.0, 10.0, 2.0)), "wall");  // 20 m long
  auto m = makeMap();
  for (int x = 40; x < 50; ++x)
    for (int y = 0; y < 40; ++y) setVoxel(m, Index3(x, y, 0), 2.0f);
  for (int y = 0; y < 40; ++y)  // the wall's face at x 4.95, seen up to 1.5 m
    for (int z = 1; z < 15; ++z) setVoxel(m, Index3(49, y, z), 2.0f);
  const auto loc = evaluateMap(m, gt, {}, {}).localisation;
  ASSERT_EQ(loc.objects.size(), 1u);
  EXPECT_TRUE(loc.objects[0].structure);
  EXPECT_TRUE(loc.objects[0].found);
  EXPECT_TRUE(std::isnan(loc.objects[0].position_error));
  EXPECT_TRUE(loc.false_objects.empty());
  EXPECT_TRUE(std::isnan(loc.mean_position_error));
}

// The simulator's scene through the same interface: a map occupying exactly the voxels its visible
// surfaces cross has no phantom, no buried voxel, surface precision 1 and recall 1, and finds its
// pylon (whose base is buried 1 m deep) within a fraction of a voxel.
TEST(Metrics, PerfectMapOfASimulatorScene) {
  sim::Scene scene;
  sim::Floor floor;
  floor.z = 0.0;
  floor.x_min = floor.y_min = -10;
  floor.x_max = floor.y_max = 10;
  scene.setFloor(floor);
  sim::Primitive pylon;
  pylon.type = sim::Primitive::Type::kCylinder;
  pylon.from = Vec3(2.0, 3.0, -1.0);
  pylon.to = Vec3(2.0, 3.0, 3.0);
  pylon.radius = 0.3;
  scene.addObject({"P1", false, {pylon}, 1.0, std::nullopt});
  scene.commit();

  const AlignedBox region = box(Vec3(0.0, 1.0, -1.5), Vec3(4.0, 5.0, 3.5));
  auto m = makeMap();
  for (const Vec3& p : scene.sampleSurfaces(0.05, region))
    if (p.z() >= -1e-9) setVoxel(m, m.layer().pointToVoxel(p), 2.0f);  // the exposed surfaces
  const FrameView above{SonarDescription::Uniform("down", 64, 120 * kDeg, 100, 0.5, 30.0, 90 * kDeg),
                        Pose::FromRollPitchYaw(Vec3(2.0, 3.0, 20.0), {0.0, 90 * kDeg, 0.0})};
  MetricsConfig cfg;
  cfg.region = region;
  const auto r = evaluateMap(m, scene, {above}, cfg);
  EXPECT_DOUBLE_EQ(r.classes.surface_precision, 1.0);
  EXPECT_EQ(r.classes.phantom, 0u);
  EXPECT_EQ(r.classes.buried, 0u);
  EXPECT_GT(r.recall.surface_voxels, 1000u);
  // Seen from straight above its axis, the pylon hides its own sides (behind its top) and the floor
  // around its foot: they are in the field of view but not in line of sight.
  EXPECT_LT(r.recall.surface_voxels, r.recall.surface_voxels_in_fov);
  EXPECT_GT(r.recall.recall, 0.99);
  ASSERT_EQ(r.localisation.objects.size(), 1u);
  EXPECT_TRUE(r.localisation.objects[0].found);
  EXPECT_TRUE(r.localisation.objects[0].in_view);
  EXPECT_LT(r.localisation.objects[0].horizontal_error, 0.5 * kS);
  EXPECT_TRUE(r.localisation.false_objects.empty());
  EXPECT_NEAR(r.localisation.objects[0].map_top, 3.0, kS + 1e-9);
}

// --- streaming --------------------------------------------------------------------------------------------

// The same map visited in another order (reversed, as a file reader might) gives the same result.
class ReversedVoxels final : public VoxelSource {
 public:
  explicit ReversedVoxels(const map::OccupancyMap& m) : m_(m) {}
  const map::OccupancyMapConfig& config() const override { return m_.config(); }
  void forEachObserved(const VoxelVisitor& visit) const override {
    std::vector<std::pair<Index3, map::OccupancyVoxel>> all;
    m_.layer().forEachVoxel([&](const Index3& i, const map::OccupancyVoxel& v) {
      if (v.observations > 0) all.emplace_back(i, v);
    });
    for (auto it = all.rbegin(); it != all.rend(); ++it) visit(it->first, it->second);
  }

 private:
  const map::OccupancyMap& m_;
};

TEST(Metrics, ResultDoesNotDependOnTheVisitingOrder) {
  ObjectScene s;
  const std::string a = toJsonText(evaluateMap(s.m, s.gt, {downwardFrame()}, {}));
  const std::string b = toJsonText(evaluateMap(ReversedVoxels(s.m), s.gt, {downwardFrame()}, {}));
  EXPECT_EQ(a, b);
}

// --- precision–recall sweep ------------------------------------------------------------------------

PrPoint pr(double t, size_t occupied, double precision, double recall) {
  PrPoint p;
  p.threshold = t;
  p.occupied = occupied;
  p.precision = precision;
  p.recall = recall;
  return p;
}

TEST(PrCurve, AreaOfAHandMadeCurve) {
  std::vector<PrPoint> pts = {pr(0.6, 10, 0.5, 0.8), pr(0.7, 5, 0.8, 0.5), pr(0.8, 2, 1.0, 0.2),
                              pr(0.9, 0, std::numeric_limits<double>::quiet_NaN(), 0.0)};
  // Held at 1.0 from recall 0 to 0.2, then trapezoids: 0.2 + 0.3·0.9 + 0.3·0.65.
  EXPECT_NEAR(prCurveArea(pts), 0.2 + 0.27 + 0.195, 1e-12);
  EXPECT_NEAR(prCurveArea({pr(0.6, 1, 1.0, 1.0), pr(0.9, 1, 1.0, 1.0)}), 1.0, 1e-12);
  EXPECT_NEAR(prCurveArea({pr(0.6, 1, 1.0, 0.5)}), 0.5, 1e-12);
  EXPECT_TRUE(std::isnan(prCurveArea({})));
}

TEST(PrCurve, SweepOverAMap) {
  AnalyticGroundTruth gt;
  gt.addPlane(Vec3(0, 0, 0.03), Vec3::UnitZ());
  auto m = makeMap();
  setVoxel(m, Index3(0, 0, 0), logOdds(0.99));
  setVoxel(m, Index3(1, 0, 0), logOdds(0.9));
  setVoxel(m, Index3(2, 0, 0), logOdds(0.7));
  setVoxel(m, Index3(0, 0, 4), logOdds(0.8));  // 0.42 m up: near, not surface
  MetricsConfig cfg;
  cfg.region = box(Vec3(0.01, 0.01, -0.5), Vec3(0.39, 0.29, 2.5));  // 12 surface voxels
  cfg.sweep_thresholds = {0.6, 0.75, 0.85, 0.95, 0.99};
  const auto r = evaluateMap(m, gt, {downwardFrame()}, cfg);
  const auto& p = r.pr_curve.points;
  ASSERT_EQ(p.size(), 5u);
  const double expected_precision[] = {0.75, 2.0 / 3.0, 1.0, 1.0, 1.0};
  const double expected_recall[] = {3.0 / 12, 2.0 / 12, 2.0 / 12, 1.0 / 12, 1.0 / 12};
  const size_t expected_occupied[] = {4, 3, 2, 1, 1};
  for (size_t i = 0; i < 5; ++i) {
    EXPECT_EQ(p[i].occupied, expected_occupied[i]) << i;
    EXPECT_NEAR(p[i].precision, expected_precision[i], 1e-12) << i;
    EXPECT_NEAR(p[i].recall, expected_recall[i], 1e-12) << i;
    EXPECT_EQ(p[i].phantom, 0u);
  }
  // Sorted: (1/12, 1) (1/12, 1) (2/12, 1) (2/12, 2/3) (3/12, 3/4).
  EXPECT_NEAR(r.pr_curve.area, (1.0 + 1.0 + 0.5 * (2.0 / 3.0 + 0.75)) / 12.0, 1e-12);
  EXPECT_NEAR(r.pr_curve.recall_min, 1.0 / 12, 1e-12);
  EXPECT_NEAR(r.pr_curve.recall_max, 3.0 / 12, 1e-12);
}

// --- open water ---------------------------------------------------------------------------------------

TEST(Metrics, OpenWaterFalseOccupancy) {
  AnalyticGroundTruth gt;
  gt.addPlane(Vec3(0, 0, -10), Vec3::UnitZ());
  auto m = makeMap();
  setVoxel(m, Index3(50, 50, 50), -2.0f);
  setVoxel(m, Index3(51, 50, 50), -2.0f);
  setVoxel(m, Index3(52, 50, 50), 0.2f);   // observed, unknown
  setVoxel(m, Index3(53, 50, 50), 2.0f);   // occupied in open water
  setVoxel(m, Index3(80, 50, 50), 2.0f);   // occupied but outside the region
  MetricsConfig cfg;
  cfg.open_water = {{"gap", box(Vec3(5, 5, 5), Vec3(6, 6, 6))}, {"above", box(Vec3(0, 0, 20), Vec3(1, 1, 21))}};
  const auto r = evaluateMap(m, gt, {}, cfg);
  ASSERT_EQ(r.open_water.size(), 2u);
  EXPECT_EQ(r.open_water[0].observed, 4u);  // the block's never-observed voxels do not count
  EXPECT_EQ(r.open_water[0].occupied, 1u);
  EXPECT_DOUBLE_EQ(r.open_water[0].fraction, 0.25);
  EXPECT_EQ(r.open_water[1].observed, 0u);
  EXPECT_TRUE(std::isnan(r.open_water[1].fraction));
  EXPECT_EQ(r.open_water_occupied, 1u);
  EXPECT_DOUBLE_EQ(r.open_water_fraction, 0.25);
}

// --- config and rendering -----------------------------------------------------------------------------

TEST(Metrics, BadConfigIsRejectedNamingTheField) {
  AnalyticGroundTruth gt;
  const auto m = makeMap();
  auto expectThrows = [&](const MetricsConfig& cfg, const std::string& field) {
    try {
      evaluateMap(m, gt, {}, cfg);
      ADD_FAILURE() << "no exception for " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  MetricsConfig c;
  c.probability_threshold = 0.5;
  expectThrows(c, "probability_threshold");
  c = {};
  c.surface_sample_fraction = 0.6;
  expectThrows(c, "surface_sample_fraction");
  c = {};
  c.sweep_thresholds = {0.7, 1.0};
  expectThrows(c, "sweep_thresholds");
  c = {};
  c.near_band = 0.2;  // below the surface band
  expectThrows(c, "near_band");
  c = {};
  c.match_radius = 0;
  expectThrows(c, "match_radius");
  c = {};
  c.segmentation.max_floor_slope = -1;
  expectThrows(c, "segmentation.max_floor_slope");
  c = {};
  c.open_water = {{"nothing", AlignedBox()}};
  expectThrows(c, "open_water");
}

TEST(Report, JsonHasEveryMetricAndNullForUndefined) {
  ObjectScene s;
  const auto r = evaluateMap(s.m, s.gt, {}, {});
  const auto j = nlohmann::json::parse(toJsonText(r));
  EXPECT_EQ(j["classes"]["occupied"].get<size_t>(), r.classes.occupied);
  EXPECT_TRUE(j["headline"]["recall"].is_null());  // no frames
  EXPECT_NEAR(j["headline"]["phantom_rate"].get<double>(), r.classes.phantom_rate, 1e-12);
  EXPECT_EQ(j["headline"]["false_objects"], 1);
  EXPECT_EQ(j["headline"]["objects_missed"], 1);
  EXPECT_NEAR(j["localisation"]["mean_error_m"].get<double>(), std::hypot(0.35, 0.15), 1e-9);
  EXPECT_EQ(j["pr_curve"]["points"].size(), defaultSweepThresholds().size());
  EXPECT_TRUE(j["solid_inclusive"].contains("precision_solids_correct"));
  EXPECT_FALSE(j.contains("classification"));  // the old ambiguous precision is gone
  EXPECT_TRUE(j.contains("open_water"));
  EXPECT_EQ(nlohmann::json::parse(toJsonText(r, -1)), j);  // the indent changes only the layout
  const std::string text = formatReport(r);
  EXPECT_NE(text.find("phantom rate"), std::string::npos);
  EXPECT_NE(text.find("P1"), std::string::npos);
}

}  // namespace
}  // namespace sonarmap::eval
