// Return detection's noise statistics (image/detection.cpp) on the bench suite's oculus_hf frame, at
// full resolution and after the default 2 × 2 average pooling:
//   NoiseProfile/k<k>        estimateNoiseProfile (radix selection of the band percentiles)
//   NoiseProfilePlain/k<k>   the same statistics by std::nth_element on a copy of each band (the plain
//                            implementation it replaced, kept here as the baseline of the same run)
//   DetectReturns/k<k>       the whole detector (statistics, thresholds, neighbour test)
// Run: taskset -c 0 ./build/bin/sonarmap_bench --benchmark_filter='NoiseProfile|DetectReturns'
//      --benchmark_repetitions=7 --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>

#include <algorithm>
#include <cmath>
#include <vector>

#include "sonarmap/image/detection.h"
#include "sonarmap/image/preprocess.h"
#include "sonarmap/perf/bench_cases.h"

namespace {

using namespace sonarmap;

const PolarImage& image(int pooling) {
  static const perf::BenchFrame frame = perf::renderBenchFrame(perf::findBenchCase("oculus_hf"));
  static const PolarImage pooled = poolImage(frame.images.front(), 2, PoolingMode::kAverage, 50.0);
  return pooling == 1 ? frame.images.front() : pooled;
}

double plainPercentile(std::vector<float>& v, double p) {
  const double pos = p / 100.0 * static_cast<double>(v.size() - 1);
  const size_t lo = static_cast<size_t>(std::floor(pos));
  std::nth_element(v.begin(), v.begin() + static_cast<std::ptrdiff_t>(lo), v.end());
  const double a = v[lo];
  if (lo + 1 >= v.size()) return a;
  const double b = *std::min_element(v.begin() + static_cast<std::ptrdiff_t>(lo) + 1, v.end());
  return a + (pos - static_cast<double>(lo)) * (b - a);
}

void BM_NoiseProfile(benchmark::State& state) {
  const PolarImage& im = image(static_cast<int>(state.range(0)));
  const DetectionConfig config;
  for (auto _ : state) benchmark::DoNotOptimize(estimateNoiseProfile(im, config));
}
BENCHMARK(BM_NoiseProfile)->Name("NoiseProfile/k")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_NoiseProfilePlain(benchmark::State& state) {
  const PolarImage& im = image(static_cast<int>(state.range(0)));
  const DetectionConfig config;
  std::vector<float> values;
  for (auto _ : state) {
    double sum = 0.0;
    for (int r0 = 0; r0 < im.rows(); r0 += config.band_rows) {
      const int r1 = std::min(im.rows(), r0 + config.band_rows);
      values.assign(im.rowData(r0), im.rowData(r0) + static_cast<size_t>(r1 - r0) * static_cast<size_t>(im.cols()));
      sum += plainPercentile(values, 50.0) + plainPercentile(values, 90.0);
    }
    benchmark::DoNotOptimize(sum);
  }
}
BENCHMARK(BM_NoiseProfilePlain)->Name("NoiseProfilePlain/k")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_DetectReturns(benchmark::State& state) {
  const PolarImage& im = image(static_cast<int>(state.range(0)));
  const DetectionConfig config;
  for (auto _ : state) benchmark::DoNotOptimize(detectReturns(im, config));
}
BENCHMARK(BM_DetectReturns)->Name("DetectReturns/k")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

}  // namespace
