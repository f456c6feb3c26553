// The suite of `sonarmap bench` under Google Benchmark (docs/performance.md): for every fixed
// configuration of sonarmap/perf/bench_cases.h, at full resolution (k = 1) and at the default pooling,
//   Suite/<case>/k<k>/threads:<t>   TensorIntegrator, steady state (map persists; t = 1: one thread)
//   OctoMap/<case>/k<k>             16 rays per return pixel, insertPointCloud at the same voxel size
//   Streaming/<case>                one read-modify-write pass over exactly the FOV voxels
// Counters: ms per stage (detection, tensor, block selection, voxel update), voxel updates/s.
// Run: ./build/bin/sonarmap_bench --benchmark_filter='Suite|OctoMap|Streaming' --benchmark_repetitions=5
//      --benchmark_report_aggregates_only=true   (pinned: taskset -c 1 …)
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <map>
#include <memory>
#include <string>
#include <vector>

#include "sonarmap/perf/bench_cases.h"
#include "sonarmap/perf/frame_runners.h"

namespace {

using namespace sonarmap;

const perf::BenchFrame& frame(const std::string& name) {
  static std::map<std::string, std::unique_ptr<perf::BenchFrame>> frames;
  auto& f = frames[name];
  if (!f) f = std::make_unique<perf::BenchFrame>(perf::renderBenchFrame(perf::findBenchCase(name)));
  return *f;
}

void suite(benchmark::State& state, const std::string& name, int pooling, int threads) {
  const tbb::global_control limit(tbb::global_control::max_allowed_parallelism, static_cast<size_t>(threads));
  perf::SonarmapRunner runner(frame(name), pooling);
  perf::StageTimes sum;
  for (auto _ : state) {
    const perf::StageTimes t = runner.runFrame();
    sum.detection_s += t.detection_s, sum.tensor_s += t.tensor_s, sum.selection_s += t.selection_s, sum.update_s += t.update_s;
  }
  using C = benchmark::Counter;
  state.counters["detection_ms"] = C(sum.detection_s * 1e3, C::kAvgIterations);
  state.counters["tensor_ms"] = C(sum.tensor_s * 1e3, C::kAvgIterations);
  state.counters["selection_ms"] = C(sum.selection_s * 1e3, C::kAvgIterations);
  state.counters["update_ms"] = C(sum.update_s * 1e3, C::kAvgIterations);
  state.counters["voxel_updates_per_s"] =
      C(static_cast<double>(runner.lastStats().voxels_updated) * static_cast<double>(state.iterations()), C::kIsRate);
  state.counters["voxels"] = static_cast<double>(runner.lastStats().voxels_updated);
}

void octomapBaseline(benchmark::State& state, const std::string& name, int pooling) {
  PreprocessConfig pre;
  pre.downsample = pooling;
  perf::OctomapBaseline octo(frame(name), pre);
  octo.insertFrame();
  for (auto _ : state) octo.insertFrame();
  state.counters["rays"] = static_cast<double>(octo.rays());
}

void streaming(benchmark::State& state, const std::string& name) {
  perf::SonarmapRunner runner(frame(name), 1);
  perf::StreamingBound bound(frame(name), runner.map());
  bound.pass();
  for (auto _ : state) bound.pass();
  state.counters["voxels"] = static_cast<double>(bound.voxels());
}

const bool registered = [] {
  const int default_k = PreprocessConfig{}.downsample;
  for (const std::string& name : perf::benchCaseNames()) {
    for (int k : default_k == 1 ? std::vector<int>{1} : std::vector<int>{1, default_k}) {
      for (int t : {1, 2})
        benchmark::RegisterBenchmark(("Suite/" + name + "/k" + std::to_string(k) + "/threads:" + std::to_string(t)).c_str(),
                                     [=](benchmark::State& s) { suite(s, name, k, t); })
            ->Unit(benchmark::kMillisecond)
            ->UseRealTime();
      benchmark::RegisterBenchmark(("OctoMap/" + name + "/k" + std::to_string(k)).c_str(),
                                   [=](benchmark::State& s) { octomapBaseline(s, name, k); })
          ->Unit(benchmark::kMillisecond)
          ->UseRealTime()
          ->Iterations(3);
    }
    benchmark::RegisterBenchmark(("Streaming/" + name).c_str(), [=](benchmark::State& s) { streaming(s, name); })
        ->Unit(benchmark::kMillisecond)
        ->UseRealTime();
  }
  return true;
}();

}  // namespace
