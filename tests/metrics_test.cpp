// Map-quality metrics on hand-computable cases (docs/evaluation.md has the definitions).
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "sonarmap/eval/analytic_ground_truth.h"
#include "sonarmap/eval/metrics.h"
#include "sonarmap/eval/report.h"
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

// --- precision, recall, F1, artefacts -------------------------------------------------------------

TEST(Metrics, PlaneGivesExactCountsPrecisionRecallF1) {
  AnalyticGroundTruth gt;
  gt.addPlane(Vec3(0, 0, 0.03), Vec3::UnitZ());  // floor, solid below; √3·s/2 = 0.0866
  auto m = makeMap();
  // Truly occupied:
  setVoxel(m, Index3(0, 0, 0), 2.0f);   // centre z 0.05: 0.02 from the floor
  setVoxel(m, Index3(1, 0, 0), 2.0f);
  setVoxel(m, Index3(2, 0, 0), 2.0f);
  setVoxel(m, Index3(0, 0, -1), 2.0f);  // centre z −0.05: 0.08 from the floor (and inside)
  setVoxel(m, Index3(0, 0, -3), 2.0f);  // centre z −0.25: inside the solid, 0.28 from the floor
  // Not truly occupied:
  setVoxel(m, Index3(0, 0, 1), 2.0f);   // centre z 0.15: 0.12 from the floor
  setVoxel(m, Index3(1, 0, 1), 2.0f);
  setVoxel(m, Index3(0, 0, 20), 2.0f);  // centre z 2.05: 2.02 m from the floor → an artefact
  // Observed but free, and a voxel just below the map's threshold.
  setVoxel(m, Index3(3, 0, 0), -2.0f);
  setVoxel(m, Index3(3, 1, 0), 0.4f);

  MetricsConfig cfg;
  cfg.region = box(Vec3(0.01, 0.01, -0.5), Vec3(0.39, 0.29, 2.5));
  const auto r = evaluateMap(m, gt, {downwardFrame()}, cfg);
  const auto& c = r.classification;
  EXPECT_EQ(r.observed_voxels, 10u);
  EXPECT_EQ(c.occupied, 8u);
  EXPECT_EQ(c.true_positive, 5u);
  EXPECT_EQ(c.interior_true_positive, 1u);
  EXPECT_EQ(c.false_positive, 3u);
  EXPECT_DOUBLE_EQ(c.precision, 5.0 / 8.0);
  // The clipped floor patch covers voxels x 0..3, y 0..2 at z index 0: 12 surface voxels, 3 occupied.
  EXPECT_EQ(c.surface_voxels, 12u);
  EXPECT_EQ(c.surface_hits, 3u);
  EXPECT_EQ(c.false_negative, 9u);
  EXPECT_DOUBLE_EQ(c.recall, 0.25);
  EXPECT_NEAR(c.f1, 2 * 0.625 * 0.25 / 0.875, 1e-12);
  EXPECT_EQ(r.surface_samples, r.surface_samples_in_view);
  EXPECT_EQ(r.artefacts.count, 1u);
  EXPECT_DOUBLE_EQ(r.artefacts.fraction, 1.0 / 8.0);
}

