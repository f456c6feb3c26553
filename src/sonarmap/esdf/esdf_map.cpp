#include "sonarmap/esdf/esdf_map.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <stdexcept>
#include <string>
#include <tuple>

namespace sonarmap::esdf {

void EsdfConfig::validate() const {
  auto bad = [](const std::string& field, const std::string& why) { throw std::invalid_argument("esdf." + field + ": " + why); };
  if (!(max_distance > 0.0) || !std::isfinite(max_distance)) bad("max_distance_m", "must be positive and finite");
  if (!(track_radius >= 0.0) || !std::isfinite(track_radius)) bad("track_radius_m", "must be finite and >= 0");
  if (!(local_radius >= 0.0) || !std::isfinite(local_radius)) bad("local_radius_m", "must be finite and >= 0 (0 = everywhere)");
}

namespace {

struct Offset {
  int dx, dy, dz;
  std::int32_t d2;
};

// The 26-neighbourhood.
const std::array<Offset, 26>& neighbourhood() {
  static const std::array<Offset, 26> offsets = [] {
    std::array<Offset, 26> o{};
    int k = 0;
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx)
          if (dx || dy || dz) o[static_cast<size_t>(k++)] = {dx, dy, dz, dx * dx + dy * dy + dz * dz};
    return o;
  }();
  return offsets;
}

std::int32_t squaredNorm(std::int64_t x, std::int64_t y, std::int64_t z) {
  return static_cast<std::int32_t>(x * x + y * y + z * z);
}

bool lexLess(const Index3& a, const Index3& b) { return std::tie(a.z(), a.y(), a.x()) < std::tie(b.z(), b.y(), b.x()); }

}  // namespace

// Visits the 26 neighbours of `item`: fn(Block* or nullptr when unallocated, local index, voxel,
// offset). Interior voxels of a block use linear offsets; the others look their block up (the last
// lookup is cached: neighbours mostly share a block).
template <class Layer, class Block, class Item, class Fn>
static void forEachNeighbour(Layer& layer, const Item& item, Fn&& fn) {
  const int n = layer.blockSize();
  const auto local = static_cast<int>(item.local);
  const int lx = local % n, ly = (local / n) % n, lz = local / (n * n);
  const auto& offsets = neighbourhood();
  if (lx > 0 && ly > 0 && lz > 0 && lx < n - 1 && ly < n - 1 && lz < n - 1) {
    for (const Offset& o : offsets) {
      const auto nl = static_cast<std::uint32_t>(local + o.dx + n * (o.dy + n * o.dz));
      fn(item.block, nl, Index3(item.voxel.x() + o.dx, item.voxel.y() + o.dy, item.voxel.z() + o.dz), o);
    }
    return;
  }
  Index3 cached_index(std::numeric_limits<std::int64_t>::min(), 0, 0);
  Block* cached = nullptr;
  for (const Offset& o : offsets) {
    const Index3 v(item.voxel.x() + o.dx, item.voxel.y() + o.dy, item.voxel.z() + o.dz);
    const Index3 bi = layer.voxelToBlock(v);
    if (bi != cached_index) {
      cached_index = bi;
      cached = layer.findBlock(bi);
    }
    if (!cached) {
      fn(static_cast<Block*>(nullptr), 0u, v, o);
      continue;
    }
    const Index3 l = layer.voxelToLocal(v);
    fn(cached, static_cast<std::uint32_t>(cached->linearIndex(static_cast<int>(l.x()), static_cast<int>(l.y()), static_cast<int>(l.z()))),
       v, o);
  }
}

EsdfMap::EsdfMap(const map::OccupancyMap& occupancy, const EsdfConfig& config)
    : occupancy_(&occupancy),
      config_((config.validate(), config)),
      layer_(occupancy.layer().voxelSize(), occupancy.layer().blockSize()) {
  const double cells = config_.max_distance / layer_.voxelSize();
  if (cells > 32000.0) throw std::invalid_argument("esdf.max_distance_m: more than 32000 voxels (parent offsets are 16-bit)");
  max_dist2_ = static_cast<std::int32_t>(std::floor(cells * cells));
}

void EsdfMap::rebind(const map::OccupancyMap& occupancy) {
  if (occupancy.layer().voxelSize() != layer_.voxelSize() || occupancy.layer().blockSize() != layer_.blockSize())
    throw std::invalid_argument("esdf: rebind to a map of another voxel or block size");
  occupancy_ = &occupancy;
}

bool EsdfMap::classOf(const Index3& voxel, const EsdfVoxel* stored) const {
  return classOf(occupancy_->layer().findVoxel(voxel), stored);
}

bool EsdfMap::classOf(const map::OccupancyVoxel* v, const EsdfVoxel* stored) const {
  if (stored && stored->on_track) return false;
  const map::Occupancy c = v ? occupancy_->classify(*v) : map::Occupancy::kUnknown;
  if (c == map::Occupancy::kOccupied) return true;
  if (c == map::Occupancy::kFree) return false;
  return config_.unknown_is_occupied;
}

