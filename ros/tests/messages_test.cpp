// Message conversions: round trips against the original values, the generated
// marine_acoustic_msgs against the published message definition (MD5), and bad input.
#include <gtest/gtest.h>

#include <cmath>


#include "sonarmap/ros1/messages.h"
#include "sonarmap/ros1/sonar_match.h"

namespace sonarmap::ros1 {
namespace {
constexpr double kPi = 3.14159265358979323846;

SonarDescription testSonar(int bits) {
  return SonarDescription::Uniform("fls", 7, 60.0 * kPi / 180.0, 5, 0.5, 10.5, 12.0 * kPi / 180.0, bits);
}

PolarImage ramp(const SonarDescription& s, float scale) {
  PolarImage image(s.range_bins, s.beams);
  for (int r = 0; r < image.rows(); ++r)
    for (int c = 0; c < image.cols(); ++c) image.at(r, c) = static_cast<float>((r * 31 + c * 7) % 256) * scale;
  return image;
}

TEST(RosMessages, ProjectedSonarImageMatchesThePublishedDefinition) {
  // MD5 of marine_acoustic_msgs/ProjectedSonarImage as published by the upstream package: equal
  // only if every field (and nested field) has the upstream name, type and order.
  EXPECT_STREQ(ros::message_traits::MD5Sum<marine_acoustic_msgs::ProjectedSonarImage>::value(), "c72fc8e29ab227a547720a36666022fd");
  EXPECT_STREQ(ros::message_traits::DataType<marine_acoustic_msgs::ProjectedSonarImage>::value(),
               "marine_acoustic_msgs/ProjectedSonarImage");
}

TEST(RosMessages, ImageRoundTrip8And16Bit) {
  for (int bits : {8, 16}) {
    const SonarDescription s = testSonar(bits);
    const PolarImage image = ramp(s, bits == 8 ? 1.0f : 257.0f);
    const sensor_msgs::Image msg = polarImageToMsg(image, bits);
    EXPECT_EQ(msg.encoding, bits == 8 ? "mono8" : "mono16");
    EXPECT_EQ(polarImageFromMsg(msg, s), image) << bits;
  }
}

TEST(RosMessages, ImageBigEndianAndPaddedRows) {
  const SonarDescription s = testSonar(16);
  sensor_msgs::Image msg;
  msg.height = 5, msg.width = 7, msg.encoding = "16UC1", msg.is_bigendian = 1, msg.step = 7 * 2 + 3;
  msg.data.assign(msg.step * msg.height, 0xEE);  // padding bytes must be ignored
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 7; ++c) {
      const unsigned v = static_cast<unsigned>(1000 * r + c);
      msg.data[static_cast<size_t>(r) * msg.step + static_cast<size_t>(2 * c)] = static_cast<std::uint8_t>(v >> 8);
      msg.data[static_cast<size_t>(r) * msg.step + static_cast<size_t>(2 * c + 1)] = static_cast<std::uint8_t>(v & 0xff);
    }
  const PolarImage image = polarImageFromMsg(msg, s);
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 7; ++c) EXPECT_EQ(image.at(r, c), static_cast<float>(1000 * r + c));
}

TEST(RosMessages, ImageBadInputNamesTheProblem) {
  const SonarDescription s = testSonar(8);
  sensor_msgs::Image msg = polarImageToMsg(ramp(s, 1.0f), 8);
  msg.width = 6;
  msg.step = 6;
  try {
    polarImageFromMsg(msg, s);
    FAIL() << "no throw";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("5 × 6"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("'fls'"), std::string::npos) << e.what();
  }
  msg = polarImageToMsg(ramp(s, 1.0f), 8);
  msg.encoding = "rgb8";
  EXPECT_THROW(polarImageFromMsg(msg, s), std::invalid_argument);
  msg = polarImageToMsg(ramp(s, 1.0f), 8);
  msg.data.pop_back();
  EXPECT_THROW(polarImageFromMsg(msg, s), std::invalid_argument);
}

