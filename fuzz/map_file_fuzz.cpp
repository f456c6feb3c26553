// libFuzzer target: any byte string as a sonarmap map file (io/map_file.h), through a scratch file
// (OpenVDB reads files). Fuzz builds skip the file and data checksums (SONARMAP_FUZZING) so that
// mutations reach the OpenVDB decoder and sonarmap's consistency checks. Allowed outcomes: a map, or
// std::runtime_error naming the file.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string_view>

#include "fuzz_common.h"
#include "sonarmap/io/map_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string path = sonarmap::fuzz::scratchDir() + "/map.vdb";
  sonarmap::fuzz::writeFile(path, std::string_view(reinterpret_cast<const char*>(data), size));
  try {
    const sonarmap::map::OccupancyMap m = sonarmap::io::loadMap(path);
    (void)sonarmap::io::summarizeMap(m);
  } catch (const std::runtime_error&) {
  }
  return 0;
}
