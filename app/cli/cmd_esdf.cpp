// sonarmap esdf: the signed Euclidean distance field of a map file (docs/esdf_planning.md).
#include <chrono>
#include <iostream>

#include "command.h"
#include "esdf_options.h"
#include "sonarmap/io/esdf_file.h"
#include "sonarmap/io/map_file.h"

namespace sonarmap::cli {
namespace {

struct EsdfCommand {
  std::string map, output, png;
  double slice_z = 0;
  bool has_slice = false;
  EsdfOptions esdf;
};

int run(const EsdfCommand& c) {
  if (!c.png.empty() && !c.has_slice) throw std::invalid_argument("--png needs --slice-z Z (the height of the slice, m)");
  const esdf::EsdfConfig config = c.esdf.resolved();
  const map::OccupancyMap m = io::loadMap(c.map);
  const std::vector<Vec3> track = c.esdf.loadTrack(c.map);
  esdf::EsdfMap field(m, config);
  addTrack(field, track);
  const auto t0 = std::chrono::steady_clock::now();
  const esdf::EsdfUpdateStats s = field.rebuild();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!c.png.empty()) io::writeEsdfSlicePng(field, c.slice_z, c.png);  // before the VDB: a bad slice writes nothing
  io::saveEsdf(field, c.output);
  std::cout << "ESDF of " << s.changed_voxels << " voxels (" << s.blocks_checked << " blocks, track of " << track.size()
            << " points) in " << seconds << " s → " << c.output << (c.png.empty() ? "" : ", slice → " + c.png) << "\n";
  return 0;
}

const bool registered = registerCommand(
    "esdf", "Signed Euclidean distance field of a map (unknown space = obstacle, the vehicle track = free) as OpenVDB",
    [](CLI::App& sub) -> std::function<int()> {
      auto c = std::make_shared<EsdfCommand>();
      sub.add_option("map", c->map, "Map file (map.vdb of `sonarmap map`)")->required();
      sub.add_option("-o,--output", c->output, "ESDF file to write (.vdb, grid 'distance', signed metres)")->required();
      sub.add_option("--slice-z", c->slice_z, "Height (m) of a horizontal slice for --png")->each([c](const std::string&) { c->has_slice = true; });
      sub.add_option("--png", c->png, "Writes the slice colour-mapped by distance: white at 0, blue with clearance (full at esdf.max_distance_m), red inside obstacles (full at esdf.max_negative_distance_m)");
      c->esdf.add(sub, true);
      return [c] { return run(*c); };
    });

}  // namespace
}  // namespace sonarmap::cli
