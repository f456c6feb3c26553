#pragma once
// The sensor entry of the SPEC §8 dataset.yaml schema, both ways, as text and files (the parser stays
// in sonar_yaml.cpp; sonarmap/io/detail/sonar_yaml_node.h is the node-level form io and sim use).
// Errors are io::YamlError naming the file (or context), the line and the field.
#include <string>
#include <vector>

#include "sonarmap/geometry/sonar.h"
#include "sonarmap/io/yaml_error.h"

namespace sonarmap::io {

// One sensor entry as YAML text; `context` names the source in errors.
SonarDescription parseSonarYaml(const std::string& yaml_text, const std::string& context);
// A file holding one sensor entry (the mapping itself, as in a dataset's sensors list).
SonarDescription loadSonarFile(const std::string& path);
// A file holding one sensor entry, or a document with a `sensors` list (a dataset.yaml): its entries.
std::vector<SonarDescription> loadSonarsFile(const std::string& path);
// The entry as YAML text (a block mapping, the form loadSonarFile reads).
std::string sonarToYamlText(const SonarDescription& sonar);

}  // namespace sonarmap::io
