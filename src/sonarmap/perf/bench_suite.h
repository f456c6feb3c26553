#pragma once
// The benchmark suite behind `sonarmap bench` (docs/performance.md): every fixed configuration of
// bench_cases.h at full resolution and at the default pooling, timed by stage, against OctoMap and
// the streaming lower bound in the same run, with the map checked against the reference integrator.
// All times are medians over `repetitions` steady-state frames.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace sonarmap::perf {

struct BenchOptions {
  std::vector<std::string> cases;  // configuration names; empty = all of benchCaseNames()
  std::vector<int> poolings;       // empty = {1, the integrator's default pooling}
  std::vector<int> threads = {1};  // TBB thread limits to run each configuration with
  int repetitions = 7;             // timed frames per measurement (medians are reported)
  int octomap_repetitions = 3;     // OctoMap is ~100× slower: fewer frames
  bool octomap = true;             // run the OctoMap baseline
  bool quality = true;             // compare one frame's map with the reference integrator's

  void validate() const;  // throws std::invalid_argument naming the option
};

struct BenchResult {
  std::string name, description;
  int pooling = 1, threads = 1;
  // Medians, milliseconds per frame (all images of the frame).
  double detection_ms = 0, tensor_ms = 0, selection_ms = 0, update_ms = 0, total_ms = 0;
  double cpu_ms = 0;  // process CPU time per frame (all threads)
  std::uint64_t returns = 0, blocks = 0, voxel_updates = 0;  // per frame
  double voxel_updates_per_s = 0;                            // voxel_updates / total
  double bytes_per_voxel = 0;                                // occupancy layer, per allocated voxel
  double esdf_bytes_per_voxel = 0;                           // the ESDF of that map (EsdfMap::memoryBytes), per voxel
  double streaming_ms = 0, streaming_cpu_ms = 0;             // the lower bound's pass (wall, CPU)
  double ratio_to_streaming = 0;                             // cpu / streaming cpu
  bool octomap_run = false;
  double octomap_ms = 0, octomap_cpu_ms = 0;
  std::uint64_t octomap_rays = 0;
  double octomap_bytes_per_leaf = 0;
  double speedup_vs_octomap = 0;  // octomap CPU / sonarmap CPU (the whole frame)
  // Map quality against the reference integrator (one frame into an empty map).
  bool quality_checked = false;
  double max_abs_log_odds_difference = 0;
  std::uint64_t observed_mismatches = 0;  // voxels observed by one integrator only
  std::uint64_t class_mismatches = 0;     // voxels classified differently (free/unknown/occupied)
};

using BenchProgress = std::function<void(const std::string& message)>;

std::vector<BenchResult> runBenchSuite(const BenchOptions& options, const BenchProgress& progress = {});

// Median of the values (the mean of the two middle ones for an even count); 0 for none.
double median(std::vector<double> values);

// The results as JSON text (2-space indent); the JSON library stays in the .cpp (issue 11).
std::string benchReportJson(const std::vector<BenchResult>& results, const BenchOptions& options);
std::string benchReportTable(const std::vector<BenchResult>& results);

}  // namespace sonarmap::perf