TEST(Metrics, ArtefactDistanceIsConfigurable) {
  AnalyticGroundTruth gt;
  gt.addPlane(Vec3(0, 0, 0.03), Vec3::UnitZ());
  auto m = makeMap();
  setVoxel(m, Index3(0, 0, 5), 2.0f);   // 0.52 m above the floor
  setVoxel(m, Index3(0, 0, 12), 2.0f);  // 1.22 m
  setVoxel(m, Index3(0, 0, 30), 2.0f);  // 3.02 m
  setVoxel(m, Index3(0, 0, -30), 2.0f); // deep inside the floor: never an artefact
  MetricsConfig cfg;
  EXPECT_EQ(evaluateMap(m, gt, {}, cfg).artefacts.count, 2u);
  cfg.artefact_distance = 0.5;
  EXPECT_EQ(evaluateMap(m, gt, {}, cfg).artefacts.count, 3u);
  cfg.artefact_distance = 2.0;
  const auto r = evaluateMap(m, gt, {}, cfg);
  EXPECT_EQ(r.artefacts.count, 1u);
  EXPECT_DOUBLE_EQ(r.artefacts.fraction, 0.25);
  // Without frames there is no surface to recall.
  EXPECT_TRUE(std::isnan(r.classification.recall));
  EXPECT_TRUE(std::isnan(r.classification.f1));
  EXPECT_EQ(r.classification.surface_voxels, 0u);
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

  auto r = evaluateMap(m, gt, {near_frame}, {});
  EXPECT_EQ(r.classification.surface_voxels, 8u);  // the far box is 22 m away: out of range
  EXPECT_EQ(r.classification.surface_hits, 6u);
  EXPECT_DOUBLE_EQ(r.classification.recall, 0.75);
  EXPECT_DOUBLE_EQ(r.classification.precision, 1.0);

  r = evaluateMap(m, gt, {near_frame, far_frame}, {});
  EXPECT_EQ(r.classification.surface_voxels, 16u);
  EXPECT_EQ(r.classification.surface_hits, 14u);
  EXPECT_DOUBLE_EQ(r.classification.recall, 14.0 / 16.0);

  // Turned away (yaw 180°) the near sonar sees nothing.
  const FrameView away{sonar, Pose::FromRollPitchYaw(Vec3(-2.0, 0.1, 0.1), {0, 0, 180 * kDeg})};
  r = evaluateMap(m, gt, {away}, {});
  EXPECT_EQ(r.classification.surface_voxels, 0u);
  EXPECT_TRUE(std::isnan(r.classification.recall));
}

TEST(Metrics, ExplicitProbabilityThresholdReplacesTheMapsOwn) {
  AnalyticGroundTruth gt;
  gt.addPlane(Vec3(0, 0, 0.03), Vec3::UnitZ());
  auto m = makeMap();
  setVoxel(m, Index3(0, 0, 0), logOdds(0.7));   // occupied by the map's 0.625 rule, not at P = 0.9
  setVoxel(m, Index3(1, 0, 0), logOdds(0.99));  // clamped value: still occupied at P = 0.99
  setVoxel(m, Index3(0, 0, 3), logOdds(0.95));  // a false positive at both
  MetricsConfig cfg;
  EXPECT_EQ(evaluateMap(m, gt, {}, cfg).classification.occupied, 3u);
  cfg.probability_threshold = 0.9;
  auto r = evaluateMap(m, gt, {}, cfg);
  EXPECT_EQ(r.classification.occupied, 2u);
  EXPECT_DOUBLE_EQ(r.classification.precision, 0.5);
  cfg.probability_threshold = 0.99;
  r = evaluateMap(m, gt, {}, cfg);
  EXPECT_EQ(r.classification.occupied, 1u);
  EXPECT_DOUBLE_EQ(r.classification.precision, 1.0);
}

// --- localisation and vertical extent ---------------------------------------------------------------

// Four occupied voxels whose centres average (2.35, 3.55), beside a pylon on the axis (2, 3).
void addPylonCluster(map::OccupancyMap& m) {
  for (int x : {22, 24})
    for (int y : {34, 36}) setVoxel(m, Index3(x, y, 10), 2.0f);
}
const double kClusterError = std::hypot(0.35, 0.55);

