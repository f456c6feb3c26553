// sonarmap_map_equal A.vdb B.vdb: exit 0 when the two maps hold exactly the same voxels (log-odds
// and observation counts bit for bit, blocks compared by index, so the files' block order does not
// matter), 1 otherwise with the number of differing voxels and the largest difference.
#include <cmath>
#include <cstdio>
#include <exception>

#include "sonarmap/io/map_file.h"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s A.vdb B.vdb\n", argv[0]);
    return 2;
  }
  try {
    using namespace sonarmap;
    const map::OccupancyMap a = io::loadMap(argv[1]);
    const map::OccupancyMap b = io::loadMap(argv[2]);
    if (a.layer().voxelSize() != b.layer().voxelSize() || a.layer().blockSize() != b.layer().blockSize()) {
      std::printf("different voxel or block size\n");
      return 1;
    }
    std::size_t differ = 0, observed = 0;
    double max_diff = 0;
    auto compare = [&](const map::OccupancyMap& x, const map::OccupancyMap& y, bool count_observed) {
      x.layer().forEachVoxel([&](const map::Index3& v, const map::OccupancyVoxel& vx) {
        const map::OccupancyVoxel* vy = y.layer().findVoxel(v);
        const map::OccupancyVoxel other = vy ? *vy : map::OccupancyVoxel{};
        if (count_observed && vx.observations) ++observed;
        if (vx.log_odds != other.log_odds || vx.observations != other.observations) {
          ++differ;
          max_diff = std::max(max_diff, std::abs(static_cast<double>(vx.log_odds) - other.log_odds));
        }
      });
    };
    compare(a, b, true);
    const std::size_t differ_ab = differ;
    compare(b, a, false);  // voxels only b has
    std::printf("%zu observed voxels in A; %zu differ (A→B), %zu (B→A); max |Δ log-odds| %g\n", observed, differ_ab, differ - differ_ab,
                max_diff);
    return differ == 0 ? 0 : 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sonarmap_map_equal: %s\n", e.what());
    return 2;
  }
}
