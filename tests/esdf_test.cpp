// The ESDF against independent references: a brute-force EDT over every voxel of random maps
// (batch and incremental, obstacles appearing and disappearing, both unknown settings, the track),
// closed-form distances to a sphere and a plane, and the direction of the gradient.
#include <gtest/gtest.h>

#include <cmath>
#include <random>
#include <set>
#include <tuple>
#include <vector>

#include "sonarmap/esdf/esdf_map.h"

namespace sonarmap {
namespace {

using esdf::EsdfConfig;
using esdf::EsdfMap;
using map::Index3;

enum class Cls { kOccupied, kFree, kUnknown };

void setVoxel(map::OccupancyMap& m, const Index3& v, Cls c) {
  map::OccupancyVoxel& x = m.layer().allocateVoxel(v);
  switch (c) {
    case Cls::kOccupied: x = {4.0f, 3}; break;
    case Cls::kFree: x = {-4.0f, 3}; break;
    case Cls::kUnknown: x = {0.0f, 0}; break;
  }
}

// A dense box of voxel classes with a margin, for the brute force. Voxels outside the occupancy
// map's blocks are unknown; the track (segments, radius) is free.
struct Reference {
  Index3 lo, hi;  // inclusive voxel box covered (map box ± margin)
  std::vector<char> obstacle;
  double voxel = 1;

  char& at(const Index3& v) {
    const Index3 d = hi - lo + Index3::Ones();
    return obstacle[static_cast<size_t>(((v.z() - lo.z()) * d.y() + (v.y() - lo.y())) * d.x() + (v.x() - lo.x()))];
  }

  Reference(const map::OccupancyMap& m, const EsdfConfig& cfg, const std::vector<std::pair<Vec3, Vec3>>& track, int margin) {
    voxel = m.config().voxel_size;
    const auto& layer = m.layer();
    lo = Index3::Constant(std::numeric_limits<std::int64_t>::max());
    hi = Index3::Constant(std::numeric_limits<std::int64_t>::min());
    auto extend = [&](const Index3& v) {
      lo = lo.cwiseMin(v);
      hi = hi.cwiseMax(v);
    };
    for (const auto& [bi, b] : layer.blocks()) {
      extend(layer.blockOrigin(bi));
      extend(layer.blockOrigin(bi) + Index3::Constant(layer.blockSize() - 1));
    }
    for (const auto& [a, b] : track) {
      extend(layer.pointToVoxel(a.cwiseMin(b).array() - cfg.track_radius));
      extend(layer.pointToVoxel(a.cwiseMax(b).array() + cfg.track_radius));
    }
    lo.array() -= margin;
    hi.array() += margin;
    const Index3 d = hi - lo + Index3::Ones();
    obstacle.assign(static_cast<size_t>(d.prod()), 0);
    for (std::int64_t z = lo.z(); z <= hi.z(); ++z)
      for (std::int64_t y = lo.y(); y <= hi.y(); ++y)
        for (std::int64_t x = lo.x(); x <= hi.x(); ++x) {
          const Index3 v(x, y, z);
          const map::OccupancyVoxel* o = layer.findVoxel(v);
          bool obs = cfg.unknown_is_occupied;
          if (o && o->observations > 0 && o->log_odds >= m.occupiedLogOdds()) obs = true;
          if (o && o->observations > 0 && o->log_odds <= -m.occupiedLogOdds()) obs = false;
          const Vec3 c = layer.voxelCentre(v);
          for (const auto& [a, b] : track) {
            const Vec3 ab = b - a;
            const double t = ab.squaredNorm() > 0 ? std::clamp((c - a).dot(ab) / ab.squaredNorm(), 0.0, 1.0) : 0.0;
            if ((c - (a + t * ab)).norm() <= cfg.track_radius) obs = false;
          }
          at(v) = obs;
        }
  }

