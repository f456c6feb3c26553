#include "sonarmap/perf/survey.h"

#include <chrono>
#include <cmath>
#include <limits>
#include <optional>
#include <numbers>
#include <sstream>
#include <stdexcept>

#include "sonarmap/io/map_file.h"
#include "sonarmap/perf/bench_suite.h"
#include "sonarmap/perf/frame_runners.h"

namespace sonarmap::perf {

void SurveyOptions::validate() const {
  findBenchCase(case_name);
  if (frames < 1) throw std::invalid_argument("bench --survey: frames must be >= 1");
  if (pooling < 0) throw std::invalid_argument("bench --pooling: must be >= 1");
  if (!(step_m > 0) || !(lane_length_m >= step_m) || !(lane_spacing_m > 0))
    throw std::invalid_argument("survey: step, lane length and lane spacing must be positive (lane length >= step)");
  if (control_every < 0 || control_map_frames < 1)
    throw std::invalid_argument("survey: control_every must be >= 0 and control_map_frames >= 1");
}

std::vector<SurveyFrame> runSurvey(const SurveyOptions& options, const std::function<void(int, int)>& progress) {
  options.validate();
  BenchFrame frame = renderBenchFrame(findBenchCase(options.case_name));
  const Pose start = frame.bench.vehicle;
  integrate::TensorIntegratorConfig config;
  if (options.pooling > 0) config.preprocess.downsample = options.pooling;
  const integrate::TensorIntegrator integrator(config);
  map::OccupancyMap map(benchMapConfig(frame.bench));
  const std::uint64_t block_bytes = io::blockMemoryBytes(map.layer().blockSize());
  const int per_lane = std::max(1, static_cast<int>(options.lane_length_m / options.step_m));
  const auto poseOfFrame = [&](int i) {
    const int lane = i / per_lane, along = i % per_lane;
    const bool back = lane % 2 == 1;
    const double x = back ? options.lane_length_m - along * options.step_m : along * options.step_m;
    return Pose(start.position() + Vec3(x, lane * options.lane_spacing_m, 0.0),
                Quat(Eigen::AngleAxisd(back ? std::numbers::pi : 0.0, Vec3::UnitZ())) * start.rotation());
  };
  // Integrates the frame's image(s) at `vehicle`; returns (wall s, CPU s, voxel updates).
  struct Timed {
    double total_s, cpu_s;
    std::uint64_t voxel_updates;
  };
  const auto integrateTimed = [&](map::OccupancyMap& target, const Pose& vehicle) {
    Timed t{0, 0, 0};
    const double cpu0 = processCpuSeconds();
    const auto t0 = std::chrono::steady_clock::now();
    for (size_t s = 0; s < frame.images.size(); ++s)
      t.voxel_updates += integrator.integrate(target, frame.bench.sonars[s], vehicle * frame.bench.sonars[s].mounting, frame.images[s]).voxels_updated;
    t.total_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    t.cpu_s = processCpuSeconds() - cpu0;
    return t;
  };
  std::optional<map::OccupancyMap> control;
  int control_frames = 0;  // frames in the control map since it was last cleared
  std::vector<SurveyFrame> out;
  out.reserve(static_cast<size_t>(options.frames));
  for (int i = 0; i < options.frames; ++i) {
    SurveyFrame f;
    f.frame = i + 1;
    const Timed t = integrateTimed(map, poseOfFrame(i));
    f.total_s = t.total_s;
    f.cpu_s = t.cpu_s;
    f.voxel_updates = t.voxel_updates;
    f.blocks = map.layer().blockCount();
    f.block_bytes = f.blocks * block_bytes;
    f.rss_bytes = residentSetBytes();  // outside the timed interval
    if (options.control_every > 0 && i % options.control_every == 0) {
      if (!control || control_frames == options.control_map_frames) {  // cleared outside the timed interval
        control.emplace(benchMapConfig(frame.bench));
        control_frames = 0;
      }
      const Timed c = integrateTimed(*control, poseOfFrame(control_frames++));
      f.has_control = true;
      f.control_total_s = c.total_s;
      f.control_cpu_s = c.cpu_s;
      f.control_blocks = control->layer().blockCount();
    }
    out.push_back(f);
    if (progress) progress(i + 1, options.frames);
  }
  return out;
}

std::string surveyCsv(const std::vector<SurveyFrame>& frames) {
  std::ostringstream o;
  constexpr double kMiB = 1024.0 * 1024.0;
  o << "frame,total_ms,cpu_ms,blocks,voxel_updates,rss_mib,block_mib,control_total_ms,control_cpu_ms\n";
  for (const SurveyFrame& f : frames) {
    o << f.frame << "," << f.total_s * 1e3 << "," << f.cpu_s * 1e3 << "," << f.blocks << "," << f.voxel_updates << ","
      << static_cast<double>(f.rss_bytes) / kMiB << "," << static_cast<double>(f.block_bytes) / kMiB << ",";
    if (f.has_control) o << f.control_total_s * 1e3 << "," << f.control_cpu_s * 1e3;
    else o << ",";
    o << "\n";
  }
  return o.str();
}

double surveyToControlRatio(const std::vector<SurveyFrame>& frames, int first, int last) {
  std::vector<double> survey, control;
  for (const SurveyFrame& f : frames) {
    if (f.frame < first || f.frame > last) continue;
    survey.push_back(f.cpu_s);
    if (f.has_control) control.push_back(f.control_cpu_s);
  }
  if (control.empty() || survey.empty()) return std::numeric_limits<double>::quiet_NaN();
  return median(survey) / median(control);
}

}  // namespace sonarmap::perf
