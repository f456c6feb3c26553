// The batch ESDF (EsdfMap::rebuild) runs its passes on TBB's threads: its field must not depend on the
// number of threads or on their interleaving. Compared voxel by voxel (parent offsets and classes,
// exactly) with the same rebuild on one thread, on random maps of a few hundred blocks (so that every
// pass of the separable EDT has many lines of blocks to run concurrently), both unknown settings, with
// a track and holes of unallocated blocks. That the one-thread field equals the brute-force EDT is
// tests/esdf_test.cpp (RandomMaps.BatchIsTheExactEdtOnEveryVoxelAndFramesFollowIt, BatchEqualsBruteForce).
// Also built into sonarmap_engine_stress, which scripts/tsan.sh runs under ThreadSanitizer.
#include <gtest/gtest.h>
#include <tbb/info.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <random>
#include <string>

#include "sonarmap/esdf/esdf_map.h"

namespace sonarmap {
namespace {

// Random classes: sparse occupied voxels, some unknown ones, the rest free; every 7th block left out.
map::OccupancyMap randomMap(unsigned seed, int nx, int ny, int nz) {
  map::OccupancyMapConfig mc;
  mc.voxel_size = 0.25;
  mc.block_size = 8;
  map::OccupancyMap m(mc);
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(0, 1);
  int k = 0;
  for (int bz = 0; bz < nz; ++bz)
    for (int by = 0; by < ny; ++by)
      for (int bx = 0; bx < nx; ++bx) {
        if (++k % 7 == 0) continue;
        const map::Index3 o = m.layer().blockOrigin(map::Index3(bx, by, bz));
        for (int z = 0; z < 8; ++z)
          for (int y = 0; y < 8; ++y)
            for (int x = 0; x < 8; ++x) {
              const double r = u(rng);
              map::OccupancyVoxel& v = m.layer().allocateVoxel(o + map::Index3(x, y, z));
              v = r < 0.01 ? map::OccupancyVoxel{4.0f, 3} : (r < 0.15 ? map::OccupancyVoxel{0.0f, 0} : map::OccupancyVoxel{-4.0f, 3});
            }
      }
  return m;
}

TEST(EsdfParallel, BatchOnManyThreadsEqualsOneThreadOnEveryVoxel) {
  for (const bool unknown_is_occupied : {true, false})
    for (unsigned seed = 1; seed <= 3; ++seed) {
      SCOPED_TRACE("unknown_is_occupied " + std::to_string(unknown_is_occupied) + ", seed " + std::to_string(seed));
      const map::OccupancyMap m = randomMap(seed, 10, 9, 3);
      esdf::EsdfConfig cfg;
      cfg.max_distance = 2.0;  // 8 voxels: waves cross blocks
      cfg.unknown_is_occupied = unknown_is_occupied;
      esdf::EsdfMap one(m, cfg), many(m, cfg);
      for (esdf::EsdfMap* e : {&one, &many}) e->addTrackSegment(Vec3(1.0, 1.0, 2.0), Vec3(18.0, 15.0, 4.0));
      tbb::task_arena(1).execute([&] { one.rebuild(); });
      esdf::EsdfUpdateStats stats;
      tbb::task_arena(std::max(2, tbb::info::default_concurrency())).execute([&] { stats = many.rebuild(); });
      ASSERT_EQ(one.layer().voxelCount(), many.layer().voxelCount());
      size_t voxels = 0, different = 0, with_parent = 0;
      one.layer().forEachVoxel([&](const map::Index3& v, const esdf::EsdfVoxel& a) {
        const esdf::EsdfVoxel* b = many.layer().findVoxel(v);
        ASSERT_NE(b, nullptr);
        ++voxels;
        with_parent += a.hasParent();
        different += a.obstacle() != b->obstacle() || a.parent[0] != b->parent[0] || a.parent[1] != b->parent[1] ||
                     a.parent[2] != b->parent[2];
      });
      EXPECT_EQ(different, 0u) << "of " << voxels << " voxels";
      EXPECT_GT(with_parent, voxels / 2);  // the transform ran
      EXPECT_GT(stats.lowered_voxels, 0u);
    }
}

}  // namespace
}  // namespace sonarmap
