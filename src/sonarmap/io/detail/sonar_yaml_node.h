#pragma once
// The sensor entry of the dataset.yaml schema as a yaml-cpp node, for the readers and writers that
// embed it in a larger document (dataset.yaml, scenarios, converted datasets). Internal (not
// installed): the public interface is sonarmap/io/sonar_yaml.h (text and paths).
#include <yaml-cpp/yaml.h>

#include <string>

#include "sonarmap/geometry/sonar.h"

namespace sonarmap::io {

// `context` names the source in errors, e.g. "dataset.yaml: sensors[0]".
SonarDescription parseSonar(const YAML::Node& node, const std::string& context);
YAML::Node sonarToYaml(const SonarDescription& sonar);

}  // namespace sonarmap::io
