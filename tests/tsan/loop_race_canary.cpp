// A deliberate data race between two parts of one parallel::parallelFor loop. scripts/tsan.sh builds
// it under ThreadSanitizer and requires TSan to report it: the proof that the TSan stage can see a
// race between the parts of the core's loops (src/sonarmap/parallel/parallel_for.h), which it could
// not while they ran inside Debian's uninstrumented TBB. Never built into the test suite.
#include <cstdio>
#include <vector>

#include "sonarmap/parallel/parallel_for.h"

int main() {
  std::vector<int> values(1 << 16, 1);
  long racy_sum = 0;  // every part adds to it without synchronisation: the race
  sonarmap::parallel::parallelFor(tbb::blocked_range<size_t>(0, values.size()), [&](const tbb::blocked_range<size_t>& part) {
    for (size_t i = part.begin(); i != part.end(); ++i) racy_sum += values[i];
  });
  std::printf("sum %ld (any value; ThreadSanitizer must have reported the race)\n", racy_sum);
  return 0;
}
