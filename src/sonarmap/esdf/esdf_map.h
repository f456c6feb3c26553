#pragma once
// A signed Euclidean distance field (ESDF) over an occupancy map, on the same block hashing.
//
// Classes. Every voxel is an obstacle or not:
//   * occupied (log-odds ≥ τ_log, OccupancyMap::classify) → obstacle;
//   * unknown (never observed, or between the thresholds, and every voxel outside the allocated
//     blocks) → obstacle when `unknown_is_occupied` (the default: a vehicle never plans through water
//     nobody saw), free otherwise;
//   * free → free;
//   * any voxel within `track_radius` of the vehicle's track (addTrackSegment) → free, whatever the
//     map says: the vehicle was there. This is Voxblox's clear_sphere_radius; it also frees the
//     sonar's blind zone (range_min) around the vehicle.
//
// Distances: with D the distance between the voxel's centre and the nearest voxel centre of the
// other class (its parent), a free voxel holds +(D − ½ voxel) and an obstacle voxel −(D − ½ voxel):
// the distance to the boundary between the two classes, zero half-way between a free and an
// obstacle voxel (Voxblox's convention), so the true distance to a surface that cuts the obstacle
// voxels is within about half a voxel diagonal of the value. Up to `max_distance` on the free side
// and `max_negative_distance` inside obstacles (default 0.5 m: the planner needs only the sign there,
// and computing the unknown inside of every new block 5 m deep was most of each frame's work);
// beyond them +max_distance / −max_negative_distance and no parent. The class (the sign) is exact
// everywhere.
//
// Algorithm: full Euclidean distances by parent propagation (each voxel keeps the offset to its
// nearest voxel of the other class; a neighbour inherits that parent when it is nearer than its
// own), over the 26-neighbourhood, as in FIESTA (Han et al. 2019). Voxblox instead propagates
// distances along the grid (quasi-Euclidean, up to 8 % wrong). Incremental updates (update()) start
// only from voxels whose class changed: a raise wave clears the voxels whose parent changed class,
// the cleared voxels take the best parent their valid neighbours offer (in the same pass), and a
// lower wave re-propagates from them and from the new boundary. The lower wave expands block by
// block (each block's queue until it is empty, while the block is in the cache; rounds until no
// block has work); EsdfConfig::reference_order keeps the plain order (nearest first by squared
// distance incrementally, one FIFO in batch) to test against. Both end at a fixed point.
// The batch mode (rebuild()) is an exact separable EDT with nearest-voxel tracking instead
// (Felzenszwalb & Huttenlocher; separable_edt.cpp): three 1-D passes over lines of blocks, the exact
// field of the classes (the waves are within the tolerance), and a fixed point the incremental
// waves continue from; with reference_order it runs the FIFO wave.
//
// Not thread-safe; queries are const and may run concurrently with each other. rebuild() runs its
// passes on TBB's threads (its result does not depend on their number; tests/esdf_parallel_test.cpp).
#include <array>
#include <cmath>
#include <cstdint>
#include <unordered_map>
#include <limits>
#include <optional>
#include <unordered_set>
#include <vector>

#include "sonarmap/esdf/pending_blocks.h"
#include "sonarmap/map/block_layer.h"
#include "sonarmap/map/occupancy_map.h"