bool EsdfMap::isObstacle(const Index3& voxel) const { return classOf(voxel, layer_.findVoxel(voxel)); }

bool EsdfMap::classAt(const Index3& voxel) const {
  const EsdfVoxel* v = layer_.findVoxel(voxel);
  return v ? v->obstacle != 0 : virtualClass();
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
        Block* block = layer_.findBlock(bi);
        if (!block) {
          block = &layer_.allocateBlock(bi);
          for (EsdfVoxel& e : block->voxels()) e.obstacle = virtualClass();
          fresh_.insert(bi);
        }
        const Index3 l = layer_.voxelToLocal(v);
        EsdfVoxel& e = block->at(static_cast<int>(l.x()), static_cast<int>(l.y()), static_cast<int>(l.z()));
        if (!e.on_track) {
          e.on_track = 1;
          dirty_.insert(bi);
        }
      }
}

void EsdfMap::seed(const QueueItem& item) {
  EsdfVoxel& self = item.block->voxels()[item.local];
  const bool cls = self.obstacle != 0;
  std::int32_t best = self.dist2;
  const Offset* best_o = nullptr;
  forEachNeighbour<map::BlockLayer<EsdfVoxel>, Block>(layer_, item, [&](Block* nb, std::uint32_t nl, const Index3&, const Offset& o) {
    const bool ncls = nb ? nb->voxels()[nl].obstacle != 0 : virtualClass();
    if (ncls != cls && o.d2 < best) {
      best = o.d2;
      best_o = &o;
    }
  });
  if (!best_o) return;
  self.dist2 = best;
  self.parent[0] = static_cast<std::int16_t>(best_o->dx);
  self.parent[1] = static_cast<std::int16_t>(best_o->dy);
  self.parent[2] = static_cast<std::int16_t>(best_o->dz);
  lower_.push_back(item);
}

void EsdfMap::propagate(std::vector<QueueItem>& changed, EsdfUpdateStats& stats) {
  // 1. Raise: clear every voxel whose parent changed class, spreading from the changed voxels.
  //    Valid voxels met on the way border the cleared region: they re-propagate in the lower wave.
  std::vector<QueueItem> cleared = changed;  // the changed voxels are reset by the caller
  for (size_t head = 0; head < cleared.size(); ++head) {
    const QueueItem item = cleared[head];
    forEachNeighbour<map::BlockLayer<EsdfVoxel>, Block>(layer_, item, [&](Block* nb, std::uint32_t nl, const Index3& v, const Offset&) {
      if (!nb) return;
      EsdfVoxel& u = nb->voxels()[nl];
      if (u.dist2 == EsdfVoxel::kNone) return;
      const Index3 p(v.x() + u.parent[0], v.y() + u.parent[1], v.z() + u.parent[2]);
      if (classAt(p) == (u.obstacle != 0)) {
        u.dist2 = EsdfVoxel::kNone;
        cleared.push_back({nb, nl, v});
      } else {
        lower_.push_back({nb, nl, v});
      }
    });
  }
  stats.raised_voxels += cleared.size();
  // 2. Cleared voxels next to the other class are boundary voxels: their parent is that neighbour.
  for (const QueueItem& item : cleared) seed(item);
  // 3. Lower: a voxel offers its parent to same-class neighbours and itself to other-class ones.
  while (!lower_.empty()) {
    const QueueItem item = lower_.front();
    lower_.pop_front();
    const EsdfVoxel& self = item.block->voxels()[item.local];
    const bool cls = self.obstacle != 0;
    const bool has_parent = self.dist2 != EsdfVoxel::kNone;
    const Index3 p(item.voxel.x() + self.parent[0], item.voxel.y() + self.parent[1], item.voxel.z() + self.parent[2]);
    forEachNeighbour<map::BlockLayer<EsdfVoxel>, Block>(layer_, item, [&](Block* nb, std::uint32_t nl, const Index3& v, const Offset& o) {
      if (!nb) return;
      EsdfVoxel& w = nb->voxels()[nl];
      if ((w.obstacle != 0) == cls) {
        if (!has_parent) return;
        const std::int32_t d2 = squaredNorm(p.x() - v.x(), p.y() - v.y(), p.z() - v.z());
        if (d2 >= w.dist2 || d2 > max_dist2_) return;
        w.dist2 = d2;
        w.parent[0] = static_cast<std::int16_t>(p.x() - v.x());
        w.parent[1] = static_cast<std::int16_t>(p.y() - v.y());
        w.parent[2] = static_cast<std::int16_t>(p.z() - v.z());
      } else {
        if (o.d2 >= w.dist2) return;
        w.dist2 = o.d2;
        w.parent[0] = static_cast<std::int16_t>(-o.dx);
        w.parent[1] = static_cast<std::int16_t>(-o.dy);
        w.parent[2] = static_cast<std::int16_t>(-o.dz);
      }
      ++stats.lowered_voxels;
      lower_.push_back({nb, nl, v});
    });
  }
}

