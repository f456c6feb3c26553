#pragma once
// Base64 (RFC 4648, with padding) for embedding binary data in report.html: PNG files as data: URLs
// and float arrays the page decodes. PNG encoding itself is io::encodeRgbPng.
#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace sonarmap::report {

std::string base64(const std::vector<std::uint8_t>& bytes);
std::string base64(const void* data, std::size_t size);

}  // namespace sonarmap::report
