// Atomic writes (io/atomic_file.h): a failed write leaves the target as it was and no temporary;
// concurrent writers never share a temporary. (A writer killed by SIGKILL mid-save:
// tests/scripts/atomic_save.sh.)
#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <set>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "sonarmap/io/atomic_file.h"

namespace sonarmap::io {
namespace {
namespace fs = std::filesystem;

fs::path freshDir(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("sonarmap_atomic_" + std::to_string(::getpid()) + "_" + name);
  fs::remove_all(d);
  fs::create_directories(d);
  return d;
}

std::string slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::vector<std::string> entries(const fs::path& dir) {
  std::vector<std::string> names;
  for (const auto& e : fs::directory_iterator(dir)) names.push_back(e.path().filename().string());
  return names;
}

TEST(AtomicFile, WritesAndReplaces) {
  const fs::path dir = freshDir("replace");
  const std::string path = (dir / "out.txt").string();
  writeFileAtomically(path, [](std::ostream& o) { o << "first"; });
  EXPECT_EQ(slurp(path), "first");
  writeFileAtomically(path, [](std::ostream& o) { o << "second"; });
  EXPECT_EQ(slurp(path), "second");
  EXPECT_EQ(entries(dir), std::vector<std::string>{"out.txt"});
  fs::remove_all(dir);
}

TEST(AtomicFile, FailureHalfwayLeavesTheTargetAndNoTemporary) {
  const fs::path dir = freshDir("fail");
  const std::string path = (dir / "map.bin").string();
  writeFileAtomically(path, [](std::ostream& o) { o << "previous map"; });
  // The stream writer fails after writing half its bytes.
  EXPECT_THROW(writeFileAtomically(path,
                                   [](std::ostream& o) {
                                     o << std::string(100000, 'x');
                                     throw std::runtime_error("disk full (simulated)");
                                   }),
               std::runtime_error);
  // The by-name writer (OpenVDB, libpng) fails after it wrote its file.
  std::string seen_tmp;
  EXPECT_THROW(writeFileAtomicallyByName(path,
                                         [&](const std::string& tmp) {
                                           seen_tmp = tmp;
                                           std::ofstream(tmp) << "half a map";
                                           throw std::runtime_error("encoder failed (simulated)");
                                         }),
               std::runtime_error);
  EXPECT_NE(seen_tmp.find((dir / "map.bin.tmp-").string()), std::string::npos) << seen_tmp;
  EXPECT_EQ(slurp(path), "previous map");
  EXPECT_EQ(entries(dir), std::vector<std::string>{"map.bin"});
  fs::remove_all(dir);
}

TEST(AtomicFile, UnwritableTargetIsAnErrorNamingIt) {
  const fs::path dir = freshDir("unwritable");
  std::ofstream(dir / "file") << "a regular file, not a directory";
  const std::string path = (dir / "file" / "out.txt").string();
  try {
    writeFileAtomically(path, [](std::ostream& o) { o << "x"; });
    FAIL() << "write below a regular file succeeded";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
  fs::remove_all(dir);
}

TEST(AtomicFile, ConcurrentWritersNeverShareATemporary) {
  const fs::path dir = freshDir("threads");
  const std::string path = (dir / "shared.txt").string();
  constexpr int kThreads = 8, kWrites = 25;
  std::vector<std::thread> threads;
  std::vector<std::set<std::string>> temporaries(kThreads);
  for (int t = 0; t < kThreads; ++t)
    threads.emplace_back([&, t] {
      for (int i = 0; i < kWrites; ++i)
        writeFileAtomicallyByName(path, [&](const std::string& tmp) {
          temporaries[static_cast<size_t>(t)].insert(tmp);
          std::ofstream(tmp) << std::string(1000, static_cast<char>('a' + t));
        });
    });
  for (auto& th : threads) th.join();
  std::set<std::string> all;
  for (const auto& s : temporaries) all.insert(s.begin(), s.end());
  EXPECT_EQ(all.size(), static_cast<size_t>(kThreads * kWrites));  // every write had its own temporary
  const std::string last = slurp(path);
  ASSERT_EQ(last.size(), 1000u);  // one writer's complete content, never a mix
  EXPECT_EQ(last, std::string(1000, last[0]));
  EXPECT_EQ(entries(dir), std::vector<std::string>{"shared.txt"});
  fs::remove_all(dir);
}

}  // namespace
}  // namespace sonarmap::io
