#include "sonarmap/io/map_export.h"

#include <octomap/OcTree.h>

#include <algorithm>
#include <bit>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <stdexcept>
#include <vector>

#include "sonarmap/io/atomic_file.h"
#include "sonarmap/io/detail/sorted_blocks.h"
#include "sonarmap/io/map_file.h"
#include "sonarmap/model/sensor_model.h"

namespace sonarmap::io {
namespace {

using detail::sortedBlocks;  // the deterministic block order (by index: x, then y, then z)

// Calls fn(global index, voxel) in the deterministic export order.
template <class Fn>
void forEachVoxelSorted(const map::OccupancyMap& map, Fn&& fn) {
  const auto& layer = map.layer();
  const int n = layer.blockSize();
  for (const auto& [bi, block] : sortedBlocks(map)) {
    const map::Index3 origin = layer.blockOrigin(bi);
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) fn(map::Index3(origin.x() + x, origin.y() + y, origin.z() + z), block->at(x, y, z));
  }
}

// The 4 bytes of v at b, little-endian on any host.
void putFloat(char* b, float v) {
  const std::uint32_t bits = std::bit_cast<std::uint32_t>(v);
  for (int i = 0; i < 4; ++i) b[i] = static_cast<char>((bits >> (8 * i)) & 0xffu);
}

octomap::OcTreeKey octreeKey(const map::Index3& i, const std::string& path) {
  constexpr std::int64_t kHalf = 32768;
  for (int a = 0; a < 3; ++a)
    if (i[a] < -kHalf || i[a] >= kHalf)
      throw std::runtime_error(path + ": voxel index " + std::to_string(i[a]) +
                               " outside OctoMap's 16-bit key range [-32768, 32767]; the map is too large for this voxel size");
  return octomap::OcTreeKey(static_cast<octomap::key_type>(i.x() + kHalf), static_cast<octomap::key_type>(i.y() + kHalf),
                            static_cast<octomap::key_type>(i.z() + kHalf));
}

void configureTree(octomap::OcTree& tree, const map::OccupancyMap& map) {
  const auto& c = map.config();
  tree.setClampingThresMin(c.clamp_low);
  tree.setClampingThresMax(c.clamp_high);
  tree.setOccupancyThres(model::logistic(map.occupiedLogOdds()));
}

}  // namespace

ExportFormat exportFormatFromString(const std::string& s) {
  if (s == "csv") return ExportFormat::kCsv;
  if (s == "ply") return ExportFormat::kPly;
  if (s == "octomap") return ExportFormat::kOctomap;
  if (s == "vdb") return ExportFormat::kVdb;
  throw std::invalid_argument("export format '" + s + "': expected csv, ply, octomap or vdb");
}

std::string toString(ExportFormat format) {
  switch (format) {
    case ExportFormat::kCsv: return "csv";
    case ExportFormat::kPly: return "ply";
    case ExportFormat::kOctomap: return "octomap";
    case ExportFormat::kVdb: return "vdb";
  }
  return "?";
}

void exportCsv(const map::OccupancyMap& map, const std::string& path) {
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "x,y,z,log_odds,probability\n";
    char line[200];
    forEachVoxelSorted(map, [&](const map::Index3& i, const map::OccupancyVoxel& v) {
      if (v.observations == 0) return;
      const Vec3 c = map.layer().voxelCentre(i);
      // Shortest text that reads back to the same double (centres, probability) / float (log-odds).
      char* p = line;
      char* const end = line + sizeof line;
      for (int a = 0; a < 3; ++a) {
        p = std::to_chars(p, end, c[a]).ptr;
        *p++ = ',';
      }
      p = std::to_chars(p, end, v.log_odds).ptr;
      *p++ = ',';
      p = std::to_chars(p, end, model::logistic(v.log_odds)).ptr;
      *p++ = '\n';
      out.write(line, p - line);
    });
  });
}

void exportPly(const map::OccupancyMap& map, const std::string& path) {
  size_t count = 0;
  for (const auto& [index, block] : map.layer().blocks())
    for (const auto& v : block->voxels()) count += map.classify(v) == map::Occupancy::kOccupied;
  exportPly(map, path, count);
}

