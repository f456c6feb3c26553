// sonarmap info: parameters and statistics of a map file.
#include <filesystem>
#include <iomanip>
#include <iostream>

#include "command.h"
#include "sonarmap/io/map_file.h"

namespace sonarmap::cli {
namespace {

int run(const std::string& path) {
  int version = 0;
  const map::OccupancyMap m = io::loadMap(path, &version);
  const io::MapSummary s = io::summarizeMap(m);
  const auto& c = m.config();
  const auto file_bytes = std::filesystem::file_size(path);
  std::cout << std::setprecision(6) << "map " << path << " (" << io::kMapFormat << "/" << version << ", checksums ok)\n"
            << "  voxel size          " << c.voxel_size << " m\n"
            << "  block size          " << c.block_size << " voxels (" << c.voxel_size * c.block_size << " m)\n"
            << "  clamp               [" << c.clamp_low << ", " << c.clamp_high << "] = log-odds [" << m.clampLow() << ", "
            << m.clampHigh() << "]\n"
            << "  occupancy threshold tau " << c.occupancy_threshold << ", lambda " << c.threshold_lambda << " → log-odds "
            << m.occupiedLogOdds() << "\n"
            << "  blocks              " << s.blocks << " (" << s.allocated_voxels << " voxels allocated)\n"
            << "  observed voxels     " << s.observed << "\n"
            << "    occupied          " << s.occupied << "\n"
            << "    free              " << s.free << "\n"
            << "    in between        " << s.unknown_observed << "\n";
  if (!s.observed_box.empty())
    std::cout << "  bounding box        [" << s.observed_box.min.x() << ", " << s.observed_box.min.y() << ", " << s.observed_box.min.z()
              << "] – [" << s.observed_box.max.x() << ", " << s.observed_box.max.y() << ", " << s.observed_box.max.z() << "] m\n";
  std::cout << "  memory              " << s.memory_bytes << " bytes = "
            << (s.allocated_voxels ? static_cast<double>(s.memory_bytes) / static_cast<double>(s.allocated_voxels) : 0.0)
            << " bytes per allocated voxel, "
            << (s.observed ? static_cast<double>(s.memory_bytes) / static_cast<double>(s.observed) : 0.0) << " per observed voxel\n"
            << "  file                " << file_bytes << " bytes = "
            << (s.observed ? static_cast<double>(file_bytes) / static_cast<double>(s.observed) : 0.0) << " bytes per observed voxel\n";
  return 0;
}

const bool registered = registerCommand("info", "Print a map file's parameters, block and voxel counts, extent and size",
                                        [](CLI::App& sub) -> std::function<int()> {
                                          auto path = std::make_shared<std::string>();
                                          sub.add_option("map", *path, "Map file")->required();
                                          return [path] { return run(*path); };
                                        });

}  // namespace
}  // namespace sonarmap::cli