TEST(Metrics, PylonCentroidOffsetGivesThatErrorAndMissingPylonsAreListed) {
  AnalyticGroundTruth gt;
  gt.addVerticalCylinder(2.0, 3.0, 0.3, 0.0, 3.0, "P1");
  gt.addVerticalCylinder(10.0, 10.0, 0.3, 0.0, 3.0, "P2");
  auto m = makeMap();
  addPylonCluster(m);
  setVoxel(m, Index3(22, 34, 35), 2.0f);  // centre z 3.55: above the pylon's bounds + a voxel
  setVoxel(m, Index3(44, 30, 10), 2.0f);  // 2.45 m from the axis: outside the search radius
  const auto r = evaluateMap(m, gt, {}, {});
  const auto& loc = r.localisation;
  ASSERT_EQ(loc.objects.size(), 2u);
  EXPECT_TRUE(loc.objects[0].found);
  EXPECT_EQ(loc.objects[0].voxels, 4u);
  EXPECT_NEAR(loc.objects[0].centroid.x(), 2.35, 1e-9);
  EXPECT_NEAR(loc.objects[0].centroid.y(), 3.55, 1e-9);
  EXPECT_NEAR(loc.objects[0].horizontal_error, kClusterError, 1e-9);
  EXPECT_FALSE(loc.objects[1].found);
  EXPECT_EQ(loc.found, 1u);
  EXPECT_NEAR(loc.mean_error, kClusterError, 1e-9);
  ASSERT_EQ(loc.missing.size(), 1u);
  EXPECT_EQ(loc.missing[0], "P2");

  MetricsConfig wide;
  wide.localisation_radius = 3.0;  // now the far voxel counts: centroid x (2·2.25 + 2·2.45 + 4.45)/5
  const auto w = evaluateMap(m, gt, {}, wide);
  EXPECT_EQ(w.localisation.objects[0].voxels, 5u);
  EXPECT_NEAR(w.localisation.objects[0].centroid.x(), (2 * 2.25 + 2 * 2.45 + 4.45) / 5, 1e-9);
}

TEST(Metrics, PylonsNoFrameSawAreMissingButNotMissedInView) {
  AnalyticGroundTruth gt;
  gt.addVerticalCylinder(2.0, 3.0, 0.3, 0.0, 3.0, "P1");
  gt.addVerticalCylinder(10.0, 10.0, 0.3, 0.0, 3.0, "P2");
  gt.addVerticalCylinder(2.0, -3.0, 0.3, 0.0, 3.0, "P3");
  auto m = makeMap();
  addPylonCluster(m);  // P1 found; P2 and P3 have no voxels
  // A sonar at (2, 0, 1) looking along +y, 60° × 60°, 5 m: P1 (3 m ahead) is in view, P3 is behind
  // it and P2 (12.8 m away) beyond its range.
  const auto sonar = SonarDescription::Uniform("fwd", 32, 60 * kDeg, 100, 0.5, 5.0, 60 * kDeg);
  const FrameView frame{sonar, Pose::FromRollPitchYaw(Vec3(2.0, 0.0, 1.0), {0, 0, 90 * kDeg})};
  auto loc = evaluateMap(m, gt, {frame}, {}).localisation;
  ASSERT_EQ(loc.objects.size(), 3u);
  EXPECT_TRUE(loc.objects[0].in_view);
  EXPECT_FALSE(loc.objects[1].in_view);
  EXPECT_FALSE(loc.objects[2].in_view);
  EXPECT_EQ(loc.in_view, 1u);
  EXPECT_EQ(loc.missing.size(), 2u);
  EXPECT_TRUE(loc.missing_in_view.empty());

  // Turned to look along −y it sees P3 (missing: a real miss) and no longer P1.
  const FrameView back{sonar, Pose::FromRollPitchYaw(Vec3(2.0, 0.0, 1.0), {0, 0, -90 * kDeg})};
  loc = evaluateMap(m, gt, {back}, {}).localisation;
  EXPECT_FALSE(loc.objects[0].in_view);
  EXPECT_TRUE(loc.objects[2].in_view);
  ASSERT_EQ(loc.missing_in_view.size(), 1u);
  EXPECT_EQ(loc.missing_in_view[0], "P3");

  // Without frames nothing can be told: every pylon counts as in view.
  loc = evaluateMap(m, gt, {}, {}).localisation;
  EXPECT_EQ(loc.in_view, 3u);
  EXPECT_EQ(loc.missing_in_view.size(), 2u);
}