namespace sonarmap::esdf {

using map::Index3;

struct EsdfConfig {
  // m; distances are computed up to this (beyond: ±max_distance). 5 m covers the clearance a
  // vehicle of 0.5 m needs plus room for planning cost terms, and bounds every wave.
  double max_distance = 5.0;
  // m; inside obstacles (occupied and, by default, unknown space) distances are computed only up to
  // this (beyond: −max_negative_distance, the sign is always right; at most max_distance). The
  // planner needs only the sign there (a state is valid at ≥ radius + margin > 0), and the negative
  // side is where most of each frame's work went: the unknown inside of newly allocated blocks, each
  // voxel recomputed to the free space within max_distance (docs/esdf_planning.md, Speed).
  double max_negative_distance = 0.5;
  // Unknown space (never observed, or neither occupied nor free) counts as an obstacle: an
  // underwater vehicle must not plan through water nobody saw (mav_voxblox_planning is optimistic).
  bool unknown_is_occupied = true;
  // m; voxels within this of the vehicle's track are free. 1 m = a 0.5 m vehicle plus a 0.2 m
  // planning margin plus a few voxels, so the vehicle's own track is a valid planning state even where
  // the sonars never looked (above and below a horizontal sonar's fan, its blind zone).
  double track_radius = 1.0;
  // m; > 0: update() only processes changed blocks whose centre lies within this distance of the
  // vehicle (the others wait until the vehicle comes near or rebuild() runs), as Fast-Planner keeps
  // its ESDF only around the vehicle. 0 = everywhere.
  double local_radius = 0.0;
  // The lower wave's order. false (default): block by block — each block's queue is expanded until
  // empty while its voxels are in the cache (1.2× less CPU incrementally, measured in
  // docs/esdf_planning.md), and rebuild() is the separable EDT. true: the plain reference order —
  // nearest first by squared distance incrementally, one FIFO wave in rebuild(). Both end at a fixed
  // point of the same propagation (tests/esdf_test.cpp compares them); not a YAML setting.
  bool reference_order = false;

  void validate() const;  // throws std::invalid_argument naming the field ("esdf.max_distance_m: …")
};

// 8 bytes per voxel: the parent offset, the class and the waves' bookkeeping together (a separate
// bookkeeping array cost a second cache miss per visited voxel). The squared distance is not stored
// but recomputed from the offset (three multiplications, on the cache line already loaded; storing it
// made the voxel 12 bytes and each wave's footprint 1.5× larger).
// A wave epoch (EsdfMap). An enum, not std::uint8_t: a store through a char type may alias anything,
// so every mark store in the waves' inner loops made the compiler reload the block and step tables
// from memory (measured in docs/esdf_planning.md, round 5).
enum class Epoch : std::uint8_t { kNone = 0 };

struct EsdfVoxel {
  static constexpr std::int16_t kNoParent = std::numeric_limits<std::int16_t>::min();  // parent[0] without a parent
  // dist2() without a parent: 32768², more than any computed squared distance (≤ 32000²).
  static constexpr std::int32_t kNone = std::int32_t{1} << 30;
  static constexpr std::uint8_t kObstacle = 1;  // flags: the class the field was computed for
  static constexpr std::uint8_t kOnTrack = 2;   // flags: within track_radius of the vehicle's track
  std::int16_t parent[3] = {kNoParent, 0, 0};  // parent − this voxel, voxels; kNoParent: none within range
  std::uint8_t flags = 0;                      // kObstacle | kOnTrack
  Epoch mark = Epoch::kNone;                   // the wave epoch that last cleared, queued or expanded it (EsdfMap)
  bool obstacle() const { return (flags & kObstacle) != 0; }
  bool onTrack() const { return (flags & kOnTrack) != 0; }
  bool hasParent() const { return parent[0] != kNoParent; }
  // Squared distance to the parent, voxels²; kNone without one.
  constexpr std::int32_t dist2() const { return parent[0] * parent[0] + parent[1] * parent[1] + parent[2] * parent[2]; }
  void setParent(int dx, int dy, int dz) {
    parent[0] = static_cast<std::int16_t>(dx);
    parent[1] = static_cast<std::int16_t>(dy);
    parent[2] = static_cast<std::int16_t>(dz);
  }
  void resetParent() { setParent(kNoParent, 0, 0); }
  void setObstacle(bool o) { flags = static_cast<std::uint8_t>((flags & ~kObstacle) | (o ? kObstacle : 0)); }
};
static_assert(sizeof(EsdfVoxel) == 8);
static_assert(EsdfVoxel{}.dist2() == EsdfVoxel::kNone);

struct EsdfUpdateStats {
  std::uint64_t blocks_checked = 0;    // blocks whose classes were compared
  std::uint64_t blocks_deferred = 0;   // changed blocks left for later (local_radius)
  std::uint64_t pending_scanned = 0;   // pending blocks looked at to find those near the vehicle (local_radius)
  std::uint64_t changed_voxels = 0;    // voxels whose class changed (or that were newly allocated)
  std::uint64_t raised_voxels = 0;     // voxels cleared by the raise wave (changed ones included; not the inside of new blocks; 0 in rebuild())
  std::uint64_t lowered_voxels = 0;    // voxel updates by the lower wave (rebuild(): the voxels given a parent)
};

class EsdfMap {
 public:
  // The occupancy map must outlive the ESDF; the ESDF reads it in rebuild() and update().
  EsdfMap(const map::OccupancyMap& occupancy, const EsdfConfig& config = {});

