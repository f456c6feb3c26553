#include "sonarmap/io/map_file_stream.h"

#include <openvdb/openvdb.h>

#include <algorithm>
#include <bit>
#include <filesystem>
#include <map>
#include <stdexcept>

#include "sonarmap/io/map_file.h"

namespace sonarmap::io {

namespace {

#ifdef SONARMAP_FUZZING
constexpr bool kFuzzingBuild = true;  // fuzz builds skip the file checksum (fuzz/README.md), as loadMap does
#else
constexpr bool kFuzzingBuild = false;
#endif

template <class T, class MetaT>
T meta(const openvdb::GridBase& grid, const std::string& key, const std::string& path) {
  const auto m = grid.getMetadata<MetaT>(key);
  if (!m) throw std::runtime_error(path + ": not a sonarmap map file: grid 'log_odds' lacks metadata '" + key + "'");
  return m->value();
}

openvdb::GridBase::Ptr readGrid(openvdb::io::File& file, const std::string& name, const std::string& path,
                                const openvdb::BBoxd* bbox = nullptr) {
  try {
    if (!file.hasGrid(name)) throw std::runtime_error("no grid '" + name + "'");
    return bbox ? file.readGrid(name, *bbox) : file.readGrid(name);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": not a sonarmap map file, or corrupt: " + e.what());
  }
}

}  // namespace

MapFileStream::MapFileStream(const std::string& path, std::size_t max_voxels_per_slab) : path_(path) {
  openvdb::initialize();
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error(path + ": no such map file");
  if (!kFuzzingBuild) verifyMapFileChecksum(path);  // fuzz builds let mutated files reach the decoder
  openvdb::io::File file(path);
  try {
    file.open(/*delayLoad=*/false);
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot read OpenVDB file (corrupt or not a map): " + e.what());
  }
  openvdb::GridBase::Ptr header;
  try {
    header = file.readGridMetadata("log_odds");
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": not a sonarmap map file: no grid 'log_odds' (" + e.what() + ")");
  }
  const std::string format = meta<std::string, openvdb::StringMetadata>(*header, "sonarmap_format", path);
  if (format != kMapFormat) throw std::runtime_error(path + ": not a sonarmap map file (format '" + format + "')");
  const int version = meta<int, openvdb::Int32Metadata>(*header, "sonarmap_format_version", path);
  requireReadableMapVersion(version, path);
  config_.voxel_size = meta<double, openvdb::DoubleMetadata>(*header, "voxel_size_m", path);
  config_.block_size = meta<int, openvdb::Int32Metadata>(*header, "block_size", path);
  config_.clamp_low = meta<double, openvdb::DoubleMetadata>(*header, "clamp_low", path);
  config_.clamp_high = meta<double, openvdb::DoubleMetadata>(*header, "clamp_high", path);
  config_.occupancy_threshold = meta<double, openvdb::DoubleMetadata>(*header, "occupancy_threshold", path);
  config_.threshold_lambda = meta<double, openvdb::DoubleMetadata>(*header, "threshold_lambda", path);
  try {
    config_.validate();
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": corrupt map parameters: " + e.what());
  }
  const auto stored = meta<std::int64_t, openvdb::Int64Metadata>(*header, "stored_voxels", path);
  if (stored < 0) throw std::runtime_error(path + ": corrupt map: negative stored voxel count");
  stored_voxels_ = static_cast<std::size_t>(stored);
  const auto block_count = meta<std::int64_t, openvdb::Int64Metadata>(*header, "block_count", path);

  // The blocks (one bool voxel per block) give the slabs: whole block columns along x, cut so that
  // no slab holds more than max_voxels_per_slab voxels of allocated blocks.
  const auto blocks = openvdb::gridPtrCast<openvdb::BoolGrid>(readGrid(file, "blocks", path));
  if (!blocks) throw std::runtime_error(path + ": not a sonarmap map file: grid 'blocks' is not a bool grid");
  // Counts first, per-block work after: a few bytes of OpenVDB tiles can stand for billions of
  // active blocks, and the slabs below are cut from the blocks one by one. saveMap writes one active
  // voxel per block, never a tile, so the blocks counted here are blocks the file spells out.
  if (blocks->tree().activeTileCount() != 0)
    throw std::runtime_error(path + ": corrupt map: grid 'blocks' holds " + std::to_string(blocks->tree().activeTileCount()) +
                             " active tiles standing for " + std::to_string(blocks->activeVoxelCount()) +
                             " blocks (a map file has one active voxel per block): refused before reading voxels");
  if (block_count < 0 || blocks->activeVoxelCount() != static_cast<openvdb::Index64>(block_count))
    throw std::runtime_error(path + ": corrupt map: grid 'blocks' has " + std::to_string(blocks->activeVoxelCount()) +
                             " active blocks, the metadata 'block_count' says " + std::to_string(block_count));
  const std::int64_t n = config_.block_size;
  const std::size_t block_voxels = static_cast<std::size_t>(n * n * n);
  if (static_cast<long double>(stored) > static_cast<long double>(block_count) * static_cast<long double>(block_voxels))
    throw std::runtime_error(path + ": corrupt map: " + std::to_string(stored) + " stored voxels do not fit in " +
                             std::to_string(block_count) + " blocks of " + std::to_string(n) + "³ voxels");
  std::map<std::int64_t, std::size_t> per_x;
  bool any = false;
  std::int64_t by0 = 0, by1 = 0, bz0 = 0, bz1 = 0;
  for (auto it = blocks->cbeginValueOn(); it; ++it) {
    const openvdb::Coord b = it.getCoord();
    ++per_x[b.x()];
    if (!any) {
      by0 = by1 = b.y();
      bz0 = bz1 = b.z();
      any = true;
    }
    by0 = std::min<std::int64_t>(by0, b.y());
    by1 = std::max<std::int64_t>(by1, b.y());
    bz0 = std::min<std::int64_t>(bz0, b.z());
    bz1 = std::max<std::int64_t>(bz1, b.z());
  }
  file.close();
  y_min_ = by0 * n;
  y_max_ = (by1 + 1) * n - 1;
  z_min_ = bz0 * n;
  z_max_ = (bz1 + 1) * n - 1;
  std::size_t in_slab = 0;
  for (const auto& [bx, count] : per_x) {
    const std::size_t voxels = count * block_voxels;
    if (slabs_.empty() || in_slab + voxels > max_voxels_per_slab) {
      slabs_.push_back({bx * n, (bx + 1) * n});
      in_slab = 0;
    }
    slabs_.back().x_end = (bx + 1) * n;
    in_slab += voxels;
  }
}