TEST(Metrics, FloorVoxelsNearAPylonAreAttributedToTheFloor) {
  AnalyticGroundTruth gt;
  gt.addPlane(Vec3(0, 0, 0.03), Vec3::UnitZ());
  gt.addVerticalCylinder(2.0, 3.0, 0.3, 0.0, 3.0, "P1");
  auto m = makeMap();
  addPylonCluster(m);
  for (int x = 30; x < 35; ++x) setVoxel(m, Index3(x, 30, 0), 2.0f);  // floor seen on one side only
  auto r = evaluateMap(m, gt, {}, {});
  EXPECT_EQ(r.localisation.objects[0].voxels, 4u);
  EXPECT_NEAR(r.localisation.objects[0].horizontal_error, kClusterError, 1e-9);
  MetricsConfig raw;
  raw.attribute_to_nearest_surface = false;
  r = evaluateMap(m, gt, {}, raw);
  EXPECT_EQ(r.localisation.objects[0].voxels, 9u);
  EXPECT_NEAR(r.localisation.objects[0].horizontal_error, std::hypot(25.65 / 9 - 2.0, 29.45 / 9 - 3.0), 1e-9);
}

TEST(Metrics, VerticalExtentOfAnObject) {
  AnalyticGroundTruth gt;
  gt.addBox(box(Vec3(1.02, 1.02, 0.0), Vec3(1.38, 1.38, 0.8)), "crate");
  auto m = makeMap();
  for (int z = 2; z <= 8; ++z) setVoxel(m, Index3(12, 12, z), 2.0f);  // faces 0.2 … 0.9
  setVoxel(m, Index3(12, 12, 12), 2.0f);  // centre z 1.25: beyond the bounds inflated by a voxel
  setVoxel(m, Index3(15, 12, 4), 2.0f);   // centre x 1.55: beyond them sideways
  setVoxel(m, Index3(13, 13, 5), -2.0f);  // free: ignored
  const auto r = evaluateMap(m, gt, {}, {});
  ASSERT_EQ(r.vertical_extent.size(), 1u);
  const auto& e = r.vertical_extent[0];
  EXPECT_EQ(e.name, "crate");
  EXPECT_TRUE(e.found);
  EXPECT_EQ(e.voxels, 7u);
  EXPECT_NEAR(e.true_bottom, 0.0, 1e-12);
  EXPECT_NEAR(e.true_top, 0.8, 1e-12);
  EXPECT_NEAR(e.map_bottom, 0.2, 1e-9);
  EXPECT_NEAR(e.map_top, 0.9, 1e-9);
  EXPECT_NEAR(e.bottom_error, 0.2, 1e-9);
  EXPECT_NEAR(e.top_error, 0.1, 1e-9);
  EXPECT_NEAR(e.extent_error, -0.1, 1e-9);
  EXPECT_TRUE(r.localisation.objects.empty());  // a box has no vertical axis
}

TEST(Metrics, VerticalExtentOfAMissingObjectIsUndefined) {
  AnalyticGroundTruth gt;
  gt.addBox(box(Vec3(1, 1, 0), Vec3(2, 2, 1)), "ghost");
  const auto r = evaluateMap(makeMap(), gt, {}, {});
  ASSERT_EQ(r.vertical_extent.size(), 1u);
  EXPECT_FALSE(r.vertical_extent[0].found);
  EXPECT_TRUE(std::isnan(r.vertical_extent[0].top_error));
}

