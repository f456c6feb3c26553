// libFuzzer target: any byte string as a sonarmap map file (io/map_file.h), through a scratch file
// (OpenVDB reads files), read by both readers: io::loadMap (the whole map) and io::MapFileStream
// (slab by slab, what `sonarmap evaluate` uses; a small slab budget so that inputs cut many slabs).
// Fuzz builds skip the file and data checksums (SONARMAP_FUZZING) so that mutations reach the
// OpenVDB decoder and sonarmap's consistency checks. Allowed outcomes: a map, or std::runtime_error
// naming the file.
//
// OpenVDB's decoder allocates sizes read from the file (io::bloscFromStream, the strings of
// io::GridDescriptor::read) before sonarmap can check anything. A production build gets the memory or
// std::bad_alloc, which loadMap and MapFileStream report as "cannot read OpenVDB file"; under
// AddressSanitizer a throwing operator new aborts instead, and a few 1 GB strings exceed the fuzzer's
// memory limit. So this target replaces the global operator new/delete (not the aligned ones): a
// request above kMaxAllocation throws std::bad_alloc, everything else goes to malloc/free, which ASan
// still checks (overflows, use after free, leaks). A bad_alloc that reaches this function from
// sonarmap's own code is not caught below and stays a finding.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <new>
#include <stdexcept>
#include <string_view>

#include "fuzz_common.h"
#include "openvdb_blosc_guard.h"
#include "sonarmap/io/map_file.h"
#include "sonarmap/io/map_file_stream.h"

namespace {
// 32 MiB: inputs are at most 117 KB (-max_len, the seed), and sonarmap allocates per block (32 KB);
// larger caps let a few damaged length fields plus ASan's quarantine pass the 2 GiB -rss_limit_mb.
constexpr std::size_t kMaxAllocation = std::size_t{1} << 25;
void* allocate(std::size_t n) {
  if (n > kMaxAllocation) throw std::bad_alloc();
  void* p = std::malloc(n == 0 ? 1 : n);
  if (!p) throw std::bad_alloc();
  return p;
}
void* allocateNoThrow(std::size_t n) noexcept {
  return n > kMaxAllocation ? nullptr : std::malloc(n == 0 ? 1 : n);
}
}  // namespace

void* operator new(std::size_t n) { return allocate(n); }
void* operator new[](std::size_t n) { return allocate(n); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept { return allocateNoThrow(n); }
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept { return allocateNoThrow(n); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = sonarmap::fuzz::scratchDir() + "/map.vdb";
  sonarmap::fuzz::writeFile(path, std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    const sonarmap::map::OccupancyMap m = sonarmap::io::loadMap(path);
    (void)sonarmap::io::summarizeMap(m);
  } catch (const std::runtime_error&) {
  }
  try {
    const sonarmap::io::MapFileStream stream(path, /*max_voxels_per_slab=*/4096);
    std::size_t visited = 0;
    stream.forEachStoredVoxel([&](const sonarmap::map::Index3&, const sonarmap::map::OccupancyVoxel&) { ++visited; });
    if (visited != stream.storedVoxels()) __builtin_trap();  // the stream's own promise
  } catch (const std::runtime_error&) {
  }
  return 0;
}
