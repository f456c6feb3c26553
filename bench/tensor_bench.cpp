// Probability-tensor construction: the three schemes on one synthetic image (A §6.2); the stencil path
// on the bench suite's oculus_hf frame after the default preprocessing at k = 1 and 2, one thread, with
// a run of returns stamped once (runs:1, the default) or one stencil per return (runs:0):
//   taskset -c 0 ./build/bin/sonarmap_bench --benchmark_filter=TensorStencils --benchmark_repetitions=7
//                --benchmark_report_aggregates_only=true
// Elevation attribution (integrate/elevation_attribution.h) on the same frame's tensor, against the map
// of the bench suite's steady state (the frame integrated 3 times), k = 1 and 2, one thread; pd:1 with
// explaining away (P_d 0.3):
//   taskset -c 0 ./build/bin/sonarmap_bench --benchmark_filter=ElevationAttribution --benchmark_repetitions=7
//                --benchmark_report_aggregates_only=true
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <numbers>
#include <random>

#include "sonarmap/image/preprocess.h"
#include "sonarmap/integrate/elevation_attribution.h"
#include "sonarmap/integrate/tensor_integrator.h"
#include "sonarmap/model/probability_tensor.h"
#include "sonarmap/model/return_stencils.h"
#include "sonarmap/perf/bench_cases.h"
#include "sonarmap/perf/frame_runners.h"

namespace {

using namespace sonarmap;

struct Fixture {
  SonarDescription sonar;
  PolarImage image;
};

Fixture makeFixture(int bins, int beams, double return_fraction) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  Fixture f{SonarDescription::Uniform("bench", beams, 130 * kDeg, bins, 0.0, 30.0, 20 * kDeg), PolarImage(bins, beams)};
  std::mt19937 rng(7);
  std::bernoulli_distribution hit(return_fraction);
  for (float& v : f.image.data()) v = hit(rng) ? 200.0f : 0.0f;
  return f;
}

void BM_Tensor(benchmark::State& state) {
  const auto scheme = static_cast<model::TensorScheme>(state.range(0));
  const Fixture f = makeFixture(110, 128, 0.05);
  model::SensorModelConfig config;
  model::TensorOptions options;
  options.scheme = scheme;
  for (auto _ : state) benchmark::DoNotOptimize(model::buildProbabilityTensor(f.sonar, f.image, config, options));
  state.SetLabel(scheme == model::TensorScheme::kSeparable ? "separable"
                 : scheme == model::TensorScheme::kDirect  ? "direct"
                                                           : "serialized-per-pixel");
}
BENCHMARK(BM_Tensor)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);

void BM_TensorStencils(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  static const perf::BenchFrame frame = perf::renderBenchFrame(perf::findBenchCase("oculus_hf"));
  PreprocessConfig pre;
  pre.downsample = k;
  const PolarImage image = preprocessImage(frame.images.front(), pre);
  const SonarDescription sonar = frame.bench.sonars.front().downsampled(k);
  const model::SensorModelConfig config;
  const model::ReturnStencils stencils(sonar, config);
  model::TensorOptions options;
  options.stencils = &stencils;
  options.merge_runs = state.range(1) != 0;
  std::vector<float> storage;
  options.storage = &storage;
  const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  for (auto _ : state) {
    model::ProbabilityTensor t = model::buildProbabilityTensor(sonar, image, config, options);
    benchmark::DoNotOptimize(t.data().data());
    storage = std::move(t.data());
  }
  state.counters["returns"] = static_cast<double>(image.countNonZero());
}
BENCHMARK(BM_TensorStencils)->ArgNames({"k", "runs"})->ArgsProduct({{1, 2}, {0, 1}})->Unit(benchmark::kMillisecond);

void BM_ElevationAttribution(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  static const perf::BenchFrame frame = perf::renderBenchFrame(perf::findBenchCase("oculus_hf"));
  const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  perf::SonarmapRunner runner(frame, k);  // its warm-up frame, then two more: the suite's steady state
  runner.runFrame();
  runner.runFrame();
  integrate::TensorIntegratorConfig config;
  config.preprocess.downsample = k;
  const integrate::TensorIntegrator integrator(config);
  const integrate::PreparedFrame prep = integrator.prepare(frame.bench.sonars.front(), frame.images.front());
  integrate::ElevationAttributionConfig attribution;
  if (state.range(1) != 0) attribution.detection_probability = 0.3;
  const Pose pose = frame.bench.vehicle * frame.bench.sonars.front().mounting;
  model::ProbabilityTensor tensor = prep.tensor;
  for (auto _ : state) {
    state.PauseTiming();
    std::copy(prep.tensor.data().begin(), prep.tensor.data().end(), tensor.data().begin());
    state.ResumeTiming();
    benchmark::DoNotOptimize(integrate::attributeElevationToMap(tensor, prep.ds, runner.map(), pose, attribution,
                                                                    prep.structure.known && prep.structure.mirrored_levels));
  }
  size_t positive = 0;
  for (const float t : prep.tensor.data()) positive += t > 0.0f;
  state.counters["positive_cells"] = static_cast<double>(positive);
}
BENCHMARK(BM_ElevationAttribution)->ArgNames({"k", "pd"})->ArgsProduct({{1, 2}, {0, 1}})->Unit(benchmark::kMillisecond);

// The voxel update alone (block selection and the update of TensorIntegrator::apply) of the same
// frame against the suite's steady-state map, one thread: the frame's tensor attributed once as apply
// would, then applied with attribution off so that every iteration sees that same tensor.
void BM_VoxelUpdate(benchmark::State& state) {
  const int k = static_cast<int>(state.range(0));
  static const perf::BenchFrame frame = perf::renderBenchFrame(perf::findBenchCase("oculus_hf"));
  const tbb::global_control one(tbb::global_control::max_allowed_parallelism, 1);
  perf::SonarmapRunner runner(frame, k);
  runner.runFrame();
  runner.runFrame();
  integrate::TensorIntegratorConfig config;
  config.preprocess.downsample = k;
  const Pose pose = frame.bench.vehicle * frame.bench.sonars.front().mounting;
  const SonarDescription& sonar = frame.bench.sonars.front();
  integrate::PreparedFrame prep = integrate::TensorIntegrator(config).prepare(sonar, frame.images.front());
  integrate::attributeElevationToMap(prep.tensor, prep.ds, runner.map(), pose, config.elevation_attribution,
                                     prep.structure.known && prep.structure.mirrored_levels);
  prep.structure.mirrored_levels = false;
  config.elevation_attribution.enabled = false;
  const integrate::TensorIntegrator integrator(config);
  integrate::FrameStats stats;
  for (auto _ : state) {
    state.PauseTiming();
    integrate::PreparedFrame copy = prep;
    state.ResumeTiming();
    stats = integrator.apply(runner.map(), sonar, pose, std::move(copy));
  }
  state.counters["voxels"] = static_cast<double>(stats.voxels_updated);
}
BENCHMARK(BM_VoxelUpdate)->ArgName("k")->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond)->MeasureProcessCPUTime();

}  // namespace
