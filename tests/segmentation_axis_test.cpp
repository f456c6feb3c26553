// The vertical-axis fit (eval/axis_fit.h) on hand-made geometry: voxelised arcs of known circles,
// with and without noise and outliers, against the closed form (the circle's centre; the arc
// centroid's distance R·sin(α)/α from it), and the fallbacks.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <numbers>
#include <random>
#include <utility>

#include "sonarmap/eval/analytic_ground_truth.h"
#include "sonarmap/eval/axis_fit.h"
#include "sonarmap/eval/metrics.h"
#include "sonarmap/eval/segmentation.h"

namespace sonarmap::eval {
namespace {

using map::Index3;
constexpr double kPi = std::numbers::pi;
constexpr double kDeg = kPi / 180.0;
constexpr double kS = 0.1;  // voxel edge, m

// A vertical circle's wall of radius `r` (m) around `centre`, `thickness` m thick radially, over the
// angles [from, from + span) (degrees), voxelised at kS: samples every third of a voxel edge along
// and across the band, each moved radially by Gaussian noise of σ = `noise` m, mark their columns,
// each weighted by `height` voxels.
std::vector<AxisColumn> voxelisedArc(Eigen::Vector2d centre, double r, double from_deg, double span_deg, double thickness = 0.1,
                                     double noise = 0.0, unsigned seed = 1, double height = 10.0) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> n(0.0, noise > 0.0 ? noise : 1.0);
  std::map<std::pair<long, long>, double> cols;
  const int steps = static_cast<int>(std::ceil(span_deg * kDeg * r / (kS / 3)));
  for (int k = 0; k < steps; ++k) {
    const double a = (from_deg + span_deg * (k + 0.5) / steps) * kDeg;
    for (double t = -0.5 * thickness; t <= 0.5 * thickness + 1e-12; t += kS / 3) {
      const double radius = r + t + (noise > 0.0 ? n(rng) : 0.0);
      const Eigen::Vector2d p = centre + radius * Eigen::Vector2d(std::cos(a), std::sin(a));
      cols[{static_cast<long>(std::floor(p.x() / kS)), static_cast<long>(std::floor(p.y() / kS))}] = height;
    }
  }
  std::vector<AxisColumn> out;
  for (const auto& [c, w] : cols)
    out.push_back({(Eigen::Vector2d(static_cast<double>(c.first), static_cast<double>(c.second)) + Eigen::Vector2d::Constant(0.5)) * kS, w});
  return out;
}

Eigen::Vector2d columnCentre(const Eigen::Vector2d& p) {
  return (Eigen::Vector2d(std::floor(p.x() / kS), std::floor(p.y() / kS)) + Eigen::Vector2d::Constant(0.5)) * kS;
}

// Distance of an arc's centroid from its circle's centre (closed form, thin arc of half-angle α).
double arcCentroidOffset(double r, double span_deg) {
  const double alpha = 0.5 * span_deg * kDeg;
  return r * std::sin(alpha) / alpha;
}

const Eigen::Vector2d kCentre(3.137, -2.718);  // not on the voxel grid
constexpr double kR = 0.9;                     // the bridge's pylons

// Noise-free voxelised arcs: the axis within one voxel edge of the true centre (each column centre
// is up to half a diagonal off the circle), the radius too; the centroid is where the closed form puts
// it, so the fit removes its bias.
TEST(AxisFit, VoxelisedArcsOfAKnownCircleGiveItsCentre) {
  for (double span : {90.0, 120.0, 180.0, 270.0, 360.0})
    for (double from : {-20.0, 0.0, 35.0, 160.0}) {
      const auto cols = voxelisedArc(kCentre, kR, from, span);
      const AxisFit f = fitVerticalAxis(cols, kS);
      SCOPED_TRACE(testing::Message() << "span " << span << "°, from " << from << "°");
      ASSERT_TRUE(f.fitted()) << toString(f.outcome);
      EXPECT_LT((f.axis - kCentre).norm(), kS);
      EXPECT_NEAR(f.radius, kR, kS);
      EXPECT_NEAR(f.arc_deg, span, 15.0);
      EXPECT_NEAR((f.centroid - kCentre).norm(), span < 360.0 ? arcCentroidOffset(kR, span) : 0.0, 0.5 * kS);
    }
}

// Radial noise of σ = 0.05 m (half a voxel edge) on every sample. Half circles and full circles:
// the axis within one voxel edge, also with outliers: a clump of smear in front of the arc's middle
// (10 % of the columns, 0.4–0.7 m outside the circle, as heavy as the wall) and 5 % of columns
// scattered over a 4 m square. Shorter arcs without outliers: the fit's own noise grows as the arc
// shortens; at 120° it still removes more than half of the centroid's bias. A 90° arc of this pylon
// is 0.26 m deep, about as deep as its noisy band (3 sigmas ≈ 0.3 m): it falls back (depth below 3
// sigmas) or, where it fits, also removes more than half of the bias.
TEST(AxisFit, NoiseAndOutliersStayWithinAVoxel) {
  for (double from : {0.0, 35.0, 160.0, 200.0})
    for (unsigned seed : {1u, 2u, 3u}) {
      for (double span : {90.0, 120.0}) {
        const AxisFit f = fitVerticalAxis(voxelisedArc(kCentre, kR, from, span, 0.1, 0.05, seed), kS);
        SCOPED_TRACE(testing::Message() << "span " << span << "°, from " << from << "°, seed " << seed);
        if (span == 90.0 && !f.fitted()) {
          EXPECT_EQ(f.outcome, AxisFitOutcome::kArcTooShallow);
          continue;
        }
        ASSERT_TRUE(f.fitted()) << toString(f.outcome);
        EXPECT_LT((f.axis - kCentre).norm(), 0.5 * arcCentroidOffset(kR, span));
      }
      for (double span : {180.0, 360.0}) {
        SCOPED_TRACE(testing::Message() << "span " << span << "°, from " << from << "°, seed " << seed);
        auto cols = voxelisedArc(kCentre, kR, from, span, 0.1, 0.05, seed);
        const AxisFit clean = fitVerticalAxis(cols, kS);
        ASSERT_TRUE(clean.fitted()) << toString(clean.outcome);
        EXPECT_LT((clean.axis - kCentre).norm(), kS);
        const double mid = (from + 0.5 * span) * kDeg;
        const Eigen::Vector2d out(std::cos(mid), std::sin(mid)), along(-std::sin(mid), std::cos(mid));
        std::map<std::pair<double, double>, bool> clump;
        for (int i = 0; clump.size() < cols.size() / 10; ++i) {
          const Eigen::Vector2d c = columnCentre(kCentre + out * (kR + 0.4 + 0.1 * (i % 4)) + along * (0.1 * (i / 4)));
          clump[{c.x(), c.y()}] = true;
        }
        for (const auto& [c, unused] : clump) cols.push_back({Eigen::Vector2d(c.first, c.second), 10.0});
        std::mt19937 rng(seed + 100);
        std::uniform_real_distribution<double> u(-2.0, 2.0);
        for (size_t k = 0, n = cols.size() / 20; k < n; ++k) cols.push_back({columnCentre(kCentre + Eigen::Vector2d(u(rng), u(rng))), 5.0});
        const AxisFit f = fitVerticalAxis(cols, kS);
        ASSERT_TRUE(f.fitted()) << toString(f.outcome);
        EXPECT_LT((f.axis - kCentre).norm(), kS);
        EXPECT_NEAR(f.radius, kR, kS);
        EXPECT_LT(f.inliers, cols.size());  // some columns rejected
      }
    }
}

TEST(AxisFit, TheResultDoesNotDependOnTheColumnOrder) {
  auto cols = voxelisedArc(kCentre, kR, 10.0, 150.0, 0.2, 0.03, 7);
  const AxisFit a = fitVerticalAxis(cols, kS);
  std::mt19937 rng(5);
  std::shuffle(cols.begin(), cols.end(), rng);
  const AxisFit b = fitVerticalAxis(cols, kS);
  ASSERT_TRUE(a.fitted());
  EXPECT_EQ(a.outcome, b.outcome);
  EXPECT_LT((a.axis - b.axis).norm(), 1e-9);
  EXPECT_NEAR(a.radius, b.radius, 1e-9);
}

// The fallbacks: the result is the weighted centroid, and the outcome says why.
TEST(AxisFit, ShortShallowOrShapelessProjectionsFallBackToTheCentroid) {
  auto expectFallback = [](const std::vector<AxisColumn>& cols, double voxel, AxisFitOutcome why) {
    const AxisFit f = fitVerticalAxis(cols, voxel);
    EXPECT_EQ(f.outcome, why) << toString(f.outcome);
    EXPECT_LT((f.axis - f.centroid).norm(), 1e-12);
    Eigen::Vector2d c = Eigen::Vector2d::Zero();
    double w = 0.0;
    for (const auto& col : cols) {
      c += col.weight * col.xy;
      w += col.weight;
    }
    EXPECT_LT((f.centroid - c / w).norm(), 1e-9);
  };
  // Arcs of 30° and 40° of the pylon: their depth (0.03, 0.05 m) is far below two voxels; the
  // circle fitted to them is wrong (smaller) and is refused (too short, too shallow or too thick for
  // its radius, depending on where the voxel grid cuts them).
  for (double span : {30.0, 40.0}) {
    const AxisFit f = fitVerticalAxis(voxelisedArc(kCentre, kR, 10.0, span), kS);
    EXPECT_FALSE(f.fitted());
    EXPECT_LT((f.axis - f.centroid).norm(), 1e-12);
  }
  // A small pile (r = 0.15 m, 1.5 voxels) seen over 120°: 0.075 m deep, too shallow, or a few
  // columns that no thin circle describes.
  {
    const AxisFit f = fitVerticalAxis(voxelisedArc(kCentre, 0.15, 0.0, 120.0), kS);
    EXPECT_FALSE(f.fitted());
    EXPECT_LT((f.axis - f.centroid).norm(), 1e-12);
  }
  // Five columns (< 8).
  auto few = voxelisedArc(kCentre, kR, 0.0, 180.0);
  few.resize(5);
  expectFallback(few, kS, AxisFitOutcome::kTooFewColumns);
  // A straight face (a wall): collinear columns.
  std::vector<AxisColumn> wall;
  for (int i = 0; i < 30; ++i) wall.push_back({Eigen::Vector2d(1.05 + 0.1 * i, 2.05), 5.0});
  expectFallback(wall, kS, AxisFitOutcome::kIllConditioned);
  // A filled 1.2 m square blob: no circle describes it.
  std::vector<AxisColumn> blob;
  for (int i = 0; i < 12; ++i)
    for (int j = 0; j < 12; ++j) blob.push_back({Eigen::Vector2d(0.05 + 0.1 * i, 0.05 + 0.1 * j), 3.0});
  expectFallback(blob, kS, AxisFitOutcome::kTooScattered);
  // The same pylon at 1 m voxels: a handful of columns.
  std::vector<AxisColumn> coarse = {{Eigen::Vector2d(2.5, -3.5), 4.0}, {Eigen::Vector2d(3.5, -3.5), 6.0}, {Eigen::Vector2d(2.5, -2.5), 3.0}};
  expectFallback(coarse, 1.0, AxisFitOutcome::kTooFewColumns);
}

TEST(AxisFit, BadArgumentsAreRefusedNamingTheField) {
  AxisFitConfig c;
  c.min_columns = 2;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  c = {};
  c.max_spread = 0.0;
  EXPECT_THROW(c.validate(), std::invalid_argument);
  EXPECT_THROW(fitVerticalAxis({{Eigen::Vector2d(0, 0), -1.0}}, kS), std::invalid_argument);
  EXPECT_THROW(fitVerticalAxis({}, 0.0), std::invalid_argument);
  EXPECT_EQ(fitVerticalAxis({}, kS).outcome, AxisFitOutcome::kTooFewColumns);
}

// End to end: a half-cylinder shell (the face of a pylon towards a sonar at −x) standing on a floor
// band, segmented without the truth, then matched: the error is the fitted axis's, far below the
// centroid's 2r/π.
TEST(AxisFit, APylonSeenFromOneSideIsLocalisedByItsAxis) {
  const double r = 0.9;
  const Eigen::Vector2d axis(3.0, 3.0);
  map::OccupancyMapConfig mc;
  mc.voxel_size = kS;
  mc.block_size = 8;
  map::OccupancyMap m(mc);
  auto set = [&](const Index3& i) {
    auto& v = m.layer().allocateVoxel(i);
    v.log_odds = 2.0f;
    v.observations = 1;
  };
  for (int x = 0; x < 60; ++x)
    for (int y = 0; y < 60; ++y)
      for (int z = -1; z <= 0; ++z) set(Index3(x, y, z));
  for (const auto& c : voxelisedArc(axis, r, 90.0, 180.0, 0.15))  // the face towards −x
    for (int z = 1; z <= 25; ++z)
      set(Index3(static_cast<std::int64_t>(std::floor(c.xy.x() / kS)), static_cast<std::int64_t>(std::floor(c.xy.y() / kS)), z));
  AnalyticGroundTruth gt;
  gt.addPlane(Vec3(0, 0, 0.1), Vec3::UnitZ());
  gt.addVerticalCylinder(axis.x(), axis.y(), r, 0.0, 3.0, "pylon");
  const auto loc = evaluateMap(m, gt, {}, {}).localisation;
  ASSERT_EQ(loc.objects.size(), 1u);
  const auto& p = loc.objects[0];
  ASSERT_TRUE(p.found);
  ASSERT_TRUE(p.axis.fitted()) << toString(p.axis.outcome);
  EXPECT_LT(p.horizontal_error, 0.5 * kS);
  EXPECT_NEAR(p.centroid_horizontal_error, 2.0 * r / kPi, 0.5 * kS);  // the closed form of the old bias
  EXPECT_NEAR(loc.mean_error, p.horizontal_error, 1e-12);
  EXPECT_NEAR(loc.mean_centroid_error, p.centroid_horizontal_error, 1e-12);
  EXPECT_EQ(loc.axes_fitted, 1u);
}

}  // namespace
}  // namespace sonarmap::eval