// A floor and a pylon standing 1 m deep in it, whose sampleSurfaces does NOT leave out the buried
// part (as a ground truth may): the metrics must drop buried samples themselves.
class UnfilteredFloorAndPylon final : public GroundTruthGeometry {
 public:
  UnfilteredFloorAndPylon() {
    floor_.addPlane(Vec3(0, 0, 0.03), Vec3::UnitZ());
    pylon_.addVerticalCylinder(2.0, 3.0, 0.3, -1.0, 3.0, "P1");
  }
  double distanceToSurface(const Vec3& p) const override {
    return std::min(floor_.distanceToSurface(p), pylon_.distanceToSurface(p));
  }
  bool insideSolid(const Vec3& p) const override { return floor_.insideSolid(p) || pylon_.insideSolid(p); }
  std::vector<Vec3> sampleSurfaces(double spacing, const AlignedBox& region) const override {
    auto a = floor_.sampleSurfaces(spacing, region), b = pylon_.sampleSurfaces(spacing, region);
    a.insert(a.end(), b.begin(), b.end());
    return a;
  }
  std::vector<GroundTruthObject> objects() const override { return pylon_.objects(); }

 private:
  AnalyticGroundTruth floor_, pylon_;
};

TEST(Metrics, BuriedSurfacesAreNeitherRecalledNorPartOfTheVisibleExtent) {
  const UnfilteredFloorAndPylon gt;
  auto m = makeMap();
  for (int z = 0; z <= 29; ++z) setVoxel(m, Index3(23, 30, z), 2.0f);  // the pylon's +x side, floor to top
  // A sonar 5 m east looking west at the pylon, its 60° × 60° view reaching well below the floor.
  const FrameView frame{SonarDescription::Uniform("w", 32, 60 * kDeg, 100, 0.5, 8.0, 60 * kDeg),
                        Pose::FromRollPitchYaw(Vec3(7.0, 3.0, 1.0), {0, 0, 180 * kDeg})};
  MetricsConfig cfg;
  cfg.region = box(Vec3(1.5, 2.5, -1.5), Vec3(2.5, 3.5, 3.5));  // around the pylon only
  const auto r = evaluateMap(m, gt, {frame}, cfg);
  // No surface voxel below the floor's voxel layer z index 0: the buried part is not asked for.
  ASSERT_GT(r.classification.surface_voxels, 0u);
  EXPECT_LT(r.surface_samples_in_view, r.surface_samples);
  ASSERT_EQ(r.vertical_extent.size(), 1u);
  const auto& e = r.vertical_extent[0];
  EXPECT_NEAR(e.bounds_bottom, -1.0, 1e-12);
  EXPECT_NEAR(e.true_bottom, 0.03, 0.026);  // the floor, within the exposure probe (s/4)
  EXPECT_NEAR(e.true_top, 3.0, 1e-12);
  EXPECT_NEAR(e.map_bottom, 0.1, 1e-9);  // the voxel at z index 0 is nearer the floor: the floor's
  EXPECT_NEAR(e.map_top, 3.0, 1e-9);
  EXPECT_NEAR(e.top_error, 0.0, 1e-9);
  // Recall: the column is occupied where the surface voxels at x index 23 are; nothing below z 0.
  AnalyticGroundTruth filtered;  // the same scene with buried samples removed at the source
  filtered.addPlane(Vec3(0, 0, 0.03), Vec3::UnitZ()).addVerticalCylinder(2.0, 3.0, 0.3, -1.0, 3.0, "P1");
  const auto f = evaluateMap(m, filtered, {frame}, cfg);
  EXPECT_EQ(f.classification.surface_voxels, r.classification.surface_voxels);
  EXPECT_EQ(f.classification.surface_hits, r.classification.surface_hits);
}

