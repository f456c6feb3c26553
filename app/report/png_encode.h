#pragma once
// PNG images encoded in memory (for embedding in report.html as data: URLs).
#include <cstdint>
#include <string>
#include <vector>

namespace sonarmap::report {

// rgb: rows × cols × 3 bytes, row 0 at the top. Returns the PNG file's bytes.
std::vector<std::uint8_t> encodeRgbPng(int rows, int cols, const std::vector<std::uint8_t>& rgb);

std::string base64(const std::vector<std::uint8_t>& bytes);
std::string base64(const void* data, std::size_t size);

}  // namespace sonarmap::report
