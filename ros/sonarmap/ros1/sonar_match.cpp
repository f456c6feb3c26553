#include "sonarmap/ros1/sonar_match.h"

#include <cmath>
#include <stdexcept>

namespace sonarmap::ros1 {

void requireSameGeometry(const SonarDescription& expected, const SonarDescription& actual) {
  const std::string who = "sensor '" + expected.id + "': ";
  if (expected.beams != actual.beams || expected.range_bins != actual.range_bins)
    throw std::invalid_argument(who + "message has " + std::to_string(actual.range_bins) + " ranges × " + std::to_string(actual.beams) +
                                " beams, the sensor " + std::to_string(expected.range_bins) + " × " + std::to_string(expected.beams));
  if (std::abs(expected.range_min - actual.range_min) > 1e-4 || std::abs(expected.range_max - actual.range_max) > 1e-4)
    throw std::invalid_argument(who + "message ranges span [" + std::to_string(actual.range_min) + ", " + std::to_string(actual.range_max) +
                                "] m, the sensor [" + std::to_string(expected.range_min) + ", " + std::to_string(expected.range_max) + "] m");
  for (std::size_t b = 0; b < expected.bearings.size(); ++b)
    if (std::abs(expected.bearings[b] - actual.bearings[b]) > 1e-5)
      throw std::invalid_argument(who + "beam " + std::to_string(b) + " bearing " + std::to_string(actual.bearings[b]) +
                                  " rad differs from the sensor's " + std::to_string(expected.bearings[b]) + " rad");
}

std::string sensorIdFromTopic(const std::string& topic) {
  std::string id;
  for (char c : topic) {
    if (c == '/') {
      if (!id.empty() && id.back() != '_') id += '_';
    } else {
      id += c;
    }
  }
  while (!id.empty() && id.back() == '_') id.pop_back();
  return id.empty() ? "sonar" : id;
}

}  // namespace sonarmap::ros1
