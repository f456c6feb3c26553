// The batch ESDF (EsdfMap::rebuild) as an exact separable Euclidean distance transform with nearest-
// feature tracking (Felzenszwalb & Huttenlocher 2012; Meijster et al. 2000), run on the block layer.
//
// Two transforms at once: free voxels get their nearest obstacle voxel (side 0), obstacle voxels
// their nearest free voxel (side 1). Each is three 1-D passes, along x, then y, then z: after the pass
// along x a voxel knows the nearest feature of its own row, after y of its plane, after z of the
// volume. A pass's sites are the features (value 0) and the voxels with the value of the passes
// before (the squared length of the parent offset the voxel holds, whose component along the
// current axis is still 0); the lower envelope of their parabolas gives every target voxel its
// nearest site. The parent offsets are written in place (EsdfVoxel::parent) and the squared distance
// is always their squared norm, so the passes need no other storage. Values beyond the side's range
// (max_distance, max_negative_distance) are dropped after every pass: later passes only add to them.
//
// Unallocated space has the unallocated class. For the side whose features are of that class, a gap
// between allocated blocks in a line is all features: its two end voxels stand for it (the nearest
// voxel of a gap is one of its ends). For the other side a gap holds no features, but its voxels still
// carry values between the passes (a voxel in a gap can be nearest to a feature of its row, and pass
// on that value along y and z): the blocks within range of allocated ones along y and z get temporary
// voxels ("halo"): those along z of an allocated block, and the others only where an allocated block
// lies within range along x (elsewhere their rows have no feature within range). The result is the exact EDT of the classes (ties broken by position),
// restricted to the ranges: what the tests' brute force computes.
#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>

#include "sonarmap/esdf/esdf_map.h"
#include "sonarmap/parallel/parallel_for.h"