  const EsdfConfig& config() const { return config_; }
  const map::BlockLayer<EsdfVoxel>& layer() const { return layer_; }
  const map::OccupancyMap& occupancy() const { return *occupancy_; }
  // Reads `occupancy` from now on (e.g. a copy of the map the field was built on); same voxel and
  // block size, else std::invalid_argument.
  void rebind(const map::OccupancyMap& occupancy);
  // Within track_radius of the vehicle's track (free whatever the map says)?
  bool onTrack(const Index3& voxel) const {
    const EsdfVoxel* v = layer_.findVoxel(voxel);
    return v && v->onTrack();
  }
  double voxelSize() const { return layer_.voxelSize(); }

  // Marks the voxels within track_radius of the segment a–b (world, m) as track; their blocks are
  // rechecked by the next update() or rebuild().
  void addTrackSegment(const Vec3& a, const Vec3& b);

  // Batch: every allocated block of the occupancy map (and every track block) from scratch.
  EsdfUpdateStats rebuild();
  // Incremental: rechecks `touched_blocks` (e.g. integrate::FrameStats::touched_blocks) plus the
  // track's blocks and any blocks deferred earlier. `vehicle` is needed when local_radius > 0.
  EsdfUpdateStats update(const std::vector<Index3>& touched_blocks, const std::optional<Vec3>& vehicle = std::nullopt);

  // Processes every pending block, wherever the vehicle is (e.g. before writing the field).
  EsdfUpdateStats flushPending();

  // The voxel's class for the current occupancy map and track (what the field should be built for).
  bool isObstacle(const Index3& voxel) const;

  // Signed distance (m) of the voxel containing p: +max_distance / −max_negative_distance where
  // nothing of the other class is within range; outside the allocated blocks unallocatedDistance().
  double distance(const Vec3& p) const { return distance(layer_.pointToVoxel(p)); }
  double distance(const Index3& voxel) const;
  // The value of every voxel outside the allocated blocks: the extreme of the unknown class, the same
  // as a voxel of that class deep inside an allocated block (−min(max_negative_distance,
  // max_distance) when unknown space is an obstacle, +max_distance otherwise). The ESDF file's
  // background (io::saveEsdf).
  double unallocatedDistance() const { return virtualClass() ? -max_negative_ : config_.max_distance; }
  // Trilinear interpolation of the voxel-centre distances (continuous, for sampling along paths).
  double interpolatedDistance(const Vec3& p) const;
  // Gradient of the interpolated field by central differences over one voxel (m/m): points away
  // from the nearest obstacle in free space.
  Vec3 gradient(const Vec3& p) const;
  // The nearest voxel of the other class (its index), if within max_distance.
  std::optional<Index3> parent(const Index3& voxel) const;

  std::size_t pendingBlocks() const { return pending_.size(); }
  // Is the block waiting for update() (local_radius) or flushPending()?
  bool isPending(const Index3& block) const { return pending_.contains(block); }
  // Bytes the field holds now: its blocks' voxels, their slots (neighbour links, queues) and both
  // hash maps' nodes and buckets (the waves' transient buffers excluded). `sonarmap bench` reports it
  // per voxel.
  std::size_t memoryBytes() const;

