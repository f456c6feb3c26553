#pragma once
// A whole file read into memory, for the readers that parse it there (Oculus .raw, DIDSON JSON, learned
// model JSON, YAML). The error names the file.
#include <fstream>
#include <iterator>
#include <sstream>
#include <stdexcept>
#include <string>
#include <type_traits>
#include <utility>

namespace sonarmap::io::detail {

// Bytes: std::string or std::vector<std::uint8_t>. Throws std::runtime_error "PATH: cannot open" + what
// (e.g. " learned-model file") or "PATH: read error".
template <typename Bytes = std::string>
Bytes readWholeFile(const std::string& path, const std::string& what = "") {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error(path + ": cannot open" + what);
  if constexpr (std::is_same_v<Bytes, std::string>) {
    // Through the stream buffer: GCC 12 warns (-Wnull-dereference) on istreambuf_iterator into a string.
    std::ostringstream text;
    text << in.rdbuf();
    if (in.bad()) throw std::runtime_error(path + ": read error");
    return std::move(text).str();
  } else {
    Bytes bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    if (in.bad()) throw std::runtime_error(path + ": read error");
    return bytes;
  }
}

}  // namespace sonarmap::io::detail