namespace sonarmap::esdf {

namespace {

// A block of one line (the blocks with the same two other block coordinates), by its coordinate along
// the pass's axis.
struct LineBlock {
  std::int64_t coord;
  EsdfVoxel* voxels;
  bool output;  // its targets are written (allocated blocks; halo blocks in the passes before the last)
};

struct Site {
  std::int32_t pos;  // along the axis, voxels from the line's start
  std::int32_t f;    // squared distance of the passes before (0: a feature)
  std::int16_t off[3];
};

struct Target {
  std::int32_t pos;
  EsdfVoxel* voxel;
};

// Per thread: one row's sites and targets per side, and the envelope.
struct RowScratch {
  std::vector<Site> sites[2];
  std::vector<Target> targets[2];
  std::vector<std::int32_t> hull;  // site indices of the lower envelope
  std::vector<double> bound;       // hull[k] is lowest on [bound[k], bound[k + 1])
  std::uint64_t parents = 0;       // targets given a parent
};

// The nearest site of every target (both sorted by position), written into the target's parent offset
// (component `axis` = site − target); beyond `cap2` no parent.
void envelope(const std::vector<Site>& sites, const std::vector<Target>& targets, int axis, std::int32_t cap2, RowScratch& s) {
  // Without sites every target keeps what it has: no parent (a target with a value is its own site).
  if (targets.empty() || sites.empty()) return;
  const auto key = [&](std::int32_t i) {
    const Site& x = sites[static_cast<size_t>(i)];
    return static_cast<double>(x.f) + static_cast<double>(x.pos) * static_cast<double>(x.pos);
  };
  // Where the parabola of site q starts to lie below that of site r (r before q).
  const auto cross = [&](std::int32_t q, std::int32_t r) {
    return (key(q) - key(r)) / (2.0 * static_cast<double>(sites[static_cast<size_t>(q)].pos - sites[static_cast<size_t>(r)].pos));
  };
  std::vector<std::int32_t>& hull = s.hull;
  std::vector<double>& bound = s.bound;
  hull.assign(1, 0);
  bound.assign(1, -std::numeric_limits<double>::infinity());
  for (std::int32_t q = 1; q < static_cast<std::int32_t>(sites.size()); ++q) {
    double x = cross(q, hull.back());
    while (x <= bound.back()) {
      hull.pop_back();
      bound.pop_back();
      x = cross(q, hull.back());
    }
    hull.push_back(q);
    bound.push_back(x);
  }
  size_t k = 0;
  for (const Target& t : targets) {
    while (k + 1 < hull.size() && bound[k + 1] <= static_cast<double>(t.pos)) ++k;
    const Site& site = sites[static_cast<size_t>(hull[k])];
    const std::int32_t step = site.pos - t.pos;
    const std::int64_t d2 = static_cast<std::int64_t>(site.f) + static_cast<std::int64_t>(step) * step;
    if (d2 > cap2) {
      t.voxel->resetParent();
      continue;
    }
    std::int16_t off[3] = {site.off[0], site.off[1], site.off[2]};
    off[axis] = static_cast<std::int16_t>(step);
    t.voxel->setParent(off[0], off[1], off[2]);
    ++s.parents;
  }
}

// The first pass (along x, stride 1): no voxel has a value yet, so a target's nearest site is the
// nearest feature of its row: one sweep forward and one back, without site lists (the general rows'
// bookkeeping was a quarter of the transform). `gap_side`: the side whose features fill the gaps.
void nearestFeatureAlongRow(const std::vector<LineBlock>& line, std::int32_t base, int n, int gap_side, const std::int32_t cap2[2]) {
  constexpr std::int64_t kFar = std::int64_t{1} << 30;  // no feature yet: beyond any range (its square fits)
  const std::int64_t first = line.front().coord;
  std::int64_t last[2] = {-kFar, -kFar};  // per side, the position of its last feature
  for (size_t b = 0; b < line.size(); ++b) {
    const std::int64_t start = (line[b].coord - first) * n;
    if (b == 0 || line[b].coord > line[b - 1].coord + 1) last[gap_side] = start - 1;
    EsdfVoxel* row = line[b].voxels + base;
    for (int i = 0; i < n; ++i) {
      EsdfVoxel& e = row[i];
      const int side = e.obstacle() ? 1 : 0;  // a target of `side`, a feature of the other
      const std::int64_t pos = start + i;
      last[side ^ 1] = pos;
      const std::int64_t step = last[side] - pos;
      if (step * step <= cap2[side]) e.setParent(static_cast<int>(step), 0, 0);
    }
  }
  std::int64_t next[2] = {kFar, kFar};
  for (size_t b = line.size(); b-- > 0;) {
    const std::int64_t start = (line[b].coord - first) * n;
    if (b + 1 == line.size() || line[b + 1].coord > line[b].coord + 1) next[gap_side] = start + n;
    EsdfVoxel* row = line[b].voxels + base;
    for (int i = n; i-- > 0;) {
      EsdfVoxel& e = row[i];
      const int side = e.obstacle() ? 1 : 0;
      const std::int64_t pos = start + i;
      next[side ^ 1] = pos;
      const std::int64_t step = next[side] - pos;
      if (step * step <= cap2[side] && (!e.hasParent() || step < -e.parent[0])) e.setParent(static_cast<int>(step), 0, 0);
    }
  }
}

}  // namespace

void EsdfMap::separableBatch(const std::vector<std::uint32_t>& slots, EsdfUpdateStats& stats) {
  const int n = layer_.blockSize();
  const bool virtual_obstacle = virtualClass();
  // Side 0: free voxels, features = obstacles; side 1: obstacle voxels, features = free. A voxel
  // within the 26-neighbourhood of the other class always keeps it (as the waves do), whatever the cap.
  const std::int32_t cap2[2] = {std::max(max_dist2_, 3), std::max(max_neg_dist2_, 3)};
  // The side whose features are not of the unallocated class needs the halo.
  const int halo_side = virtual_obstacle ? 1 : 0;
  const auto reach = static_cast<std::int64_t>(std::floor(std::sqrt(static_cast<double>(cap2[halo_side]))));
  const std::int64_t r = std::max<std::int64_t>(1, (reach + n - 1) / n);  // in blocks

  std::unordered_map<Index3, EsdfVoxel*, map::Index3Hash> present;
  present.reserve(slots.size() * 2);
  for (const std::uint32_t slot : slots) present.emplace(slots_[slot].index, slots_[slot].voxels);
  // Halo: blocks within r along y and z of an allocated block, with an allocated block within r along x.
  std::vector<Index3> halo;
  {
    std::unordered_set<Index3, map::Index3Hash> seen;
    for (const std::uint32_t slot : slots) {
      const Index3& s = slots_[slot].index;
      for (std::int64_t dz = -r; dz <= r; ++dz)
        for (std::int64_t dy = -r; dy <= r; ++dy) {
          const Index3 h(s.x(), s.y() + dy, s.z() + dz);
          if (present.count(h) || !seen.insert(h).second) continue;
          // Along z of an allocated block (dy = 0) the pass along y gives h values the pass along z
          // reads, even where h's rows have no feature; elsewhere h matters only with an allocated
          // block within r along x (its rows' features).
          bool near = dy == 0;
          for (std::int64_t ex = -r; ex <= r && !near; ++ex) near = ex != 0 && present.count(Index3(h.x() + ex, h.y(), h.z())) > 0;
          if (near) halo.push_back(h);
        }
    }
  }
  const size_t block_voxels = static_cast<size_t>(n) * static_cast<size_t>(n) * static_cast<size_t>(n);
  std::vector<EsdfVoxel> halo_voxels(halo.size() * block_voxels);
  for (EsdfVoxel& e : halo_voxels) e.setObstacle(virtual_obstacle);  // no parent (EsdfVoxel's default)
  std::unordered_set<Index3, map::Index3Hash> allocated;
  allocated.reserve(present.size());
  for (const auto& [bi, voxels] : present) allocated.insert(bi);
  for (size_t i = 0; i < halo.size(); ++i) present.emplace(halo[i], halo_voxels.data() + i * block_voxels);

  tbb::enumerable_thread_specific<RowScratch> scratch;
  for (int axis = 0; axis < 3; ++axis) {
    // The line's key axes, a1 of the smaller stride (rows along a1 innermost: neighbouring cache lines).
    const int a1 = axis == 0 ? 1 : 0, a2 = axis == 2 ? 1 : 2;
    // The lines: blocks sorted by the two other coordinates, then along the axis.
    std::vector<std::tuple<std::int64_t, std::int64_t, std::int64_t, EsdfVoxel*, bool>> order;
    order.reserve(present.size());
    for (const auto& [bi, voxels] : present) {
      const bool output = axis < 2 || allocated.count(bi) > 0;
      order.emplace_back(bi[a2], bi[a1], bi[axis], voxels, output);
    }
    std::sort(order.begin(), order.end(), [](const auto& x, const auto& y) {
      return std::tie(std::get<0>(x), std::get<1>(x), std::get<2>(x)) < std::tie(std::get<0>(y), std::get<1>(y), std::get<2>(y));
    });
    std::vector<std::pair<size_t, size_t>> lines;
    for (size_t i = 0; i < order.size();) {
      size_t j = i + 1;
      while (j < order.size() && std::get<0>(order[j]) == std::get<0>(order[i]) && std::get<1>(order[j]) == std::get<1>(order[i])) ++j;
      bool any_output = false;
      for (size_t k = i; k < j; ++k) any_output |= std::get<4>(order[k]);
      if (any_output) lines.emplace_back(i, j);
      i = j;
    }
    // Local index = x + n (y + n z): the stride along the axis and of the two row coordinates.
    const std::int32_t stride[3] = {1, n, n * n};
    const std::int32_t sa = stride[axis], s1 = stride[a1], s2 = stride[a2];
    for (RowScratch& rs : scratch) rs.parents = 0;  // counted in the last pass (its targets are the allocated voxels)
    // Each pass reads what the pass before wrote on other threads (parallel/parallel_for.h: how TSan sees it).
    parallel::parallelFor(tbb::blocked_range<size_t>(0, lines.size()), [&](const tbb::blocked_range<size_t>& range) {
      RowScratch& rs = scratch.local();
      std::vector<LineBlock> line;
      for (size_t li = range.begin(); li != range.end(); ++li) {
        line.clear();
        for (size_t k = lines[li].first; k < lines[li].second; ++k)
          line.push_back({std::get<2>(order[k]), std::get<3>(order[k]), std::get<4>(order[k])});
        const std::int64_t first = line.front().coord;
        // Rows: the second key axis outermost, the first innermost (the z and y passes then walk
        // neighbouring cache lines row after row).
        for (int v = 0; v < n; ++v) {
          // Across the axis the rows of the next v lie a stride of a plane or a row apart, which the
          // hardware does not prefetch: their cache lines are requested while this v's rows run.
          if (axis > 0 && v + 1 < n)
            for (const LineBlock& b : line)
              for (int i = 0; i < n; ++i)
                for (int x = 0; x < n; x += 8) __builtin_prefetch(b.voxels + (v + 1) * s2 + i * sa + x);
          for (int u = 0; u < n; ++u) {
            const std::int32_t base = u * s1 + v * s2;
            if (axis == 0) {
              nearestFeatureAlongRow(line, base, n, halo_side ^ 1, cap2);
              continue;
            }
            for (int side = 0; side < 2; ++side) {
              rs.sites[side].clear();
              rs.targets[side].clear();
            }
            // A feature site. Of a run of features only its two ends can be nearest to a voxel outside
            // it (targets are never inside), so a run's last site moves along instead of a new one.
            bool run_end[2] = {false, false};  // the side's last site is the moved end of a run of ≥ 2
            const auto feature = [&](int side, std::int32_t pos) {
              std::vector<Site>& list = rs.sites[side];
              if (!list.empty() && list.back().pos == pos) return;  // a gap's two ends at one voxel (blocks of 1)
              if (!list.empty() && list.back().f == 0 && list.back().pos == pos - 1) {
                if (run_end[side]) {
                  list.back().pos = pos;
                  return;
                }
                run_end[side] = true;
              } else {
                run_end[side] = false;
              }
              list.push_back({pos, 0, {0, 0, 0}});
            };
            const int gap_side = halo_side ^ 1;  // features in unallocated space
            const auto gapFeature = [&](std::int32_t pos) { feature(gap_side, pos); };
            for (size_t b = 0; b < line.size(); ++b) {
              const auto start = static_cast<std::int32_t>((line[b].coord - first) * n);
              if (b == 0 || line[b].coord > line[b - 1].coord + 1) {
                if (b > 0) gapFeature(static_cast<std::int32_t>((line[b - 1].coord - first + 1) * n));
                gapFeature(start - 1);
              }
              EsdfVoxel* row = line[b].voxels + base;
              for (int i = 0; i < n; ++i) {
                EsdfVoxel& e = row[i * sa];
                const std::int32_t pos = start + i;
                const int target_side = e.obstacle() ? 1 : 0;
                feature(target_side ^ 1, pos);
                const std::int32_t d2 = e.dist2();
                if (d2 <= cap2[target_side]) rs.sites[target_side].push_back({pos, d2, {e.parent[0], e.parent[1], e.parent[2]}});
                if (line[b].output) rs.targets[target_side].push_back({pos, &e});
              }
            }
            gapFeature(static_cast<std::int32_t>((line.back().coord - first + 1) * n));
            for (int side = 0; side < 2; ++side) envelope(rs.sites[side], rs.targets[side], axis, cap2[side], rs);
          }
        }
      }
    });
  }
  // The waves' bookkeeping after a batch: no marks (resetClasses set them to 0; beginWave's argument
  // needs only that a voxel with a parent holds 0 or an expanded epoch), no queues.
  for (const RowScratch& rs : scratch) stats.lowered_voxels += rs.parents;
}

}  // namespace sonarmap::esdf
