// Save / load of a ~1 M-voxel map file (OpenVDB + checksums), and the exports.
//   build/bin/sonarmap_bench --benchmark_filter=MapIo
#include <benchmark/benchmark.h>
#include <unistd.h>

#include <filesystem>
#include <random>

#include "sonarmap/io/map_export.h"
#include "sonarmap/io/map_file.h"

namespace {

using namespace sonarmap;

// 1 M observed voxels: 244 full 16³ blocks of a seabed-like slab (a 2.5 m thick layer at 0.1 m),
// random log-odds and counts.
map::OccupancyMap millionVoxelMap() {
  map::OccupancyMap m;
  std::mt19937 rng(1);
  std::uniform_real_distribution<float> value(m.clampLow(), m.clampHigh());
  std::uniform_int_distribution<std::uint32_t> count(1, 200);
  const int blocks = 1000000 / 4096 + 1;
  for (int b = 0; b < blocks; ++b) {
    auto& block = m.layer().allocateBlock(map::Index3(b % 16, (b / 16) % 16, b / 256));
    for (auto& v : block.voxels()) v = {value(rng), count(rng)};
  }
  return m;
}

std::string benchPath(const char* name) {
  return (std::filesystem::temp_directory_path() / (std::string("sonarmap_bench_") + std::to_string(::getpid()) + name)).string();
}

void MapIoSave(benchmark::State& state) {
  const auto m = millionVoxelMap();
  const std::string path = benchPath(".vdb");
  for (auto _ : state) io::saveMap(m, path);
  state.counters["voxels"] = static_cast<double>(m.countObserved());
  state.counters["file_bytes_per_voxel"] = static_cast<double>(std::filesystem::file_size(path)) / static_cast<double>(m.countObserved());
  state.counters["memory_bytes_per_voxel"] = static_cast<double>(io::summarizeMap(m).memory_bytes) / static_cast<double>(m.countObserved());
  std::filesystem::remove(path);
}
BENCHMARK(MapIoSave)->Unit(benchmark::kMillisecond)->UseRealTime();

void MapIoLoad(benchmark::State& state) {
  const auto m = millionVoxelMap();
  const std::string path = benchPath("_load.vdb");
  io::saveMap(m, path);
  for (auto _ : state) benchmark::DoNotOptimize(io::loadMap(path));
  state.counters["voxels"] = static_cast<double>(m.countObserved());
  std::filesystem::remove(path);
}
BENCHMARK(MapIoLoad)->Unit(benchmark::kMillisecond)->UseRealTime();

// The summary `sonarmap map` writes into run.json (counts by class, the observed box).
void MapIoSummary(benchmark::State& state) {
  const auto m = millionVoxelMap();
  for (auto _ : state) benchmark::DoNotOptimize(io::summarizeMap(m));
}
BENCHMARK(MapIoSummary)->Unit(benchmark::kMillisecond)->UseRealTime();

void MapIoChecksum(benchmark::State& state) {
  const auto m = millionVoxelMap();
  for (auto _ : state) benchmark::DoNotOptimize(io::mapChecksum(m));
}
BENCHMARK(MapIoChecksum)->Unit(benchmark::kMillisecond)->UseRealTime();

void MapIoExport(benchmark::State& state) {
  const auto m = millionVoxelMap();
  const auto format = static_cast<io::ExportFormat>(state.range(0));
  const char* ext[] = {".csv", ".ply", ".ot", ".vdb"};
  const std::string path = benchPath(ext[state.range(0)]);
  for (auto _ : state) io::exportMap(m, format, path);
  state.SetLabel(io::toString(format));
  std::filesystem::remove(path);
}
BENCHMARK(MapIoExport)->DenseRange(0, 3)->Unit(benchmark::kMillisecond)->UseRealTime()->Iterations(1);

}  // namespace
