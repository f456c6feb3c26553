#pragma once
// The fixed benchmark configurations of `sonarmap bench` and bench/suite_bench.cpp (issue 12,
// docs/performance.md). Each is one realistic simulated frame: a plane floor with boxes, a pylon
// and a sphere standing on it, seen by the case's sonar(s) from a vehicle 0.2 × range above the
// floor, pitched down so that the floor fills the far third of the image.
//
//   name             image (beams × bins)  field of view  range  voxels
//   oculus_hf        512 × 720             60° × 12°      10 m   5 cm
//   oculus_lf_20cm   512 × 500             130° × 20°     30 m   20 cm
//   oculus_lf_10cm   512 × 500             130° × 20°     30 m   10 cm
//   seed_b_50cm      2048 × 461            90° × 15°      90 m   0.5 m  (source B's finest axis)
//   seed_b_25cm      2048 × 461            90° × 15°      90 m   0.25 m
//   dual             horizontal 2048 × 461 90° × 15° plus vertical 1024 × 461 45° × 15° (rolled 90°),
//                    both 90 m, 0.5 m voxels: one vehicle pose, two images (source B's pair)
#include <string>
#include <vector>

#include "sonarmap/geometry/pose.h"
#include "sonarmap/geometry/sonar.h"
#include "sonarmap/image/polar_image.h"

namespace sonarmap::perf {

struct BenchCase {
  std::string name;
  std::string description;               // the table row above, for reports
  std::vector<SonarDescription> sonars;  // one, or two for `dual`; mounting = H_RS
  Pose vehicle;                          // H_IR of the frame
  double voxel_size = 0.1;               // m
};

std::vector<BenchCase> benchCases();
std::vector<std::string> benchCaseNames();
// Throws std::invalid_argument listing the known names.
BenchCase findBenchCase(const std::string& name);

struct BenchFrame {
  BenchCase bench;
  std::vector<PolarImage> images;  // raw 8-bit images, one per sonar of the case
};

// Renders the case's frame with the simulator (deterministic: fixed seed).
BenchFrame renderBenchFrame(const BenchCase& bench);

}  // namespace sonarmap::perf
