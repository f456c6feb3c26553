#pragma once
// Gathers everything report.html shows from a mapping run's output folder (map.vdb, run.json, and
// when present evaluation.json, path.json, esdf_slice.png) and from its dataset (track, ground-truth
// objects, sample frames, sensor model). Every part that is missing is left out and the page says so.
#include <nlohmann/json.hpp>
#include <string>
#include <vector>

namespace sonarmap::report {

struct ReportOptions {
  std::string run_dir;          // the output folder of `sonarmap map`
  std::string dataset_dir;      // empty: run.json's dataset.directory, when it still exists
  std::string output;           // empty: RUN_DIR/report.html
  std::string title;            // empty: "sonarmap report: <run folder>"
  std::size_t max_cells = 50000;  // voxel cells drawn in the 3-D view (see voxel_cells.h, docs/report.md)
  std::vector<double> slice_z;  // empty: the quartiles of the occupied voxels' heights
  int sample_frames = 3;        // raw / detected frames shown
  std::string learned_model;    // a `sonarmap calibrate` model: adds each sample frame's Bayesian image [B 3-7]
};

// The JSON document embedded in the page. Throws std::runtime_error naming the file that is missing
// (map.vdb, run.json) or unreadable.
nlohmann::json gatherReportData(const ReportOptions& options);

}  // namespace sonarmap::report