// The simulator's scene through the same interface: a map occupying exactly the voxels its visible
// surfaces cross scores precision 1 and recall 1, locates its pylon to a fraction of a voxel and
// recovers the pylon's visible height (its base is buried 1 m deep).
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
  EXPECT_DOUBLE_EQ(r.classification.precision, 1.0);
  EXPECT_GT(r.classification.surface_voxels, 1000u);
  EXPECT_GT(r.classification.recall, 0.99);
  EXPECT_EQ(r.artefacts.count, 0u);
  ASSERT_EQ(r.localisation.objects.size(), 1u);
  EXPECT_TRUE(r.localisation.objects[0].found);
  EXPECT_LT(r.localisation.objects[0].horizontal_error, 0.5 * kS);
  ASSERT_EQ(r.vertical_extent.size(), 1u);
  const auto& e = r.vertical_extent[0];
  // The scene reports object bounds from the floor up (the GroundTruthGeometry contract), so the
  // buried metre of the pylon is not part of them.
  EXPECT_NEAR(e.bounds_bottom, 0.0, 1e-9);
  EXPECT_NEAR(e.true_bottom, 0.0, 0.03);
  EXPECT_NEAR(e.true_top, 3.0, 1e-6);
  EXPECT_NEAR(e.top_error, 0.0, kS + 1e-9);
  EXPECT_NEAR(e.bottom_error, 0.0, kS + 0.03);
}

// --- precision–recall sweep ------------------------------------------------------------------------

TEST(PrCurve, AreaOfAHandMadeCurve) {
  std::vector<PrPoint> pts = {{0.6, 10, 0.5, 0.8}, {0.7, 5, 0.8, 0.5}, {0.8, 2, 1.0, 0.2},
                              {0.9, 0, std::numeric_limits<double>::quiet_NaN(), 0.0}};
  // Held at 1.0 from recall 0 to 0.2, then trapezoids: 0.2 + 0.3·0.9 + 0.3·0.65.
  EXPECT_NEAR(prCurveArea(pts), 0.2 + 0.27 + 0.195, 1e-12);
  EXPECT_NEAR(prCurveArea({{0.6, 1, 1.0, 1.0}, {0.9, 1, 1.0, 1.0}}), 1.0, 1e-12);
  EXPECT_NEAR(prCurveArea({{0.6, 1, 1.0, 0.5}}), 0.5, 1e-12);
  EXPECT_TRUE(std::isnan(prCurveArea({})));
}

TEST(PrCurve, SweepOverAMap) {
  AnalyticGroundTruth gt;
  gt.addPlane(Vec3(0, 0, 0.03), Vec3::UnitZ());
  auto m = makeMap();
  setVoxel(m, Index3(0, 0, 0), logOdds(0.99));
  setVoxel(m, Index3(1, 0, 0), logOdds(0.9));
  setVoxel(m, Index3(2, 0, 0), logOdds(0.7));
  setVoxel(m, Index3(0, 0, 1), logOdds(0.8));  // false positive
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
  c.localisation_radius = 0;
  expectThrows(c, "localisation_radius");
  c = {};
  c.open_water = {{"nothing", AlignedBox()}};
  expectThrows(c, "open_water");
}

TEST(Report, JsonHasEveryMetricAndNullForUndefined) {
  AnalyticGroundTruth gt;
  gt.addPlane(Vec3(0, 0, 0.03), Vec3::UnitZ());
  gt.addVerticalCylinder(2.0, 3.0, 0.3, 0.0, 3.0, "P1");
  auto m = makeMap();
  addPylonCluster(m);
  const auto r = evaluateMap(m, gt, {}, {});
  const auto j = toJson(r);
  EXPECT_EQ(j["classification"]["occupied"], 4);
  EXPECT_TRUE(j["classification"]["recall"].is_null());  // no frames
  EXPECT_NEAR(j["localisation"]["mean_error_m"].get<double>(), kClusterError, 1e-9);
  EXPECT_EQ(j["pr_curve"]["points"].size(), defaultSweepThresholds().size());
  EXPECT_TRUE(j.contains("artefacts"));
  EXPECT_TRUE(j.contains("open_water"));
  EXPECT_TRUE(j.contains("vertical_extent"));
  EXPECT_NO_THROW((void)j.dump());
  const std::string text = formatReport(r);
  EXPECT_NE(text.find("precision"), std::string::npos);
  EXPECT_NE(text.find("P1"), std::string::npos);
}

}  // namespace
}  // namespace sonarmap::eval
