#include <gtest/gtest.h>

#include <cmath>
#include <numbers>
#include <random>

#include "sonarmap/geometry/pose.h"
#include "sonarmap/geometry/ray_box.h"
#include "sonarmap/geometry/sonar.h"

namespace sonarmap {
namespace {

constexpr double kDeg = std::numbers::pi / 180.0;

TEST(Pose, RollPitchYawRoundTrip) {
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> a(-3.0, 3.0), p(-1.5, 1.5);
  for (int i = 0; i < 200; ++i) {
    const RollPitchYaw in{a(rng), p(rng), a(rng)};
    const RollPitchYaw out = rollPitchYawFromQuaternion(quaternionFromRollPitchYaw(in));
    EXPECT_NEAR(out.roll, in.roll, 1e-9);
    EXPECT_NEAR(out.pitch, in.pitch, 1e-9);
    EXPECT_NEAR(out.yaw, in.yaw, 1e-9);
  }
}

TEST(Pose, IntrinsicZYXOrder) {
  // R = Rz(yaw)·Ry(pitch)·Rx(roll) applied to x̂: yaw 90° then pitch 0 points x̂ to +y.
  const Pose yaw90 = Pose::FromRollPitchYaw(Vec3::Zero(), {0, 0, 90 * kDeg});
  EXPECT_TRUE((yaw90 * Vec3::UnitX()).isApprox(Vec3::UnitY(), 1e-12));
  const Mat3 expected = (Eigen::AngleAxisd(0.3, Vec3::UnitZ()) * Eigen::AngleAxisd(0.2, Vec3::UnitY()) *
                         Eigen::AngleAxisd(0.1, Vec3::UnitX())).toRotationMatrix();
  EXPECT_TRUE(Pose::FromRollPitchYaw(Vec3::Zero(), {0.1, 0.2, 0.3}).rotationMatrix().isApprox(expected, 1e-12));
}

TEST(Pose, CompositionAndInverse) {
  const Pose a = Pose::FromRollPitchYaw({1, 2, 3}, {0.1, -0.2, 0.5});
  const Pose b = Pose::FromRollPitchYaw({-0.5, 0.3, 0.1}, {0.0, 0.4, -1.0});
  const Vec3 p(0.7, -1.1, 2.3);
  EXPECT_TRUE(((a * b) * p).isApprox(a * (b * p), 1e-12));
  EXPECT_TRUE((a.inverse() * (a * p)).isApprox(p, 1e-12));
  const Pose id = a * a.inverse();
  EXPECT_LT(id.position().norm(), 1e-12);
  EXPECT_NEAR(std::abs(id.rotation().w()), 1.0, 1e-12);
}

TEST(Pose, InterpolationIsLinearAndSpherical) {
  const Pose a = Pose::FromRollPitchYaw({0, 0, 0}, {0, 0, 0});
  const Pose b = Pose::FromRollPitchYaw({2, 4, -2}, {0, 0, 1.0});
  const Pose m = Pose::Interpolate(a, b, 0.25);
  EXPECT_TRUE(m.position().isApprox(Vec3(0.5, 1.0, -0.5), 1e-12));
  EXPECT_NEAR(m.rollPitchYaw().yaw, 0.25, 1e-12);
}

// SPEC §1: a sonar 1 m above a flat floor tilted 30° down sees the floor at 2 m on its centre beam.
double floorRangeOnBoresight(WorldFrame frame) {
  const double up = frame == WorldFrame::kENU ? 1.0 : -1.0;
  // ENU/FLU: positive pitch = boresight down. NED/FRD: z is down, so "down" is a negative pitch.
  const double pitch = frame == WorldFrame::kENU ? 30 * kDeg : -30 * kDeg;
  // The vehicle floats at height 1 m above a floor at world height 0 (ENU z = 1, NED z = −1).
  const Pose world_from_robot(Vec3(3.0, -2.0, up * 1.0), Quat::Identity());
  const Pose robot_from_sonar = Pose::FromRollPitchYaw(Vec3::Zero(), {0.0, pitch, 0.0});
  const Pose world_from_sonar = world_from_robot * robot_from_sonar;
  const Vec3 origin = world_from_sonar.position();
  const Vec3 dir = world_from_sonar.rotation() * Vec3::UnitX();
  // Intersect with the floor plane (height 0 along the world's up axis).
  const double height_rate = up * dir.z();
  EXPECT_LT(height_rate, 0.0) << "the boresight must point down";
  return -(up * origin.z()) / height_rate;
}

TEST(Geometry, FloorAtTwoMetresOnCentreBeamENU) { EXPECT_NEAR(floorRangeOnBoresight(WorldFrame::kENU), 2.0, 1e-12); }
TEST(Geometry, FloorAtTwoMetresOnCentreBeamNED) { EXPECT_NEAR(floorRangeOnBoresight(WorldFrame::kNED), 2.0, 1e-12); }

TEST(Spherical, RoundTripAndConvention) {
  std::mt19937 rng(2);
  std::uniform_real_distribution<double> r(0.1, 50), a(-3.0, 3.0), e(-1.5, 1.5);
  for (int i = 0; i < 500; ++i) {
    const Spherical s{r(rng), a(rng), e(rng)};
    const Spherical back = toSpherical(fromSpherical(s));
    EXPECT_NEAR(back.range, s.range, 1e-9);
    EXPECT_NEAR(back.azimuth, s.azimuth, 1e-9);
    EXPECT_NEAR(back.elevation, s.elevation, 1e-9);
  }
  const Spherical left = toSpherical(Vec3(1, 1, 0));
  EXPECT_NEAR(left.azimuth, 45 * kDeg, 1e-12);  // positive azimuth towards +y
  const Spherical up = toSpherical(Vec3(1, 0, 1));
  EXPECT_NEAR(up.elevation, 45 * kDeg, 1e-12);  // positive elevation towards +z
}

SonarDescription nonUniformSonar() {
  SonarDescription s = SonarDescription::Uniform("nu", 5, 40 * kDeg, 100, 0.5, 10.5, 12 * kDeg);
  s.bearings = {-20 * kDeg, -8 * kDeg, 0.0, 4 * kDeg, 20 * kDeg};
  return s;
}

TEST(Sonar, UniformBearingsAreCentred) {
  const auto s = SonarDescription::Uniform("u", 4, 60 * kDeg, 10, 0, 10, 12 * kDeg);
  EXPECT_NEAR(s.bearings[0], -22.5 * kDeg, 1e-12);
  EXPECT_NEAR(s.bearings[3], 22.5 * kDeg, 1e-12);
  EXPECT_NEAR(s.azimuthMin(), -30 * kDeg, 1e-12);
  EXPECT_NEAR(s.azimuthMax(), 30 * kDeg, 1e-12);
  EXPECT_NO_THROW(s.validate());
}

TEST(Sonar, BeamIndexThroughBearingTable) {
  const auto s = nonUniformSonar();
  EXPECT_DOUBLE_EQ(s.azimuthToBeam(-20 * kDeg), 0.0);
  EXPECT_NEAR(s.azimuthToBeam(-14 * kDeg), 0.5, 1e-12);
  EXPECT_NEAR(s.azimuthToBeam(2 * kDeg), 2.5, 1e-12);
  EXPECT_NEAR(s.azimuthToBeam(12 * kDeg), 3.5, 1e-12);
  for (double b = 0.0; b <= 4.0; b += 0.125) EXPECT_NEAR(s.azimuthToBeam(s.beamToAzimuth(b)), b, 1e-12);
}

TEST(Sonar, RangeBins) {
  const auto s = nonUniformSonar();  // 0.5 .. 10.5 m, 100 bins of 0.1 m
  EXPECT_NEAR(s.binSize(), 0.1, 1e-12);
  EXPECT_NEAR(s.binCentre(0), 0.55, 1e-12);
  EXPECT_NEAR(s.rangeToBin(0.55), 0.0, 1e-9);
  EXPECT_NEAR(s.rangeToBin(s.binToRange(37.3)), 37.3, 1e-9);
}

TEST(Sonar, ValidationNamesTheField) {
  auto expect_error = [](SonarDescription s, const std::string& field) {
    try {
      s.validate();
      ADD_FAILURE() << "expected an error about " << field;
    } catch (const std::invalid_argument& e) {
      EXPECT_NE(std::string(e.what()).find(field), std::string::npos) << e.what();
    }
  };
  auto s = nonUniformSonar();
  s.bearings[2] = s.bearings[1];
  expect_error(s, "bearings_deg[2]");
  s = nonUniformSonar();
  s.range_max = s.range_min;
  expect_error(s, "range_max_m");
  s = nonUniformSonar();
  s.beams = 0;
  expect_error(s, "beams");
  s = nonUniformSonar();
  s.range_bins = 0;
  expect_error(s, "range_bins");
  s = nonUniformSonar();
  s.elevation_aperture = 0.0;
  expect_error(s, "elevation_aperture_deg");
  s.elevation_aperture = std::numbers::pi;
  expect_error(s, "elevation_aperture_deg");
  s = nonUniformSonar();
  s.bearings[1] = std::nan("");
  expect_error(s, "bearings_deg[1]");
  s = nonUniformSonar();
  s.range_max = std::numeric_limits<double>::infinity();
  expect_error(s, "range_max_m");
}

TEST(Sonar, FieldOfViewTest) {
  const auto s = nonUniformSonar();
  EXPECT_TRUE(s.inFieldOfView({5.0, 0.0, 0.0}));
  EXPECT_TRUE(s.inFieldOfView({5.0, 0.0, 5.9 * kDeg}));
  EXPECT_FALSE(s.inFieldOfView({5.0, 0.0, 6.1 * kDeg}));
  EXPECT_FALSE(s.inFieldOfView({0.4, 0.0, 0.0}));
  EXPECT_FALSE(s.inFieldOfView({10.6, 0.0, 0.0}));
  EXPECT_TRUE(s.inFieldOfView({5.0, s.azimuthMax() - 1e-9, 0.0}));
  EXPECT_FALSE(s.inFieldOfView({5.0, s.azimuthMax() + 1e-9, 0.0}));
}

TEST(Sonar, FieldOfViewBoxContainsEverySamplePoint) {
  std::mt19937 rng(3);
  for (double fov_deg : {30.0, 130.0, 200.0}) {
    auto s = SonarDescription::Uniform("u", 64, fov_deg * kDeg, 100, 1.0, 30.0, 20 * kDeg);
    const Pose pose = Pose::FromRollPitchYaw({5, -3, 2}, {0.3, 0.4, -1.2});
    const AlignedBox box = s.fieldOfViewBox(pose);
    std::uniform_real_distribution<double> r(s.range_min, s.range_max), a(s.azimuthMin(), s.azimuthMax()),
        e(-s.halfAperture(), s.halfAperture());
    for (int i = 0; i < 20000; ++i) {
      const Vec3 p = pose * fromSpherical({r(rng), a(rng), e(rng)});
      ASSERT_TRUE(box.contains(p)) << "fov " << fov_deg;
    }
    // Not absurdly loose: the box is no bigger than the sphere of radius range_max around the sonar.
    EXPECT_LE((box.max - box.min).maxCoeff(), 2 * s.range_max + 1e-9);
  }
}

TEST(Sonar, DownsampledKeepsMetricBins) {
  const auto s = SonarDescription::Uniform("u", 130, 60 * kDeg, 441, 0.0, 44.1, 12 * kDeg);
  const auto d = s.downsampled(4);
  EXPECT_EQ(d.beams, 33);       // ragged: 32 full blocks + 1 partial
  EXPECT_EQ(d.range_bins, 111);
  EXPECT_NEAR(d.binSize(), 0.4, 1e-12);
  EXPECT_NEAR(d.bearings[0], 0.5 * (s.bearings[0] + s.bearings[3]), 1e-12);
  EXPECT_NO_THROW(d.validate());
}

// Hand-computed cases: the unit cube [0, 1]³ seen from outside, from inside and past it.
TEST(RayBox, EntryDistanceAndFaceNormalOnHandComputedCases) {
  const Vec3 lo(0, 0, 0), hi(1, 1, 1);
  const auto front = rayBoxEntry(Vec3(-2, 0.5, 0.5), Vec3(1, 0, 0), lo, hi);  // enters the x = 0 face
  ASSERT_TRUE(front);
  EXPECT_DOUBLE_EQ(front->t, 2.0);
  EXPECT_EQ(front->normal, Vec3(-1, 0, 0));
  const auto top = rayBoxEntry(Vec3(0.5, 0.5, 3), Vec3(0, 0, -2), lo, hi);  // t in units of |d|
  ASSERT_TRUE(top);
  EXPECT_DOUBLE_EQ(top->t, 1.0);
  EXPECT_EQ(top->normal, Vec3(0, 0, 1));
  const Vec3 diagonal = Vec3(1, 1, 1).normalized();  // meets the corner region through the x face last
  const auto corner = rayBoxEntry(Vec3(-1, -0.5, -0.25), diagonal, lo, hi);
  ASSERT_TRUE(corner);
  EXPECT_NEAR(corner->t, std::sqrt(3.0), 1e-12);
  EXPECT_EQ(corner->normal, Vec3(-1, 0, 0));
  const auto inside = rayBoxEntry(Vec3(0.5, 0.5, 0.5), Vec3(0, 1, 0), lo, hi);
  ASSERT_TRUE(inside);
  EXPECT_DOUBLE_EQ(inside->t, 0.0);
  EXPECT_EQ(inside->normal, Vec3::Zero());
  EXPECT_FALSE(rayBoxEntry(Vec3(-2, 0.5, 0.5), Vec3(-1, 0, 0), lo, hi));   // points away
  EXPECT_FALSE(rayBoxEntry(Vec3(-2, 1.5, 0.5), Vec3(1, 0, 0), lo, hi));    // parallel, outside the y slab
  EXPECT_FALSE(rayBoxEntry(Vec3(-2, 0.5, 0.5), Vec3(1, 2, 0).normalized(), lo, hi));  // passes beside it
}

}  // namespace
}  // namespace sonarmap
