// Voxel-update integrators on an Oculus-like frame: 512 beams × 720 bins, 60° × 12°, 10 m, 5 cm voxels.
// The image is a floor arc (three bins thick, one per beam) plus 2 % random noise returns.
//
//   BM_TensorIntegrator/<downsample>/<threads>   threads 1 = tbb::global_control(max_allowed_parallelism, 1),
//                                                 0 = TBB default (all cores)
//   BM_ReferenceIntegrator/<downsample>
// Steady state: the map persists across iterations (same pose), so blocks exist after the first frame;
// BM_TensorIntegratorFirstFrame measures a frame into an empty map (allocation included).
// Counters: per-frame stage split in ms (preprocess, tensor, allocate = culling + allocation, update).
#include <benchmark/benchmark.h>
#include <tbb/global_control.h>

#include <cmath>
#include <memory>
#include <numbers>
#include <random>

#include "sonarmap/integrate/tensor_integrator.h"
#include "sonarmap/model/probability_tensor.h"

namespace {

using namespace sonarmap;
constexpr double kDeg = std::numbers::pi / 180.0;

struct OculusFrame {
  SonarDescription sonar;
  Pose pose;
  PolarImage image;
};

const OculusFrame& oculusFrame() {
  static const OculusFrame frame = [] {
    OculusFrame f;
    const int beams = 512, bins = 720;
    f.sonar = SonarDescription::Uniform("oculus", beams, 60 * kDeg, bins, 0.0, 10.0, 12 * kDeg);
    // Oculus-like non-uniform bearing table: centre beams ~20 % narrower than the edges.
    double total = 0;
    std::vector<double> w(beams);
    for (int b = 0; b < beams; ++b) total += w[static_cast<size_t>(b)] = 0.8 + 0.4 * std::abs(b - 255.5) / 256.0;
    double acc = -30 * kDeg;
    for (int b = 0; b < beams; ++b) {
      const double width = w[static_cast<size_t>(b)] / total * 60 * kDeg;
      f.sonar.bearings[static_cast<size_t>(b)] = acc + 0.5 * width;
      acc += width;
    }
    // 2 m above the floor, pitched 10° down (positive pitch = boresight down).
    f.pose = Pose::FromRollPitchYaw(Vec3(0.0, 0.0, 2.0), {0.0, 10 * kDeg, 0.0});
    f.image = PolarImage(bins, beams);
    std::mt19937 rng(11);
    std::bernoulli_distribution noise(0.02);
    std::uniform_real_distribution<float> weak(20.0f, 90.0f);
    for (float& v : f.image.data()) v = noise(rng) ? weak(rng) : 0.0f;
    for (int b = 0; b < beams; ++b) {
      const double theta = f.sonar.bearings[static_cast<size_t>(b)];
      const double range = 7.0 + 0.5 * (theta / (30 * kDeg)) * (theta / (30 * kDeg));  // 7 m ahead, 7.5 m at the edges
      const int bin = std::min(bins - 3, static_cast<int>(f.sonar.rangeToBin(range)));
      for (int d = 0; d < 3; ++d) f.image.at(bin + d, b) = 200.0f;
    }
    return f;
  }();
  return frame;
}

map::OccupancyMapConfig mapConfig() {
  map::OccupancyMapConfig c;
  c.voxel_size = 0.05;
  c.block_size = 16;
  return c;
}

integrate::TensorIntegratorConfig integratorConfig(int downsample) {
  integrate::TensorIntegratorConfig c;
  c.preprocess.downsample = downsample;
  return c;
}

void addStages(benchmark::State& state, const integrate::FrameStats& s) {
  state.counters["preprocess_ms"] = benchmark::Counter(s.preprocess_s * 1e3, benchmark::Counter::kAvgIterations);
  state.counters["tensor_ms"] = benchmark::Counter(s.tensor_s * 1e3, benchmark::Counter::kAvgIterations);
  state.counters["allocate_ms"] = benchmark::Counter(s.allocate_s * 1e3, benchmark::Counter::kAvgIterations);
  state.counters["update_ms"] = benchmark::Counter(s.update_s * 1e3, benchmark::Counter::kAvgIterations);
}

void accumulate(integrate::FrameStats& total, const integrate::FrameStats& s) {
  total.preprocess_s += s.preprocess_s;
  total.tensor_s += s.tensor_s;
  total.allocate_s += s.allocate_s;
  total.update_s += s.update_s;
  total.voxels_updated = s.voxels_updated;
  total.blocks_touched = s.blocks_touched;
  total.returns = s.returns;
}

void BM_TensorIntegrator(benchmark::State& state) {
  const OculusFrame& f = oculusFrame();
  const int downsample = static_cast<int>(state.range(0));
  std::unique_ptr<tbb::global_control> limit;
  if (state.range(1) == 1) limit = std::make_unique<tbb::global_control>(tbb::global_control::max_allowed_parallelism, 1);
  const integrate::TensorIntegrator integrator(integratorConfig(downsample));
  map::OccupancyMap m(mapConfig());
  integrator.integrate(m, f.sonar, f.pose, f.image);  // warm-up: allocate the blocks
  integrate::FrameStats total;
  for (auto _ : state) accumulate(total, integrator.integrate(m, f.sonar, f.pose, f.image));
  addStages(state, total);
  state.counters["voxels"] = static_cast<double>(total.voxels_updated);
  state.counters["blocks"] = static_cast<double>(total.blocks_touched);
  state.counters["returns"] = static_cast<double>(total.returns);
  state.SetLabel(state.range(1) == 1 ? "1 thread" : "all threads");
}
BENCHMARK(BM_TensorIntegrator)
    ->Args({1, 1})->Args({4, 1})->Args({1, 0})->Args({4, 0})
    ->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

// The same frame with source A's model (no first-return free space): the default's cost against A's.
void BM_TensorIntegratorSourceA(benchmark::State& state) {
  const OculusFrame& f = oculusFrame();
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
  integrate::TensorIntegratorConfig config = integratorConfig(static_cast<int>(state.range(0)));
  config.model.first_return_free_log_odds = 0.0;
  const integrate::TensorIntegrator integrator(config);
  map::OccupancyMap m(mapConfig());
  integrator.integrate(m, f.sonar, f.pose, f.image);
  integrate::FrameStats total;
  for (auto _ : state) accumulate(total, integrator.integrate(m, f.sonar, f.pose, f.image));
  addStages(state, total);
  state.SetLabel("1 thread, first_return_free_log_odds 0");
}
BENCHMARK(BM_TensorIntegratorSourceA)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime()->MeasureProcessCPUTime();

void BM_TensorIntegratorFirstFrame(benchmark::State& state) {
  const OculusFrame& f = oculusFrame();
  tbb::global_control limit(tbb::global_control::max_allowed_parallelism, 1);
  const integrate::TensorIntegrator integrator(integratorConfig(static_cast<int>(state.range(0))));
  integrate::FrameStats total;
  for (auto _ : state) {
    map::OccupancyMap m(mapConfig());
    accumulate(total, integrator.integrate(m, f.sonar, f.pose, f.image));
    state.PauseTiming();
    m = map::OccupancyMap(mapConfig());  // free outside the timed region
    state.ResumeTiming();
  }
  addStages(state, total);
  state.SetLabel("1 thread, empty map");
}
BENCHMARK(BM_TensorIntegratorFirstFrame)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();

// Stage costs measured on their own (CPU time is meaningful even on a loaded machine, unlike the
// wall-clock stage counters above): preprocessing alone, and preprocessing + tensor.
void BM_StagePreprocess(benchmark::State& state) {
  const OculusFrame& f = oculusFrame();
  const integrate::TensorIntegratorConfig config = integratorConfig(static_cast<int>(state.range(0)));
  for (auto _ : state) benchmark::DoNotOptimize(preprocessImage(f.image, config.preprocess));
}
BENCHMARK(BM_StagePreprocess)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);

void BM_StagePreprocessAndTensor(benchmark::State& state) {
  const OculusFrame& f = oculusFrame();
  const integrate::TensorIntegratorConfig config = integratorConfig(static_cast<int>(state.range(0)));
  const SonarDescription ds = f.sonar.downsampled(config.preprocess.downsample);
  for (auto _ : state)
    benchmark::DoNotOptimize(model::buildProbabilityTensor(ds, preprocessImage(f.image, config.preprocess), config.model));
}
BENCHMARK(BM_StagePreprocessAndTensor)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond);

void BM_ReferenceIntegrator(benchmark::State& state) {
  const OculusFrame& f = oculusFrame();
  const integrate::TensorIntegratorConfig config = integratorConfig(static_cast<int>(state.range(0)));
  map::OccupancyMap m(mapConfig());
  integrate::integrateReference(config, m, f.sonar, f.pose, f.image);
  integrate::FrameStats total;
  for (auto _ : state) accumulate(total, integrate::integrateReference(config, m, f.sonar, f.pose, f.image));
  addStages(state, total);
}
BENCHMARK(BM_ReferenceIntegrator)->Arg(1)->Arg(4)->Unit(benchmark::kMillisecond)->UseRealTime();

}  // namespace
