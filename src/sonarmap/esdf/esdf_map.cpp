#include "sonarmap/esdf/esdf_map.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <string>
#include <tuple>

#include <tbb/blocked_range.h>
#include <tbb/enumerable_thread_specific.h>

#include "sonarmap/parallel/parallel_for.h"

namespace sonarmap::esdf {

void EsdfConfig::validate() const {
  auto bad = [](const std::string& field, const std::string& why) { throw std::invalid_argument("esdf." + field + ": " + why); };
  if (!(max_distance > 0.0) || !std::isfinite(max_distance)) bad("max_distance_m", "must be positive and finite");
  if (!(max_negative_distance > 0.0) || !std::isfinite(max_negative_distance))
    bad("max_negative_distance_m", "must be positive and finite");
  if (!(track_radius >= 0.0) || !std::isfinite(track_radius)) bad("track_radius_m", "must be finite and >= 0");
  if (!(local_radius >= 0.0) || !std::isfinite(local_radius)) bad("local_radius_m", "must be finite and >= 0 (0 = everywhere)");
}

namespace {

constexpr int kSelf = 13;  // Slot::neighbours index of the block itself

int neighbourIndex(int bx, int by, int bz) { return (bx + 1) + 3 * (by + 1) + 9 * (bz + 1); }

bool lexLess(const Index3& a, const Index3& b) { return std::tie(a.z(), a.y(), a.x()) < std::tie(b.z(), b.y(), b.x()); }

// The classes (bit j = 1: obstacle) of the `len` ≤ 64 occupancy voxels at `o`, by the rule of
// EsdfMap::classOf without the track: one byte (0 or 1) per voxel first (a loop the compiler
// vectorises; classify()'s branches mispredicted on the mixed classes of a touched block), then 8
// bytes into 8 bits at a time: the multiplication moves byte i's low bit to bit 56 + i (bytes read
// little-endian). Bits from `len` on are 0.
std::uint64_t occupancyClassBits(const map::OccupancyVoxel* o, std::uint32_t len, float tau, bool unknown_is_obstacle) {
  static_assert(std::endian::native == std::endian::little);
  alignas(8) std::uint8_t cls[64] = {};
  for (std::uint32_t j = 0; j < len; ++j) {
    const bool observed = o[j].observations != 0;
    const bool occupied = observed & (o[j].log_odds >= tau), free = observed & (o[j].log_odds <= -tau);
    cls[j] = static_cast<std::uint8_t>(unknown_is_obstacle ? !free : occupied);
  }
  std::uint64_t bits = 0;
  for (std::uint32_t k = 0; k < 8; ++k) {
    std::uint64_t eight;
    std::memcpy(&eight, cls + 8 * k, 8);
    bits |= ((eight * 0x0102040810204080ull) >> 56) << (8 * k);
  }
  return bits;
}

std::uint64_t lowBits(std::uint32_t len) { return len >= 64 ? ~std::uint64_t{0} : (std::uint64_t{1} << len) - 1; }

// Every one of a block's `count` voxels gets its class (the occupancy's, 64 at a time, or the
// unallocated class without an occupancy block; free on the track) in its flags and in the block's
// obstacle bits, and is reset (no parent, the wave's cleared mark); returns the number of obstacle
// voxels. The same classes as EsdfMap::classOf. Writes only this block.
size_t resetClasses(EsdfVoxel* voxels, std::uint32_t count, const std::uint64_t* track_bits, std::uint64_t* obstacle_bits,
                    const map::OccupancyVoxel* occupancy, float tau, bool unknown_is_obstacle, Epoch cleared) {
  size_t obstacles = 0;
  for (std::uint32_t base = 0; base < count; base += 64) {
    const std::uint32_t len = std::min<std::uint32_t>(64, count - base);
    std::uint64_t bits = occupancy ? occupancyClassBits(occupancy + base, len, tau, unknown_is_obstacle)
                                   : (unknown_is_obstacle ? lowBits(len) : 0);
    bits &= ~track_bits[base >> 6];
    obstacle_bits[base >> 6] = bits;
    obstacles += static_cast<size_t>(std::popcount(bits));
    for (std::uint32_t j = 0; j < len; ++j) {
      EsdfVoxel& e = voxels[base + j];
      e.setObstacle(((bits >> j) & 1u) != 0);
      e.resetParent();
      e.mark = cleared;
    }
  }
  return obstacles;
}

}  // namespace

EsdfMap::EsdfMap(const map::OccupancyMap& occupancy, const EsdfConfig& config)
    : occupancy_(&occupancy),
      config_((config.validate(), config)),
      layer_(occupancy.layer().voxelSize(), occupancy.layer().blockSize()),
      by_block_(!config_.reference_order) {
  const double cells = config_.max_distance / layer_.voxelSize();
  if (cells > 32000.0) throw std::invalid_argument("esdf.max_distance_m: more than 32000 voxels (parent offsets are 16-bit)");
  max_dist2_ = static_cast<std::int32_t>(std::floor(cells * cells));
  max_negative_ = std::min(config_.max_negative_distance, config_.max_distance);
  const double neg_cells = max_negative_ / layer_.voxelSize();
  max_neg_dist2_ = static_cast<std::int32_t>(std::floor(neg_cells * neg_cells));
  while ((1 << shift_) < layer_.blockSize()) ++shift_;
  const int n = layer_.blockSize();
  // Pending cells a quarter of the reach wide: a frame then visits at most ~10³ cells, and the
  // pending blocks it checks lie within a box ~2.5 reaches wide.
  pending_.setCellSize(static_cast<std::int64_t>(std::ceil(0.25 * localReach() / layer_.blockSizeMetres())));
  scratch_.assign(static_cast<size_t>(n) * static_cast<size_t>(n) * static_cast<size_t>(n), 0u);
  size_t k = 0;
  for (int dz = -1; dz <= 1; ++dz)
    for (int dy = -1; dy <= 1; ++dy)
      for (int dx = -1; dx <= 1; ++dx)
        if (dx || dy || dz) steps_[k++] = {dx, dy, dz, dx * dx + dy * dy + dz * dz, dx + n * (dy + n * dz)};
  // Face cases: coordinate class 0 (= 0), 1 (inside), 2 (= n − 1); a representative coordinate each.
  const std::array<int, 3> rep = {0, std::min(1, n - 1), n - 1};
  for (int cz = 0; cz < 3; ++cz)
    for (int cy = 0; cy < 3; ++cy)
      for (int cx = 0; cx < 3; ++cx) {
        FaceSteps& f = face_steps_[static_cast<size_t>(cx + 3 * cy + 9 * cz)];
        for (size_t i = 0; i < steps_.size(); ++i) {
          const Step& o = steps_[i];
          auto side = [n](int c) { return c < 0 ? -1 : (c >= n ? 1 : 0); };
          const int bx = side(rep[static_cast<size_t>(cx)] + o.dx), by = side(rep[static_cast<size_t>(cy)] + o.dy),
                    bz = side(rep[static_cast<size_t>(cz)] + o.dz);
          f.block[i] = static_cast<std::uint8_t>(neighbourIndex(bx, by, bz));
          f.delta[i] = o.linear - n * (bx + n * (by + n * bz));
        }
      }
  // One bucket per squared distance, up to max (same class) or 3 (a neighbour of the other class);
  // for very long ranges in voxels, buckets of 2^bucket_shift_ squared distances (at most 65536).
  const std::int32_t top = std::max(max_dist2_, 3);
  while ((top >> bucket_shift_) >= 65536) ++bucket_shift_;
  buckets_.resize(static_cast<size_t>(top >> bucket_shift_) + 1);
}

void EsdfMap::rebind(const map::OccupancyMap& occupancy) {
  if (occupancy.layer().voxelSize() != layer_.voxelSize() || occupancy.layer().blockSize() != layer_.blockSize())
    throw std::invalid_argument("esdf: rebind to a map of another voxel or block size");
  occupancy_ = &occupancy;
}

std::uint32_t EsdfMap::findSlot(const Index3& block) const {
  const auto it = slot_of_.find(block);
  return it == slot_of_.end() ? kNoSlot : it->second;
}

std::uint32_t EsdfMap::allocate(const Index3& bi) {
  const auto id = static_cast<std::uint32_t>(slots_.size());
  const auto [it, inserted] = slot_of_.try_emplace(bi, id);
  if (!inserted) return it->second;
  Block& block = layer_.allocateBlock(bi);
  for (EsdfVoxel& e : block.voxels()) e.setObstacle(virtualClass());
  Slot s{&block, block.data(), bi, {}};
  const size_t words = (block.voxels().size() + 63) / 64;
  s.obstacle_bits.assign(words, virtualClass() ? ~std::uint64_t{0} : 0);
  s.track_bits.assign(words, 0);
  s.neighbours.fill(kNoSlot);
  s.neighbours[kSelf] = id;
  for (int bz = -1; bz <= 1; ++bz)
    for (int by = -1; by <= 1; ++by)
      for (int bx = -1; bx <= 1; ++bx) {
        const int k = neighbourIndex(bx, by, bz);
        if (k == kSelf) continue;
        const std::uint32_t other = findSlot(Index3(bi.x() + bx, bi.y() + by, bi.z() + bz));
        if (other == kNoSlot) continue;
        s.neighbours[static_cast<size_t>(k)] = other;
        slots_[other].neighbours[static_cast<size_t>(26 - k)] = id;  // the mirrored offset
      }
  slots_.push_back(std::move(s));
  return id;
}

bool EsdfMap::onBlockFace(std::uint32_t local) const {
  const int n = layer_.blockSize(), mask = n - 1;
  const auto l = static_cast<int>(local);
  const int lx = l & mask, ly = (l >> shift_) & mask, lz = l >> (2 * shift_);
  return lx == 0 || ly == 0 || lz == 0 || lx == n - 1 || ly == n - 1 || lz == n - 1;
}

// fn(voxel or nullptr when unallocated, its slot (kNoSlot), its local index, step) for the 26
// neighbours of (slot, local). Interior voxels use linear offsets; the others step into the
// neighbouring block through its slot, with the precomputed wrap of their face case. The tables
// and block pointers are read into locals first (the loop is the waves' innermost).
template <class Fn>
void EsdfMap::forEachNeighbour(std::uint32_t slot, std::uint32_t local, Fn&& fn) {
  const int n = layer_.blockSize(), mask = n - 1, shift = shift_;
  const auto l = static_cast<int>(local);
  const int lx = l & mask, ly = (l >> shift) & mask, lz = l >> (2 * shift);
  const Step* const steps = steps_.data();
  if (lx > 0 && ly > 0 && lz > 0 && lx < n - 1 && ly < n - 1 && lz < n - 1) {
    EsdfVoxel* const base = slots_[slot].voxels;
    for (size_t i = 0; i < 26; ++i) {
      const auto nl = static_cast<std::uint32_t>(l + steps[i].linear);
      fn(base + nl, slot, nl, steps[i]);
    }
    return;
  }
  auto cls = [n](int c) { return c == 0 ? 0 : (c == n - 1 ? 2 : 1); };
  const FaceSteps& f = face_steps_[static_cast<size_t>(cls(lx) + 3 * cls(ly) + 9 * cls(lz))];
  // The 27 blocks around, once (a neighbour's block pointer would otherwise be two dependent loads).
  const Slot& s = slots_[slot];
  std::array<std::uint32_t, 27> ns_of;
  std::array<EsdfVoxel*, 27> base_of;
  for (size_t k = 0; k < 27; ++k) {
    ns_of[k] = s.neighbours[k];
    base_of[k] = ns_of[k] == kNoSlot ? nullptr : slots_[ns_of[k]].voxels;
  }
  for (size_t i = 0; i < 26; ++i) {
    const std::uint8_t k = f.block[i];
    const auto nl = static_cast<std::uint32_t>(l + f.delta[i]);
    if (base_of[k] == nullptr)
      fn(nullptr, kNoSlot, 0u, steps[i]);
    else
      fn(base_of[k] + nl, ns_of[k], nl, steps[i]);
  }
}

bool EsdfMap::classAtOffset(std::uint32_t slot, std::uint32_t local, const std::int16_t offset[3]) const {
  const int mask = layer_.blockSize() - 1;
  const auto l = static_cast<int>(local);
  const int x = (l & mask) + offset[0], y = ((l >> shift_) & mask) + offset[1], z = (l >> (2 * shift_)) + offset[2];
  const int bx = x >> shift_, by = y >> shift_, bz = z >> shift_;  // floor division (arithmetic shift)
  const Slot& s = slots_[slot];
  std::uint32_t ns;
  if (bx >= -1 && bx <= 1 && by >= -1 && by <= 1 && bz >= -1 && bz <= 1)
    ns = s.neighbours[static_cast<size_t>(neighbourIndex(bx, by, bz))];
  else
    ns = findSlot(Index3(s.index.x() + bx, s.index.y() + by, s.index.z() + bz));
  if (ns == kNoSlot) return virtualClass();
  return slots_[ns].block->voxels()[static_cast<size_t>((x & mask) | ((y & mask) << shift_) | ((z & mask) << (2 * shift_)))].obstacle();
}


bool EsdfMap::isObstacle(const Index3& voxel) const {
  return classOf(occupancy_->layer().findVoxel(voxel), layer_.findVoxel(voxel));
}

void EsdfMap::addTrackSegment(const Vec3& a, const Vec3& b) {
  const double r = config_.track_radius;
  if (r <= 0.0) return;
  const Vec3 lo = a.cwiseMin(b).array() - r, hi = a.cwiseMax(b).array() + r;
  const Index3 vlo = layer_.pointToVoxel(lo), vhi = layer_.pointToVoxel(hi);
  const Vec3 ab = b - a;
  const double len2 = ab.squaredNorm();
  for (std::int64_t z = vlo.z(); z <= vhi.z(); ++z)
    for (std::int64_t y = vlo.y(); y <= vhi.y(); ++y)
      for (std::int64_t x = vlo.x(); x <= vhi.x(); ++x) {
        const Index3 v(x, y, z);
        const Vec3 c = layer_.voxelCentre(v);
        const double t = len2 > 0.0 ? std::clamp((c - a).dot(ab) / len2, 0.0, 1.0) : 0.0;
        if ((c - (a + t * ab)).squaredNorm() > r * r) continue;
        const Index3 bi = layer_.voxelToBlock(v);
        if (!slot_of_.count(bi)) fresh_.insert(bi);
        Slot& s = slots_[allocate(bi)];
        const Index3 l = layer_.voxelToLocal(v);
        const auto local = static_cast<std::uint32_t>(l.x() | (l.y() << shift_) | (l.z() << (2 * shift_)));
        EsdfVoxel& e = s.voxels[local];
        if (!e.onTrack()) {
          e.flags |= EsdfVoxel::kOnTrack;
          s.track_bits[local >> 6] |= std::uint64_t{1} << (local & 63u);
          pending_.insert(bi);
        }
      }
}

void EsdfMap::beginWave() {
  // Three marks per wave, epochs 1 … 255 (85 waves), then again from 1 — with no reset of the marks
  // left in the voxels (until round 5 every mark of the map was cleared here: work proportional to
  // the map). None is needed, because at the end of every wave
  //   * a voxel with a parent holds 0 or an expanded epoch (≡ 0 mod 3): every seeded voxel and every
  //     one queued by queueShell is pushed and expanded before the wave ends, the raise's validated
  //     voxels get 0 at its end (propagate), an improved one has its mark set to 0 and is pushed again;
  //   * a voxel without a parent may hold an old cleared epoch (≡ 1), but every test of the cleared and
  //     queued marks (raiseAndSeed, queueShell) skips a voxel without a parent anyway;
  //   * the expanded test (the lower wave) reads only voxels pushed in this wave, whose mark the push
  //     path has set (0, cleared or queued).
  // So an old mark never equals a current cleared or queued epoch where it matters, and never the
  // current expanded one either (test RandomMaps.WaveMarksNeedNoResetWhenTheEpochsWrap).
  static_assert(255 % 3 == 0, "the three epochs keep their residues mod 3 across the wrap");
  if (epoch_ > 252) epoch_ = 0;
  cleared_mark_ = Epoch{++epoch_};
  queued_mark_ = Epoch{++epoch_};
  expanded_mark_ = Epoch{++epoch_};
  current_bucket_ = 0;
}

void EsdfMap::queueShell(std::uint32_t slot, std::vector<Item>& cleared) {
  const int n = layer_.blockSize();
  const Slot& s = slots_[slot];
  for (int bz = -1; bz <= 1; ++bz)
    for (int by = -1; by <= 1; ++by)
      for (int bx = -1; bx <= 1; ++bx) {
        const int k = neighbourIndex(bx, by, bz);
        const std::uint32_t ns = s.neighbours[static_cast<size_t>(k)];
        if (k == kSelf || ns == kNoSlot) continue;
        // In the neighbour block, the layer that touches this one: coordinate n − 1 towards −1, 0
        // towards +1, every coordinate along a shared face or edge.
        auto range = [n](int b) { return b < 0 ? std::pair{n - 1, n} : (b > 0 ? std::pair{0, 1} : std::pair{0, n}); };
        const auto [x0, x1] = range(bx);
        const auto [y0, y1] = range(by);
        const auto [z0, z1] = range(bz);
        std::vector<EsdfVoxel>& voxels = slots_[ns].block->voxels();
        for (int z = z0; z < z1; ++z)
          for (int y = y0; y < y1; ++y)
            for (int x = x0; x < x1; ++x) {
              const auto l = static_cast<std::uint32_t>(x | (y << shift_) | (z << (2 * shift_)));
              EsdfVoxel& u = voxels[l];
              if (u.mark == cleared_mark_ || u.mark == queued_mark_ || !u.hasParent()) continue;
              if (classAtOffset(ns, l, u.parent) == u.obstacle()) {
                clear(u);
                cleared.push_back({ns, l, EsdfVoxel::kNone});
              } else {
                u.mark = queued_mark_;
                push(ns, l, u.dist2(), active_);
              }
            }
      }
}

void EsdfMap::push(std::uint32_t slot, std::uint32_t local, std::int32_t d2, std::vector<std::uint32_t>& activated) {
  if (by_block_) {
    Slot& s = slots_[slot];
    s.queue.push_back(local);
    if (!s.active) {
      s.active = true;
      activated.push_back(slot);
    }
    return;
  }
  // A value nearer than the bucket being expanded (possible: parents are not passed on in exact
  // distance order) is expanded with the current bucket.
  const auto b = nearest_first_
                     ? static_cast<size_t>(std::clamp(d2 >> bucket_shift_, current_bucket_, static_cast<std::int32_t>(buckets_.size()) - 1))
                     : static_cast<size_t>(current_bucket_);
  buckets_[b].push_back({slot, local, d2});
}

// One pass over the neighbours of every voxel in `cleared` (which grows while the raise spreads):
//   * raise (when `raise`): a neighbour whose parent now has its own class is cleared and spreads the
//     raise; a valid one (its parent still of the other class) borders the cleared region: it is
//     checked once per wave (marked queued) and
//   * pull: the cleared voxel takes the best of its valid same-class neighbours' parents (what their
//     expansion would offer it; until round 5 each valid neighbour was queued and expanded over all
//     26 of its neighbours, of which only the cleared ones can improve: the others are at the last
//     wave's fixed point with it, its value unchanged since), and
//   * seed: a cleared voxel next to the other class takes the nearest such neighbour as parent.
// A cleared voxel with a value is queued for the lower wave, which offers it to its neighbours: so of
// two adjacent cleared voxels of different classes one seed suffices (the inside of a new block is
// seeded that way), and cleared voxels pass the pulled values on among themselves.
void EsdfMap::raiseAndSeed(std::vector<Item>& cleared, bool raise, std::vector<std::uint32_t>& activated) {
  const bool virtual_cls = virtualClass();
  std::vector<Item>& validated = validated_;
  for (size_t head = 0; head < cleared.size(); ++head) {
    const Item item = cleared[head];
    EsdfVoxel& self = voxel(item.slot, item.local);
    const bool cls = self.obstacle();
    const std::int32_t limit = cls ? max_neg_dist2_ : max_dist2_;
    std::int32_t best = self.dist2();
    int bx = 0, by = 0, bz = 0;
    forEachNeighbour(item.slot, item.local, [&](EsdfVoxel* up, std::uint32_t ns, std::uint32_t nl, const Step& o) {
      if (!up) {
        if (virtual_cls != cls && o.d2 < best) {
          best = o.d2;
          bx = o.dx, by = o.dy, bz = o.dz;
        }
        return;
      }
      EsdfVoxel& u = *up;
      if (u.obstacle() != cls) {
        if (o.d2 < best) {
          best = o.d2;
          bx = o.dx, by = o.dy, bz = o.dz;
        }
      }
      if (!raise || u.mark == cleared_mark_ || !u.hasParent()) return;
      if (u.mark != queued_mark_) {
        if (classAtOffset(ns, nl, u.parent) == u.obstacle()) {
          clear(u);
          cleared.push_back({ns, nl, EsdfVoxel::kNone});
          return;
        }
        u.mark = queued_mark_;
        validated.push_back({ns, nl, 0});
      }
      if (u.obstacle() != cls) return;
      // u's parent seen from this voxel: step to u plus u's parent offset.
      const int px = o.dx + u.parent[0], py = o.dy + u.parent[1], pz = o.dz + u.parent[2];
      const std::int32_t d2 = px * px + py * py + pz * pz;
      if (d2 <= limit && d2 < best) {
        best = d2;
        bx = px, by = py, bz = pz;
      }
    });
    if (best == EsdfVoxel::kNone) continue;
    self.setParent(bx, by, bz);
    push(item.slot, item.local, best, activated);
  }
}

// A voxel offers its parent to same-class neighbours and itself to other-class ones; an improved
// neighbour is queued again (and its expanded mark reset).
void EsdfMap::expand(std::uint32_t slot, std::uint32_t local, std::uint64_t& lowered, std::vector<std::uint32_t>& activated) {
  EsdfVoxel& self = voxel(slot, local);
  self.mark = expanded_mark_;
  const bool cls = self.obstacle();
  const std::int32_t limit = cls ? max_neg_dist2_ : max_dist2_;
  const std::int16_t px0 = self.parent[0], py0 = self.parent[1], pz0 = self.parent[2];
  forEachNeighbour(slot, local, [&](EsdfVoxel* wp, std::uint32_t ns, std::uint32_t nl, const Step& o) {
    if (!wp) return;
    EsdfVoxel& w = *wp;
    if (w.obstacle() == cls) {
      // The same parent, seen from the neighbour: parent − neighbour = parent offset − step.
      const int px = px0 - o.dx, py = py0 - o.dy, pz = pz0 - o.dz;
      const std::int32_t d2 = px * px + py * py + pz * pz;
      if (d2 > limit || d2 >= w.dist2()) return;
      w.setParent(px, py, pz);
    } else {
      if (o.d2 >= w.dist2()) return;
      w.setParent(-o.dx, -o.dy, -o.dz);
    }
    ++lowered;
    w.mark = Epoch::kNone;
    push(ns, nl, w.dist2(), activated);
  });
}

// Nearest first (buckets by squared distance). Entries whose voxel changed since, or was expanded
// with this value, are skipped.
void EsdfMap::lower(EsdfUpdateStats& stats) {
  if (by_block_) return lowerByBlock(stats);
  for (; static_cast<size_t>(current_bucket_) < buckets_.size(); ++current_bucket_) {
    std::vector<Item>& bucket = buckets_[static_cast<size_t>(current_bucket_)];
    for (size_t i = 0; i < bucket.size(); ++i) {
      const Item item = bucket[i];  // a copy: pushes into this bucket may reallocate it
      const EsdfVoxel& self = voxel(item.slot, item.local);
      if (self.dist2() != item.d2 || self.mark == expanded_mark_) continue;
      expand(item.slot, item.local, stats.lowered_voxels, active_);
    }
    bucket.clear();
  }
}

// Block by block: each block's queue is expanded until it is empty (its voxels stay in the cache),
// pushes into other blocks wait for their turn; rounds over the blocks with work until none has.
// A voxel is expanded after its last improvement (the mark), so the result is a fixed point of the
// same propagation as nearest first.
void EsdfMap::lowerByBlock(EsdfUpdateStats& stats) {
  std::vector<std::uint32_t> round;
  while (!active_.empty()) {
    round.swap(active_);
    active_.clear();
    std::sort(round.begin(), round.end());
    for (const std::uint32_t slot : round) expandBlock(slot, stats.lowered_voxels, active_);
  }
}

void EsdfMap::expandBlock(std::uint32_t slot, std::uint64_t& lowered, std::vector<std::uint32_t>& activated) {
  slots_[slot].active = false;
  for (size_t i = 0; i < slots_[slot].queue.size(); ++i) {
    const std::uint32_t local = slots_[slot].queue[i];  // pushes may reallocate the queue
    if (voxel(slot, local).mark == expanded_mark_) continue;
    expand(slot, local, lowered, activated);
  }
  std::vector<std::uint32_t>().swap(slots_[slot].queue);
}

void EsdfMap::propagate(std::vector<Item>& cleared, bool raise, EsdfUpdateStats& stats) {
  raiseAndSeed(cleared, raise, active_);
  if (raise) stats.raised_voxels += cleared.size();
  lower(stats);
  // The validated voxels are not expanded (the cleared ones pulled from them): their queued mark must
  // not outlive the wave (beginWave()'s argument: a voxel with a parent holds 0 or an expanded epoch).
  for (const Item& v : validated_) {
    EsdfVoxel& e = voxel(v.slot, v.local);
    if (e.mark == queued_mark_) e.mark = Epoch::kNone;
  }
  validated_.clear();
}

EsdfUpdateStats EsdfMap::rebuild() {
  EsdfUpdateStats stats;
  std::vector<Index3> order;
  for (const auto& [bi, block] : occupancy_->layer().blocks()) order.push_back(bi);
  for (const auto& [bi, slot] : slot_of_)
    if (!occupancy_->layer().findBlock(bi)) order.push_back(bi);
  std::sort(order.begin(), order.end(), lexLess);
  beginWave();
  // Allocation touches the hash maps: serial. Then every pass works on its own block (parallel).
  std::vector<std::uint32_t> slots;
  std::vector<const map::OccupancyVoxel*> occupancy_voxels;
  slots.reserve(order.size());
  occupancy_voxels.reserve(order.size());
  size_t total = 0;
  for (const Index3& bi : order) {
    slots.push_back(allocate(bi));
    const auto* occupancy_block = occupancy_->layer().findBlock(bi);  // same block size: same local index
    occupancy_voxels.push_back(occupancy_block ? occupancy_block->voxels().data() : nullptr);
    total += slots_[slots.back()].block->voxels().size();
  }
  stats.blocks_checked = slots.size();
  const float tau = occupancy_->occupiedLogOdds();
  const size_t obstacles = parallel::parallelReduce(
      tbb::blocked_range<size_t>(0, slots.size()), size_t{0},
      [&](const tbb::blocked_range<size_t>& r, size_t count) {
        for (size_t i = r.begin(); i != r.end(); ++i) {
          Slot& s = slots_[slots[i]];
          count += resetClasses(s.voxels, static_cast<std::uint32_t>(s.block->voxels().size()), s.track_bits.data(),
                                s.obstacle_bits.data(), occupancy_voxels[i], tau, virtualClass(),
                                by_block_ ? Epoch::kNone : cleared_mark_);
        }
        return count;
      },
      [](size_t a, size_t b) { return a + b; });
  // Seeds: of two adjacent voxels of different classes, one seeded voxel suffices (the lower wave
  // offers it to the other), so only the voxels of the rarer class are scanned — plus, when that is
  // the unallocated space's class, the other class's voxels on faces towards unallocated blocks,
  // whose other-class neighbours there are never expanded.
  const bool seed_class = obstacles * 2 <= total;
  const bool border_too = seed_class == virtualClass();
  const auto seedsOf = [&](std::uint32_t slot, std::vector<Item>& seeds) {
    const Slot& s = slots_[slot];
    const bool open = border_too && std::find(s.neighbours.begin(), s.neighbours.end(), kNoSlot) != s.neighbours.end();
    const std::vector<EsdfVoxel>& voxels = s.block->voxels();
    for (size_t local = 0; local < voxels.size(); ++local) {
      const auto l = static_cast<std::uint32_t>(local);
      if (voxels[local].obstacle() == seed_class || (open && onBlockFace(l))) seeds.push_back({slot, l, EsdfVoxel::kNone});
    }
  };
  stats.changed_voxels = total;
  std::vector<Index3> done;
  pending_.takeAll(done);  // every block was just computed
  fresh_.clear();
  if (!by_block_) {
    // The reference order: one FIFO (one bucket), serial. With every boundary voxel seeded at once,
    // nearest first would sweep the whole map once per squared distance (measured 1.6× the CPU time of
    // FIFO); the FIFO wave stays near its seeds. No raise wave: every voxel was reset.
    std::vector<Item> all;
    for (const std::uint32_t slot : slots) seedsOf(slot, all);
    nearest_first_ = false;
    propagate(all, false, stats);
    nearest_first_ = true;
    return stats;
  }
  // The exact separable EDT over the blocks (separable_edt.cpp), on TBB's threads by lines of blocks.
  separableBatch(slots, stats);
  return stats;
}

EsdfUpdateStats EsdfMap::update(const std::vector<Index3>& touched_blocks, const std::optional<Vec3>& vehicle) {
  for (const Index3& b : touched_blocks) pending_.insert(b);
  if (config_.local_radius > 0.0 && !vehicle)
    throw std::invalid_argument("esdf.local_radius_m: update() needs the vehicle position when the local radius is set");
  return process(config_.local_radius <= 0.0, vehicle);
}

EsdfUpdateStats EsdfMap::flushPending() { return process(true, std::nullopt); }

// An old block with its occupancy: only the voxels whose class changed (about 1 %) go on, found 64 at a
// time against the block's class bits, without a branch on the voxel data (classify()'s branches
// mispredicted on the mixed classes of a touched block) and without loading the ESDF voxels (until
// round 6 their flags were read: half of this pass's bytes). The same classes as classOf().
std::uint32_t EsdfMap::changedClasses(const Slot& slot, const map::OccupancyVoxel* occupancy) {
  const float tau = occupancy_->occupiedLogOdds();
  const bool unknown_is_obstacle = virtualClass();
  const auto count = static_cast<std::uint32_t>(slot.block->voxels().size());
  std::uint32_t candidates = 0;
  for (std::uint32_t base = 0; base < count; base += 64) {
    const std::uint32_t len = std::min<std::uint32_t>(64, count - base);
    const std::uint64_t bits = occupancyClassBits(occupancy + base, len, tau, unknown_is_obstacle);
    const std::uint64_t mask = lowBits(len);
    std::uint64_t diff = ((bits & ~slot.track_bits[base >> 6]) ^ slot.obstacle_bits[base >> 6]) & mask;
    while (diff != 0) {
      scratch_[candidates++] = base + static_cast<std::uint32_t>(__builtin_ctzll(diff));
      diff &= diff - 1;
    }
  }
  return candidates;
}

EsdfUpdateStats EsdfMap::process(bool everywhere, const std::optional<Vec3>& vehicle) {
  EsdfUpdateStats stats;
  std::vector<Index3> work;
  if (everywhere) {
    pending_.takeAll(work);
  } else {
    // Only the pending blocks in the cells around the vehicle are looked at (PendingBlocks).
    const double reach = localReach();
    const Index3 lo = layer_.pointToBlock(*vehicle - Vec3::Constant(reach)), hi = layer_.pointToBlock(*vehicle + Vec3::Constant(reach));
    stats.pending_scanned = pending_.takeWithin(
        lo, hi,
        [&](const Index3& b) {
          const Vec3 centre = (layer_.blockOrigin(b).cast<double>().array() + 0.5 * layer_.blockSize()).matrix() * layer_.voxelSize();
          return (centre - *vehicle).norm() <= reach;
        },
        work);
  }
  stats.blocks_deferred = pending_.size();
  std::sort(work.begin(), work.end(), lexLess);
  beginWave();
  std::vector<Item> changed;
  std::vector<std::uint32_t> fresh_slots;
  for (const Index3& bi : work) {
    const auto* occupancy_block = occupancy_->layer().findBlock(bi);
    std::uint32_t slot = findSlot(bi);
    bool fresh = false;
    if (slot == kNoSlot) {
      if (!occupancy_block) continue;  // nothing here
      slot = allocate(bi);
      fresh = true;
    } else {
      fresh = fresh_.erase(bi) > 0;
    }
    ++stats.blocks_checked;
    std::vector<EsdfVoxel>& voxels = slots_[slot].block->voxels();
    const map::OccupancyVoxel* occupancy_voxels = occupancy_block ? occupancy_block->voxels().data() : nullptr;
    if (fresh) {
      // Every voxel is new: all get their class and are reset, 64 at a time; only those not of the
      // class they had while unallocated start waves. A new block's voxel of the class it had while
      // unallocated changes no parent elsewhere: it only needs its own value, which the lower wave
      // brings from its changed neighbours and from the valid voxels around the block (queueShell).
      Slot& s = slots_[slot];
      const auto count = static_cast<std::uint32_t>(voxels.size());
      resetClasses(s.voxels, count, s.track_bits.data(), s.obstacle_bits.data(), occupancy_voxels, occupancy_->occupiedLogOdds(),
                   virtualClass(), cleared_mark_);
      stats.changed_voxels += count;
      for (std::uint32_t base = 0; base < count; base += 64) {
        const std::uint64_t unallocated_class = virtualClass() ? lowBits(std::min<std::uint32_t>(64, count - base)) : 0;
        for (std::uint64_t other = s.obstacle_bits[base >> 6] ^ unallocated_class; other != 0; other &= other - 1)
          changed.push_back({slot, base + static_cast<std::uint32_t>(__builtin_ctzll(other)), EsdfVoxel::kNone});
      }
      fresh_slots.push_back(slot);
      continue;
    }
    // An old block with its occupancy: only the voxels whose class changed (changedClasses).
    const bool compacted = occupancy_voxels != nullptr;
    const std::uint32_t candidates = compacted ? changedClasses(slots_[slot], occupancy_voxels) : static_cast<std::uint32_t>(voxels.size());
    for (std::uint32_t k = 0; k < candidates; ++k) {
      const std::uint32_t local = compacted ? scratch_[k] : k;
      EsdfVoxel& e = voxels[local];
      const bool cls = classOf(occupancy_voxels ? &occupancy_voxels[local] : nullptr, &e);
      if (cls == e.obstacle()) continue;
      setClass(slot, local, cls);
      clear(e);
      ++stats.changed_voxels;
      changed.push_back({slot, local, EsdfVoxel::kNone});
    }
  }
  // After every class is final: the voxels around the new blocks (the new blocks' own faces did this
  // through 26 neighbours each, ~35 k visits per block, for mostly unknown blocks with nothing to pass).
  for (const std::uint32_t slot : fresh_slots) queueShell(slot, changed);
  propagate(changed, true, stats);
  return stats;
}

std::size_t EsdfMap::memoryBytes() const {
  // One unordered_map node: the key, the value, the next pointer and the cached hash.
  const auto nodes = [](std::size_t count, std::size_t value, std::size_t buckets) {
    return count * (sizeof(Index3) + value + 2 * sizeof(void*)) + buckets * sizeof(void*);
  };
  std::size_t bytes = slots_.capacity() * sizeof(Slot);
  for (const Slot& s : slots_)
    bytes += s.block->voxels().capacity() * sizeof(EsdfVoxel) + sizeof(Block) + s.queue.capacity() * sizeof(std::uint32_t) +
             (s.obstacle_bits.capacity() + s.track_bits.capacity()) * sizeof(std::uint64_t);
  bytes += nodes(layer_.blockCount(), sizeof(void*), layer_.blocks().bucket_count());
  bytes += nodes(slot_of_.size(), sizeof(std::uint32_t), slot_of_.bucket_count());
  bytes += pending_.memoryBytes() + nodes(fresh_.size(), 0, fresh_.bucket_count());
  return bytes;
}

double EsdfMap::distance(const Index3& voxel) const {
  const EsdfVoxel* e = layer_.findVoxel(voxel);
  if (!e) return unallocatedDistance();
  const double limit = e->obstacle() ? max_negative_ : config_.max_distance;
  const double sign = e->obstacle() ? -1.0 : 1.0;
  if (!e->hasParent()) return sign * limit;
  const double v = layer_.voxelSize();
  return sign * std::min(limit, (std::sqrt(static_cast<double>(e->dist2())) - 0.5) * v);
}

std::optional<Index3> EsdfMap::parent(const Index3& voxel) const {
  const EsdfVoxel* e = layer_.findVoxel(voxel);
  if (!e || !e->hasParent()) return std::nullopt;
  return Index3(voxel.x() + e->parent[0], voxel.y() + e->parent[1], voxel.z() + e->parent[2]);
}

double EsdfMap::interpolatedDistance(const Vec3& p) const {
  const double s = layer_.voxelSize();
  const Vec3 g = p / s - Vec3::Constant(0.5);  // voxel-centre grid coordinates
  const Index3 base(static_cast<std::int64_t>(std::floor(g.x())), static_cast<std::int64_t>(std::floor(g.y())),
                    static_cast<std::int64_t>(std::floor(g.z())));
  const Vec3 t = g - base.cast<double>();
  double out = 0.0;
  for (int k = 0; k < 8; ++k) {
    const int dx = k & 1, dy = (k >> 1) & 1, dz = (k >> 2) & 1;
    const double w = (dx ? t.x() : 1.0 - t.x()) * (dy ? t.y() : 1.0 - t.y()) * (dz ? t.z() : 1.0 - t.z());
    if (w != 0.0) out += w * distance(Index3(base.x() + dx, base.y() + dy, base.z() + dz));
  }
  return out;
}

Vec3 EsdfMap::gradient(const Vec3& p) const {
  const double h = layer_.voxelSize();
  Vec3 g;
  for (int a = 0; a < 3; ++a) {
    Vec3 d = Vec3::Zero();
    d[a] = h;
    g[a] = (interpolatedDistance(p + d) - interpolatedDistance(p - d)) / (2.0 * h);
  }
  return g;
}

}  // namespace sonarmap::esdf
