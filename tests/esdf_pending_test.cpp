// esdf::PendingBlocks (the local radius's deferred blocks by coarse cells) against a plain set:
// random inserts and takes of boxes, cells of 1, 3 and 7 blocks, negative block indices.
#include <gtest/gtest.h>

#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "sonarmap/esdf/pending_blocks.h"

namespace sonarmap {
namespace {

using map::Index3;
using Key = std::tuple<std::int64_t, std::int64_t, std::int64_t>;

Key key(const Index3& b) { return {b.x(), b.y(), b.z()}; }

TEST(EsdfPending, EqualsAPlainSetForEveryCellSize) {
  for (const std::int64_t cell : {1, 3, 7}) {
    SCOPED_TRACE("cell " + std::to_string(cell));
    std::mt19937 rng(static_cast<unsigned>(cell));
    esdf::PendingBlocks pending;
    pending.setCellSize(cell);
    std::set<Key> model;
    auto coord = [&](int lo, int hi) { return static_cast<std::int64_t>(std::uniform_int_distribution<int>(lo, hi)(rng)); };
    for (int step = 0; step < 400; ++step) {
      for (int k = 0; k < 20; ++k) {
        const Index3 b(coord(-30, 30), coord(-30, 30), coord(-5, 5));
        EXPECT_EQ(pending.insert(b), model.insert(key(b)).second);
      }
      // A box with an extra condition (like the reach sphere), anywhere, also across cell borders.
      const Index3 lo(coord(-35, 25), coord(-35, 25), coord(-6, 4));
      const Index3 hi = lo + Index3(coord(0, 12), coord(0, 12), coord(0, 4));
      auto take = [](const Index3& b) { return (b.x() + b.y() + b.z()) % 3 != 0; };
      std::vector<Index3> got;
      const std::size_t looked_at = pending.takeWithin(lo, hi, take, got);
      std::set<Key> expected;
      std::size_t in_cells = 0;
      const auto cellOf = [cell](std::int64_t c) { return c >= 0 ? c / cell : -((-c + cell - 1) / cell); };
      for (auto it = model.begin(); it != model.end();) {
        const Index3 b(std::get<0>(*it), std::get<1>(*it), std::get<2>(*it));
        bool cells_overlap = true;
        for (int a = 0; a < 3; ++a) cells_overlap = cells_overlap && cellOf(b[a]) >= cellOf(lo[a]) && cellOf(b[a]) <= cellOf(hi[a]);
        in_cells += cells_overlap;
        if ((b.array() >= lo.array()).all() && (b.array() <= hi.array()).all() && take(b)) {
          expected.insert(*it);
          it = model.erase(it);
        } else {
          ++it;
        }
      }
      std::set<Key> got_keys;
      for (const Index3& b : got) EXPECT_TRUE(got_keys.insert(key(b)).second) << "taken twice";
      EXPECT_EQ(got_keys, expected);
      EXPECT_EQ(looked_at, in_cells);  // exactly the blocks of the cells that overlap the box
      EXPECT_EQ(pending.size(), model.size());
      for (int k = 0; k < 10; ++k) {
        const Index3 b(coord(-30, 30), coord(-30, 30), coord(-5, 5));
        EXPECT_EQ(pending.contains(b), model.count(key(b)) > 0);
      }
    }
    EXPECT_GT(model.size(), 1000u);
    std::vector<Index3> all;
    pending.takeAll(all);
    EXPECT_EQ(all.size(), model.size());
    EXPECT_EQ(pending.size(), 0u);
    for (const Index3& b : all) EXPECT_TRUE(model.count(key(b)));
  }
}

}  // namespace
}  // namespace sonarmap
