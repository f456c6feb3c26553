#include "sonarmap/io/atomic_file.h"

#include <fcntl.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <stdexcept>

namespace sonarmap::io {
namespace {

std::string errnoText() { return std::strerror(errno); }

// Creates a new, empty temporary beside `path` and returns its name. O_EXCL makes it ours alone:
// the name mixes the process id, a per-process counter (threads) and a random number (a reused pid
// after a crash), and a name that exists anyway is skipped, never shared or truncated.
std::string createTemporary(const std::string& path) {
  static std::atomic<unsigned> counter{0};
  thread_local std::mt19937_64 random{std::random_device{}()};
  for (int attempt = 0; attempt < 100; ++attempt) {
    const std::string tmp = path + ".tmp-" + std::to_string(::getpid()) + "-" + std::to_string(counter++) + "-" +
                            std::to_string(random() % 1000000);
    const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0666);  // the umask applies, as for any new file
    if (fd >= 0) {
      ::close(fd);
      return tmp;
    }
    if (errno != EEXIST) throw std::runtime_error(path + ": cannot create a temporary file beside it: " + errnoText());
  }
  throw std::runtime_error(path + ": cannot create a unique temporary file beside it");
}

// Flushes a file's data (or a directory's entries) to the device.
void syncPath(const std::string& p, int flags, const std::string& what, const std::string& path) {
  const int fd = ::open(p.c_str(), flags | O_CLOEXEC);
  if (fd < 0) throw std::runtime_error(path + ": cannot open " + what + " to sync it: " + errnoText());
  const int rc = ::fsync(fd);
  const std::string error = rc != 0 ? errnoText() : "";
  ::close(fd);
  if (rc != 0) throw std::runtime_error(path + ": fsync of " + what + " failed: " + error);
}

std::string directoryOf(const std::string& path) {
  const std::filesystem::path parent = std::filesystem::path(path).parent_path();
  return parent.empty() ? "." : parent.string();
}

}  // namespace

void writeFileAtomically(const std::string& path, const std::function<void(std::ostream&)>& write) {
  writeFileAtomicallyByName(path, [&](const std::string& tmp) {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw std::runtime_error(path + ": cannot open for writing");
    write(out);
    out.close();
    if (!out) throw std::runtime_error(path + ": write failed");
  });
}

void writeFileAtomicallyByName(const std::string& path, const std::function<void(const std::string&)>& write) {
  const std::string tmp = createTemporary(path);
  try {
    write(tmp);
    syncPath(tmp, O_RDONLY, "the temporary file", path);  // the data is on disk before the name points at it
    if (::rename(tmp.c_str(), path.c_str()) != 0) throw std::runtime_error(path + ": cannot replace file: " + errnoText());
  } catch (...) {
    std::error_code ec;
    std::filesystem::remove(tmp, ec);
    throw;
  }
  // The rename itself is durable once the directory is synced; before that a power cut may show the
  // old file, never a partial new one.
  syncPath(directoryOf(path), O_RDONLY | O_DIRECTORY, "its directory", path);
}

void checkOutputDirectory(const std::string& dir) {
  namespace fs = std::filesystem;
  fs::path p = fs::absolute(fs::path(dir));
  std::error_code ec;
  while (!fs::exists(p, ec)) {
    if (!p.has_parent_path() || p.parent_path() == p) break;
    p = p.parent_path();
  }
  if (!fs::is_directory(p, ec))
    throw std::runtime_error(dir + ": cannot write output here: " + p.string() + " is not a directory");
  if (::access(p.c_str(), W_OK | X_OK) != 0)
    throw std::runtime_error(dir + ": cannot write output here: " + p.string() + " is not writable (" + errnoText() + ")");
}

}  // namespace sonarmap::io
