// The real recordings the tests use, inside the checkout: <source>/tests/data (origin and licence of
// each folder in tests/data/README.md). A missing or empty file fails the test with a message that
// names it, before any test code can index into an empty buffer.
#pragma once

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace sonarmap::test {

// "<source>/tests/data/<relative>". Throws std::runtime_error (GoogleTest reports it as the test's
// failure) when the file or folder does not exist, so a checkout without its data fails loudly.
inline std::string testData(const std::string& relative) {
  const std::string path = std::string(SONARMAP_TEST_DATA_DIR) + "/" + relative;
  if (!std::filesystem::exists(path))
    throw std::runtime_error("test data missing: " + path + " (it belongs in the checkout's tests/data, see tests/data/README.md)");
  return path;
}

// The bytes of a test data file; throws if it is missing, unreadable or empty.
inline std::vector<std::uint8_t> readTestData(const std::string& relative) {
  const std::string path = testData(relative);
  std::ifstream in(path, std::ios::binary);
  std::vector<std::uint8_t> bytes{std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>()};
  if (!in.good() && !in.eof()) throw std::runtime_error("test data unreadable: " + path);
  if (bytes.empty()) throw std::runtime_error("test data empty: " + path);
  return bytes;
}

}  // namespace sonarmap::test
