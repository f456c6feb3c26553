// ESDF and planner on the simulated scenarios (one core: tbb::global_control 1 thread).
//
//   BM_EsdfIncremental/<scenario>/<voxel mm>/<local radius m>/<max negative distance mm, 0 = default>
//                     [/<images, 0 = all>]
//       maps the scenario frame by frame (io::runMapping, untimed) and times EsdfMap::update after
//       every frame (image); one iteration = the whole mission, or its first <images> images (the
//       bridge at 0.1 m: the whole mission takes 5.8 GB and ~10 min to map, so its benchmarks take
//       the first kBridgeImages images, the same frames as the whole mission's beginning). Counters: median and worst frame (ms, wall
//       clock and CPU time of this thread), changed voxels per second (class changes + newly
//       allocated voxels / ESDF wall time, and / its CPU time), raised and lowered voxels per frame,
//       the ESDF's bytes per voxel at the end (EsdfMap::memoryBytes / voxels).
//   BM_EsdfBatch/<scenario>/<threads>   EsdfMap::rebuild on that many TBB threads of the whole 0.1 m map (lakebed: 3 iterations; bridge:
//       the map of its first kBridgeImages images, 1 iteration); voxels per second of wall clock and
//       of this thread's and the process's CPU time (median; the process's counts TBB's workers too);
//       lowered_per_voxel: rebuild()'s lowered_voxels per voxel (since round 8 the voxels given a parent;
//       before, the lower wave's improvements).
//   BM_EsdfLocalPendingScan/<pending blocks>  update() with the local radius while that many blocks wait
//       far away (synthetic; the scan of the pending set, per frame).
//   BM_PlanBridge/<voxel mm>  plan::planPath through the bridge passage of docs/esdf_planning.md (its
//       start, goal, R and margin) on the ESDF of the whole mission's map at that voxel size (200: the
//       acceptance table's; 100: 5.8 GB, ~10 min to map), 7 plans.
// The datasets are simulated once into $TMPDIR/sonarmap_bench_<scenario> (seconds; kept for reuse).
// Heavy: run these alone, e.g. --benchmark_filter=Esdf.
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <algorithm>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <functional>
#include <string>
#include <map>
#include <memory>
#include <tuple>
#include <utility>

#include "sonarmap/esdf/esdf_map.h"
#include "sonarmap/io/dataset.h"
#include "sonarmap/io/mapping_pipeline.h"
#include "sonarmap/plan/planner.h"
#include "sonarmap/sim/scenario.h"