void MapFileStream::forEachStoredVoxel(const std::function<void(const map::Index3&, const map::OccupancyVoxel&)>& visit) const {
  openvdb::io::File file(path_);
  try {
    file.open(/*delayLoad=*/false);
  } catch (const std::exception& e) {
    throw std::runtime_error(path_ + ": cannot read OpenVDB file: " + e.what());
  }
  const double s = config_.voxel_size;
  std::size_t seen = 0;
  for (const Slab& slab : slabs_) {
    // One voxel of margin on every side (the world → index conversion of the clip box rounds);
    // only the voxels inside the slab's index range are visited below, so none is visited twice.
    const openvdb::BBoxd box(openvdb::Vec3d(static_cast<double>(slab.x_begin - 1) * s, static_cast<double>(y_min_ - 1) * s,
                                            static_cast<double>(z_min_ - 1) * s),
                             openvdb::Vec3d(static_cast<double>(slab.x_end + 1) * s, static_cast<double>(y_max_ + 2) * s,
                                            static_cast<double>(z_max_ + 2) * s));
    const auto log_odds = openvdb::gridPtrCast<openvdb::FloatGrid>(readGrid(file, "log_odds", path_, &box));
    const auto observations = openvdb::gridPtrCast<openvdb::Int32Grid>(readGrid(file, "observations", path_, &box));
    if (!log_odds || !observations)
      throw std::runtime_error(path_ + ": not a sonarmap map file: 'log_odds' must be float and 'observations' int32");
    auto oa = observations->getConstAccessor();
    // Clipping on read prunes uniform leaves (a block of clamped free space) into active tiles: an
    // active value is one voxel or a tile of them, so every voxel of its box is visited.
    for (auto it = log_odds->cbeginValueOn(); it; ++it) {
      const float value = *it;
      // Only the part inside the slab: voxels of the margin belong to the neighbouring slab.
      openvdb::CoordBBox cells = it.getBoundingBox();
      const std::int64_t x0 = std::max<std::int64_t>(cells.min().x(), slab.x_begin);
      const std::int64_t x1 = std::min<std::int64_t>(cells.max().x(), slab.x_end - 1);
      if (x0 > x1) continue;
      cells.min().x() = static_cast<openvdb::Int32>(x0);  // both inside the tile's own int32 range
      cells.max().x() = static_cast<openvdb::Int32>(x1);
      // A tile is visited voxel by voxel: one larger than the voxels still to come is corrupt, and is
      // refused before a long loop over it (a damaged file can hold a tile of 2^45 voxels).
      if (cells.volume() > stored_voxels_ - std::min(seen, stored_voxels_))
        throw std::runtime_error(path_ + ": corrupt map: more voxels than the " + std::to_string(stored_voxels_) +
                                 " the file says it stores");
      for (auto c = cells.begin(); c; ++c) {
        const openvdb::Coord xyz = *c;
        std::int32_t count = 0;
        if (!oa.probeValue(xyz, count))
          throw std::runtime_error(path_ + ": corrupt map: voxel (" + std::to_string(xyz.x()) + ", " + std::to_string(xyz.y()) +
                                   ", " + std::to_string(xyz.z()) + ") has a log-odds but no observation count");
        ++seen;
        visit(map::Index3(xyz.x(), xyz.y(), xyz.z()), map::OccupancyVoxel{value, std::bit_cast<std::uint32_t>(count)});
      }
    }
  }
  if (seen != stored_voxels_)
    throw std::runtime_error(path_ + ": corrupt map: " + std::to_string(seen) + " voxels read, the file says " +
                             std::to_string(stored_voxels_));
}

}  // namespace sonarmap::io
