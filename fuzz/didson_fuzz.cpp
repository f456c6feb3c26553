// libFuzzer target: any text through the DIDSON sensor/frame JSON parser (io/didson_reader.h).
// Allowed outcomes: a sensor description that passes SonarDescription::validate(), or
// std::runtime_error naming the input and the field.
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "sonarmap/io/didson_reader.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const sonarmap::SonarDescription s =
        sonarmap::io::parseDidsonSensor(std::string(reinterpret_cast<const char*>(data), size), "fuzz");
    s.validate();  // a description the parser returns must be valid: an exception here escapes
  } catch (const std::runtime_error&) {
  }
  return 0;
}
