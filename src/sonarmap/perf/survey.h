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

  void validate() const;  // throws std::invalid_argument naming the option
};

struct SurveyFrame {
  int frame = 0;
  double total_s = 0, cpu_s = 0;  // wall and process CPU time of the frame
  std::uint64_t blocks = 0;       // allocated blocks after the frame (the map's size)
  std::uint64_t voxel_updates = 0;
  std::uint64_t rss_bytes = 0;    // the process's resident set after the frame (0 where unknown)
  std::uint64_t block_bytes = 0;  // blocks × io::blockMemoryBytes: the map's own memory after the frame
};

std::vector<SurveyFrame> runSurvey(const SurveyOptions& options, const std::function<void(int done, int total)>& progress = {});

// CSV: frame,total_ms,cpu_ms,blocks,voxel_updates,rss_mib,block_mib
std::string surveyCsv(const std::vector<SurveyFrame>& frames);

}  // namespace sonarmap::perf
