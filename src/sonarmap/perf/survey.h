#pragma once
// The cost follows the field of view, not the map (issue 12): one bench frame's image(s) integrated
// along a long lawn-mower survey, so the map grows with every frame, timing every frame. The same
// run is the long-run memory check (issue 15): after every frame it records the process's resident
// set and the memory of the map's blocks, whose difference must stay flat (no per-frame growth
// besides newly allocated blocks). Results: docs/long_run.md.
#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace sonarmap::perf {

struct SurveyOptions {
  std::string case_name = "oculus_hf";  // a benchCaseNames() entry
  int frames = 10000;
  int pooling = 0;             // 0: the integrator's default
  double step_m = 0.05;        // advance per frame (0.5 m/s at a 10 Hz ping rate)
  double lane_length_m = 50;   // then a 180° turn onto the next lane
  double lane_spacing_m = 8;   // m between lanes (new ground on every lane)
  // A load control, because the machine's load drifts over a run of minutes and the CPU time of a
  // frame rises with it (other processes evict the caches): every `control_every` frames the same
  // frame is also integrated into a small control map that only ever holds the survey's first
  // `control_map_frames` frames (it is cleared and rebuilt along the first lane's first poses).
  // The ratio of the survey's time to the control's, in the same window of frames, is then the
  // map's own effect, with the load divided out. 0 = no control.
  int control_every = 5;
  int control_map_frames = 10;

  void validate() const;  // throws std::invalid_argument naming the option
};

struct SurveyFrame {
  int frame = 0;
  double total_s = 0, cpu_s = 0;  // wall and process CPU time of the frame
  std::uint64_t blocks = 0;       // allocated blocks after the frame (the map's size)
  std::uint64_t voxel_updates = 0;
  std::uint64_t rss_bytes = 0;    // the process's resident set after the frame (0 where unknown)
  std::uint64_t block_bytes = 0;  // blocks × io::blockMemoryBytes: the map's own memory after the frame
  bool has_control = false;        // a control frame was timed right after this one
  double control_total_s = 0, control_cpu_s = 0;
  std::uint64_t control_blocks = 0;  // the control map's blocks after its frame (it stays small)
};

std::vector<SurveyFrame> runSurvey(const SurveyOptions& options, const std::function<void(int done, int total)>& progress = {});

// CSV: frame,total_ms,cpu_ms,blocks,voxel_updates,rss_mib,block_mib,control_total_ms,control_cpu_ms
// (the control columns empty on frames without a control).
std::string surveyCsv(const std::vector<SurveyFrame>& frames);

// Survey CPU time over control CPU time, median over median, for frames [first, last] (1-based);
// NaN where the window holds no control frame.
double surveyToControlRatio(const std::vector<SurveyFrame>& frames, int first, int last);

}  // namespace sonarmap::perf
