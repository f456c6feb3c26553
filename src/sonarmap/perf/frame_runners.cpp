#include "sonarmap/perf/frame_runners.h"

#include <octomap/OcTree.h>

#include <time.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <stdexcept>

#include "sonarmap/geometry/spherical.h"
#include "sonarmap/image/preprocess.h"

namespace sonarmap::perf {

namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

Pose sonarPose(const BenchFrame& frame, size_t i) { return frame.bench.vehicle * frame.bench.sonars[i].mounting; }
}  // namespace

double processCpuSeconds() {
  timespec ts{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
  return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

std::uint64_t residentSetBytes() {
  std::ifstream statm("/proc/self/statm");
  std::uint64_t pages_total = 0, pages_resident = 0;
  if (!(statm >> pages_total >> pages_resident)) return 0;
  return pages_resident * static_cast<std::uint64_t>(::sysconf(_SC_PAGESIZE));
}

map::OccupancyMapConfig benchMapConfig(const BenchCase& bench) {
  map::OccupancyMapConfig c;
  c.voxel_size = bench.voxel_size;
  return c;
}

SonarmapRunner::SonarmapRunner(const BenchFrame& frame, int pooling, integrate::TensorIntegratorConfig config)
    : frame_(frame),
      integrator_([&] {
        config.preprocess.downsample = pooling;
        return config;
      }()),
      map_(benchMapConfig(frame.bench)) {
  runFrame();
}

StageTimes SonarmapRunner::runFrame() {
  StageTimes t;
  last_ = {};
  const double cpu0 = processCpuSeconds();
  const auto t0 = Clock::now();
  for (size_t i = 0; i < frame_.images.size(); ++i) {
    const integrate::FrameStats s = integrator_.integrate(map_, frame_.bench.sonars[i], sonarPose(frame_, i), frame_.images[i]);
    t.detection_s += s.preprocess_s;
    t.tensor_s += s.tensor_s;
    t.selection_s += s.allocate_s;
    t.update_s += s.update_s;
    last_.preprocess_s += s.preprocess_s;
    last_.tensor_s += s.tensor_s;
    last_.allocate_s += s.allocate_s;
    last_.update_s += s.update_s;
    last_.returns += s.returns;
    last_.blocks_touched += s.blocks_touched;
    last_.voxels_updated += s.voxels_updated;
  }
  t.total_s = since(t0);
  t.cpu_s = processCpuSeconds() - cpu0;
  return t;
}

// ---------------------------------------------------------------------------------------------------

struct OctomapBaseline::Impl {
  explicit Impl(double resolution) : tree(resolution) {}
  octomap::OcTree tree;
  std::vector<octomap::Pointcloud> clouds;
  std::vector<octomap::point3d> origins;
};

OctomapBaseline::OctomapBaseline(const BenchFrame& frame, const PreprocessConfig& preprocess)
    : impl_(std::make_unique<Impl>(frame.bench.voxel_size)) {
  constexpr int kRaysPerReturn = 16;
  for (size_t i = 0; i < frame.images.size(); ++i) {
    const SonarDescription ds = frame.bench.sonars[i].downsampled(preprocess.downsample);
    const PolarImage image = preprocessImage(frame.images[i], preprocess);
    const Pose pose = sonarPose(frame, i);
    octomap::Pointcloud cloud;
    for (int row = 0; row < image.rows(); ++row)
      for (int col = 0; col < image.cols(); ++col) {
        if (image.at(row, col) == 0.0f) continue;
        for (int k = 0; k < kRaysPerReturn; ++k) {
          Spherical s;
          s.range = ds.binCentre(row);
          s.azimuth = ds.bearings[static_cast<size_t>(col)];
          s.elevation = -ds.halfAperture() + ds.elevation_aperture * (k + 0.5) / kRaysPerReturn;
          const Vec3 p = pose * fromSpherical(s);
          cloud.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()), static_cast<float>(p.z()));
          ++rays_;
        }
      }
    const Vec3 o = pose.position();
    impl_->clouds.push_back(std::move(cloud));
    impl_->origins.emplace_back(static_cast<float>(o.x()), static_cast<float>(o.y()), static_cast<float>(o.z()));
  }
}

OctomapBaseline::~OctomapBaseline() = default;

double OctomapBaseline::insertFrame() {
  const auto t0 = Clock::now();
  for (size_t i = 0; i < impl_->clouds.size(); ++i) impl_->tree.insertPointCloud(impl_->clouds[i], impl_->origins[i]);
  return since(t0);
}

std::uint64_t OctomapBaseline::leafNodes() const { return impl_->tree.getNumLeafNodes(); }
std::uint64_t OctomapBaseline::memoryBytes() const { return impl_->tree.memoryUsage(); }

// ---------------------------------------------------------------------------------------------------

StreamingBound::StreamingBound(const BenchFrame& frame, map::OccupancyMap& map) : map_(map) {
  auto& layer = map.layer();
  const int n = layer.blockSize();
  for (size_t i = 0; i < frame.images.size(); ++i) {
    // The FOV voxels of image i: those one frame updates in an empty map (the integrator updates
    // exactly the voxels whose centre is in the FOV; tests check it against the reference).
    map::OccupancyMap fov(map.config());
    integrate::TensorIntegrator().integrate(fov, frame.bench.sonars[i], sonarPose(frame, i), frame.images[i]);
    for (const auto& [index, block] : fov.layer().blocks()) {
      auto* target = layer.findBlock(index);
      if (!target) throw std::logic_error("StreamingBound: the map lacks a block of the field of view");
      const map::OccupancyVoxel* v = block->data();
      const size_t count = static_cast<size_t>(n) * static_cast<size_t>(n) * static_cast<size_t>(n);
      for (size_t k = 0; k < count;) {
        if (v[k].observations == 0) {
          ++k;
          continue;
        }
        size_t end = k;
        while (end < count && v[end].observations != 0 && (end == k || end % static_cast<size_t>(n) != 0)) ++end;
        runs_.push_back({target->data() + k, static_cast<std::uint32_t>(end - k)});
        voxels_ += end - k;
        k = end;
      }
    }
  }
}

double StreamingBound::pass() {
  const auto t0 = Clock::now();
  constexpr float kDelta = -0.3f;
  for (const Run& run : runs_)
    for (std::uint32_t k = 0; k < run.length; ++k) map_.update(run.first[k], kDelta);
  return since(t0);
}

}  // namespace sonarmap::perf