TEST(RosMessages, ProjectedSonarImageRoundTripRecoversGeometryAndImage) {
  for (int bits : {8, 16}) {
    SonarDescription s = testSonar(bits);
    const PolarImage image = ramp(s, bits == 8 ? 1.0f : 200.0f);
    const auto msg = projectedSonarImageToMsg(s, image);
    SonarDescription base;
    base.id = "fls";
    const ProjectedFrame f = projectedSonarImageFromMsg(msg, base);
    EXPECT_EQ(f.image, image);
    EXPECT_EQ(f.sonar.intensity_bits, bits);
    EXPECT_NEAR(f.sonar.elevation_aperture, s.elevation_aperture, 1e-6);  // float32 in the message
    EXPECT_NO_THROW(requireSameGeometry(s, f.sonar));
    for (int b = 0; b < s.beams; ++b) EXPECT_NEAR(f.sonar.bearings[static_cast<size_t>(b)], s.bearings[static_cast<size_t>(b)], 1e-12);
  }
}

TEST(RosMessages, ProjectedSonarImageBeamsAreSortedToSonarmapAzimuth) {
  // A driver listing beams starboard → port in its x-forward, z-down frame: azimuth atan2(−y, x) puts
  // the starboard beam (y > 0 in the message) at negative sonarmap azimuth, column 0.
  marine_acoustic_msgs::ProjectedSonarImage msg;
  const double a = 0.3;
  msg.beam_directions.resize(2);
  msg.beam_directions[0].x = std::cos(a), msg.beam_directions[0].y = -std::sin(a);  // port (sonarmap +a)
  msg.beam_directions[1].x = std::cos(a), msg.beam_directions[1].y = std::sin(a);   // starboard (−a)
  msg.ranges = {1.0f, 2.0f, 3.0f};
  msg.image.dtype = marine_acoustic_msgs::SonarImageData::DTYPE_UINT8;
  msg.image.beam_count = 2;
  msg.image.data = {10, 20, 11, 21, 12, 22};  // range-major, beam fastest
  SonarDescription base;
  base.id = "x";
  base.elevation_aperture = 0.2;
  const ProjectedFrame f = projectedSonarImageFromMsg(msg, base);
  ASSERT_EQ(f.sonar.beams, 2);
  EXPECT_NEAR(f.sonar.bearings[0], -a, 1e-12);
  EXPECT_NEAR(f.sonar.bearings[1], a, 1e-12);
  EXPECT_DOUBLE_EQ(f.sonar.range_min, 0.5);
  EXPECT_DOUBLE_EQ(f.sonar.range_max, 3.5);
  for (int r = 0; r < 3; ++r) {
    EXPECT_EQ(f.image.at(r, 0), static_cast<float>(20 + r));  // starboard beam
    EXPECT_EQ(f.image.at(r, 1), static_cast<float>(10 + r));
  }
  msg.ranges = {1.0f, 2.0f, 4.0f};
  EXPECT_THROW(projectedSonarImageFromMsg(msg, base), std::invalid_argument);  // non-uniform bins
  msg.ranges = {1.0f, 2.0f, 3.0f};
  msg.image.data.pop_back();
  EXPECT_THROW(projectedSonarImageFromMsg(msg, base), std::invalid_argument);
}

TEST(RosMessages, PosesRejectNaNAndNonUnitQuaternions) {
  const Pose p(Vec3(1, -2, 3), Quat(Eigen::AngleAxisd(0.4, Vec3(0.3, 0.1, 1).normalized())));
  const Pose back = poseFromMsg(poseToMsg(p));
  EXPECT_EQ(back.position(), p.position());
  EXPECT_NEAR(back.rotation().angularDistance(p.rotation()), 0.0, 1e-12);
  geometry_msgs::Pose m = poseToMsg(p);
  m.orientation.w *= 1.1;
  EXPECT_THROW(poseFromMsg(m), std::invalid_argument);
  m = poseToMsg(p);
  m.position.y = std::nan("");
  EXPECT_THROW(poseFromMsg(m), std::invalid_argument);
  EXPECT_THROW(toRosTime(-1.0), std::invalid_argument);
  EXPECT_EQ(normalizeFrameId("//base_link"), "base_link");
  EXPECT_EQ(sensorIdFromTopic("/oculus//sonar_image/"), "oculus_sonar_image");
}

}  // namespace
}  // namespace sonarmap::ros1