void exportPly(const map::OccupancyMap& map, const std::string& path, std::size_t occupied_voxels) {
  writeFileAtomically(path, [&](std::ostream& out) {
    out << "ply\nformat binary_little_endian 1.0\n"
        << "comment sonarmap occupied voxels (log-odds >= " << map.occupiedLogOdds() << "), voxel size "
        << map.config().voxel_size << " m, points at voxel centres\n"
        << "element vertex " << occupied_voxels << "\n"
        << "property float x\nproperty float y\nproperty float z\n"
        << "property float probability\nproperty float log_odds\nend_header\n";
    // The vertices go through a buffer of whole vertices: one stream write per 64 KiB, not per float.
    constexpr size_t kVertexBytes = 5 * 4, kBufferVertices = 3276;
    std::vector<char> buffer(kVertexBytes * kBufferVertices);
    size_t used = 0, written = 0;
    const auto& layer = map.layer();
    const int n = layer.blockSize();
    // forEachVoxelSorted's order, walking each block's memory row by row.
    for (const auto& [bi, block] : sortedBlocks(map)) {
      const map::Index3 origin = layer.blockOrigin(bi);
      const map::OccupancyVoxel* v = block->data();
      for (int z = 0; z < n; ++z)
        for (int y = 0; y < n; ++y)
          for (int x = 0; x < n; ++x, ++v) {
            if (map.classify(*v) != map::Occupancy::kOccupied) continue;
            const Vec3 c = layer.voxelCentre(map::Index3(origin.x() + x, origin.y() + y, origin.z() + z));
            char* p = buffer.data() + used;
            putFloat(p, static_cast<float>(c.x()));
            putFloat(p + 4, static_cast<float>(c.y()));
            putFloat(p + 8, static_cast<float>(c.z()));
            putFloat(p + 12, static_cast<float>(model::logistic(v->log_odds)));
            putFloat(p + 16, v->log_odds);
            used += kVertexBytes;
            ++written;
            if (used == buffer.size()) {
              out.write(buffer.data(), static_cast<std::streamsize>(used));
              used = 0;
            }
          }
    }
    out.write(buffer.data(), static_cast<std::streamsize>(used));
    if (written != occupied_voxels)
      throw std::logic_error(path + ": exportPly was told " + std::to_string(occupied_voxels) + " occupied voxels, the map has " +
                             std::to_string(written));
  });
}

void exportOctomapFull(const map::OccupancyMap& map, const std::string& path) {
  octomap::OcTree tree(map.config().voxel_size);
  configureTree(tree, map);
  forEachVoxelSorted(map, [&](const map::Index3& i, const map::OccupancyVoxel& v) {
    if (v.observations == 0) return;
    octomap::OcTreeNode* node = tree.setNodeValue(octreeKey(i, path), v.log_odds, /*lazy_eval=*/true);
    node->setLogOdds(v.log_odds);  // bypass OctoMap's clamp to its (float-rounded) limits: keep the bits
  });
  tree.updateInnerOccupancy();
  tree.prune();
  writeFileAtomicallyByName(path, [&](const std::string& tmp) {
    if (!tree.write(tmp)) throw std::runtime_error(path + ": OctoMap could not write the tree");
  });
}

void exportOctomapBinary(const map::OccupancyMap& map, const std::string& path) {
  octomap::OcTree tree(map.config().voxel_size);
  configureTree(tree, map);
  const float occupied = tree.getClampingThresMaxLog(), free = tree.getClampingThresMinLog();
  forEachVoxelSorted(map, [&](const map::Index3& i, const map::OccupancyVoxel& v) {
    const map::Occupancy o = map.classify(v);
    if (o == map::Occupancy::kUnknown) return;
    tree.setNodeValue(octreeKey(i, path), o == map::Occupancy::kOccupied ? occupied : free, /*lazy_eval=*/true);
  });
  tree.updateInnerOccupancy();
  tree.prune();
  writeFileAtomicallyByName(path, [&](const std::string& tmp) {
    if (!tree.writeBinaryConst(tmp)) throw std::runtime_error(path + ": OctoMap could not write the binary tree");
  });
}

void exportOctomap(const map::OccupancyMap& map, const std::string& path) {
  const std::string ext = std::filesystem::path(path).extension().string();
  if (ext == ".bt") return exportOctomapBinary(map, path);
  if (ext == ".ot") return exportOctomapFull(map, path);
  throw std::invalid_argument(path + ": OctoMap export needs a .bt (binary, maximum likelihood) or .ot (full probabilities) file name");
}

void exportVdb(const map::OccupancyMap& map, const std::string& path) { saveMap(map, path, {.probability_grid = true}); }

void exportMap(const map::OccupancyMap& map, ExportFormat format, const std::string& path) {
  switch (format) {
    case ExportFormat::kCsv: return exportCsv(map, path);
    case ExportFormat::kPly: return exportPly(map, path);
    case ExportFormat::kOctomap: return exportOctomap(map, path);
    case ExportFormat::kVdb: return exportVdb(map, path);
  }
}

}  // namespace sonarmap::io
