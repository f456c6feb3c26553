#include "progress.h"

#include <unistd.h>

#include <cstdio>

namespace sonarmap::cli {
namespace {

// The CLI's one piece of process state: the program's verbosity, set from argv before any work.
Verbosity g_verbosity = Verbosity::kNormal;

}  // namespace

Verbosity globalVerbosity() { return g_verbosity; }
void setGlobalVerbosity(Verbosity v) { g_verbosity = v; }
Verbosity effectiveVerbosity(bool command_quiet) { return command_quiet ? Verbosity::kQuiet : g_verbosity; }

ProgressBar::ProgressBar(std::string task, std::string unit, Verbosity verbosity)
    : task_(std::move(task)),
      unit_(std::move(unit)),
      enabled_(verbosity != Verbosity::kQuiet && ::isatty(STDERR_FILENO)),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - std::chrono::seconds(1)) {}

ProgressBar::~ProgressBar() {
  if (line_open_) std::fputc('\n', stderr);
}

void ProgressBar::update(std::size_t done, std::size_t total) {
  if (!enabled_) return;
  const auto now = std::chrono::steady_clock::now();
  const bool last = done >= total;
  if (!last && now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  constexpr std::size_t kWidth = 30;
  const std::size_t filled = total ? std::min(kWidth, kWidth * done / total) : kWidth;
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  char eta[48] = "";
  if (!last && done > 0 && total > done)
    std::snprintf(eta, sizeof eta, ", ~%.0f s left", elapsed * static_cast<double>(total - done) / static_cast<double>(done));
  std::fprintf(stderr, "\r%s [%s%s] %zu/%zu %s  %.1f s%s\033[K", task_.c_str(), std::string(filled, '#').c_str(),
               std::string(kWidth - filled, ' ').c_str(), done, total, unit_.c_str(), elapsed, eta);
  line_open_ = !last;
  if (last) std::fputc('\n', stderr);
  std::fflush(stderr);
}

}  // namespace sonarmap::cli
