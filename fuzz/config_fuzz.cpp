// libFuzzer target: any text as a mapping configuration YAML (io/config.h). Allowed outcomes: a
// config that validates, or an error naming the field: std::runtime_error (YAML syntax, unknown
// keys, bad values; yaml-cpp's exceptions derive from it) or std::invalid_argument (out of range).
#include <yaml-cpp/yaml.h>

#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "sonarmap/io/config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const YAML::Node root = YAML::Load(std::string(reinterpret_cast<const char*>(data), size));
    const sonarmap::io::MappingConfig c = sonarmap::io::parseMappingConfig(root, "fuzz.yaml");
    c.validate();
    (void)sonarmap::io::mappingConfigToYaml(c);
  } catch (const std::runtime_error&) {
  } catch (const std::invalid_argument&) {
  }
  return 0;
}
