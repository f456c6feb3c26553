#pragma once
// map_file_fuzz only: OpenVDB 10.0's io::bloscFromStream (Compression.cc) reads a chunk stored
// uncompressed with `is.read(data, -numCompressedBytes)` BEFORE it checks that this length equals
// the buffer's size, so a damaged length overflows the buffer (heap-buffer-overflow in the istream's
// memcpy; found by this target, docs/fuzzing.md run 4). Later OpenVDB releases check first.
// Production builds cannot get there by accident: they verify the file checksum before OpenVDB reads
// a byte, and fuzz builds skip it (SONARMAP_FUZZING) so that mutations reach the decoder.
//
// So that fuzzing goes on exploring sonarmap's checks instead of stopping at this known upstream bug,
// this definition takes the place of OpenVDB's for the grid readers sonarmap instantiates (the
// templates of openvdb/io/Compression.h call it; a definition in the fuzz executable binds first).
// It does the missing check, then rewinds and hands the stream to the real function.
#include <dlfcn.h>

#include <cstdint>
#include <istream>
#include <string>

#include <openvdb/Exceptions.h>
#include <openvdb/version.h>

// Only the release it was found and checked in (Debian 12's), whose namespace is v10_0 (the mangled
// name below); any other OpenVDB keeps its own function, and the fuzzer reports it if it has the bug.
#if OPENVDB_LIBRARY_MAJOR_VERSION_NUMBER == 10 && OPENVDB_LIBRARY_MINOR_VERSION_NUMBER == 0 && OPENVDB_ABI_VERSION_NUMBER == 10
namespace openvdb {
OPENVDB_USE_VERSION_NAMESPACE
namespace OPENVDB_VERSION_NAME {
namespace io {

void bloscFromStream(std::istream& is, char* data, size_t numBytes) {
  using Real = void (*)(std::istream&, char*, size_t);
  static const Real real = reinterpret_cast<Real>(dlsym(RTLD_NEXT, "_ZN7openvdb5v10_02io15bloscFromStreamERSiPcm"));
  if (real == nullptr) __builtin_trap();  // cannot happen with OpenVDB 10.0 linked
  const std::istream::pos_type start = is.tellg();
  std::int64_t stored = 0;
  is.read(reinterpret_cast<char*>(&stored), sizeof stored);
  if (is.good() && stored <= 0 && static_cast<std::uint64_t>(-stored) != numBytes)
    OPENVDB_THROW(RuntimeError, "uncompressed blosc chunk of " + std::to_string(-stored) + " bytes, expected " +
                                    std::to_string(numBytes));
  is.clear();
  is.seekg(start);
  real(is, data, numBytes);
}

}  // namespace io
}  // namespace OPENVDB_VERSION_NAME
}  // namespace openvdb
#endif
