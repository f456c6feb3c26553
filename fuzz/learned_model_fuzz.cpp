// libFuzzer target: any text as a learned noise/detection model file (io/learned_model_file.h).
// Fuzz builds skip the payload checksum (SONARMAP_FUZZING) so that mutations reach the field checks.
// Allowed outcomes: a model, or std::runtime_error naming the field (invalid JSON is
// nlohmann::json::parse_error, rejected here before the reader, as readLearnedModel does).
#include <nlohmann/json.hpp>

#include <cstddef>
#include <cstdint>
#include <stdexcept>

#include "sonarmap/io/learned_model_file.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const nlohmann::json doc = nlohmann::json::parse(data, data + size, nullptr, /*allow_exceptions=*/false);
  if (doc.is_discarded()) return 0;
  try {
    (void)sonarmap::io::learnedModelFromJson(doc, "fuzz.json");
  } catch (const std::runtime_error&) {
  }
  return 0;
}
