// libFuzzer target: any text as a learned noise/detection model file (io/learned_model_file.h).
// Fuzz builds skip the payload checksum (SONARMAP_FUZZING) so that mutations reach the field checks.
// Allowed outcomes: a model, or std::runtime_error naming the field (invalid JSON included).
#include <cstddef>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "sonarmap/io/learned_model_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    (void)sonarmap::io::learnedModelFromText(std::string(reinterpret_cast<const char*>(data), size), "fuzz.json");
  } catch (const std::runtime_error&) {
  }
  return 0;
}
