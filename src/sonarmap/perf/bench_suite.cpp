#include "sonarmap/perf/bench_suite.h"

#include <tbb/global_control.h>

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <nlohmann/json.hpp>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "sonarmap/esdf/esdf_map.h"
#include "sonarmap/io/map_file.h"
#include "sonarmap/perf/frame_runners.h"
#include "sonarmap/perf/map_comparison.h"

namespace sonarmap::perf {

void BenchOptions::validate() const {
  const auto known = benchCaseNames();
  for (const std::string& c : cases) findBenchCase(c);  // throws naming the known ones
  for (int k : poolings)
    if (k < 1) throw std::invalid_argument("bench --pooling: must be >= 1, got " + std::to_string(k));
  if (threads.empty()) throw std::invalid_argument("bench --threads: at least one thread count");
  for (int t : threads)
    if (t < 1) throw std::invalid_argument("bench --threads: must be >= 1, got " + std::to_string(t));
  if (repetitions < 1) throw std::invalid_argument("bench --repetitions: must be >= 1");
  if (octomap_repetitions < 1) throw std::invalid_argument("bench --octomap-repetitions: must be >= 1");
}

double median(std::vector<double> v) {
  if (v.empty()) return 0.0;
  std::sort(v.begin(), v.end());
  const size_t n = v.size();
  return n % 2 ? v[n / 2] : 0.5 * (v[n / 2 - 1] + v[n / 2]);
}

namespace {

BenchResult measure(const BenchFrame& frame, int pooling, int threads, const BenchOptions& options) {
  BenchResult r;
  r.name = frame.bench.name;
  r.description = frame.bench.description;
  r.pooling = pooling;
  r.threads = threads;
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));

  integrate::TensorIntegratorConfig config;
  SonarmapRunner runner(frame, pooling, config);
  std::vector<double> det, ten, sel, upd, tot, cpu;
  for (int i = 0; i < options.repetitions; ++i) {
    const StageTimes t = runner.runFrame();
    det.push_back(t.detection_s), ten.push_back(t.tensor_s), sel.push_back(t.selection_s), upd.push_back(t.update_s);
    tot.push_back(t.total_s);
    cpu.push_back(t.cpu_s);
  }
  r.detection_ms = 1e3 * median(det), r.tensor_ms = 1e3 * median(ten), r.selection_ms = 1e3 * median(sel);
  r.update_ms = 1e3 * median(upd), r.total_ms = 1e3 * median(tot);
  r.cpu_ms = 1e3 * median(cpu);
  r.returns = runner.lastStats().returns;
  r.blocks = runner.lastStats().blocks_touched;
  r.voxel_updates = runner.lastStats().voxels_updated;
  r.voxel_updates_per_s = r.total_ms > 0 ? static_cast<double>(r.voxel_updates) / (r.total_ms * 1e-3) : 0.0;
  const int n = runner.map().layer().blockSize();
  r.bytes_per_voxel = static_cast<double>(io::blockMemoryBytes(n)) / (static_cast<double>(n) * n * n);
  {  // the distance field over the same map (batch; untimed: its speed is bench/esdf_bench.cpp's)
    esdf::EsdfMap field(runner.map());
    field.rebuild();
    const std::size_t voxels = field.layer().voxelCount();
    r.esdf_bytes_per_voxel = voxels ? static_cast<double>(field.memoryBytes()) / static_cast<double>(voxels) : 0.0;
  }

  StreamingBound bound(frame, runner.map());
  std::vector<double> stream, stream_cpu;
  bound.pass();  // warm the caches like the integrator's warm-up frame
  for (int i = 0; i < options.repetitions; ++i) {
    const double c0 = processCpuSeconds();
    stream.push_back(bound.pass());
    stream_cpu.push_back(processCpuSeconds() - c0);
  }
  r.streaming_ms = 1e3 * median(stream);
  r.streaming_cpu_ms = 1e3 * median(stream_cpu);
  r.ratio_to_streaming = r.streaming_cpu_ms > 0 ? r.cpu_ms / r.streaming_cpu_ms : 0.0;

  if (options.octomap) {
    PreprocessConfig pre = config.preprocess;
    pre.downsample = pooling;
    OctomapBaseline octo(frame, pre);
    octo.insertFrame();  // warm-up, like the integrator's
    std::vector<double> times, cpu_times;
    for (int i = 0; i < options.octomap_repetitions; ++i) {
      const double c0 = processCpuSeconds();
      times.push_back(octo.insertFrame());
      cpu_times.push_back(processCpuSeconds() - c0);
    }
    r.octomap_run = true;
    r.octomap_ms = 1e3 * median(times);
    r.octomap_cpu_ms = 1e3 * median(cpu_times);
    r.octomap_rays = octo.rays();
    r.octomap_bytes_per_leaf = octo.leafNodes() ? static_cast<double>(octo.memoryBytes()) / static_cast<double>(octo.leafNodes()) : 0.0;
    r.speedup_vs_octomap = r.cpu_ms > 0 ? r.octomap_cpu_ms / r.cpu_ms : 0.0;
  }

  if (options.quality) {
    config.preprocess.downsample = pooling;
    const MapDifference d = compareWithReference(frame, config);
    r.quality_checked = true;
    r.max_abs_log_odds_difference = d.max_abs_log_odds;
    r.observed_mismatches = d.observed_mismatches;
    r.class_mismatches = d.class_mismatches;
  }
  return r;
}

}  // namespace

