#include <gtest/gtest.h>

#include "sonarmap/image/histogram.h"
#include "sonarmap/image/preprocess.h"
#include "sonarmap/io/oculus_reader.h"
#include "test_data.h"

namespace sonarmap {
namespace {

TEST(Histogram, CountsAndSummary) {
  PolarImage im(2, 5);
  const float v[] = {0, 0, 5, 10, 10, 20, 30, 255, 300, -1};
  for (int i = 0; i < 10; ++i) im.data()[static_cast<std::size_t>(i)] = v[i];
  HistogramConfig cfg;
  cfg.bins = 16;  // width 16
  const IntensityHistogram h = computeHistogram(im, cfg);
  EXPECT_EQ(h.total, 10u);
  EXPECT_EQ(h.zeros, 2u);
  EXPECT_EQ(h.counts[0], 6u);   // 0, 0, 5, 10, 10, −1 (below range → bin 0)
  EXPECT_EQ(h.counts[1], 2u);   // 20, 30
  EXPECT_EQ(h.counts[15], 2u);  // 255, 300 (above range → last bin)
  EXPECT_EQ(h.min, -1.0);
  EXPECT_EQ(h.max, 300.0);
  EXPECT_NEAR(h.mean, 62.9, 1e-9);
  EXPECT_DOUBLE_EQ(h.binWidth(), 16.0);
  EXPECT_NEAR(h.quantile(0.3), 8.0, 1e-9);  // 3 of 6 in bin 0 → half way through it
  HistogramConfig bad;
  bad.bins = 0;
  EXPECT_THROW(computeHistogram(im, bad), std::invalid_argument);
}

TEST(Histogram, FlooringEffectsMatchFloorImage) {
  PolarImage im(4, 25);
  for (int i = 0; i < 100; ++i) im.data()[static_cast<std::size_t>(i)] = static_cast<float>(i);
  im.data()[3] = 0;  // an extra zero
  const auto effects = flooringEffects({im}, {0, 10, 50, 100});
  ASSERT_EQ(effects.size(), 4u);
  EXPECT_EQ(effects[0].zero_after, 2u);
  EXPECT_EQ(effects[0].changed, 0u);
  EXPECT_EQ(effects[1].zero_after, 10u);  // 0..9
  EXPECT_EQ(effects[1].changed, 8u);      // 1, 2, 4..9
  EXPECT_DOUBLE_EQ(effects[2].fractionZero(), 0.5);
  EXPECT_DOUBLE_EQ(effects[3].fractionZero(), 1.0);
  for (const auto& e : effects) {
    const PolarImage f = floorImage(im, e.threshold);
    EXPECT_EQ(e.total - e.zero_after, f.countNonZero()) << e.threshold;
  }
}

TEST(Histogram, RealOculusPingIsMonotonic) {
  const auto frames = io::readOculusFile(test::testData("oculus_m1200d/one_ping_8bit.raw"));
  const auto effects = flooringEffects({frames[0].image}, {10, 20, 30, 40, 50});
  for (std::size_t i = 1; i < effects.size(); ++i) EXPECT_GE(effects[i].zero_after, effects[i - 1].zero_after);
  EXPECT_EQ(effects[0].total, 703u * 256u);
}

}  // namespace
}  // namespace sonarmap
