#pragma once
// The blocks an EsdfMap has still to recheck (its local radius defers the far ones), kept by coarse
// cells of `cell`³ blocks, so that a frame looks only at the cells around the vehicle and not at every
// pending block: on a long mission the pending set grows with the map (24 k blocks after the bridge's
// first 40 images), and until round 7 each frame scanned all of it. With the cells a frame's work is
// the pending blocks within a box about its reach (the local radius) wide: proportional to the
// field of view, never to the map.
#include <cstdint>
#include <unordered_map>
#include <unordered_set>
#include <vector>

#include "sonarmap/map/block_layer.h"

namespace sonarmap::esdf {

class PendingBlocks {
 public:
  using Index3 = map::Index3;

  // cell: the coarse cells' edge, in blocks (≥ 1). Only while empty.
  void setCellSize(std::int64_t cell) { cell_ = cell < 1 ? 1 : cell; }
  std::int64_t cellSize() const { return cell_; }

  bool insert(const Index3& block) {
    const bool inserted = cells_[cellOf(block)].insert(block).second;
    if (inserted) ++size_;
    return inserted;
  }
  bool contains(const Index3& block) const {
    const auto it = cells_.find(cellOf(block));
    return it != cells_.end() && it->second.count(block) > 0;
  }
  std::size_t size() const { return size_; }

  // Moves every pending block to `out`.
  void takeAll(std::vector<Index3>& out) {
    for (auto& [cell, blocks] : cells_) out.insert(out.end(), blocks.begin(), blocks.end());
    cells_.clear();
    size_ = 0;
  }

  // Moves to `out` the pending blocks b in [lo, hi] (block indices, inclusive) with take(b); visits
  // only the cells that overlap the box. Returns the number of pending blocks looked at.
  template <class Take>
  std::size_t takeWithin(const Index3& lo, const Index3& hi, Take&& take, std::vector<Index3>& out) {
    std::size_t looked_at = 0;
    if (size_ == 0) return looked_at;
    const Index3 clo = cellOf(lo), chi = cellOf(hi);
    for (std::int64_t z = clo.z(); z <= chi.z(); ++z)
      for (std::int64_t y = clo.y(); y <= chi.y(); ++y)
        for (std::int64_t x = clo.x(); x <= chi.x(); ++x) {
          const auto it = cells_.find(Index3(x, y, z));
          if (it == cells_.end()) continue;
          auto& blocks = it->second;
          for (auto b = blocks.begin(); b != blocks.end();) {
            ++looked_at;
            if (((b->array() >= lo.array()).all() && (b->array() <= hi.array()).all()) && take(*b)) {
              out.push_back(*b);
              b = blocks.erase(b);
              --size_;
            } else {
              ++b;
            }
          }
          if (blocks.empty()) cells_.erase(it);
        }
    return looked_at;
  }

  // Bytes of the hash nodes and buckets (an estimate of the standard library's layout, as
  // EsdfMap::memoryBytes does for its own maps).
  std::size_t memoryBytes() const {
    std::size_t bytes = cells_.bucket_count() * sizeof(void*);
    for (const auto& [cell, blocks] : cells_)
      bytes += sizeof(Index3) + sizeof(blocks) + 2 * sizeof(void*) + blocks.bucket_count() * sizeof(void*) +
               blocks.size() * (sizeof(Index3) + 2 * sizeof(void*));
    return bytes;
  }

 private:
  static std::int64_t floorDiv(std::int64_t a, std::int64_t b) { return a >= 0 ? a / b : -((-a + b - 1) / b); }
  Index3 cellOf(const Index3& b) const { return Index3(floorDiv(b.x(), cell_), floorDiv(b.y(), cell_), floorDiv(b.z(), cell_)); }

  std::int64_t cell_ = 1;
  std::unordered_map<Index3, std::unordered_set<Index3, map::Index3Hash>, map::Index3Hash> cells_;
  std::size_t size_ = 0;
};

}  // namespace sonarmap::esdf
