#include "sonarmap/io/block_store_directory.h"

#include <bit>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "sonarmap/io/atomic_file.h"

namespace sonarmap::io {
namespace {

static_assert(std::endian::native == std::endian::little, "the block file format is little-endian");
constexpr char kMagic[8] = {'S', 'M', 'B', 'L', 'O', 'C', 'K', '1'};

std::uint64_t fnv1a(const char* data, std::size_t n) {
  std::uint64_t h = 14695981039346656037ULL;
  for (std::size_t i = 0; i < n; ++i) {
    h ^= static_cast<unsigned char>(data[i]);
    h *= 1099511628211ULL;
  }
  return h;
}

template <class T>
void put(std::string& out, T v) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  out.append(b, sizeof(T));
}

template <class T>
T get(const std::string& in, std::size_t& pos) {
  T v;
  std::memcpy(&v, in.data() + pos, sizeof(T));
  pos += sizeof(T);
  return v;
}

}  // namespace

DirectoryBlockStore::DirectoryBlockStore(std::string directory) : directory_(std::move(directory)) {
  std::error_code ec;
  std::filesystem::create_directories(directory_, ec);
  if (ec) throw std::runtime_error(directory_ + ": cannot create the block store directory: " + ec.message());
}

std::string DirectoryBlockStore::pathOf(std::size_t layer, const map::Index3& i) const {
  return directory_ + "/layer" + std::to_string(layer) + "/" + std::to_string(i.x()) + "_" + std::to_string(i.y()) + "_" +
         std::to_string(i.z()) + ".block";
}

void DirectoryBlockStore::save(std::size_t layer, const map::Index3& index, const std::vector<map::OccupancyVoxel>& voxels) {
  std::string bytes(kMagic, sizeof(kMagic));
  put<std::uint64_t>(bytes, layer);
  put<std::int64_t>(bytes, index.x());
  put<std::int64_t>(bytes, index.y());
  put<std::int64_t>(bytes, index.z());
  put<std::uint64_t>(bytes, voxels.size());
  for (const auto& v : voxels) {
    put<float>(bytes, v.log_odds);
    put<std::uint32_t>(bytes, v.observations);
  }
  put<std::uint64_t>(bytes, fnv1a(bytes.data(), bytes.size()));
  const std::string path = pathOf(layer, index);
  std::error_code ec;
  std::filesystem::create_directories(std::filesystem::path(path).parent_path(), ec);
  if (ec) throw std::runtime_error(path + ": cannot create its directory: " + ec.message());
  writeFileAtomically(path, [&](std::ostream& o) { o.write(bytes.data(), static_cast<std::streamsize>(bytes.size())); });
}

bool DirectoryBlockStore::load(std::size_t layer, const map::Index3& index, std::vector<map::OccupancyVoxel>& voxels) {
  const std::string path = pathOf(layer, index);
  std::ifstream in(path, std::ios::binary | std::ios::ate);
  if (!in) return false;
  const std::streamoff size = in.tellg();
  std::string bytes(size > 0 ? static_cast<std::size_t>(size) : 0, '\0');
  in.seekg(0);
  if (!in.read(bytes.data(), static_cast<std::streamsize>(bytes.size())))
    throw std::runtime_error(path + ": cannot read the block file");
  const auto bad = [&](const std::string& why) { throw std::runtime_error(path + ": not a valid block file: " + why); };
  constexpr std::size_t kHeader = sizeof(kMagic) + 5 * 8;
  if (bytes.size() < kHeader + 8) bad("too short (" + std::to_string(bytes.size()) + " bytes)");
  if (std::memcmp(bytes.data(), kMagic, sizeof(kMagic)) != 0) bad("wrong magic (expected SMBLOCK1)");
  std::size_t pos = sizeof(kMagic);
  const auto file_layer = get<std::uint64_t>(bytes, pos);
  map::Index3 file_index;
  for (int a = 0; a < 3; ++a) file_index[a] = get<std::int64_t>(bytes, pos);  // in order (not as constructor arguments)
  const auto n = get<std::uint64_t>(bytes, pos);
  if (file_layer != layer || file_index != index) bad("its layer or block index differs from its name");
  if (n > (bytes.size() - kHeader - 8) / 8 || bytes.size() != kHeader + 8 * n + 8)
    bad("size " + std::to_string(bytes.size()) + " bytes does not match its " + std::to_string(n) + " voxels");
  std::size_t sum_pos = kHeader + 8 * n;
  if (get<std::uint64_t>(bytes, sum_pos) != fnv1a(bytes.data(), kHeader + 8 * n)) bad("checksum mismatch");
  voxels.resize(n);
  for (auto& v : voxels) {
    v.log_odds = get<float>(bytes, pos);
    v.observations = get<std::uint32_t>(bytes, pos);
  }
  return true;
}

void DirectoryBlockStore::erase(std::size_t layer, const map::Index3& index) {
  std::error_code ec;
  std::filesystem::remove(pathOf(layer, index), ec);  // a file that cannot go is merely stale: never read again
}

}  // namespace sonarmap::io
