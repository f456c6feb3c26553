#include "sonarmap/io/map_file.h"

#include <openvdb/io/File.h>
#include <fcntl.h>
#include <sys/mman.h>
#include <sys/stat.h>
#include <unistd.h>
#include <openvdb/openvdb.h>

#include <algorithm>
#include <cerrno>
#include <array>
#include <map>
#include <memory>
#include <bit>
#include <cmath>
#include <limits>
#include <optional>
#include <cinttypes>
#include <cstdio>
#include <cstddef>
#include <cstring>
#include <string_view>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <stdexcept>
#include <vector>

#include "sonarmap/io/atomic_file.h"
#include "sonarmap/io/detail/sorted_blocks.h"
#include "sonarmap/io/map_file_stream.h"

// xxHash (Debian libxxhash-dev), compiled in here: XXH3-64 is the checksum of format version 2.
#define XXH_INLINE_ALL
#include <xxhash.h>

namespace sonarmap::io {
namespace {

constexpr std::uint64_t kFnvOffset = 1469598103934665603ULL;
constexpr std::uint64_t kFnvPrime = 1099511628211ULL;

// The checksums' words as little-endian bytes (portable), for either hash: Hash provides bytes().
template <class Hash>
struct LittleEndianWords {
  void u64(std::uint64_t v) {
    unsigned char b[8];
    for (int i = 0; i < 8; ++i) b[i] = static_cast<unsigned char>(v >> (8 * i));
    static_cast<Hash&>(*this).bytes(b, 8);
  }
  void u32(std::uint32_t v) {
    unsigned char b[4];
    for (int i = 0; i < 4; ++i) b[i] = static_cast<unsigned char>(v >> (8 * i));
    static_cast<Hash&>(*this).bytes(b, 4);
  }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
};

struct Fnv : LittleEndianWords<Fnv> {
  std::uint64_t h = kFnvOffset;
  void bytes(const void* data, size_t n) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (size_t i = 0; i < n; ++i) {
      h ^= p[i];
      h *= kFnvPrime;
    }
  }
  std::uint64_t digest() const { return h; }
};

// XXH3-64 (seed 0) over the same byte sequence as Fnv: the checksum of format version 2. FNV-1a is a
// serial chain of one multiply per byte (~4 cycles per byte: 0.17 s for the lakebed's 135 MB of
// voxels); XXH3 reads 32 bytes at a time in parallel lanes, about 50× faster.
class Xxh3 : public LittleEndianWords<Xxh3> {
 public:
  Xxh3() : state_(XXH3_createState()) {
    if (!state_) throw std::bad_alloc();
    XXH3_64bits_reset(state_.get());
  }
  void bytes(const void* data, size_t n) { XXH3_64bits_update(state_.get(), data, n); }
  std::uint64_t digest() const { return XXH3_64bits_digest(state_.get()); }