namespace {

using namespace sonarmap;
namespace fs = std::filesystem;

const io::Dataset& dataset(const std::string& scenario) {
  static std::map<std::string, io::Dataset> cache;
  auto it = cache.find(scenario);
  if (it != cache.end()) return it->second;
  const fs::path dir = fs::temp_directory_path() / ("sonarmap_bench_" + scenario);
  if (!fs::exists(dir / "dataset.yaml")) {
    sim::Scenario s = sim::loadScenario(scenario);
    sim::simulateDataset(s, dir.string());
  }
  return cache.emplace(scenario, io::readDataset(dir.string())).first->second;
}

io::MappingConfig mappingConfig(const std::string& scenario, double voxel) {
  io::MappingConfig c;
  c.map.voxel_size = voxel;
  (void)scenario;
  return c;
}

double secondsSince(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// CPU time of the calling thread (s): on the shared machine the wall clock also counts the time other
// jobs held the core, so both are reported.
double threadCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// The bridge's benchmarks at 0.1 m map its first 40 images (20 pings of each sonar, the first 30 m of
// the approach with the pylons and the berm in view) of 124: the whole mission takes 5.8 GB and ~10 min.
constexpr int kBridgeImages = 40;

// Stops io::runMapping after `images` images (0 = never): its stop_requested is polled once before each
// image is read.
std::function<bool()> stopAfter(int images) {
  if (images <= 0) return {};
  auto polled = std::make_shared<int>(0);
  return [polled, images] { return (*polled)++ >= images; };
}

// CPU time of the whole process (s; every thread): with TBB's workers, the work rebuild() did in all.
double processCpuSeconds() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v.empty() ? 0.0 : v[v.size() / 2];
}

void BM_EsdfIncremental(benchmark::State& state, const std::string& scenario) {
  tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  const double voxel = static_cast<double>(state.range(0)) / 1000.0;
  esdf::EsdfConfig ec;
  ec.local_radius = static_cast<double>(state.range(1));
  if (state.range(2) > 0) ec.max_negative_distance = static_cast<double>(state.range(2)) / 1000.0;
  const int images = state.range(3) > 0 ? static_cast<int>(state.range(3)) : 0;
  const io::Dataset& d = dataset(scenario);
  for (auto _ : state) {
    std::optional<esdf::EsdfMap> field;
    std::optional<Vec3> last;
    std::vector<double> frame_s, frame_cpu_s;
    std::uint64_t changed = 0, raised = 0, lowered = 0, checked = 0;
    io::MappingRunOptions options;
    options.stop_requested = stopAfter(images);
    options.on_frame = [&](const map::OccupancyMap& m, const io::FrameRecord& f, const Pose& pose) {
      const auto t0 = std::chrono::steady_clock::now();
      const double c0 = threadCpuSeconds();
      if (!field) field.emplace(m, ec);
      const Vec3 p = pose.position();
      field->addTrackSegment(last.value_or(p), p);
      last = p;
      const esdf::EsdfUpdateStats s = field->update(f.stats.touched_blocks, p);
      changed += s.changed_voxels;
      raised += s.raised_voxels;
      lowered += s.lowered_voxels;
      checked += s.blocks_checked;
      frame_cpu_s.push_back(threadCpuSeconds() - c0);
      frame_s.push_back(secondsSince(t0));
    };
    io::runMapping(d, mappingConfig(scenario, voxel), {}, options);
    std::sort(frame_s.begin(), frame_s.end());
    double total = 0;
    for (double s : frame_s) total += s;
    state.SetIterationTime(total);
    state.counters["frames"] = static_cast<double>(frame_s.size());
    state.counters["median_frame_ms"] = 1e3 * frame_s[frame_s.size() / 2];
    state.counters["worst_frame_ms"] = 1e3 * frame_s.back();
    state.counters["changed_Mvoxels_per_s"] = static_cast<double>(changed) / total / 1e6;
    state.counters["changed_voxels_per_frame"] = static_cast<double>(changed) / static_cast<double>(frame_s.size());
    state.counters["raised_voxels_per_frame"] = static_cast<double>(raised) / static_cast<double>(frame_s.size());
    state.counters["blocks_checked_per_frame"] = static_cast<double>(checked) / static_cast<double>(frame_s.size());
    state.counters["lowered_voxels_per_frame"] = static_cast<double>(lowered) / static_cast<double>(frame_s.size());
    state.counters["median_frame_cpu_ms"] = 1e3 * median(frame_cpu_s);
    double cpu_total = 0;
    for (double s : frame_cpu_s) cpu_total += s;
    state.counters["worst_frame_cpu_ms"] = 1e3 * *std::max_element(frame_cpu_s.begin(), frame_cpu_s.end());
    state.counters["changed_Mvoxels_per_cpu_s"] = static_cast<double>(changed) / cpu_total / 1e6;
    state.counters["bytes_per_voxel"] = static_cast<double>(field->memoryBytes()) / static_cast<double>(field->layer().voxelCount());
    state.counters["pending_blocks_at_end"] = static_cast<double>(field->pendingBlocks());  // local radius: deferred
  }
}
BENCHMARK_CAPTURE(BM_EsdfIncremental, lakebed, std::string("lakebed"))
    ->Args({100, 0, 0, 0})->Args({100, 0, 5000, 0})->Args({50, 0, 0, 0})->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);
BENCHMARK_CAPTURE(BM_EsdfIncremental, bridge, std::string("bridge"))
    ->Args({100, 0, 0, kBridgeImages})->Args({100, 10, 0, kBridgeImages})->Iterations(1)->UseManualTime()->Unit(benchmark::kMillisecond);

// The local radius's per-frame scan of the pending blocks on a long mission: <pending> blocks wait
// 1.6 km away (no occupancy), the vehicle moves back and forth over 20 m of an empty map and each
// iteration is one update() with nothing touched near it. Before round 7 every frame looked at every
// pending block; now only at those in the cells around the vehicle (esdf/pending_blocks.h).
void BM_EsdfLocalPendingScan(benchmark::State& state) {
  map::OccupancyMapConfig mc;
  mc.voxel_size = 0.1;
  const map::OccupancyMap m(mc);
  esdf::EsdfConfig ec;
  ec.local_radius = 10.0;
  esdf::EsdfMap field(m, ec);
  std::vector<map::Index3> far;
  for (std::int64_t i = 0; i < state.range(0); ++i) far.emplace_back(1000 + i % 100, (i / 100) % 100, i / 10000);
  field.update(far, Vec3::Zero());
  int frame = 0;
  for (auto _ : state) {
    const esdf::EsdfUpdateStats s = field.update({}, Vec3(static_cast<double>(frame++ % 20), 0.0, 0.0));
    benchmark::DoNotOptimize(s.blocks_checked);
  }
  state.counters["pending_blocks"] = static_cast<double>(field.pendingBlocks());
}
BENCHMARK(BM_EsdfLocalPendingScan)->Arg(24000)->Arg(240000)->Unit(benchmark::kMicrosecond);

// A scenario's map with its track (voxel m; of its first `images` images, 0 = all), built once.
const io::MappingResult& scenarioMap(const std::string& scenario, int images, double voxel = 0.1) {
  static std::map<std::tuple<std::string, int, double>, io::MappingResult> cache;
  const auto key = std::make_tuple(scenario, images, voxel);
  auto it = cache.find(key);
  if (it == cache.end()) {
    io::MappingRunOptions options;
    options.stop_requested = stopAfter(images);
    it = cache.emplace(key, io::runMapping(dataset(scenario), mappingConfig(scenario, voxel), {}, options)).first;
  }
  return it->second;
}