  // Signed brute-force distance: ± the distance D to the nearest voxel centre of the other class,
  // less half a voxel; ±max where there is none within max (max: `max_distance` on the free side,
  // `max_negative` inside obstacles, where the field is computed only that far).
  double distance(const Index3& v, double max_distance, double max_negative) {
    const bool cls = at(v);
    const double max = cls ? max_negative : max_distance;
    const auto r = static_cast<std::int64_t>(std::ceil(max / voxel));
    double best2 = std::numeric_limits<double>::infinity();
    for (std::int64_t z = v.z() - r; z <= v.z() + r; ++z)
      for (std::int64_t y = v.y() - r; y <= v.y() + r; ++y)
        for (std::int64_t x = v.x() - r; x <= v.x() + r; ++x) {
          const Index3 u(x, y, z);
          if ((u.array() < lo.array()).any() || (u.array() > hi.array()).any()) continue;
          if (static_cast<bool>(at(u)) == cls) continue;
          best2 = std::min(best2, static_cast<double>((u - v).squaredNorm()));
        }
    // The ESDF's convention: the distance to the class boundary, D − ½ voxel.
    const double d = best2 * voxel * voxel <= max * max ? std::min(max, (std::sqrt(best2) - 0.5) * voxel) : max;
    return cls ? -d : d;
  }
};

// The tolerance: 1 % of the true distance plus half a voxel diagonal.
double tolerance(double truth, double voxel) { return 0.01 * std::abs(truth) + 0.5 * std::sqrt(3.0) * voxel; }

struct Comparison {
  size_t voxels = 0, exact = 0;
  double max_error = 0;
};

Comparison compareWithBruteForce(const EsdfMap& e, const map::OccupancyMap& m, const std::vector<std::pair<Vec3, Vec3>>& track,
                                 const std::string& what) {
  const EsdfConfig& cfg = e.config();
  const int margin = static_cast<int>(std::ceil(cfg.max_distance / m.config().voxel_size)) + 1;
  Reference ref(m, cfg, track, margin);
  Comparison c;
  // Every occupancy block has its ESDF block.
  for (const auto& [bi, b] : m.layer().blocks()) EXPECT_NE(e.layer().findBlock(bi), nullptr) << what;
  e.layer().forEachVoxel([&](const Index3& v, const esdf::EsdfVoxel&) {
    const double truth = ref.distance(v, cfg.max_distance, std::min(cfg.max_negative_distance, cfg.max_distance));
    const double got = e.distance(v);
    const double err = std::abs(got - truth);
    ++c.voxels;
    c.exact += err < 1e-9;
    c.max_error = std::max(c.max_error, err);
    if (err > tolerance(truth, ref.voxel))
      ADD_FAILURE() << what << ": voxel " << v.transpose() << " ESDF " << got << " brute force " << truth;
    // The parent is a voxel of the other class at the stored distance.
    if (const auto p = e.parent(v)) {
      EXPECT_NE(static_cast<bool>(ref.at(*p)), static_cast<bool>(ref.at(v))) << what << " parent of " << v.transpose();
      EXPECT_NEAR(std::abs(got), ((*p - v).cast<double>().norm() - 0.5) * ref.voxel, 1e-6);
    }
  });
  EXPECT_GT(c.voxels, 0u);
  return c;
}

Cls randomClass(std::mt19937& rng, double p_occupied, double p_unknown) {
  const double u = std::uniform_real_distribution<double>(0, 1)(rng);
  return u < p_occupied ? Cls::kOccupied : (u < p_occupied + p_unknown ? Cls::kUnknown : Cls::kFree);
}

// Fills a block with random classes: sparse obstacles (so that distances are long) and some unknown.
void randomBlock(map::OccupancyMap& m, const Index3& bi, std::mt19937& rng, double p_occupied, double p_unknown) {
  const int n = m.layer().blockSize();
  const Index3 o = m.layer().blockOrigin(bi);
  for (int z = 0; z < n; ++z)
    for (int y = 0; y < n; ++y)
      for (int x = 0; x < n; ++x) setVoxel(m, o + Index3(x, y, z), randomClass(rng, p_occupied, p_unknown));
}

map::OccupancyMapConfig smallMap() {
  map::OccupancyMapConfig mc;
  mc.voxel_size = 0.25;
  mc.block_size = 8;
  return mc;
}

// Parameters: unknown space is an obstacle; the negative side is capped (max_negative_distance 0.5 m
// = 2 voxels, the default contract's shape) or computed as far as the free side (the cap ≥ max_distance).
class RandomMaps : public ::testing::TestWithParam<std::tuple<bool, bool>> {
 protected:
  bool unknownIsOccupied() const { return std::get<0>(GetParam()); }
  // Sets the unknown switch and the cap (after max_distance is set).
  void configure(EsdfConfig& cfg) const {
    cfg.unknown_is_occupied = unknownIsOccupied();
    cfg.max_negative_distance = std::get<1>(GetParam()) ? 0.5 : cfg.max_distance;
  }
};

TEST_P(RandomMaps, BatchEqualsBruteForce) {
  for (int seed = 0; seed < 4; ++seed) {
    std::mt19937 rng(100 + static_cast<unsigned>(seed));
    map::OccupancyMap m(smallMap());
    // 3 × 3 × 2 blocks with one hole (an unallocated block inside the map is unknown).
    for (int z = 0; z < 2; ++z)
      for (int y = 0; y < 3; ++y)
        for (int x = 0; x < 3; ++x)
          if (!(x == 1 && y == 1 && z == 0)) randomBlock(m, Index3(x, y, z), rng, 0.01 + 0.01 * seed, 0.05 * seed);
    EsdfConfig cfg;
    cfg.max_distance = 1.5;  // 6 voxels
    configure(cfg);
    cfg.track_radius = 0.6;
    EsdfMap e(m, cfg);
    const std::vector<std::pair<Vec3, Vec3>> track = {{Vec3(0.3, 0.4, 1.1), Vec3(5.5, 3.1, 2.9)}};
    e.addTrackSegment(track[0].first, track[0].second);
    e.rebuild();
    const Comparison c = compareWithBruteForce(e, m, track, "seed " + std::to_string(seed));
    // The batch is the exact transform (esdf/separable_edt.cpp), not a wave: every voxel, not most.
    EXPECT_EQ(c.exact, c.voxels) << "max error " << c.max_error << ", " << (c.voxels - c.exact) << " of " << c.voxels << " voxels inexact";
  }
}

TEST_P(RandomMaps, IncrementalEqualsBruteForceAsObstaclesAppearAndDisappear) {
  std::mt19937 rng(7);
  map::OccupancyMap m(smallMap());
  EsdfConfig cfg;
  cfg.max_distance = 1.5;
  configure(cfg);
  cfg.track_radius = 0.5;
  EsdfMap e(m, cfg);
  std::vector<std::pair<Vec3, Vec3>> track;
  std::vector<Index3> blocks;
  for (int z = 0; z < 2; ++z)
    for (int y = 0; y < 3; ++y)
      for (int x = 0; x < 4; ++x) blocks.emplace_back(x, y, z);
  for (int frame = 0; frame < 12; ++frame) {
    SCOPED_TRACE("frame " + std::to_string(frame));
    std::vector<Index3> touched;
    // A few blocks get new random contents (new blocks appear; old obstacles vanish or move)...
    for (int k = 0; k < 3; ++k) {
      const Index3 bi = blocks[std::uniform_int_distribution<size_t>(0, blocks.size() - 1)(rng)];
      randomBlock(m, bi, rng, frame % 3 == 2 ? 0.0 : 0.03, 0.1);
      touched.push_back(bi);
    }
    // ...and single voxels flip (a wall of occupied voxels is cleared in frame 6).
    for (int k = 0; k < 20; ++k) {
      const Index3 bi = blocks[std::uniform_int_distribution<size_t>(0, blocks.size() - 1)(rng)];
      if (!m.layer().findBlock(bi)) continue;
      const Index3 v = m.layer().blockOrigin(bi) + Index3(static_cast<std::int64_t>(rng() % 8), static_cast<std::int64_t>(rng() % 8),
                                                          static_cast<std::int64_t>(rng() % 8));
      setVoxel(m, v, randomClass(rng, 0.5, 0.2));
      touched.push_back(bi);
    }
    if (frame == 3)
      for (int y = 0; y < 24; ++y)
        for (int z = 0; z < 16; ++z) {
          setVoxel(m, Index3(12, y, z), Cls::kOccupied);
          touched.push_back(m.layer().voxelToBlock(Index3(12, y, z)));
        }
    if (frame == 6)
      for (int y = 0; y < 24; ++y)
        for (int z = 0; z < 16; ++z) {
          setVoxel(m, Index3(12, y, z), Cls::kFree);
          touched.push_back(m.layer().voxelToBlock(Index3(12, y, z)));
        }
    if (frame == 4) {
      track.push_back({Vec3(0.5, 0.5, 0.5), Vec3(7.5, 5.0, 3.5)});
      e.addTrackSegment(track.back().first, track.back().second);
    }
    e.update(touched);
    compareWithBruteForce(e, m, track, "incremental frame " + std::to_string(frame));
  }
  // The same final map in batch mode gives the same field to the tolerance (both are checked above
  // against the brute force; here they are also compared with each other).
  EsdfMap batch(m, cfg);
  for (const auto& [a, b] : track) batch.addTrackSegment(a, b);
  batch.rebuild();
  batch.layer().forEachVoxel([&](const Index3& v, const esdf::EsdfVoxel&) {
    EXPECT_NEAR(batch.distance(v), e.distance(v), tolerance(batch.distance(v), 0.25)) << v.transpose();
  });
}

// New blocks whose voxels are mostly of the class they had while unallocated (unknown): the update
// skips the inside of such a block as a raise source and seeds it from its changed voxels only, so
// the field must still equal the brute force there (single voxels of the other class deep inside new
// blocks, new all-unknown blocks beside observed ones and beside each other).
TEST_P(RandomMaps, NewBlocksOfTheUnallocatedClassEqualBruteForce) {
  std::mt19937 rng(23);
  map::OccupancyMap m(smallMap());
  EsdfConfig cfg;
  cfg.max_distance = 1.5;
  configure(cfg);
  cfg.track_radius = 0.5;
  EsdfMap e(m, cfg);
  const Cls other = unknownIsOccupied() ? Cls::kFree : Cls::kOccupied;  // the class unallocated space is not
  std::vector<Index3> touched;
  randomBlock(m, Index3(0, 0, 0), rng, 0.02, 0.3);
  touched.emplace_back(0, 0, 0);
  e.update(touched);
  compareWithBruteForce(e, m, {}, "first block");
  for (int frame = 0; frame < 6; ++frame) {
    SCOPED_TRACE("frame " + std::to_string(frame));
    touched.clear();
    for (int k = 0; k < 3; ++k) {
      const Index3 bi(1 + frame, static_cast<std::int64_t>(k % 2), static_cast<std::int64_t>(k / 2));
      m.layer().allocateBlock(bi);  // every voxel unknown
      const Index3 o = m.layer().blockOrigin(bi);
      // one voxel of the other class deep inside, in one block of the three, and a pair in another
      if (k == 1) setVoxel(m, o + Index3(3 + frame % 2, 4, 3), other);
      if (k == 2 && frame % 2 == 0) {
        setVoxel(m, o + Index3(2, 2, 5), other);
        setVoxel(m, o + Index3(3, 2, 5), other);
      }
      touched.push_back(bi);
    }
    if (frame == 3) {  // an old voxel changes class beside the new blocks
      setVoxel(m, Index3(7, 3, 3), other);
      touched.emplace_back(0, 0, 0);
    }
    e.update(touched);
    compareWithBruteForce(e, m, {}, "frame " + std::to_string(frame));
  }
}

// A new block entirely of the class unallocated space is not: the voxels beside it had their parents
// in it while it was unallocated, and are raised through its shell (EsdfMap::queueShell); a new
// block entirely of the unallocated class then sits beside it and only takes values from outside.
TEST_P(RandomMaps, NewBlocksRaiseAndFillFromTheirShell) {
  map::OccupancyMap m(smallMap());
  EsdfConfig cfg;
  cfg.max_distance = 1.5;
  configure(cfg);
  EsdfMap e(m, cfg);
  const Cls same = unknownIsOccupied() ? Cls::kOccupied : Cls::kFree;  // the class unallocated space has
  const Cls other = unknownIsOccupied() ? Cls::kFree : Cls::kOccupied;
  auto fill = [&](const Index3& bi, Cls c) {
    const Index3 o = m.layer().blockOrigin(bi);
    for (int z = 0; z < 8; ++z)
      for (int y = 0; y < 8; ++y)
        for (int x = 0; x < 8; ++x) setVoxel(m, o + Index3(x, y, z), c);
  };
  fill(Index3(0, 0, 0), other);
  e.update({Index3(0, 0, 0)});
  compareWithBruteForce(e, m, {}, "one block");
  const Index3 face(7, 3, 3);  // beside the next block, its parent there
  EXPECT_NEAR(std::abs(e.distance(face)), 0.5 * 0.25, 1e-9);
  fill(Index3(1, 0, 0), other);
  e.update({Index3(1, 0, 0)});
  compareWithBruteForce(e, m, {}, "a block of the other class beside it");
  EXPECT_GT(std::abs(e.distance(face)), 1.5 * 0.25);  // raised: the nearest other class is 4 voxels away
  // Entirely of the unallocated class, beside both: values from their shell only.
  m.layer().allocateBlock(Index3(0, 1, 0));
  fill(Index3(1, 1, 0), same);
  e.update({Index3(0, 1, 0), Index3(1, 1, 0)});
  compareWithBruteForce(e, m, {}, "blocks of the unallocated class beside them");
}

// The default lower wave (block by block) against the plain reference order (nearest first
// incrementally, one FIFO in batch): on the same maps both equal the brute force, and each other to
// the tolerance, batch and incremental, as obstacles appear and disappear.
TEST_P(RandomMaps, BlockOrderEqualsTheReferenceOrder) {
  std::mt19937 rng(41);
  map::OccupancyMap m(smallMap());
  EsdfConfig fast_cfg;
  fast_cfg.max_distance = 1.5;
  configure(fast_cfg);
  fast_cfg.track_radius = 0.5;
  EsdfConfig ref_cfg = fast_cfg;
  ref_cfg.reference_order = true;
  EsdfMap fast(m, fast_cfg), ref(m, ref_cfg);
  const std::vector<std::pair<Vec3, Vec3>> track = {{Vec3(0.5, 0.5, 0.5), Vec3(7.5, 4.0, 3.0)}};
  auto compare = [&](const EsdfMap& a, const EsdfMap& b, const std::string& what) {
    size_t voxels = 0, equal = 0;
    a.layer().forEachVoxel([&](const Index3& v, const esdf::EsdfVoxel&) {
      ++voxels;
      equal += a.distance(v) == b.distance(v);
      EXPECT_NEAR(a.distance(v), b.distance(v), tolerance(b.distance(v), 0.25)) << what << " " << v.transpose();
    });
    EXPECT_EQ(voxels, b.layer().voxelCount()) << what;
    RecordProperty(what + "_equal_fraction", std::to_string(static_cast<double>(equal) / static_cast<double>(voxels)));
  };
  for (int frame = 0; frame < 8; ++frame) {
    SCOPED_TRACE("frame " + std::to_string(frame));
    std::vector<Index3> touched;
    for (int k = 0; k < 3; ++k) {
      const Index3 bi(static_cast<std::int64_t>(rng() % 4), static_cast<std::int64_t>(rng() % 3), static_cast<std::int64_t>(rng() % 2));
      randomBlock(m, bi, rng, frame % 3 == 2 ? 0.0 : 0.03, 0.2);
      touched.push_back(bi);
    }
    if (frame == 2)
      for (EsdfMap* e : {&fast, &ref}) e->addTrackSegment(track[0].first, track[0].second);
    fast.update(touched);
    ref.update(touched);
    compare(fast, ref, "incremental frame " + std::to_string(frame));
    compareWithBruteForce(fast, m, frame >= 2 ? track : std::vector<std::pair<Vec3, Vec3>>{}, "block order, frame " + std::to_string(frame));
  }
  EsdfMap fast_batch(m, fast_cfg), ref_batch(m, ref_cfg);
  for (EsdfMap* e : {&fast_batch, &ref_batch}) {
    e->addTrackSegment(track[0].first, track[0].second);
    e->rebuild();
  }
  compare(fast_batch, ref_batch, "batch");
  compareWithBruteForce(fast_batch, m, track, "block order, batch");
  compareWithBruteForce(ref_batch, m, track, "reference order, batch");
}

// The waves' 8-bit marks (three epochs per wave) wrap every 85 waves and are not reset then (until
// round 5 the whole map's marks were: work proportional to the map). That is right only while a voxel
// with a parent never keeps a cleared or queued epoch after its wave (EsdfMap::beginWave): checked on
// every voxel after every update. On a 5 × 5 map, 200 updates (two wraps) change voxels of block B
// (the corner (4, 4)) every time and, twice, of block A ((1, 1), away from it); the second visit to A
// comes exactly one cycle after the first, so the voxels there still hold the marks of the same
// epochs. A: a free block with an occupied plane W0 (local x = 0); the first visit adds a plane W1
// (x = 3) and removes it (the voxels beside it are raised, queued, expanded), the second removes W0
// (the same voxels must be raised again). Starting the epochs after the wrap one step later (so that
// an old expanded epoch equals a new queued one) fails the brute-force check on 290–915 voxels per
// setting, besides the mark check (tried).
TEST_P(RandomMaps, WaveMarksNeedNoResetWhenTheEpochsWrap) {
  std::mt19937 rng(57);
  map::OccupancyMap m(smallMap());
  const Index3 a(1, 1, 0), b(4, 4, 0);
  for (int y = 0; y < 5; ++y)
    for (int x = 0; x < 5; ++x) randomBlock(m, Index3(x, y, 0), rng, 0.03, 0.1);
  const Index3 ao = m.layer().blockOrigin(a);
  auto plane = [&](int lx, Cls c) {
    for (int z = 0; z < 8; ++z)
      for (int y = 0; y < 8; ++y) setVoxel(m, ao + Index3(lx, y, z), c);
  };
  for (int x = 0; x < 8; ++x) plane(x, x == 0 ? Cls::kOccupied : Cls::kFree);
  EsdfConfig cfg;
  cfg.max_distance = 1.0;  // 4 voxels: the waves stay within A's and B's neighbour blocks
  configure(cfg);
  EsdfMap e(m, cfg);
  e.rebuild();                         // wave 1: frame f is wave f + 2
  constexpr int kCycle = 85;           // waves per epoch cycle
  constexpr int kFirstVisit = 73;      // frames 73 (adds W1) and 74 (removes it): waves 75 and 76
  constexpr int kSecondVisit = kFirstVisit + 1 + kCycle;  // removes W0 with the epochs of wave 76
  for (int frame = 0; frame < 200; ++frame) {
    std::vector<Index3> touched = {b};
    for (int k = 0; k < 3; ++k)
      setVoxel(m, m.layer().blockOrigin(b) + Index3(static_cast<std::int64_t>(rng() % 8), static_cast<std::int64_t>(rng() % 8),
                                                    static_cast<std::int64_t>(rng() % 8)),
               randomClass(rng, 0.4, 0.2));
    if (frame == kFirstVisit) plane(3, Cls::kOccupied);
    if (frame == kFirstVisit + 1) plane(3, Cls::kFree);
    if (frame == kSecondVisit) plane(0, Cls::kFree);
    if (frame == kFirstVisit || frame == kFirstVisit + 1 || frame == kSecondVisit) touched.push_back(a);
    e.update(touched);
    size_t bad_marks = 0;
    e.layer().forEachVoxel([&](const Index3&, const esdf::EsdfVoxel& v) { bad_marks += v.hasParent() && static_cast<int>(v.mark) % 3 != 0; });
    EXPECT_EQ(bad_marks, 0u) << "frame " << frame << ": voxels with a parent and a cleared or queued mark after the wave";
    if (frame % 10 == 0 || frame == kFirstVisit + 1 || frame == kSecondVisit) compareWithBruteForce(e, m, {}, "frame " + std::to_string(frame));
  }
}

// The class pass (EsdfMap::changedClasses) compares the occupancy with per-block class bits, 64 voxels
// at a time, and handles only the voxels whose class changed: after every update every voxel's stored
// class must equal the plain per-voxel rule (EsdfMap::isObstacle: classify() and the track). Block
// sizes 2 (8 voxels: a partial word), 4 (one word) and 8; voxels exactly at ±τ, between the
// thresholds, with log-odds but no observation; the track added midway; then the brute force.
TEST_P(RandomMaps, StoredClassesEqualThePlainRuleOfEveryVoxel) {
  for (const int n : {2, 4, 8}) {
    SCOPED_TRACE("block size " + std::to_string(n));
    std::mt19937 rng(71 + static_cast<unsigned>(n));
    map::OccupancyMapConfig mc = smallMap();
    mc.block_size = n;
    map::OccupancyMap m(mc);
    EsdfConfig cfg;
    cfg.max_distance = 1.0;
    configure(cfg);
    cfg.track_radius = 0.4;
    EsdfMap e(m, cfg);
    const float tau = m.occupiedLogOdds();
    const std::vector<map::OccupancyVoxel> kinds = {{4.0f, 3}, {-4.0f, 3}, {0.0f, 0}, {tau, 1}, {-tau, 1},
                                                   {0.5f * tau, 2}, {4.0f, 0}, {-4.0f, 0}};
    const int extent = 16;  // voxels per axis
    std::vector<std::pair<Vec3, Vec3>> track;
    for (int frame = 0; frame < 10; ++frame) {
      std::vector<Index3> touched;
      const int flips = frame == 0 ? extent * extent * extent : 200;
      for (int k = 0; k < flips; ++k) {
        const Index3 v = frame == 0 ? Index3(k % extent, (k / extent) % extent, k / (extent * extent))
                                    : Index3(static_cast<std::int64_t>(rng() % extent), static_cast<std::int64_t>(rng() % extent),
                                             static_cast<std::int64_t>(rng() % extent));
        m.layer().allocateVoxel(v) = kinds[rng() % kinds.size()];
        touched.push_back(m.layer().voxelToBlock(v));
      }
      if (frame == 4) {
        track.push_back({Vec3(0.3, 0.3, 0.3), Vec3(3.5, 2.0, 1.5)});
        e.addTrackSegment(track.back().first, track.back().second);
      }
      e.update(touched);
      size_t voxels = 0, wrong = 0;
      e.layer().forEachVoxel([&](const Index3& v, const esdf::EsdfVoxel& x) {
        ++voxels;
        wrong += x.obstacle() != e.isObstacle(v);
      });
      EXPECT_EQ(wrong, 0u) << "frame " << frame << ": of " << voxels << " voxels";
    }
    compareWithBruteForce(e, m, track, "block size " + std::to_string(n));
  }
}

// The brute force over the classes the field holds (EsdfVoxel::obstacle(); outside its blocks the
// unallocated class): with a local radius the pending blocks keep their old classes, and the waves
// keep the whole field a fixed point of the stored ones. Every voxel of the field is compared.
void compareWithStoredClasses(const EsdfMap& e, const std::string& what) {
  const EsdfConfig& cfg = e.config();
  map::OccupancyMap stored(smallMap());
  e.layer().forEachVoxel([&](const Index3& v, const esdf::EsdfVoxel& x) { setVoxel(stored, v, x.obstacle() ? Cls::kOccupied : Cls::kFree); });
  const int margin = static_cast<int>(std::ceil(cfg.max_distance / stored.config().voxel_size)) + 1;
  EsdfConfig unknown_only = cfg;  // no track: the stored classes already include it
  Reference ref(stored, unknown_only, {}, margin);
  e.layer().forEachVoxel([&](const Index3& v, const esdf::EsdfVoxel&) {
    const double truth = ref.distance(v, cfg.max_distance, std::min(cfg.max_negative_distance, cfg.max_distance));
    if (std::abs(e.distance(v) - truth) > tolerance(truth, ref.voxel))
      ADD_FAILURE() << what << ": voxel " << v.transpose() << " ESDF " << e.distance(v) << " brute force of the stored classes " << truth;
  });
}

// A long mission with the local radius: the vehicle drives 40 m (through negative coordinates), each
// frame refills blocks near it and far from it (those wait: the pending set grows to hundreds of
// blocks). After every frame: the pending blocks are exactly the touched ones never within reach of the
// vehicle (a plain set model); a frame looks only at pending blocks near the vehicle, not at the whole
// set; every voxel within local_radius − max_distance of the vehicle equals the brute force of the true
// classes; every few frames the whole field equals the brute force of its stored classes; at the end,
// after flushPending(), everything equals the brute force.
TEST_P(RandomMaps, LocalRadiusStaysExactNearTheVehicleOnALongMission) {
  std::mt19937 rng(31);
  map::OccupancyMap m(smallMap());  // 0.25 m voxels, blocks of 8 (2 m)
  EsdfConfig cfg;
  cfg.max_distance = 1.0;
  configure(cfg);
  cfg.track_radius = 0.0;  // no track: the pending model below is then the touched blocks only
  cfg.local_radius = 3.0;
  EsdfMap e(m, cfg);
  const double reach = cfg.local_radius + 0.5 * std::sqrt(3.0) * 2.0;
  const auto centre = [&](const Index3& b) { return ((m.layer().blockOrigin(b).cast<double>().array() + 4.0) * 0.25).matrix().eval(); };
  std::set<std::tuple<std::int64_t, std::int64_t, std::int64_t>> model;
  const auto key = [](const Index3& b) { return std::make_tuple(b.x(), b.y(), b.z()); };
  size_t max_pending = 0, checked_near = 0;
  double min_nearby_share = 1.0;  // the smallest share of the pending set near the vehicle (from frame 10)
  for (int frame = 0; frame < 40; ++frame) {
    SCOPED_TRACE("frame " + std::to_string(frame));
    const Vec3 vehicle(-20.0 + static_cast<double>(frame), 0.5 * std::sin(0.3 * frame), 0.0);
    std::vector<Index3> touched;
    // Near the vehicle (ahead, beside, behind) ...
    for (int k = 0; k < 4; ++k) {
      const Index3 b = m.layer().pointToBlock(vehicle + Vec3(std::uniform_real_distribution<double>(-4, 8)(rng),
                                                             std::uniform_real_distribution<double>(-4, 4)(rng),
                                                             std::uniform_real_distribution<double>(-2, 2)(rng)));
      randomBlock(m, b, rng, 0.03, 0.1);
      touched.push_back(b);
    }
    // ... single voxels near it, and far blocks (20–40 m off the track, never within reach).
    for (int k = 0; k < 30; ++k) {
      const Vec3 p = vehicle + Vec3(std::uniform_real_distribution<double>(-3, 3)(rng), std::uniform_real_distribution<double>(-3, 3)(rng),
                                    std::uniform_real_distribution<double>(-2, 2)(rng));
      setVoxel(m, m.layer().pointToVoxel(p), randomClass(rng, 0.3, 0.2));
      touched.push_back(m.layer().pointToBlock(p));
    }
    for (int k = 0; k < 6; ++k) {
      const Index3 b = m.layer().pointToBlock(Vec3(std::uniform_real_distribution<double>(-25, 25)(rng),
                                                   (k % 2 ? 1.0 : -1.0) * std::uniform_real_distribution<double>(20, 40)(rng), 0.0));
      randomBlock(m, b, rng, 0.03, 0.1);
      touched.push_back(b);
    }
    for (const Index3& b : touched) model.insert(key(b));
    // A frame may look only at pending blocks near the vehicle (within a few cells of its reach), not
    // at the whole set.
    std::size_t pending_nearby = 0;
    for (const auto& k : model)
      pending_nearby += (centre(Index3(std::get<0>(k), std::get<1>(k), std::get<2>(k))) - vehicle).cwiseAbs().maxCoeff() <= 3.0 * reach;
    const esdf::EsdfUpdateStats s = e.update(touched, vehicle);
    EXPECT_LE(s.pending_scanned, pending_nearby);
    for (auto it = model.begin(); it != model.end();) {
      const Index3 b(std::get<0>(*it), std::get<1>(*it), std::get<2>(*it));
      it = (centre(b) - vehicle).norm() <= reach ? model.erase(it) : std::next(it);
    }
    ASSERT_EQ(e.pendingBlocks(), model.size());
    for (const auto& k : model) EXPECT_TRUE(e.isPending(Index3(std::get<0>(k), std::get<1>(k), std::get<2>(k))));
    EXPECT_EQ(s.blocks_deferred, model.size());
    min_nearby_share = std::min(min_nearby_share, frame < 10 ? 1.0 : static_cast<double>(pending_nearby) / static_cast<double>(model.size()));
    max_pending = std::max(max_pending, model.size());
    // Near the vehicle the field is the true one. The brute force over the blocks around it only (a
    // copy; its voxels within max_distance of the checked ones are all there).
    map::OccupancyMap around(smallMap());
    for (const auto& [bi, b] : m.layer().blocks())
      if ((centre(bi) - vehicle).cwiseAbs().maxCoeff() <= cfg.local_radius + 2.0) around.layer().allocateBlock(bi).voxels() = b->voxels();
    Reference ref(around, cfg, {}, static_cast<int>(std::ceil(cfg.max_distance / 0.25)) + 1);
    e.layer().forEachVoxel([&](const Index3& v, const esdf::EsdfVoxel&) {
      if ((m.layer().voxelCentre(v) - vehicle).norm() > cfg.local_radius - cfg.max_distance) return;
      ++checked_near;
      const double truth = ref.distance(v, cfg.max_distance, std::min(cfg.max_negative_distance, cfg.max_distance));
      if (std::abs(e.distance(v) - truth) > tolerance(truth, ref.voxel))
        ADD_FAILURE() << "voxel " << v.transpose() << " near the vehicle: ESDF " << e.distance(v) << " brute force " << truth;
    });
    if (frame == 39) compareWithStoredClasses(e, "frame " + std::to_string(frame));
  }
  // A long mission's pending set, mostly far from the vehicle (so the bound above means something).
  EXPECT_GT(max_pending, 100u);  // measured: 195, of which as few as 9 % within 3 reaches
  EXPECT_LT(min_nearby_share, 0.5);
  RecordProperty("max_pending", std::to_string(max_pending));
  RecordProperty("min_nearby_share", std::to_string(min_nearby_share));
  EXPECT_GT(checked_near, 20000u);
  e.flushPending();
  EXPECT_EQ(e.pendingBlocks(), 0u);
  compareWithBruteForce(e, m, {}, "after flushPending");
}

// The batch is an exact separable EDT (separable_edt.cpp): equal to the brute force on every voxel, not
// only to the tolerance (the waves are not: ~1-7 % of the voxels of these maps differ by less than
// the tolerance). Blocks of 4 voxels, so the range (6 voxels) spans two blocks and the halo of
// temporary blocks in unallocated space is two blocks deep: a dense part with holes of one and more
// blocks, and isolated blocks off it along every axis (gaps longer and shorter than the range, rows
// whose only features lie in another block line). Then incremental frames from that field.
TEST_P(RandomMaps, BatchIsTheExactEdtOnEveryVoxelAndFramesFollowIt) {
  // Sparse obstacles and little unknown, then mostly unknown (few voxels of the class unallocated
  // space is not when unknown is an obstacle: long distances on that side, through the halo).
  const double p_unknown[] = {0.0, 0.1, 0.6, 0.95};
  for (int seed = 0; seed < 4; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    std::mt19937 rng(300 + static_cast<unsigned>(seed));
    map::OccupancyMapConfig mc = smallMap();
    mc.block_size = 4;
    map::OccupancyMap m(mc);
    std::vector<Index3> blocks;
    for (int z = 0; z < 3; ++z)
      for (int y = 0; y < 4; ++y)
        for (int x = 0; x < 5; ++x)
          if (rng() % 5 != 0) blocks.emplace_back(x, y, z);
    for (const Index3& b : {Index3(8, 1, 1), Index3(2, 7, 0), Index3(1, 2, 5), Index3(7, 6, 4), Index3(-3, 0, 2)}) blocks.push_back(b);
    for (const Index3& b : blocks) randomBlock(m, b, rng, 0.02 + 0.01 * seed, p_unknown[seed]);
    EsdfConfig cfg;
    cfg.max_distance = 1.5;  // 6 voxels
    configure(cfg);
    cfg.track_radius = 0.5;
    EsdfMap e(m, cfg);
    const std::vector<std::pair<Vec3, Vec3>> track = {{Vec3(0.2, 0.3, 0.4), Vec3(4.5, 2.9, 2.2)}};
    e.addTrackSegment(track[0].first, track[0].second);
    e.rebuild();
    const Comparison c = compareWithBruteForce(e, m, track, "batch");
    EXPECT_EQ(c.exact, c.voxels) << "max error " << c.max_error << ", " << (c.voxels - c.exact) << " of " << c.voxels << " voxels inexact";
    for (int frame = 0; frame < 4; ++frame) {
      std::vector<Index3> touched;
      for (int k = 0; k < 3; ++k) {
        const Index3 bi = blocks[std::uniform_int_distribution<size_t>(0, blocks.size() - 1)(rng)];
        randomBlock(m, bi, rng, frame % 2 ? 0.0 : 0.05, 0.1);
        touched.push_back(bi);
      }
      touched.emplace_back(5, 0, 0);  // a new block beside the dense part
      randomBlock(m, touched.back() + Index3(0, frame, 0), rng, 0.05, 0.1);
      touched.back() += Index3(0, frame, 0);
      e.update(touched);
      compareWithBruteForce(e, m, track, "frame " + std::to_string(frame));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(UnknownIsOccupied, RandomMaps, ::testing::Combine(::testing::Bool(), ::testing::Bool()), [](const auto& p) {
  return std::string(std::get<0>(p.param) ? "UnknownOccupied" : "UnknownFree") + (std::get<1>(p.param) ? "NegativeCapped" : "NegativeFull");
});

// A fully observed box of voxels: classes from a predicate on the voxel centre.
template <class Inside>
map::OccupancyMap observedBox(double voxel, const Vec3& lo, const Vec3& hi, Inside inside) {
  map::OccupancyMapConfig mc;
  mc.voxel_size = voxel;
  mc.block_size = 8;
  map::OccupancyMap m(mc);
  const Index3 a = m.layer().pointToVoxel(lo), b = m.layer().pointToVoxel(hi);
  for (std::int64_t z = a.z(); z <= b.z(); ++z)
    for (std::int64_t y = a.y(); y <= b.y(); ++y)
      for (std::int64_t x = a.x(); x <= b.x(); ++x) {
        const Index3 v(x, y, z);
        setVoxel(m, v, inside(m.layer().voxelCentre(v)) ? Cls::kOccupied : Cls::kFree);
      }
  return m;
}

TEST(Esdf, DistancesToASphereMatchTheClosedForm) {
  const double radius = 0.8, voxel = 0.1;
  const Vec3 centre(0.03, -0.02, 0.01);
  const map::OccupancyMap m = observedBox(voxel, Vec3::Constant(-2.4), Vec3::Constant(2.4),
                                          [&](const Vec3& c) { return (c - centre).norm() <= radius; });
  // Inside the sphere: computed as deep as outside (the cap at max_distance), and capped at the
  // default max_negative_distance (0.5 m of the 0.8 m radius): then the closed form clamped there.
  for (const double cap : {1.5, EsdfConfig{}.max_negative_distance}) {
    SCOPED_TRACE("max_negative_distance " + std::to_string(cap));
    EsdfConfig cfg;
    cfg.unknown_is_occupied = false;  // the box's outside is not an obstacle
    cfg.max_distance = 1.5;
    cfg.max_negative_distance = cap;
    EsdfMap e(m, cfg);
    e.rebuild();
    size_t checked = 0, clamped = 0;
    m.layer().forEachVoxel([&](const Index3& v, const map::OccupancyVoxel&) {
      const Vec3 c = m.layer().voxelCentre(v);
      const double truth = (c - centre).norm() - radius;  // signed distance to the sphere
      if (std::abs(truth) > cfg.max_distance - 0.2 || (c.array().abs() > 2.2).any()) return;
      EXPECT_NEAR(e.distance(v), std::max(truth, -cap), tolerance(truth, voxel)) << c.transpose();
      ++checked;
      clamped += truth < -cap - voxel;
    });
    EXPECT_GT(checked, 10000u);
    if (cap < radius) {
      EXPECT_GT(clamped, 20u);  // the clamp was exercised: a ball of radius 0.2 m holds ~33 voxels
    }
  }
}

TEST(Esdf, DistancesToAPlaneMatchTheClosedForm) {
  const double voxel = 0.1, z0 = -0.43;
  const map::OccupancyMap m = observedBox(voxel, Vec3(-1.6, -1.6, -2.0), Vec3(1.6, 1.6, 2.0), [&](const Vec3& c) { return c.z() < z0; });
  for (const double cap : {5.0, EsdfConfig{}.max_negative_distance}) {  // as in the sphere test
    SCOPED_TRACE("max_negative_distance " + std::to_string(cap));
    EsdfConfig cfg;
    cfg.unknown_is_occupied = false;
    cfg.max_distance = 5.0;
    cfg.max_negative_distance = cap;
    EsdfMap e(m, cfg);
    e.rebuild();
    size_t checked = 0;
    m.layer().forEachVoxel([&](const Index3& v, const map::OccupancyVoxel& o) {
      if (o.observations == 0) return;  // the blocks reach beyond the box: the plane ends at the box
      const Vec3 c = m.layer().voxelCentre(v);
      const double truth = c.z() - z0;
      // Near the box's sides and bottom the unobserved (here: free) space beyond them is nearer than the plane.
      if (std::min(1.55 - std::max(std::abs(c.x()), std::abs(c.y())), c.z() + 1.95) < std::abs(truth) + voxel) return;
      EXPECT_NEAR(e.distance(v), std::max(truth, -cap), tolerance(truth, voxel)) << c.transpose();
      ++checked;
    });
    EXPECT_GT(checked, 5000u);
  }
}

TEST(Esdf, GradientPointsAwayFromTheNearestObstacle) {
  const double radius = 0.6, voxel = 0.1;
  const Vec3 centre(0.0, 0.0, 0.0);
  const map::OccupancyMap m = observedBox(voxel, Vec3::Constant(-2.4), Vec3::Constant(2.4),
                                          [&](const Vec3& c) { return (c - centre).norm() <= radius; });
  EsdfConfig cfg;
  cfg.unknown_is_occupied = false;
  cfg.max_distance = 3.0;
  EsdfMap e(m, cfg);
  e.rebuild();
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.6, 1.6);
  int checked = 0;
  while (checked < 500) {
    const Vec3 p(u(rng), u(rng), u(rng));
    const double r = (p - centre).norm();
    if (r < radius + 3 * voxel || r > 1.6) continue;
    const Vec3 g = e.gradient(p);
    const Vec3 away = (p - centre) / r;
    // The nearest obstacle voxel centre lies within about a voxel diagonal of the true nearest
    // surface point, so the direction may be off by up to atan(diagonal / distance).
    const double allowed = std::atan2(std::sqrt(3.0) * voxel, r - radius);
    EXPECT_GT(g.normalized().dot(away), std::cos(allowed)) << p.transpose() << " gradient " << g.transpose();
    EXPECT_NEAR(g.norm(), 1.0, 0.15) << p.transpose();  // a distance field has unit slope
    ++checked;
  }
}

TEST(Esdf, UnknownSpaceAndTheTrack) {
  map::OccupancyMap m(smallMap());
  for (int x = 0; x < 16; ++x)
    for (int y = 0; y < 8; ++y)
      for (int z = 0; z < 8; ++z) setVoxel(m, Index3(x, y, z), Cls::kFree);
  EsdfConfig cfg;
  cfg.track_radius = 0.5;
  EsdfMap e(m, cfg);
  e.rebuild();
  // Outside the map: unknown = obstacle.
  EXPECT_EQ(e.distance(Vec3(-3, 0, 0)), -cfg.max_negative_distance);  // as deep unknown voxels inside the blocks
  EXPECT_TRUE(e.isObstacle(Index3(-1, 0, 0)));
  // The free box is 4 × 2 × 2 m (8 voxels of 0.25 m across y and z): voxel (8, 3, 3) is 4 voxel
  // centres from the unknown outside, 3.5 voxels from the boundary.
  EXPECT_NEAR(e.distance(Index3(8, 3, 3)), 3.5 * 0.25, 1e-6);
  // A track leaving the box frees unknown space around it.
  e.addTrackSegment(Vec3(2.0, 1.0, 1.0), Vec3(2.0, 1.0, -2.0));
  EXPECT_TRUE(e.isObstacle(Index3(8, 4, -6)) == false);
  e.update({});
  EXPECT_GT(e.distance(Vec3(2.0, 1.0, -1.0)), 0.0);
  EXPECT_LT(e.distance(Vec3(2.0, 1.0, -1.0)), 1.0);  // the unknown walls of the 0.5 m tube
}

TEST(Esdf, LocalRadiusDefersFarBlocksUntilTheVehicleComes) {
  std::mt19937 rng(11);
  map::OccupancyMap m(smallMap());
  EsdfConfig cfg;
  cfg.max_distance = 1.0;
  cfg.local_radius = 2.0;
  cfg.unknown_is_occupied = false;
  EsdfMap e(m, cfg);
  std::vector<Index3> touched;
  for (int x = 0; x < 6; ++x) {
    randomBlock(m, Index3(x, 0, 0), rng, 0.02, 0.0);
    touched.emplace_back(x, 0, 0);
  }
  // Blocks are 2 m wide: near the origin only the first two are within reach.
  const auto s = e.update(touched, Vec3(0, 0, 0));
  EXPECT_GT(s.blocks_deferred, 0u);
  EXPECT_EQ(e.layer().findBlock(Index3(5, 0, 0)), nullptr);
  EXPECT_THROW(e.update({}), std::invalid_argument);  // the vehicle position is required
  // Driving along, every block is processed; then the field is the brute force's.
  for (double x = 0; x <= 12; x += 1.0) e.update({}, Vec3(x, 1, 1));
  EXPECT_EQ(e.pendingBlocks(), 0u);
  compareWithBruteForce(e, m, {}, "local radius");
}

TEST(Esdf, ConfigValidation) {
  map::OccupancyMap m(smallMap());
  EsdfConfig c;
  c.max_distance = 0;
  EXPECT_THROW(EsdfMap(m, c), std::invalid_argument);
  c = {};
  c.track_radius = -1;
  EXPECT_THROW(EsdfMap(m, c), std::invalid_argument);
  c = {};
  c.local_radius = std::nan("");
  EXPECT_THROW(EsdfMap(m, c), std::invalid_argument);
}

}  // namespace
}  // namespace sonarmap
