// libFuzzer target: any text as a mapping configuration YAML (io/config.h). Allowed outcomes: a
// config that validates and prints back to YAML that parses to the same YAML, or an error naming the
// field: std::runtime_error (YAML syntax, unknown keys, bad values; io::YamlError and yaml-cpp's
// exceptions derive from it) or std::invalid_argument (out of range).
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <stdexcept>
#include <string>

#include "sonarmap/io/config.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  sonarmap::io::MappingConfig c;
  try {
    c = sonarmap::io::parseMappingConfig(std::string(reinterpret_cast<const char*>(data), size), "fuzz.yaml");
    c.validate();
  } catch (const std::runtime_error&) {
    return 0;
  } catch (const std::invalid_argument&) {
    return 0;
  }
  // An accepted config must print to YAML that this build reads back to the same text: a failure
  // here is a finding (the printer and the parser disagree), not an allowed outcome.
  const std::string yaml = sonarmap::io::mappingConfigToYaml(c, /*comments=*/false);
  const std::string again = sonarmap::io::mappingConfigToYaml(sonarmap::io::parseMappingConfig(yaml, "fuzz-roundtrip.yaml"), false);
  if (again != yaml) std::abort();
  return 0;
}