EsdfUpdateStats EsdfMap::rebuild() {
  EsdfUpdateStats stats;
  for (const auto& [bi, block] : occupancy_->layer().blocks())
    if (!layer_.findBlock(bi)) layer_.allocateBlock(bi);
  std::vector<QueueItem> all;
  all.reserve(layer_.voxelCount());
  std::vector<Index3> order;
  for (const auto& [bi, block] : layer_.blocks()) order.push_back(bi);
  std::sort(order.begin(), order.end(), lexLess);
  const int n = layer_.blockSize();
  for (const Index3& bi : order) {
    Block* block = layer_.findBlock(bi);
    const auto* occupancy_block = occupancy_->layer().findBlock(bi);  // same block size: same local index
    const Index3 origin = layer_.blockOrigin(bi);
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          const Index3 v(origin.x() + x, origin.y() + y, origin.z() + z);
          const auto local = static_cast<std::uint32_t>(block->linearIndex(x, y, z));
          EsdfVoxel& e = block->voxels()[local];
          e.obstacle = classOf(occupancy_block ? &occupancy_block->voxels()[local] : nullptr, &e);
          e.dist2 = EsdfVoxel::kNone;
          all.push_back({block, local, v});
        }
    ++stats.blocks_checked;
  }
  stats.changed_voxels = all.size();
  dirty_.clear();
  fresh_.clear();
  lower_.clear();
  for (const QueueItem& item : all) seed(item);
  // No raise wave: every voxel was reset.
  std::vector<QueueItem> none;
  propagate(none, stats);
  stats.raised_voxels = all.size();
  return stats;
}

EsdfUpdateStats EsdfMap::update(const std::vector<Index3>& touched_blocks, const std::optional<Vec3>& vehicle) {
  for (const Index3& b : touched_blocks) dirty_.insert(b);
  if (config_.local_radius > 0.0 && !vehicle)
    throw std::invalid_argument("esdf.local_radius_m: update() needs the vehicle position when the local radius is set");
  return process(config_.local_radius <= 0.0, vehicle);
}

EsdfUpdateStats EsdfMap::flushPending() { return process(true, std::nullopt); }

EsdfUpdateStats EsdfMap::process(bool everywhere, const std::optional<Vec3>& vehicle) {
  EsdfUpdateStats stats;
  std::vector<Index3> work;
  const double reach = config_.local_radius + 0.5 * std::sqrt(3.0) * layer_.blockSizeMetres();
  for (auto it = dirty_.begin(); it != dirty_.end();) {
    const Vec3 centre = (layer_.blockOrigin(*it).cast<double>().array() + 0.5 * layer_.blockSize()).matrix() * layer_.voxelSize();
    if (!everywhere && (centre - *vehicle).norm() > reach) {
      ++it;
      continue;
    }
    work.push_back(*it);
    it = dirty_.erase(it);
  }
  stats.blocks_deferred = dirty_.size();
  std::sort(work.begin(), work.end(), lexLess);
  std::vector<QueueItem> changed;
  const int n = layer_.blockSize();
  for (const Index3& bi : work) {
    Block* block = layer_.findBlock(bi);
    bool fresh = false;
    if (!block) {
      if (!occupancy_->layer().findBlock(bi)) continue;  // nothing here
      block = &layer_.allocateBlock(bi);
      for (EsdfVoxel& e : block->voxels()) e.obstacle = virtualClass();
      fresh = true;
    } else {
      fresh = fresh_.erase(bi) > 0;
    }
    ++stats.blocks_checked;
    const auto* occupancy_block = occupancy_->layer().findBlock(bi);
    const Index3 origin = layer_.blockOrigin(bi);
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          const Index3 v(origin.x() + x, origin.y() + y, origin.z() + z);
          const auto local = static_cast<std::uint32_t>(block->linearIndex(x, y, z));
          EsdfVoxel& e = block->voxels()[local];
          const bool cls = classOf(occupancy_block ? &occupancy_block->voxels()[local] : nullptr, &e);
          if (!fresh && cls == (e.obstacle != 0)) continue;
          e.obstacle = cls;
          e.dist2 = EsdfVoxel::kNone;
          changed.push_back({block, local, v});
        }
  }
  stats.changed_voxels = changed.size();
  if (!changed.empty()) propagate(changed, stats);
  return stats;
}

double EsdfMap::distance(const Index3& voxel) const {
  const EsdfVoxel* e = layer_.findVoxel(voxel);
  if (!e) return virtualClass() ? -config_.max_distance : config_.max_distance;
  const double sign = e->obstacle ? -1.0 : 1.0;
  if (e->dist2 == EsdfVoxel::kNone) return sign * config_.max_distance;
  const double v = layer_.voxelSize();
  return sign * std::min(config_.max_distance, (std::sqrt(static_cast<double>(e->dist2)) - 0.5) * v);
}

std::optional<Index3> EsdfMap::parent(const Index3& voxel) const {
  const EsdfVoxel* e = layer_.findVoxel(voxel);
  if (!e || e->dist2 == EsdfVoxel::kNone) return std::nullopt;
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
