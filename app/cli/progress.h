#pragma once
// What the commands tell a person while they work: a progress bar on a terminal (stderr), nothing
// in a pipe or a log (so scripts and CI logs stay clean), and per-item lines with --verbose.
// `sonarmap -q CMD` / `sonarmap -v CMD` (before the command) set the verbosity for every command;
// a command's own -q,--quiet does the same for it.
#include <chrono>
#include <cstddef>
#include <string>

namespace sonarmap::cli {

enum class Verbosity { kQuiet, kNormal, kVerbose };

// Set once by main() from the global flags, before the command runs; read by the commands.
Verbosity globalVerbosity();
void setGlobalVerbosity(Verbosity v);
// kQuiet with the command's own --quiet, else the global setting.
Verbosity effectiveVerbosity(bool command_quiet);

// A single-line bar: "map  [#####     ] 12/30 frames  4.1 s, ~6.2 s left". Redrawn at most ten
// times a second; drawn only when stderr is a terminal and the verbosity is not quiet.
class ProgressBar {
 public:
  ProgressBar(std::string task, std::string unit, Verbosity verbosity);
  ~ProgressBar();  // ends a partly drawn line, so later messages start on their own line
  ProgressBar(const ProgressBar&) = delete;
  ProgressBar& operator=(const ProgressBar&) = delete;

  void update(std::size_t done, std::size_t total);
  bool drawing() const { return enabled_; }

 private:
  std::string task_, unit_;
  bool enabled_;
  bool line_open_ = false;
  std::chrono::steady_clock::time_point start_, last_draw_;
};

}  // namespace sonarmap::cli
