// sonarmap map: a dataset directory (SPEC §8) in, an occupancy map and its exports out.
#include <unistd.h>

#include <cstdio>
#include <iostream>

#include "command.h"
#include "sonarmap/io/config.h"
#include "sonarmap/io/dataset.h"
#include "sonarmap/io/map_file.h"
#include "sonarmap/io/mapping_pipeline.h"

namespace sonarmap::cli {
namespace {

struct MapCommand {
  std::string dataset, output, config, format = "vdb";
  bool quiet = false, voxels_csv = false, no_voxels_csv = false;
};

void drawProgress(size_t done, size_t total) {
  constexpr int kWidth = 40;
  const int filled = total ? static_cast<int>(kWidth * done / total) : kWidth;
  std::fprintf(stderr, "\r[%s%s] %zu/%zu frames", std::string(static_cast<size_t>(filled), '#').c_str(),
               std::string(static_cast<size_t>(kWidth - filled), ' ').c_str(), done, total);
  if (done == total) std::fprintf(stderr, "\n");
  std::fflush(stderr);
}

int run(const MapCommand& c) {
  if (c.format != "vdb") throw std::invalid_argument("--format " + c.format + ": the map file format is vdb (use `sonarmap export` for others)");
  const io::MappingConfig config = c.config.empty() ? io::MappingConfig{} : io::loadMappingConfig(c.config);
  const io::Dataset dataset = io::readDataset(c.dataset);
  const bool bar = !c.quiet && ::isatty(STDERR_FILENO);
  const io::MappingResult result = io::runMapping(dataset, config, bar ? io::ProgressCallback(drawProgress) : io::ProgressCallback());
  io::writeMappingOutputs(result, dataset, config, c.output, {.voxels_csv = c.voxels_csv});
  const io::MapSummary s = io::summarizeMap(result.map);
  std::cout << result.frames.size() << " frames in " << result.total_s << " s ("
            << (result.frames.empty() ? 0.0 : result.total_s / static_cast<double>(result.frames.size())) << " s/frame): "
            << s.observed << " observed voxels, " << s.occupied << " occupied, " << s.blocks << " blocks → " << c.output
            << (c.voxels_csv ? "/{map.vdb, occupied.ply, voxels.csv, run.json}\n" : "/{map.vdb, occupied.ply, run.json}\n");
  return 0;
}

const bool registered = registerCommand(
    "map", "Build an occupancy map from a dataset directory (writes map.vdb, occupied.ply, run.json; voxels.csv on request)",
    [](CLI::App& sub) -> std::function<int()> {
      auto c = std::make_shared<MapCommand>();
      sub.add_option("dataset", c->dataset, "Dataset directory (dataset.yaml, poses.csv, frames.csv, images/)")->required();
      sub.add_option("-o,--output", c->output, "Output directory")->required();
      sub.add_option("-c,--config", c->config, "Mapping config YAML (see `sonarmap config --defaults`)");
      sub.add_option("--format", c->format, "Map file format (vdb)")->check(CLI::IsMember({"vdb"}));
      sub.add_flag("-q,--quiet", c->quiet, "No progress bar");
      sub.add_flag("--voxels-csv", c->voxels_csv,
                   "Also write voxels.csv: every observed voxel as text (~36 B each, GBs for fine maps). Without it, a "
                   "voxels.csv left by an earlier run is removed");
      sub.add_flag("--no-voxels-csv", c->no_voxels_csv, "The default (no voxels.csv); accepted for older scripts")
          ->excludes("--voxels-csv");
      return [c] { return run(*c); };
    });

}  // namespace
}  // namespace sonarmap::cli
