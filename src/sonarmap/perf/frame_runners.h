#pragma once
// What the benchmark times on one BenchFrame, each steady-state (the map persists between frames, so
// blocks exist after the warm-up frame, as in a survey that revisits space):
//   * SonarmapRunner: TensorIntegrator::integrate of every image of the frame, by stage;
//   * OctomapBaseline: the way FLS users feed OctoMap today: every return pixel of the preprocessed
//     image becomes 16 rays from the sonar origin, evenly spread over the elevation aperture, ending
//     at the pixel's range; inserted with OcTree::insertPointCloud at the same voxel size with
//     OctoMap's default settings;
//   * StreamingBound: one read-modify-write pass (add, clamp, count) over exactly the voxels inside
//     the field(s) of view, found beforehand: no geometry, no tensor, only memory traffic.
#include <cstdint>
#include <memory>
#include <vector>

#include "sonarmap/integrate/tensor_integrator.h"
#include "sonarmap/map/occupancy_map.h"
#include "sonarmap/perf/bench_cases.h"

namespace sonarmap::perf {

// Seconds by stage for one frame (all images of it).
struct StageTimes {
  double detection_s = 0;  // flooring + pooling (preprocess) of the raw image(s)
  double tensor_s = 0;     // probability tensor and free-space limits
  double selection_s = 0;  // candidate block selection, culling, allocation
  double update_s = 0;     // the voxel update
  double total_s = 0;      // wall time of the whole integrate() call(s)
  double cpu_s = 0;        // CPU time of the process over the same interval (all threads): robust on a
                           // loaded machine, where wall time includes waiting for a core
};

// CPU time of the process so far (s).
double processCpuSeconds();

// The process's resident set size now (bytes, from /proc/self/statm); 0 where that is unavailable.
std::uint64_t residentSetBytes();

map::OccupancyMapConfig benchMapConfig(const BenchCase& bench);

class SonarmapRunner {
 public:
  // `config.preprocess.downsample` is replaced by `pooling`. Runs one warm-up frame.
  SonarmapRunner(const BenchFrame& frame, int pooling, integrate::TensorIntegratorConfig config = {});
  StageTimes runFrame();
  const map::OccupancyMap& map() const { return map_; }
  map::OccupancyMap& map() { return map_; }
  const integrate::FrameStats& lastStats() const { return last_; }  // summed over the frame's images

 private:
  const BenchFrame& frame_;
  integrate::TensorIntegrator integrator_;
  map::OccupancyMap map_;
  integrate::FrameStats last_;
};

class OctomapBaseline {
 public:
  OctomapBaseline(const BenchFrame& frame, const PreprocessConfig& preprocess);
  ~OctomapBaseline();
  double insertFrame();  // seconds for the frame's point clouds
  std::uint64_t rays() const { return rays_; }
  std::uint64_t leafNodes() const;
  std::uint64_t memoryBytes() const;  // OcTree::memoryUsage()

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
  std::uint64_t rays_ = 0;
};

class StreamingBound {
 public:
  // The FOV voxels of every image of the frame (each image's field of view separately, so a voxel seen
  // by two sonars is passed twice, as the integrator updates it twice), located in `map`, which must
  // already hold their blocks (a SonarmapRunner's map after its warm-up frame).
  StreamingBound(const BenchFrame& frame, map::OccupancyMap& map);
  double pass();  // seconds
  std::uint64_t voxels() const { return voxels_; }

 private:
  struct Run {
    map::OccupancyVoxel* first;
    std::uint32_t length;
  };
  map::OccupancyMap& map_;
  std::vector<Run> runs_;
  std::uint64_t voxels_ = 0;
};

}  // namespace sonarmap::perf
