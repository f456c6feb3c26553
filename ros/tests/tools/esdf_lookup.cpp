// sonarmap_esdf_lookup ESDF.vdb: reads "x y z" lines (world, m) from stdin and prints, per line, the
// distance stored in the file (io::saveEsdf) for the voxel containing the point, or "none" when the
// file holds no such voxel; with `--layer Z` instead, the number of stored voxels in the horizontal
// layer containing height Z. For the node tests: an independent read of `sonarmap map --esdf`'s field.
#include <cmath>
#include <cstdio>
#include <exception>
#include <iostream>
#include <map>
#include <string>
#include <tuple>

#include "sonarmap/io/esdf_file.h"

int main(int argc, char** argv) {
  if (argc != 2 && !(argc == 4 && std::string(argv[2]) == "--layer")) {
    std::fprintf(stderr, "usage: %s ESDF.vdb [--layer Z]   (points on stdin)\n", argv[0]);
    return 2;
  }
  try {
    const sonarmap::io::EsdfFileContents e = sonarmap::io::loadEsdf(argv[1]);
    const auto index = [&](double v) { return static_cast<std::int64_t>(std::floor(v / e.voxel_size)); };
    if (argc == 4) {
      const std::int64_t k = index(std::stod(argv[3]));
      std::size_t n = 0;
      for (const auto& [v, d] : e.voxels) n += v.z() == k;
      std::printf("%zu\n", n);
      return 0;
    }
    std::map<std::tuple<std::int64_t, std::int64_t, std::int64_t>, float> by_index;
    for (const auto& [v, d] : e.voxels) by_index[{v.x(), v.y(), v.z()}] = d;
    double x, y, z;
    while (std::cin >> x >> y >> z) {
      const auto it = by_index.find({index(x), index(y), index(z)});
      if (it == by_index.end()) std::printf("none\n");
      else std::printf("%.9g\n", static_cast<double>(it->second));
    }
    return 0;
  } catch (const std::exception& ex) {
    std::fprintf(stderr, "%s\n", ex.what());
    return 2;
  }
}
