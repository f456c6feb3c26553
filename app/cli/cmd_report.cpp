// sonarmap report: report.html for any mapping run (simulated or real): run summary, map quality
// (when evaluation.json is there), slices, the interactive 3-D view, sample frames, sensor model.
#include <iostream>

#include "command.h"
#include "report_data.h"
#include "report_html.h"

namespace sonarmap::cli {
namespace {

const bool registered = registerCommand(
    "report", "Write OUT/report.html for a mapping run (static, self-contained: opens from disk)",
    [](CLI::App& sub) -> std::function<int()> {
      auto o = std::make_shared<report::ReportOptions>();
      sub.add_option("run", o->run_dir, "Output folder of `sonarmap map` (map.vdb, run.json; evaluation.json, path.json, esdf_slice.png when present)")
          ->required()->check(CLI::ExistingDirectory);
      sub.add_option("--dataset", o->dataset_dir,
                     "Dataset folder, for the track, ground-truth objects and sample frames (default: the one run.json names, if it exists)")
          ->check(CLI::ExistingDirectory);
      sub.add_option("-o,--output", o->output, "Report file (default RUN/report.html)");
      sub.add_option("--title", o->title, "Page title");
      sub.add_option("--max-cells", o->max_cells,
                     "Most voxel cells drawn in the 3-D view; above it voxels are merged 2×, 4×, … (the page states the factor)")
          ->check(CLI::Range(std::size_t{1}, std::size_t{20000000}));
      sub.add_option("--slice-z", o->slice_z, "Heights (m) of the horizontal slices (default: quartiles of the occupied voxels)");
      sub.add_option("--learned-model", o->learned_model, "A `sonarmap calibrate` model: sample frames also show their Bayesian image")
          ->check(CLI::ExistingFile);
      sub.add_option("--sample-frames", o->sample_frames, "Sonar frames shown raw and detected")->check(CLI::Range(0, 50));
      return [o] {
        const std::string path = report::writeReport(*o);
        std::cout << "report → " << path << " (open it in a browser, or `sonarmap view " << o->run_dir << "`)\n";
        return 0;
      };
    });

}  // namespace
}  // namespace sonarmap::cli