std::vector<BenchResult> runBenchSuite(const BenchOptions& options, const BenchProgress& progress) {
  options.validate();
  const std::vector<std::string> names = options.cases.empty() ? benchCaseNames() : options.cases;
  std::vector<int> poolings = options.poolings;
  if (poolings.empty()) {
    const int k = integrate::TensorIntegratorConfig{}.preprocess.downsample;
    poolings = k == 1 ? std::vector<int>{1} : std::vector<int>{1, k};
  }
  std::vector<BenchResult> results;
  for (const std::string& name : names) {
    if (progress) progress("rendering " + name);
    const BenchFrame frame = renderBenchFrame(findBenchCase(name));
    for (int k : poolings)
      for (int t : options.threads) {
        if (progress) progress(name + " k=" + std::to_string(k) + " threads=" + std::to_string(t));
        results.push_back(measure(frame, k, t, options));
      }
  }
  return results;
}

std::string benchReportJson(const std::vector<BenchResult>& results, const BenchOptions& options) {
  nlohmann::json j;
  j["hardware_threads"] = std::thread::hardware_concurrency();
  j["repetitions"] = options.repetitions;
  j["octomap_repetitions"] = options.octomap_repetitions;
  j["statistic"] = "median";
  auto& rows = j["results"] = nlohmann::json::array();
  for (const BenchResult& r : results) {
    nlohmann::json row = {{"name", r.name},
                          {"description", r.description},
                          {"pooling", r.pooling},
                          {"threads", r.threads},
                          {"ms", {{"detection", r.detection_ms}, {"tensor", r.tensor_ms}, {"block_selection", r.selection_ms},
                                  {"voxel_update", r.update_ms}, {"total", r.total_ms}, {"cpu", r.cpu_ms}}},
                          {"returns", r.returns},
                          {"blocks", r.blocks},
                          {"voxel_updates", r.voxel_updates},
                          {"voxel_updates_per_s", r.voxel_updates_per_s},
                          {"bytes_per_voxel", r.bytes_per_voxel},
                          {"esdf_bytes_per_voxel", r.esdf_bytes_per_voxel},
                          {"streaming_bound_ms", r.streaming_ms},
                          {"streaming_bound_cpu_ms", r.streaming_cpu_ms},
                          {"ratio_to_streaming_bound", r.ratio_to_streaming}};
    if (r.octomap_run)
      row["octomap"] = {{"ms", r.octomap_ms}, {"cpu_ms", r.octomap_cpu_ms}, {"rays", r.octomap_rays}, {"bytes_per_leaf", r.octomap_bytes_per_leaf},
                        {"speedup", r.speedup_vs_octomap}};
    if (r.quality_checked)
      row["quality_vs_reference"] = {{"max_abs_log_odds_difference", r.max_abs_log_odds_difference},
                                     {"observed_mismatches", r.observed_mismatches},
                                     {"class_mismatches", r.class_mismatches}};
    rows.push_back(row);
  }
  return j.dump(2);
}

std::string benchReportTable(const std::vector<BenchResult>& results) {
  std::ostringstream o;
  o << std::fixed;
  o << std::left << std::setw(16) << "configuration" << std::right << std::setw(3) << "k" << std::setw(4) << "thr"
    << std::setw(9) << "total" << std::setw(9) << "cpu" << std::setw(8) << "detect" << std::setw(8) << "tensor" << std::setw(8) << "select"
    << std::setw(8) << "update" << std::setw(11) << "Mvox/s" << std::setw(6) << "B/vox" << std::setw(7) << "ESDF B" << std::setw(9) << "stream"
    << std::setw(7) << "x str" << std::setw(10) << "octomap" << std::setw(8) << "x octo" << std::setw(10) << "max|dl|"
    << std::setw(7) << "class" << "\n";
  for (const BenchResult& r : results) {
    o << std::left << std::setw(16) << r.name << std::right << std::setw(3) << r.pooling << std::setw(4) << r.threads
      << std::setprecision(2) << std::setw(9) << r.total_ms << std::setw(9) << r.cpu_ms << std::setw(8) << r.detection_ms << std::setw(8) << r.tensor_ms
      << std::setw(8) << r.selection_ms << std::setw(8) << r.update_ms << std::setprecision(1) << std::setw(11)
      << r.voxel_updates_per_s * 1e-6 << std::setw(6) << r.bytes_per_voxel << std::setw(7) << r.esdf_bytes_per_voxel
      << std::setprecision(2) << std::setw(9)
      << r.streaming_cpu_ms << std::setprecision(1) << std::setw(7) << r.ratio_to_streaming;
    if (r.octomap_run)
      o << std::setprecision(1) << std::setw(10) << r.octomap_cpu_ms << std::setw(8) << r.speedup_vs_octomap;
    else
      o << std::setw(10) << "-" << std::setw(8) << "-";
    if (r.quality_checked)
      o << std::scientific << std::setprecision(1) << std::setw(10) << r.max_abs_log_odds_difference << std::fixed
        << std::setw(7) << r.class_mismatches;
    else
      o << std::setw(10) << "-" << std::setw(7) << "-";
    o << "\n";
  }
  o << "times: ms per frame, medians (wall; cpu = process CPU time); k = pooling;\n"
       "B/vox: bytes per voxel of the occupancy layer; ESDF B: of the distance field over the same map;\n"
       "stream, octomap: CPU ms of the baselines; x str = cpu / streaming lower bound; x octo = OctoMap / cpu (CPU times);\n"
       "max|dl| and class: largest log-odds difference and voxels classified differently vs the reference integrator\n";
  return o.str();
}

}  // namespace sonarmap::perf
