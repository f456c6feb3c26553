// libFuzzer target: any byte string through the PNG decoder (io/png_image.h). Allowed outcomes: a
// grey image of the header's size, or std::runtime_error naming the input. Fuzz builds ignore PNG
// CRCs (SONARMAP_FUZZING), so mutations reach the decoder instead of failing the chunk checksum.
// Differential: whenever the libdeflate fast path (io/detail/png_grey_fast.h) accepts an input,
// libpng alone must accept it too and decode the same bit depth and samples.
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "sonarmap/io/detail/png_grey_fast.h"
#include "sonarmap/io/png_image.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const sonarmap::io::GreyPng png = sonarmap::io::decodeGreyPng(data, size, "fuzz");
    if (png.bit_depth != 8 && png.bit_depth != 16) __builtin_trap();
    const float limit = png.bit_depth == 8 ? 255.0f : 65535.0f;
    for (float v : png.image.data())
      if (!(v >= 0.0f && v <= limit)) __builtin_trap();
  } catch (const std::runtime_error&) {
    // The documented failure mode; anything else escapes and is reported as a crash.
  }
  sonarmap::io::GreyPng fast;
  if (sonarmap::io::detail::decodeGreyPngFast(data, size, fast)) {
    sonarmap::io::GreyPng reference;
    try {
      reference = sonarmap::io::detail::decodeGreyPngWithLibpng(data, size, "fuzz");
    } catch (const std::runtime_error&) {
      __builtin_trap();  // the fast path accepted a file libpng refuses
    }
    if (reference.bit_depth != fast.bit_depth || !(reference.image == fast.image)) __builtin_trap();
  }
  return 0;
}