 private:
  struct Free {
    void operator()(XXH3_state_t* s) const { XXH3_freeState(s); }
  };
  std::unique_ptr<XXH3_state_t, Free> state_;
};

std::string hex64(std::uint64_t v) {
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016" PRIx64, v);
  return buf;
}

// Whole-file checksum: file-level metadata string of 16 hex digits, computed over every byte of the
// file with those 16 digits replaced by the placeholder. Checked before OpenVDB parses anything, so a
// corrupt file never reaches its decoder (a flipped length field can make that allocate gigabytes).
// The key names the hash: FNV-1a 64 in version-1 files, XXH3-64 since version 2 (the same length, so
// the digits sit at the same offset after either).
constexpr const char* kFileChecksumKeyV1 = "sonarmap_file_checksum_fnv1a64";
constexpr const char* kFileChecksumKey = "sonarmap_file_checksum_xxh3_64";
static_assert(std::char_traits<char>::length(kFileChecksumKeyV1) == std::char_traits<char>::length(kFileChecksumKey));
constexpr size_t kFileChecksumKeySize = std::char_traits<char>::length(kFileChecksumKey);
constexpr const char* kChecksumPlaceholder = "................";
// The data checksum's metadata key on the "log_odds" grid, by format version.
constexpr const char* kDataChecksumKeyV1 = "checksum_fnv1a64";
constexpr const char* kDataChecksumKey = "checksum_xxh3_64";
// OpenVDB writes a metadata entry as: name (uint32 length + bytes), type name (uint32 length +
// "string"), value (uint32 length + bytes). The value digits start this far after the name.
constexpr size_t kChecksumValueOffset = 4 + 6 + 4;

// The first file-checksum key in `text` (either version's) and the hash it names.
struct ChecksumKeyAt {
  size_t at = std::string::npos;  // offset of the key, npos if none
  bool fnv = false;               // the version-1 key (FNV-1a 64), else XXH3-64
};
ChecksumKeyAt findChecksumKey(std::string_view text) {
  const size_t v2 = text.find(kFileChecksumKey), v1 = text.find(kFileChecksumKeyV1);
  if (v1 < v2) return {v1, true};
  return {v2, false};
}

// Stamps the file checksum into a written file. The file is mapped read-only and hashed in place,
// its 16 digits hashed as the placeholder whatever they hold, and the digits written with pwrite:
// no copy of the file in memory (reading back a 31 MB map was ~0.4 s per 1 000 frames of `sonarmap
// map`, docs/performance.md §11).
void stampFileChecksumAs(const std::string& file, const std::string& name) {
  const int fd = ::open(file.c_str(), O_RDWR | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(name + ": cannot open to write the file checksum: " + std::strerror(errno));
  struct Close {
    int fd;
    ~Close() { ::close(fd); }
  } close_fd{fd};
  struct stat st {};
  if (::fstat(fd, &st) != 0) throw std::runtime_error(name + ": cannot stat to write the file checksum: " + std::strerror(errno));
  const auto size = static_cast<size_t>(st.st_size);
  const std::string missing = name + ": no '" + std::string(kFileChecksumKey) + "' metadata to stamp";
  if (size == 0) throw std::runtime_error(missing);
  void* mapped = ::mmap(nullptr, size, PROT_READ, MAP_SHARED, fd, 0);
  if (mapped == MAP_FAILED) throw std::runtime_error(name + ": cannot map to write the file checksum: " + std::strerror(errno));
  struct Unmap {
    void* p;
    size_t n;
    ~Unmap() { ::munmap(p, n); }
  } unmap{mapped, size};
  const char* bytes = static_cast<const char*>(mapped);
  const ChecksumKeyAt key = findChecksumKey(std::string_view(bytes, size));
  if (key.at == std::string::npos) throw std::runtime_error(missing);
  const size_t pos = key.at + kFileChecksumKeySize + kChecksumValueOffset;
  if (pos + 16 > size) throw std::runtime_error(missing);
  // Every byte of the file, the 16 digits read as the placeholder (as verifyMapFileChecksum reads them).
  std::uint64_t hash = 0;
  if (key.fnv) {
    Fnv f;
    f.bytes(bytes, pos);
    f.bytes(kChecksumPlaceholder, 16);
    f.bytes(bytes + pos + 16, size - pos - 16);
    hash = f.digest();
  } else {
    Xxh3 x;
    x.bytes(bytes, pos);
    x.bytes(kChecksumPlaceholder, 16);
    x.bytes(bytes + pos + 16, size - pos - 16);
    hash = x.digest();
  }
  const std::string digits = hex64(hash);
  if (::pwrite(fd, digits.data(), 16, static_cast<off_t>(pos)) != 16)
    throw std::runtime_error(name + ": cannot write the file checksum: " + std::strerror(errno));
}

std::uint64_t physicalMemoryBytes() {
  const long pages = ::sysconf(_SC_PHYS_PAGES), page = ::sysconf(_SC_PAGESIZE);
  return pages > 0 && page > 0 ? static_cast<std::uint64_t>(pages) * static_cast<std::uint64_t>(page) : std::uint64_t{1} << 34;
}

#ifdef SONARMAP_FUZZING
constexpr bool kFuzzingBuild = true;  // fuzz builds skip both checksums (fuzz/README.md)
#else
constexpr bool kFuzzingBuild = false;
#endif

bool isStored(const map::OccupancyVoxel& v) { return v.observations != 0 || std::bit_cast<std::uint32_t>(v.log_odds) != 0; }


void initializeOpenVdb() {
  static std::once_flag once;
  std::call_once(once, [] { openvdb::initialize(); });
}

using detail::sortedBlocks;  // the deterministic block order (by index: x, then y, then z)

openvdb::math::Transform::Ptr voxelTransform(double voxel_size) {
  auto t = openvdb::math::Transform::createLinearTransform(voxel_size);
  t->postTranslate(openvdb::Vec3d(0.5 * voxel_size));  // index (i,j,k) ↦ centre ((i,j,k) + ½)·size
  return t;
}

bool inCoordRange(const map::Index3& i) {
  constexpr std::int64_t kLimit = std::numeric_limits<std::int32_t>::max() / 2;
  return std::abs(i.x()) <= kLimit && std::abs(i.y()) <= kLimit && std::abs(i.z()) <= kLimit;
}

openvdb::Coord toCoord(const map::Index3& i, const std::string& path) {
  if (!inCoordRange(i)) throw std::runtime_error(path + ": voxel index out of OpenVDB's 32-bit coordinate range");
  return openvdb::Coord(static_cast<std::int32_t>(i.x()), static_cast<std::int32_t>(i.y()), static_cast<std::int32_t>(i.z()));
}

// The data checksum's byte sequence (the same for both versions but the version number it starts
// with): the version, the map parameters, the block count, then per block in index order its index
// and every voxel's (log-odds bits, count), all little-endian.
template <class Hash>
std::uint64_t hashMap(const map::OccupancyMap& map, int version) {
  const auto& c = map.config();
  Hash hash;
  hash.u32(static_cast<std::uint32_t>(version));
  hash.f64(c.voxel_size);
  hash.u32(static_cast<std::uint32_t>(c.block_size));
  hash.f64(c.clamp_low);
  hash.f64(c.clamp_high);
  hash.f64(c.occupancy_threshold);
  hash.f64(c.threshold_lambda);
  const auto blocks = sortedBlocks(map);
  hash.u64(blocks.size());
  // A voxel in memory is (float, uint32) without padding: on a little-endian machine its bytes are
  // the sequence above, so a block's voxels are hashed as they lie.
  constexpr bool kVoxelsAsStored = std::endian::native == std::endian::little && sizeof(map::OccupancyVoxel) == 8 &&
                                   offsetof(map::OccupancyVoxel, log_odds) == 0 && offsetof(map::OccupancyVoxel, observations) == 4;
  for (const auto& [b, block] : blocks) {
    for (int a = 0; a < 3; ++a) hash.u64(static_cast<std::uint64_t>(b[a]));
    const auto& voxels = block->voxels();
    if constexpr (kVoxelsAsStored) {
      hash.bytes(voxels.data(), voxels.size() * sizeof(map::OccupancyVoxel));
    } else {
      for (const auto& v : voxels) {
        hash.u32(std::bit_cast<std::uint32_t>(v.log_odds));
        hash.u32(v.observations);
      }
    }
  }
  return hash.digest();
}

// The data checksum of format `version` (1: FNV-1a 64, 2: XXH3-64).
std::uint64_t mapChecksumOfVersion(const map::OccupancyMap& map, int version) {
  return version == 1 ? hashMap<Fnv>(map, 1) : hashMap<Xxh3>(map, version);
}

}  // namespace

std::uint64_t mapChecksum(const map::OccupancyMap& map) { return mapChecksumOfVersion(map, kMapFormatVersion); }

namespace {


// The stored voxels (isStored) of one OpenVDB leaf (8³ voxels at an origin that is a multiple of 8),
// in the map's memory order, with their offsets in the leaf (LeafNode::coordToOffset).
struct LeafVoxels {
  static constexpr int kSize = 512;
  int count = 0;
  openvdb::Index offset[kSize];
  const map::OccupancyVoxel* voxel[kSize];
};

// Calls fn(leaf origin, its stored voxels) for every OpenVDB leaf that holds a stored voxel of the
// map, each once. Filling the grids' leaves directly gives the same trees as setting every voxel
// through an accessor (the same leaves: exactly those with a stored voxel; the same values and
// active masks) without descending the tree per voxel: for a block size that is a multiple of 8 a
// block is whole leaves; for smaller blocks (1, 2, 4) a leaf gathers the voxels of several blocks,
// so those go voxel by voxel into a leaf map. Throws like toCoord for a voxel index out of range.
template <class Fn>
void forEachStoredLeaf(const map::OccupancyMap& map, const std::string& path, Fn&& fn) {
  const auto& layer = map.layer();
  const int n = layer.blockSize();
  auto leaf = std::make_unique<LeafVoxels>();
  if (n % 8 == 0) {
    for (const auto& [bi, block] : layer.blocks()) {
      const map::Index3 origin = layer.blockOrigin(bi);
      for (int lz = 0; lz < n; lz += 8)
        for (int ly = 0; ly < n; ly += 8)
          for (int lx = 0; lx < n; lx += 8) {
            const map::Index3 first = origin + map::Index3(lx, ly, lz);
            // Both corners in range: every voxel between is (else each stored voxel is checked).
            const bool in_range = inCoordRange(first) && inCoordRange(first + map::Index3(7, 7, 7));
            leaf->count = 0;
            for (int z = 0; z < 8; ++z)
              for (int y = 0; y < 8; ++y)
                for (int x = 0; x < 8; ++x) {
                  const map::OccupancyVoxel& v = block->at(lx + x, ly + y, lz + z);
                  if (!isStored(v)) continue;
                  if (!in_range) toCoord(first + map::Index3(x, y, z), path);  // throws when out of range
                  leaf->offset[leaf->count] = static_cast<openvdb::Index>((x << 6) | (y << 3) | z);
                  leaf->voxel[leaf->count] = &v;
                  ++leaf->count;
                }
            // The origin of a leaf with a voxel in range fits in 32 bits (the range is half of it).
            if (leaf->count > 0)
              fn(openvdb::Coord(static_cast<std::int32_t>(first.x()), static_cast<std::int32_t>(first.y()),
                                static_cast<std::int32_t>(first.z())),
                 *leaf);
          }
    }
    return;
  }
  std::map<std::array<std::int32_t, 3>, std::vector<std::pair<openvdb::Index, const map::OccupancyVoxel*>>> leaves;
  for (const auto& [bi, block] : layer.blocks()) {
    const map::Index3 origin = layer.blockOrigin(bi);
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y)
        for (int x = 0; x < n; ++x) {
          const map::OccupancyVoxel& v = block->at(x, y, z);
          if (!isStored(v)) continue;
          const openvdb::Coord c = toCoord(origin + map::Index3(x, y, z), path);
          const openvdb::Coord o = c & ~openvdb::Int32(7);
          leaves[{o.x(), o.y(), o.z()}].emplace_back(openvdb::FloatTree::LeafNodeType::coordToOffset(c), &v);
        }
  }
  for (const auto& [o, voxels] : leaves) {
    leaf->count = 0;
    for (const auto& [offset, v] : voxels) {
      leaf->offset[leaf->count] = offset;
      leaf->voxel[leaf->count] = v;
      ++leaf->count;
    }
    fn(openvdb::Coord(o[0], o[1], o[2]), *leaf);
  }
}

// The log-odds and observation trees of a map whose blocks are whole OpenVDB leaves (block size a
// multiple of 8): the trees forEachStoredLeaf's callback would build (the same leaves, values and
// active masks; test MapFile.LeafFilledGridsEqualGridsSetVoxelByVoxel), in one pass per leaf. A
// voxel that is not stored has all-zero bits, which is the grids' background (0.0f, 0), so every
// voxel of a leaf with a stored one is copied without a branch; the active mask is built as words
// (offset x·64 + y·8 + z: word x, bit y·8 + z) and given to both leaves. Returns the stored count.
std::int64_t fillWholeLeaves(const map::OccupancyMap& map, const std::string& path, openvdb::FloatTree& log_odds,
                             openvdb::Int32Tree& observations) {
  static_assert(openvdb::util::NodeMask<3>::WORD_COUNT == 8);
  const auto& layer = map.layer();
  const int n = layer.blockSize();
  std::int64_t stored = 0;
  for (const auto& [bi, block] : layer.blocks()) {
    const map::Index3 origin = layer.blockOrigin(bi);
    const map::OccupancyVoxel* voxels = block->data();
    for (int lz = 0; lz < n; lz += 8)
      for (int ly = 0; ly < n; ly += 8)
        for (int lx = 0; lx < n; lx += 8) {
          std::uint64_t words[8] = {};
          for (int z = 0; z < 8; ++z)
            for (int y = 0; y < 8; ++y) {
              const map::OccupancyVoxel* row = voxels + (static_cast<std::size_t>(lz + z) * n + static_cast<std::size_t>(ly + y)) * n + lx;
              for (int x = 0; x < 8; ++x) words[x] |= std::uint64_t{isStored(row[x])} << (y * 8 + z);
            }
          std::uint64_t any = 0;
          for (std::uint64_t w : words) any |= w;
          if (any == 0) continue;
          const map::Index3 first = origin + map::Index3(lx, ly, lz);
          if (!(inCoordRange(first) && inCoordRange(first + map::Index3(7, 7, 7)))) {
            // Some voxel of the leaf is out of range: throw (as toCoord) if a stored one is.
            for (int x = 0; x < 8; ++x)
              for (int b = 0; b < 64; ++b)
                if ((words[x] >> b) & 1u) toCoord(first + map::Index3(x, b >> 3, b & 7), path);
          }
          // The origin of a leaf with a voxel in range fits in 32 bits (the range is half of it).
          const openvdb::Coord leaf_origin(static_cast<std::int32_t>(first.x()), static_cast<std::int32_t>(first.y()),
                                           static_cast<std::int32_t>(first.z()));
          openvdb::FloatTree::LeafNodeType* lo_leaf = log_odds.touchLeaf(leaf_origin);
          openvdb::Int32Tree::LeafNodeType* ob_leaf = observations.touchLeaf(leaf_origin);
          float* lo = lo_leaf->buffer().data();
          std::int32_t* ob = ob_leaf->buffer().data();
          for (int z = 0; z < 8; ++z)
            for (int y = 0; y < 8; ++y) {
              const map::OccupancyVoxel* row = voxels + (static_cast<std::size_t>(lz + z) * n + static_cast<std::size_t>(ly + y)) * n + lx;
              for (int x = 0; x < 8; ++x) {
                const openvdb::Index offset = static_cast<openvdb::Index>((x << 6) | (y << 3) | z);
                lo[offset] = row[x].log_odds;
                ob[offset] = std::bit_cast<std::int32_t>(row[x].observations);
              }
            }
          openvdb::util::NodeMask<3> mask;
          for (int x = 0; x < 8; ++x) {
            mask.getWord<std::uint64_t>(static_cast<openvdb::Index>(x)) = words[x];
            stored += std::popcount(words[x]);
          }
          lo_leaf->setValueMask(mask);
          ob_leaf->setValueMask(mask);
        }
  }
  return stored;
}

openvdb::GridPtrVec mapToGrids(const map::OccupancyMap& map, const std::string& path, bool probability_grid) {
  initializeOpenVdb();
  const auto& c = map.config();
  const auto& layer = map.layer();
  auto log_odds = openvdb::FloatGrid::create(0.0f);
  auto observations = openvdb::Int32Grid::create(0);
  auto blocks = openvdb::BoolGrid::create(false);
  log_odds->setName("log_odds");
  observations->setName("observations");
  blocks->setName("blocks");
  log_odds->setTransform(voxelTransform(c.voxel_size));
  observations->setTransform(voxelTransform(c.voxel_size));
  blocks->setTransform(voxelTransform(c.voxel_size * c.block_size));
  auto ba = blocks->getAccessor();
  std::int64_t stored = 0;
  for (const auto& [bi, block] : layer.blocks()) ba.setValueOn(toCoord(bi, path), true);
  if (layer.blockSize() % 8 == 0) {
    stored = fillWholeLeaves(map, path, log_odds->tree(), observations->tree());
  } else {
    forEachStoredLeaf(map, path, [&](const openvdb::Coord& origin, const LeafVoxels& voxels) {
      openvdb::FloatTree::LeafNodeType* lo = log_odds->tree().touchLeaf(origin);
      openvdb::Int32Tree::LeafNodeType* ob = observations->tree().touchLeaf(origin);
      for (int k = 0; k < voxels.count; ++k) {
        const map::OccupancyVoxel& v = *voxels.voxel[k];
        lo->setValueOn(voxels.offset[k], v.log_odds);
        ob->setValueOn(voxels.offset[k], std::bit_cast<std::int32_t>(v.observations));
      }
      stored += voxels.count;
    });
  }
  log_odds->insertMeta("sonarmap_format", openvdb::StringMetadata(kMapFormat));
  log_odds->insertMeta("sonarmap_format_version", openvdb::Int32Metadata(kMapFormatVersion));
  log_odds->insertMeta("voxel_size_m", openvdb::DoubleMetadata(c.voxel_size));
  log_odds->insertMeta("block_size", openvdb::Int32Metadata(c.block_size));
  log_odds->insertMeta("clamp_low", openvdb::DoubleMetadata(c.clamp_low));
  log_odds->insertMeta("clamp_high", openvdb::DoubleMetadata(c.clamp_high));
  log_odds->insertMeta("occupancy_threshold", openvdb::DoubleMetadata(c.occupancy_threshold));
  log_odds->insertMeta("threshold_lambda", openvdb::DoubleMetadata(c.threshold_lambda));
  log_odds->insertMeta("stored_voxels", openvdb::Int64Metadata(stored));
  log_odds->insertMeta("block_count", openvdb::Int64Metadata(static_cast<std::int64_t>(layer.blockCount())));
  log_odds->insertMeta(kDataChecksumKey, openvdb::StringMetadata(hex64(mapChecksum(map))));
  log_odds->setGridClass(openvdb::GRID_UNKNOWN);
  log_odds->setSaveFloatAsHalf(false);
  openvdb::GridPtrVec grids{log_odds, observations, blocks};
  if (probability_grid) {
    // For viewers (Houdini, Blender, ParaView): p = logistic(l) of the observed voxels.
    auto probability = openvdb::FloatGrid::create(0.0f);
    probability->setName("probability");
    probability->setTransform(voxelTransform(c.voxel_size));
    probability->setGridClass(openvdb::GRID_FOG_VOLUME);
    forEachStoredLeaf(map, path, [&](const openvdb::Coord& origin, const LeafVoxels& voxels) {
      openvdb::FloatTree::LeafNodeType* leaf = nullptr;
      for (int k = 0; k < voxels.count; ++k) {
        const map::OccupancyVoxel& v = *voxels.voxel[k];
        if (v.observations == 0) continue;
        if (!leaf) leaf = probability->tree().touchLeaf(origin);  // only leaves with an observed voxel
        leaf->setValueOn(voxels.offset[k], static_cast<float>(1.0 / (1.0 + std::exp(-static_cast<double>(v.log_odds)))));
      }
    });
    grids.push_back(probability);
  }
  return grids;
}

void writeGrids(const openvdb::GridPtrVec& grids, const std::string& path) {
  writeFileAtomicallyByName(path, [&](const std::string& tmp) {
    try {
      openvdb::io::File file(tmp);
      openvdb::MetaMap meta;
      meta.insertMeta("creator", openvdb::StringMetadata("sonarmap"));
      meta.insertMeta(kFileChecksumKey, openvdb::StringMetadata(kChecksumPlaceholder));
      file.write(grids, meta);
      file.close();
    } catch (const openvdb::Exception& e) {
      throw std::runtime_error(path + ": cannot write OpenVDB file: " + e.what());
    }
    stampFileChecksumAs(tmp, path);
  });
}

}  // namespace

