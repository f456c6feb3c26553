// The inspection colour maps (io/colormap.h): the diverging map's ends and middle, and a tensor
// level laid out as sonar displays show it (nearest range bin at the bottom), shared by
// `sonarmap tensor --png` and report.html.
#include <gtest/gtest.h>

#include "sonarmap/io/colormap.h"

namespace sonarmap::io {
namespace {

TEST(Colormap, DivergingEndsAndMiddle) {
  using C = std::array<std::uint8_t, 3>;
  EXPECT_EQ(divergingColour(0.0, 2.0), (C{255, 255, 255}));
  EXPECT_EQ(divergingColour(2.0, 2.0), (C{255, 38, 25}));    // occupied: red ((1 − 0.9)·255 rounds down in binary)
  EXPECT_EQ(divergingColour(-5.0, 2.0), (C{25, 102, 255}));  // free, beyond the limit: clamped blue
  EXPECT_EQ(divergingColour(1.0, 0.0), (C{255, 255, 255}));  // no range: neutral
}

TEST(Colormap, TensorLevelIsRangeUpBeamsAcross) {
  model::ProbabilityTensor t(2, 3, 4, {-0.1, 0.1});
  for (int l = 0; l < 2; ++l)
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) t.at(l, i, j) = static_cast<float>((l ? -1 : 1) * (i * 4 + j));
  EXPECT_DOUBLE_EQ(tensorColourLimit(t), 11.0);
  for (int l = 0; l < 2; ++l) {
    const std::vector<std::uint8_t> rgb = tensorLevelRgb(t, l, 11.0);
    ASSERT_EQ(rgb.size(), 3u * 4u * 3u);
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 4; ++j) {
        const auto expected = divergingColour(t.at(l, i, j), 11.0);
        const std::size_t at = (static_cast<std::size_t>(2 - i) * 4 + static_cast<std::size_t>(j)) * 3;  // bin 0 is the last row
        for (std::size_t k = 0; k < 3; ++k) EXPECT_EQ(rgb[at + k], expected[k]) << l << "," << i << "," << j;
      }
  }
}

}  // namespace
}  // namespace sonarmap::io