void BM_EsdfBatch(benchmark::State& state, const std::string& scenario) {
  tbb::global_control threads(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(state.range(0)));
  const io::MappingResult& b = scenarioMap(scenario, scenario == "bridge" ? kBridgeImages : 0);
  std::uint64_t voxels = 0, lowered = 0;
  std::vector<double> cpu_s, wall_s, process_cpu_s;
  for (auto _ : state) {
    esdf::EsdfMap field(b.map, {});
    for (size_t i = 1; i < b.track.size(); ++i) field.addTrackSegment(b.track[i - 1], b.track[i]);
    const double c0 = threadCpuSeconds(), p0 = processCpuSeconds();
    const auto t0 = std::chrono::steady_clock::now();
    const esdf::EsdfUpdateStats st = field.rebuild();
    wall_s.push_back(secondsSince(t0));
    cpu_s.push_back(threadCpuSeconds() - c0);
    process_cpu_s.push_back(processCpuSeconds() - p0);
    voxels = st.changed_voxels;
    lowered = st.lowered_voxels;
  }
  state.counters["lowered_per_voxel"] = static_cast<double>(lowered) / static_cast<double>(voxels);
  state.counters["voxels"] = static_cast<double>(voxels);
  state.counters["voxels_per_s"] = benchmark::Counter(static_cast<double>(voxels), benchmark::Counter::kIsIterationInvariantRate);
  // rebuild() alone (the track and the construction excluded): CPU time of this thread (with more than
  // one thread only the calling thread's share), of the whole process (every thread: the work), wall.
  state.counters["rebuild_cpu_ms"] = 1e3 * median(cpu_s);
  state.counters["voxels_per_cpu_s"] = static_cast<double>(voxels) / median(cpu_s);
  state.counters["rebuild_process_cpu_ms"] = 1e3 * median(process_cpu_s);
  state.counters["voxels_per_process_cpu_s"] = static_cast<double>(voxels) / median(process_cpu_s);
  state.counters["rebuild_wall_ms"] = 1e3 * median(wall_s);
  state.counters["voxels_per_wall_s"] = static_cast<double>(voxels) / median(wall_s);
}
BENCHMARK_CAPTURE(BM_EsdfBatch, lakebed, std::string("lakebed"))->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(3);
BENCHMARK_CAPTURE(BM_EsdfBatch, bridge, std::string("bridge"))->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->Iterations(1);

// The acceptance problem of docs/esdf_planning.md (start, goal, R 0.5 m, margin 0.4 m ≥ the 0.35 m
// voxel diagonal at 0.2 m) on the whole mission's map at <voxel mm> (the defaults otherwise), its ESDF
// built once by rebuild() (untimed): the time of plan::planPath alone, 7 plans (plan_cpu_ms: their median
// CPU time; the Time column: their mean wall clock).
void BM_PlanBridge(benchmark::State& state) {
  const double voxel = static_cast<double>(state.range(0)) / 1000.0;
  const io::MappingResult& b = scenarioMap("bridge", 0, voxel);  // the whole mission: the passage lies beyond the first images
  esdf::EsdfMap field(b.map, {});
  for (size_t i = 1; i < b.track.size(); ++i) field.addTrackSegment(b.track[i - 1], b.track[i]);
  field.rebuild();
  const Vec3 start(30.0, 8.0, -3.0), goal(75.0, 4.5, -3.5);
  plan::PlannerConfig pc;
  pc.radius = 0.5;
  pc.margin = 0.4;
  plan::PlanResult r;
  std::vector<double> cpu_s;
  for (auto _ : state) {
    const double c0 = threadCpuSeconds();
    r = plan::planPath(field, start, goal, pc);
    cpu_s.push_back(threadCpuSeconds() - c0);
    if (!r.success()) state.SkipWithError(r.message.c_str());
    // (No benchmark::DoNotOptimize(r.length): its read-write form on a double overwrote r.length with
    // another value here, GCC 12 / Debian's Google Benchmark; r is used after the loop anyway.)
  }
  state.counters["plan_cpu_ms"] = 1e3 * median(cpu_s);
  state.counters["length_m"] = r.length;
  state.counters["straight_m"] = (goal - start).norm();
  state.counters["min_clearance_m"] = r.clearance.min;
  state.counters["expanded_voxels"] = static_cast<double>(r.expanded);
  state.counters["waypoints"] = static_cast<double>(r.path.size());
  std::string label = r.message;
  for (const Vec3& w : r.path) label += " (" + std::to_string(w.x()) + "," + std::to_string(w.y()) + "," + std::to_string(w.z()) + ")";
  state.SetLabel(label);
}
BENCHMARK(BM_PlanBridge)->Arg(200)->Arg(100)->Unit(benchmark::kMillisecond)->Iterations(7);

}  // namespace