void saveMap(const map::OccupancyMap& map, const std::string& path, const SaveMapOptions& options) {
  writeGrids(mapToGrids(map, path, options.probability_grid), path);
}

namespace {

template <class T, class MetaT>
T meta(const openvdb::GridBase& grid, const std::string& key, const std::string& path) {
  const auto m = grid.getMetadata<MetaT>(key);
  if (!m) throw std::runtime_error(path + ": not a sonarmap map file: grid 'log_odds' lacks metadata '" + key + "'");
  return m->value();
}

std::string coordText(const openvdb::Coord& c) {
  return "(" + std::to_string(c.x()) + ", " + std::to_string(c.y()) + ", " + std::to_string(c.z()) + ")";
}

}  // namespace

void requireReadableMapVersion(int version, const std::string& path) {
  if (version < kOldestMapFormatVersion || version > kMapFormatVersion)
    throw std::runtime_error(path + ": unsupported sonarmap map format version " + std::to_string(version) +
                             " (this build reads versions " + std::to_string(kOldestMapFormatVersion) + " to " +
                             std::to_string(kMapFormatVersion) + ")");
}

void verifyMapFileChecksum(const std::string& path) {
  constexpr size_t kChunk = size_t{1} << 20;
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open");
  const auto size = static_cast<size_t>(std::filesystem::file_size(path));
  char magic[4] = {};
  if (size < 8 || !in.read(magic, 4) || std::memcmp(magic, "\x20\x42\x44\x56", 4) != 0)
    throw std::runtime_error(path + ": not an OpenVDB file (bad magic number)");
  // Pass 1: where the 16 digits are (the first occurrence of a key, as stampFileChecksumAs finds it) and which
  // hash the key names.
  const size_t key_size = kFileChecksumKeySize;
  size_t pos = std::string::npos;
  bool fnv = false;
  {
    in.seekg(0);
    std::string window;
    size_t window_start = 0;  // file offset of window[0]
    std::vector<char> chunk(kChunk);
    while (pos == std::string::npos && in) {
      in.read(chunk.data(), static_cast<std::streamsize>(kChunk));
      const auto got = static_cast<size_t>(in.gcount());
      if (got == 0) break;
      window.append(chunk.data(), got);
      const ChecksumKeyAt k = findChecksumKey(window);
      if (k.at != std::string::npos) {
        pos = window_start + k.at + key_size + kChecksumValueOffset;
        fnv = k.fnv;
      } else if (window.size() >= key_size) {  // keep the tail a key could start in
        const size_t keep = key_size - 1;
        window_start += window.size() - keep;
        window.erase(0, window.size() - keep);
      }
    }
  }
  if (pos == std::string::npos || pos + 16 > size)
    throw std::runtime_error(path + ": not a sonarmap map file, or truncated/corrupt (no '" + std::string(kFileChecksumKey) +
                             "' or '" + kFileChecksumKeyV1 + "' metadata)");
  // Pass 2: the key's hash over every byte, the 16 digits read as the placeholder.
  in.clear();
  in.seekg(0);
  Fnv f;
  Xxh3 x;
  std::string stored;
  std::vector<char> chunk(kChunk);
  size_t offset = 0;
  while (offset < size) {
    in.read(chunk.data(), static_cast<std::streamsize>(std::min(kChunk, size - offset)));
    const auto got = static_cast<size_t>(in.gcount());
    if (got == 0) throw std::runtime_error(path + ": read failed");
    for (size_t i = 0; i < got; ++i) {
      const size_t at = offset + i;
      if (at >= pos && at < pos + 16) {
        stored.push_back(chunk[i]);
        chunk[i] = '.';
      }
    }
    if (fnv)
      f.bytes(chunk.data(), got);
    else
      x.bytes(chunk.data(), got);
    offset += got;
  }
  const std::string computed = hex64(fnv ? f.digest() : x.digest());
  if (stored != computed)
    throw std::runtime_error(path + ": file checksum mismatch (stored " + stored + ", computed " + computed +
                             "): the file is corrupt or truncated");
}

