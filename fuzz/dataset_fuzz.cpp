// libFuzzer target: a dataset index (io/dataset.h): the input holds dataset.yaml, poses.csv and
// frames.csv separated by lines "--" (fuzz_common.h), written to a scratch folder and read by
// readDataset. Allowed outcomes: a dataset whose frames name known sensors and whose pose times
// increase, or an error naming the file, line and field (std::runtime_error / std::invalid_argument).
#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "fuzz_common.h"
#include "sonarmap/io/dataset.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const auto parts = sonarmap::fuzz::splitParts(data, size, 3);
  const std::string& dir = sonarmap::fuzz::scratchDir();
  sonarmap::fuzz::writeFile(dir + "/dataset.yaml", parts[0]);
  sonarmap::fuzz::writeFile(dir + "/poses.csv", parts[1]);
  sonarmap::fuzz::writeFile(dir + "/frames.csv", parts[2]);
  try {
    const sonarmap::io::Dataset d = sonarmap::io::readDataset(dir);
    for (const auto& f : d.frames) (void)d.sensor(f.sensor);  // throws if a frame names an unknown sensor
    const auto& samples = d.poses.samples();
    for (std::size_t i = 1; i < samples.size(); ++i)
      if (!(samples[i].time > samples[i - 1].time)) __builtin_trap();
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
