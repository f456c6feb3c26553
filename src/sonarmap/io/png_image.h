#pragma once
// Grey PNG images (8- or 16-bit) as polar images, and RGB PNGs for inspection output.
//
// Reading rules (docs/bad_input.md):
//   * grey, 1–16 bit, interlaced or not: read as stored (1/2/4-bit values are not rescaled);
//   * colour (RGB, palette), with or without alpha: accepted only when every pixel is grey
//     (R = G = B), as tools that save grey as RGB or with a grey palette write it; a real colour
//     pixel is an error naming the file and the pixel — a false-colour rendering is not sonar data;
//   * alpha is ignored by readGreyPng (readPngAlpha returns it);
//   * more than kMaxPngPixels pixels or kMaxPngSide per side is refused before the image is
//     allocated; a corrupt or truncated file is an error naming the file.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "sonarmap/geometry/sonar.h"
#include "sonarmap/image/polar_image.h"

namespace sonarmap::io {

// Limits of what sonarmap reads as a PNG: far above any sonar image (the largest real one here is
// 703 × 256), far below what would exhaust memory (2^26 pixels = 256 MiB as float).
inline constexpr std::uint32_t kMaxPngSide = 65535;
inline constexpr std::uint64_t kMaxPngPixels = std::uint64_t{1} << 26;
inline constexpr std::uint64_t kMaxPngFileBytes = std::uint64_t{1} << 30;

struct GreyPng {
  PolarImage image;  // rows × cols, raw intensity values
  int bit_depth = 8;
};

// Reads a PNG under the rules above. Throws std::runtime_error naming the file.
GreyPng readGreyPng(const std::string& path);
// The same from bytes in memory; `name` stands for the file in errors (also the fuzz entry point).
GreyPng decodeGreyPng(const std::uint8_t* data, std::size_t size, const std::string& name);
// Refuses an image that does not fit the sensor's declared bit depth: a 16-bit PNG for a sonar
// declared 8-bit (intensity_bits ≤ 8), or any value above 2^intensity_bits − 1 (e.g. a 12-bit sonar
// stored in 16 bits must stay below 4096). Throws std::runtime_error naming the file, the image's
// and the declared bit depth.
void requireSensorBitDepth(const GreyPng& png, const std::string& path, const SonarDescription& sonar);
// Reads only the alpha channel (0–255; 255 where the file has none), for annotation masks.
PolarImage readPngAlpha(const std::string& path);

// Values are rounded and clamped into the bit depth's range. Written atomically.
void writeGreyPng(const std::string& path, const PolarImage& image, int bit_depth);
// rgb: rows × cols × 3 bytes, row 0 at the top. Written atomically.
void writeRgbPng(const std::string& path, int rows, int cols, const std::vector<std::uint8_t>& rgb);
// The same image as the bytes of a PNG file in memory (e.g. for a data: URL in report.html).
std::vector<std::uint8_t> encodeRgbPng(int rows, int cols, const std::vector<std::uint8_t>& rgb);

}  // namespace sonarmap::io