 private:
  using Block = map::Block<EsdfVoxel>;
  static constexpr std::uint32_t kNoSlot = std::numeric_limits<std::uint32_t>::max();
  // An allocated ESDF block with the slots of its 26 neighbours, so that the waves step across block
  // faces without a hash lookup (the lookups were most of the time).
  struct Slot {
    Block* block;
    EsdfVoxel* voxels;  // block->data() (a block never reallocates its voxels)
    Index3 index;
    std::array<std::uint32_t, 27> neighbours;  // [(dx+1) + 3 (dy+1) + 9 (dz+1)]; kNoSlot: unallocated
    std::vector<std::uint32_t> queue = {};  // the lower wave's voxels to expand here (by block)
    // The voxels' classes (EsdfVoxel::obstacle()) and track bits, 64 voxels per word (bit j of word w:
    // local index 64 w + j): the class pass compares the occupancy's classes with these instead of
    // loading the 8-byte voxels (a 64th of their bytes). Kept equal to the voxels' flags (setClass).
    std::vector<std::uint64_t> obstacle_bits = {};
    std::vector<std::uint64_t> track_bits = {};
    bool active = false;                    // in active_
  };
  // A voxel in a wave: its block's slot, its linear index there, and (lower wave) the squared
  // distance it had when queued — an entry whose voxel has changed since is stale and skipped.
  struct Item {
    std::uint32_t slot;
    std::uint32_t local;
    std::int32_t d2;
  };
  // A neighbour offset, with its linear offset inside a block (dx + n (dy + n dz), n = block size).
  struct Step {
    int dx, dy, dz;
    std::int32_t d2;
    std::int32_t linear;
  };
  // For a voxel on a block face, edge or corner: per step, the neighbour block (Slot::neighbours
  // index) and the change of the linear index, wrapping into that block. 27 cases, by whether each
  // coordinate is 0, inside, or n − 1.
  struct FaceSteps {
    std::array<std::uint8_t, 26> block;
    std::array<std::int32_t, 26> delta;
  };

  std::uint32_t allocate(const Index3& block);  // the block's slot, allocating it (virtual class) if new
  std::uint32_t findSlot(const Index3& block) const;
  EsdfVoxel& voxel(std::uint32_t slot, std::uint32_t local) { return slots_[slot].voxels[local]; }
  // Sets the voxel's class in its flags and in its block's obstacle_bits.
  void setClass(std::uint32_t slot, std::uint32_t local, bool obstacle) {
    Slot& s = slots_[slot];
    s.voxels[local].setObstacle(obstacle);
    const std::uint64_t bit = std::uint64_t{1} << (local & 63u);
    std::uint64_t& word = s.obstacle_bits[local >> 6];
    word = obstacle ? (word | bit) : (word & ~bit);
  }
  // The class pass of one old block: the local indices whose class (occupancy + track) differs from
  // the stored one, into scratch_; returns their count.
  std::uint32_t changedClasses(const Slot& slot, const map::OccupancyVoxel* occupancy);
  bool onBlockFace(std::uint32_t local) const;
  template <class Fn>
  void forEachNeighbour(std::uint32_t slot, std::uint32_t local, Fn&& fn);
  // The stored class of the voxel at `offset` (voxels) from (slot, local); unallocated → virtual.
  bool classAtOffset(std::uint32_t slot, std::uint32_t local, const std::int16_t offset[3]) const;

