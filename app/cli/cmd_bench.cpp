// sonarmap bench: the fixed benchmark suite (docs/performance.md) — time per frame by stage, voxel
// updates per second, bytes per voxel, OctoMap and the streaming lower bound in the same run, and the
// map against the reference integrator. Text table on stdout, or JSON with --json.
#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <iomanip>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <vector>

#include "command.h"
#include "sonarmap/perf/bench_cases.h"
#include "sonarmap/perf/bench_suite.h"
#include "sonarmap/perf/survey.h"
#include "sonarmap/io/atomic_file.h"

namespace sonarmap::cli {
namespace {

struct BenchCommand {
  perf::BenchOptions options;
  bool json = false;
  bool no_octomap = false;
  bool no_quality = false;
  bool list = false;
  int survey = 0;  // > 0: the survey run instead of the suite
  std::string survey_csv;
  double survey_step = perf::SurveyOptions{}.step_m;
  int survey_control = perf::SurveyOptions{}.control_every;
};

int runSurvey(const BenchCommand& c) {
  perf::SurveyOptions s;
  s.frames = c.survey;
  if (c.options.cases.size() > 1) throw std::invalid_argument("bench --survey: one --case at most");
  if (!c.options.cases.empty()) s.case_name = c.options.cases.front();
  if (c.options.poolings.size() > 1) throw std::invalid_argument("bench --survey: one --pooling at most");
  if (!c.options.poolings.empty()) s.pooling = c.options.poolings.front();
  s.step_m = c.survey_step;
  s.control_every = c.survey_control;
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(c.options.threads.front()));
  const auto frames = perf::runSurvey(s, [](int done, int total) {
    if (done % 500 == 0 || done == total) std::cerr << "bench: survey " << done << "/" << total << "\n";
  });
  if (!c.survey_csv.empty())
    io::writeFileAtomically(c.survey_csv, [&](std::ostream& o) { o << perf::surveyCsv(frames); });
  // Medians over windows of frames, at map sizes growing by decades; memory at each window's end.
  constexpr double kMiB = 1024.0 * 1024.0;
  const auto mib = [&](std::uint64_t bytes) { return static_cast<double>(bytes) / kMiB; };
  const auto residual = [&](const perf::SurveyFrame& f) { return mib(f.rss_bytes) - mib(f.block_bytes); };
  std::cout << "survey " << s.case_name << ", " << s.frames << " frames, " << s.step_m << " m per frame\n"
            << "frames          median ms (wall)  median ms (cpu)  control ms (cpu)  survey/control  blocks at end   block MiB    RSS MiB  RSS-blocks MiB\n"
            << std::fixed;
  // Windows by decades of map size; the control (perf/survey.h) divides the machine's load out.
  std::vector<double> ratios;
  for (int lo = 1; lo <= s.frames; lo *= 10) {
    const int hi = std::min(s.frames, lo * 10 - 1);
    std::vector<double> wall, cpu, control;
    for (int i = lo; i <= hi; ++i) {
      const perf::SurveyFrame& f = frames[static_cast<size_t>(i - 1)];
      wall.push_back(f.total_s * 1e3);
      cpu.push_back(f.cpu_s * 1e3);
      if (f.has_control) control.push_back(f.control_cpu_s * 1e3);
    }
    const double ratio = perf::surveyToControlRatio(frames, lo, hi);
    if (lo >= 10 && std::isfinite(ratio)) ratios.push_back(ratio);
    const perf::SurveyFrame& end = frames[static_cast<size_t>(hi - 1)];
    std::cout << std::setw(6) << lo << "-" << std::setw(6) << hi << std::setprecision(2) << std::setw(18) << perf::median(wall)
              << std::setw(17) << perf::median(cpu) << std::setw(18) << (control.empty() ? std::nan("") : perf::median(control))
              << std::setw(16) << ratio << std::setw(15) << end.blocks << std::setprecision(1) << std::setw(12)
              << mib(end.block_bytes) << std::setw(11) << mib(end.rss_bytes) << std::setw(16) << residual(end) << "\n";
  }
  // Issue 12's criterion: the time per frame stays within ±10 % as the map grows from 10 frames on.
  if (ratios.size() >= 2) {
    const auto [lo_it, hi_it] = std::minmax_element(ratios.begin() + 1, ratios.end());
    std::cout << std::setprecision(1) << "time per frame against the load control, from frames 10-99 on: " << std::showpos
              << 100 * (*lo_it / ratios.front() - 1) << " % to " << 100 * (*hi_it / ratios.front() - 1) << " %" << std::noshowpos
              << "\n";
  }
  // The long-run criterion (docs/long_run.md): memory grows only by the map's new blocks. The
  // baseline is the end of the first 10 frames, once the integrator's per-frame buffers, TBB's
  // threads and the allocator's first arenas exist (they are paid once, not per frame).
  const perf::SurveyFrame& base = frames[static_cast<size_t>(std::min(s.frames, 10) - 1)];
  const perf::SurveyFrame& last = frames.back();
  std::cout << std::setprecision(1) << "memory, frame " << base.frame << " to " << last.frame << ": RSS " << mib(base.rss_bytes)
            << " -> " << mib(last.rss_bytes) << " MiB, map blocks " << base.blocks << " -> " << last.blocks << " ("
            << mib(base.block_bytes) << " -> " << mib(last.block_bytes) << " MiB); growth besides blocks "
            << residual(last) - residual(base) << " MiB\n";
  return 0;
}

int run(BenchCommand& c) {
  if (c.list) {
    for (const perf::BenchCase& b : perf::benchCases()) std::cout << b.name << "  " << b.description << "\n";
    return 0;
  }
  if (c.survey > 0) return runSurvey(c);
  c.options.octomap = !c.no_octomap;
  c.options.quality = !c.no_quality;
  const auto results = perf::runBenchSuite(c.options, [](const std::string& m) { std::cerr << "bench: " << m << "\n"; });
  if (c.json)
    std::cout << perf::benchReportJson(results, c.options) << "\n";
  else
    std::cout << perf::benchReportTable(results);
  return 0;
}

std::string caseList() {
  std::string s;
  for (const std::string& n : perf::benchCaseNames()) s += (s.empty() ? "" : ", ") + n;
  return s;
}

const bool registered = registerCommand(
    "bench", "Benchmark suite: time per frame by stage at full resolution and default pooling, against OctoMap and the streaming lower bound",
    [](CLI::App& sub) -> std::function<int()> {
      auto c = std::make_shared<BenchCommand>();
      sub.add_option("--case", c->options.cases, "Configurations to run, comma separated (default: all of " + caseList() + ")")
          ->delimiter(',');
      sub.add_option("--pooling", c->options.poolings, "Pooling factors, comma separated (default: 1 and the integrator's default)")
          ->delimiter(',');
      sub.add_option("--threads", c->options.threads, "TBB thread limits, comma separated (default 1; pin with taskset for one core)")
          ->delimiter(',');
      sub.add_option("--repetitions", c->options.repetitions, "Timed frames per measurement; medians are reported (default 7)");
      sub.add_option("--octomap-repetitions", c->options.octomap_repetitions, "Timed OctoMap frames (default 3)");
      sub.add_flag("--no-octomap", c->no_octomap, "Skip the OctoMap baseline");
      sub.add_flag("--no-quality", c->no_quality, "Skip the comparison with the reference integrator (slow for large fields of view)");
      sub.add_flag("--json", c->json, "Print the results as JSON instead of a table");
      sub.add_flag("--list", c->list, "List the configurations and exit");
      sub.add_option("--survey", c->survey,
                     "Instead of the suite: integrate the case's frame (default oculus_hf) along a lawn-mower survey of N frames "
                     "(the map grows every frame) and print the time per frame by decade of frames and the memory "
                     "(resident set against the map blocks' memory; docs/long_run.md)");
      sub.add_option("--survey-csv", c->survey_csv, "With --survey: every frame's time and map size as CSV (plot: scripts/plot_survey.py)");
      sub.add_option("--survey-step", c->survey_step, "With --survey: metres advanced per frame (default 0.05)");
      sub.add_option("--survey-control", c->survey_control,
                     "With --survey: every N frames also time the frame on a small control map (the survey's first 10 frames), "
                     "so that the machine's load divides out of the survey/control ratio; 0 = off (default 5)");
      return [c] { return run(*c); };
    });

}  // namespace
}  // namespace sonarmap::cli