map::OccupancyMap loadMap(const std::string& path, int* format_version) {
  initializeOpenVdb();
  if (!std::filesystem::is_regular_file(path)) throw std::runtime_error(path + ": no such map file");
  if (!kFuzzingBuild) verifyMapFileChecksum(path);  // fuzz builds let mutated files reach the decoder
  openvdb::GridPtrVecPtr grids;
  try {
    openvdb::io::File file(path);
    file.open(/*delayLoad=*/false);
    grids = file.getGrids();
    file.close();
  } catch (const std::exception& e) {
    throw std::runtime_error(path + ": cannot read OpenVDB file (corrupt or not a map): " + e.what());
  }
  openvdb::FloatGrid::Ptr log_odds;
  openvdb::Int32Grid::Ptr observations;
  openvdb::BoolGrid::Ptr blocks;
  for (const auto& g : *grids) {
    if (g->getName() == "log_odds") log_odds = openvdb::gridPtrCast<openvdb::FloatGrid>(g);
    if (g->getName() == "observations") observations = openvdb::gridPtrCast<openvdb::Int32Grid>(g);
    if (g->getName() == "blocks") blocks = openvdb::gridPtrCast<openvdb::BoolGrid>(g);
  }
  if (!log_odds || !observations || !blocks)
    throw std::runtime_error(path + ": not a sonarmap map file: needs grids 'log_odds' (float), 'observations' (int32) and 'blocks' (bool)");
  const std::string format = meta<std::string, openvdb::StringMetadata>(*log_odds, "sonarmap_format", path);
  if (format != kMapFormat) throw std::runtime_error(path + ": not a sonarmap map file (format '" + format + "')");
  const int version = meta<int, openvdb::Int32Metadata>(*log_odds, "sonarmap_format_version", path);
  requireReadableMapVersion(version, path);
  map::OccupancyMapConfig c;
  c.voxel_size = meta<double, openvdb::DoubleMetadata>(*log_odds, "voxel_size_m", path);
  c.block_size = meta<int, openvdb::Int32Metadata>(*log_odds, "block_size", path);
  c.clamp_low = meta<double, openvdb::DoubleMetadata>(*log_odds, "clamp_low", path);
  c.clamp_high = meta<double, openvdb::DoubleMetadata>(*log_odds, "clamp_high", path);
  c.occupancy_threshold = meta<double, openvdb::DoubleMetadata>(*log_odds, "occupancy_threshold", path);
  c.threshold_lambda = meta<double, openvdb::DoubleMetadata>(*log_odds, "threshold_lambda", path);
  // Versions 1 and 2 differ only in the checksums' hash (FNV-1a 64, XXH3-64) and their keys.
  const std::string stored_checksum =
      meta<std::string, openvdb::StringMetadata>(*log_odds, version == 1 ? kDataChecksumKeyV1 : kDataChecksumKey, path);
  const std::int64_t stored_voxels = meta<std::int64_t, openvdb::Int64Metadata>(*log_odds, "stored_voxels", path);

  std::optional<map::OccupancyMap> result;
  try {
    result.emplace(c);
  } catch (const std::invalid_argument& e) {
    throw std::runtime_error(path + ": corrupt map parameters: " + e.what());
  }
  map::OccupancyMap& m = *result;
  auto& layer = m.layer();
  // Counts first, allocation after: a few bytes of OpenVDB tiles can stand for billions of active
  // voxels, so the file's counts must agree and the blocks must fit in memory before any is made.
  const std::int64_t block_count = meta<std::int64_t, openvdb::Int64Metadata>(*log_odds, "block_count", path);
  if (block_count < 0 || blocks->activeVoxelCount() != static_cast<openvdb::Index64>(block_count))
    throw std::runtime_error(path + ": corrupt map: grid 'blocks' has " + std::to_string(blocks->activeVoxelCount()) +
                             " active blocks, the metadata 'block_count' says " + std::to_string(block_count));
  if (log_odds->activeVoxelCount() != static_cast<openvdb::Index64>(stored_voxels) ||
      observations->activeVoxelCount() != static_cast<openvdb::Index64>(stored_voxels))
    throw std::runtime_error(path + ": corrupt map: voxel counts of 'log_odds' (" + std::to_string(log_odds->activeVoxelCount()) +
                             ") and 'observations' (" + std::to_string(observations->activeVoxelCount()) +
                             ") do not match the stored count " + std::to_string(stored_voxels));
  const long double needed = static_cast<long double>(block_count) * static_cast<long double>(blockMemoryBytes(c.block_size));
  const long double available = static_cast<long double>(physicalMemoryBytes());
  if (needed > available)
    throw std::runtime_error(path + ": map of " + std::to_string(block_count) + " blocks of " + std::to_string(c.block_size) +
                             "³ voxels needs " + std::to_string(static_cast<double>(needed / (1024.0L * 1024 * 1024))) +
                             " GiB, more than this machine's " +
                             std::to_string(static_cast<double>(available / (1024.0L * 1024 * 1024))) + " GiB: refused before loading");
  // saveMap writes one active voxel per block, never a tile; a tile would allocate one block for many.
  if (blocks->tree().activeTileCount() != 0)
    throw std::runtime_error(path + ": corrupt map: grid 'blocks' holds " + std::to_string(blocks->tree().activeTileCount()) +
                             " active tiles (a map file has one active voxel per block)");
  for (auto it = blocks->cbeginValueOn(); it; ++it) {
    const openvdb::Coord b = it.getCoord();
    layer.allocateBlock(map::Index3(b.x(), b.y(), b.z()));
  }
  auto oa = observations->getConstAccessor();
  for (auto it = log_odds->cbeginValueOn(); it; ++it) {
    const openvdb::Coord xyz = it.getCoord();
    std::int32_t count = 0;
    if (!oa.probeValue(xyz, count))
      throw std::runtime_error(path + ": corrupt map: voxel " + coordText(xyz) + " has a log-odds but no observation count");
    map::OccupancyVoxel* v = layer.findVoxel(map::Index3(xyz.x(), xyz.y(), xyz.z()));
    if (!v) throw std::runtime_error(path + ": corrupt map: voxel " + coordText(xyz) + " lies outside every stored block");
    v->log_odds = *it;
    v->observations = std::bit_cast<std::uint32_t>(count);
  }
  const std::string checksum = hex64(mapChecksumOfVersion(m, version));
  if (checksum != stored_checksum && !kFuzzingBuild)
    throw std::runtime_error(path + ": checksum mismatch (stored " + stored_checksum + ", computed " + checksum +
                             "): the file is corrupt");
  if (format_version) *format_version = version;
  return std::move(*result);
}