  // nullptr: unallocated. Inline: called for every voxel of every touched block.
  bool classOf(const map::OccupancyVoxel* occupancy, const EsdfVoxel* stored) const {
    if (stored && stored->onTrack()) return false;
    const map::Occupancy c = occupancy ? occupancy_->classify(*occupancy) : map::Occupancy::kUnknown;
    return c == map::Occupancy::kOccupied || (c == map::Occupancy::kUnknown && config_.unknown_is_occupied);
  }
  bool virtualClass() const { return config_.unknown_is_occupied; }
  EsdfUpdateStats process(bool everywhere, const std::optional<Vec3>& vehicle);
  // m: a changed block is processed when its centre is within this of the vehicle (local_radius plus
  // half a block diagonal, so that every voxel within local_radius is up to date).
  double localReach() const { return config_.local_radius + 0.5 * std::sqrt(3.0) * layer_.blockSizeMetres(); }
  // Marks a reset voxel (no parent) as cleared by this wave.
  void clear(EsdfVoxel& v) {
    v.resetParent();
    v.mark = cleared_mark_;
  }
  // 1. From the cleared voxels in `cleared` (when `raise`: spreading to every voxel whose parent changed
  //    class), seeding the boundary; 2. the lower wave.
  void propagate(std::vector<Item>& cleared, bool raise, EsdfUpdateStats& stats);
  // `activated` collects the slots whose queue became non-empty (by block; active_ when serial).
  void raiseAndSeed(std::vector<Item>& cleared, bool raise, std::vector<std::uint32_t>& activated);
  void lower(EsdfUpdateStats& stats);
  void lowerByBlock(EsdfUpdateStats& stats);
  // rebuild() without reference_order: the exact separable EDT of the classes `slots` hold (reset, no
  // parents) over those blocks, on TBB's threads (separable_edt.cpp); the same field on any number of
  // them. stats.lowered_voxels: the voxels given a parent.
  void separableBatch(const std::vector<std::uint32_t>& slots, EsdfUpdateStats& stats);
  // Expands the block's queue until it is empty.
  void expandBlock(std::uint32_t slot, std::uint64_t& lowered, std::vector<std::uint32_t>& activated);
  void expand(std::uint32_t slot, std::uint32_t local, std::uint64_t& lowered, std::vector<std::uint32_t>& activated);
  void push(std::uint32_t slot, std::uint32_t local, std::int32_t d2, std::vector<std::uint32_t>& activated);
  void beginWave();
  // The voxels of allocated blocks that touch the new block `slot` (its one-voxel shell): a valid
  // one passes its value into the block (queued); one whose parent has its own class now is cleared
  // into `cleared` (the raise); see process().
  void queueShell(std::uint32_t slot, std::vector<Item>& cleared);

  const map::OccupancyMap* occupancy_;
  EsdfConfig config_;
  map::BlockLayer<EsdfVoxel> layer_;
  std::int32_t max_dist2_ = 0;      // voxels², free side (max_distance)
  std::int32_t max_neg_dist2_ = 0;  // voxels², obstacle side (max_negative_distance)
  double max_negative_ = 0;         // m, min(max_negative_distance, max_distance)
  int shift_ = 0;  // log2(block size)
  std::array<Step, 26> steps_{};  // the 26-neighbourhood
  std::array<FaceSteps, 27> face_steps_{};
  std::vector<Slot> slots_;
  std::unordered_map<Index3, std::uint32_t, map::Index3Hash> slot_of_;
  PendingBlocks pending_;  // blocks to recheck, by coarse cells (a frame looks only at those near the vehicle)
  std::unordered_set<Index3, map::Index3Hash> fresh_;  // allocated for the track, never computed
  // The lower wave's queue by squared distance (a bucket queue: voxels are expanded nearest first,
  // so most get their final value before they pass it on), and the bucket being expanded.
  std::vector<std::vector<Item>> buckets_;
  std::int32_t current_bucket_ = 0;
  int bucket_shift_ = 0;
  bool nearest_first_ = true;  // false: one FIFO bucket (rebuild())
  bool by_block_ = true;       // the lower wave block by block (lowerByBlock; !reference_order)
  std::vector<std::uint32_t> active_;  // slots with a non-empty queue (by block)
  std::vector<std::uint32_t> scratch_;  // one block's voxels whose class changed (process())
  std::vector<Item> validated_;          // valid voxels beside the raised region, this wave (raiseAndSeed)
  // Per wave, three epochs in EsdfVoxel::mark: cleared (reset by this wave: dist2 is being recomputed),
  // queued (valid, offered to the lower wave by the raise; not checked again) and expanded (passed on
  // its current value; a later improvement resets the mark). Wave k of a cycle of 85 has the epochs
  // 3k − 2, 3k − 1, 3k: cleared ≡ 1, queued ≡ 2, expanded ≡ 0 (mod 3), also after the wrap. Marks left
  // from earlier waves therefore need no reset (beginWave()).
  std::uint8_t epoch_ = 0;
  Epoch cleared_mark_ = Epoch::kNone, queued_mark_ = Epoch::kNone, expanded_mark_ = Epoch::kNone;
};

}  // namespace sonarmap::esdf
