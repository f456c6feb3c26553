#pragma once
// Checks that a sonar geometry carried by messages matches the configured sensor, and names sensors
// after topics.
#include <string>

#include "sonarmap/geometry/sonar.h"

namespace sonarmap::ros1 {

// Throws std::invalid_argument naming the field when `actual` (from a message) differs from
// `expected` (the sensor): beam or bin counts; range limits by more than 1e-4 m (messages carry
// float32 ranges); bearings by more than 1e-5 rad.
void requireSameGeometry(const SonarDescription& expected, const SonarDescription& actual);

// "/oculus/sonar_image" → "oculus_sonar_image".
std::string sensorIdFromTopic(const std::string& topic);

}  // namespace sonarmap::ros1
