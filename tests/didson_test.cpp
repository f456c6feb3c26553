// DIDSON PNG + JSON reader on the real didson_hull frames.
#include <gtest/gtest.h>

#include <cmath>

#include "sonarmap/io/didson_reader.h"
#include "test_data.h"

namespace sonarmap::io {
namespace {

using test::testData;

TEST(Didson, BackgroundFrames) {
  EXPECT_EQ(detectSonarFormat(testData("didson_hull/background")), SonarFormat::kDidson);
  DidsonReader reader(testData("didson_hull/background"));
  EXPECT_EQ(reader.size(), 116u);
  SonarFrame f;
  double last = -1;
  std::size_t n = 0;
  while (reader.next(f)) {
    EXPECT_GT(f.time, last);
    last = f.time;
    ++n;
    const SonarDescription& s = f.sonar;
    EXPECT_EQ(s.beams, 96);
    EXPECT_EQ(s.range_bins, 512);
    EXPECT_DOUBLE_EQ(s.range_min, 2.25);
    EXPECT_DOUBLE_EQ(s.range_max, 11.25);
    EXPECT_EQ(f.image.rows(), 512);
    EXPECT_EQ(f.image.cols(), 96);
    // The bearing table of didson.json (non-uniform, slightly asymmetric).
    EXPECT_NEAR(s.bearings.front(), -0.2568723503315568, 1e-15);
    EXPECT_NEAR(s.bearings.back(), 0.2459903051995455, 1e-15);
    EXPECT_EQ(f.metadata.at("gain_db"), 20.0);
  }
  EXPECT_EQ(n, 116u);
  EXPECT_NEAR(last, 1468966397.006010, 1e3);  // 2016-07-19, µs-since-epoch file names
}

TEST(Didson, TestFramesAndFirstFrameTime) {
  DidsonReader reader(testData("didson_hull/test"));
  EXPECT_EQ(reader.size(), 5u);
  SonarFrame f;
  ASSERT_TRUE(reader.next(f));
  EXPECT_NEAR(f.time, 1468966347.175925, 1e-6);
  EXPECT_NE(f.source.find("1468966347175925_raw.png"), std::string::npos);
  EXPECT_GT(f.image.countNonZero(), 0u);
}

TEST(Didson, SensorFromJsonWithoutTable) {
  const SonarDescription s =
      parseDidsonSensor(R"({"fov": 0.5026548245743669, "min_range": 2.25, "max_range": 11.25, "num_beams": 96, "num_bins": 512})", "x");
  EXPECT_NEAR(s.fieldOfView(), 0.5026548245743669, 1e-12);
  EXPECT_THROW(parseDidsonSensor(R"({"fov": 0.5})", "x.json"), std::runtime_error);
  EXPECT_THROW(parseDidsonSensor("{", "x.json"), std::runtime_error);
  EXPECT_THROW(parseDidsonSensor(R"({"fov": 0.5, "min_range": 5, "max_range": 1, "num_beams": 96, "num_bins": 512})", "x.json"),
               std::runtime_error);
}

}  // namespace
}  // namespace sonarmap::io