void stampFileChecksum(const std::string& path) { stampFileChecksumAs(path, path); }

std::size_t blockMemoryBytes(int block_size) {
  const std::size_t voxels = static_cast<std::size_t>(block_size) * static_cast<std::size_t>(block_size) * static_cast<std::size_t>(block_size);
  // Voxel array + the Block object (index, size, vector header) + one unordered_map node
  // (key, unique_ptr, next pointer, cached hash) + one bucket pointer.
  const std::size_t node = sizeof(map::Index3) + sizeof(void*) * 3;
  return voxels * sizeof(map::OccupancyVoxel) + sizeof(map::Block<map::OccupancyVoxel>) + node + sizeof(void*);
}

MapSummary summarizeMap(const map::OccupancyMap& map) {
  MapSummary s;
  const auto& layer = map.layer();
  s.blocks = layer.blockCount();
  s.allocated_voxels = layer.voxelCount();
  const double vs = layer.voxelSize();
  const int n = layer.blockSize();
  // Per block, the integer bounds of its observed voxels; the box is extended by their extreme cubes
  // only: i·vs is monotone in i, so this is the box of every observed voxel's cube, the same doubles
  // (`sonarmap map` summarizes the whole map twice; per voxel that was ~5 % of the lakebed run).
  for (const auto& [bi, block] : layer.blocks()) {
    const map::Index3 origin = layer.blockOrigin(bi);
    map::Index3 lo(n, n, n), hi(-1, -1, -1);
    const map::OccupancyVoxel* v = block->data();
    // Counted without a branch per voxel (classify's three cases as 0/1 sums: the same counts, NaN
    // log-odds included, which classify calls unknown); a row's observed x range is looked for only
    // in a row with an observed voxel, from both ends.
    const float occupied = map.occupiedLogOdds();
    for (int z = 0; z < n; ++z)
      for (int y = 0; y < n; ++y, v += n) {
        std::size_t seen = 0, occ = 0, fr = 0;
        for (int x = 0; x < n; ++x) {
          const bool observed = v[x].observations != 0;
          seen += observed;
          const bool is_occupied = v[x].log_odds >= occupied;  // classify's order: occupied first
          occ += observed & is_occupied;
          fr += observed & !is_occupied & (v[x].log_odds <= -occupied);
        }
        if (seen == 0) continue;
        s.observed += seen;
        s.occupied += occ;
        s.free += fr;
        s.unknown_observed += seen - occ - fr;
        int first = 0, last = n - 1;
        while (v[first].observations == 0) ++first;
        while (v[last].observations == 0) --last;
        lo = lo.cwiseMin(map::Index3(first, y, z));
        hi = hi.cwiseMax(map::Index3(last, y, z));
      }
    if (hi.x() < 0) continue;
    s.observed_box.extend((origin + lo).cast<double>() * vs);
    s.observed_box.extend(((origin + hi).cast<double>().array() + 1.0).matrix() * vs);
  }
  s.memory_bytes = s.blocks * blockMemoryBytes(layer.blockSize());
  return s;
}

}  // namespace sonarmap::io
