#include "sonarmap/io/learned_model_file.h"

#include <cctype>
#include <cmath>
#include <cstdint>
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <sstream>
#include <type_traits>
#include <stdexcept>

#include "sonarmap/io/atomic_file.h"
#include "sonarmap/io/detail/read_file.h"
#include "sonarmap/io/png_image.h"

namespace sonarmap::io {
namespace {

std::string fnv1a64(const std::string& bytes) {
  std::uint64_t h = 14695981039346656037ull;
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 1099511628211ull;
  }
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return std::string("fnv1a64:") + buf;
}

std::string checksumOf(const nlohmann::json& payload) { return fnv1a64(payload.dump()); }

[[noreturn]] void fail(const std::string& context, const std::string& what) {
  throw std::runtime_error(context + ": " + what);
}

const nlohmann::json& field(const nlohmann::json& j, const char* key, const std::string& context, const std::string& where) {
  if (!j.is_object() || !j.contains(key)) fail(context, "missing field \"" + where + key + "\"");
  return j.at(key);
}

template <typename T>
T get(const nlohmann::json& j, const char* key, const std::string& context, const std::string& where) {
  const auto& v = field(j, key, context, where);
  if constexpr (std::is_integral_v<T> && !std::is_same_v<T, bool>) {
    // nlohmann converts a float, or an integer out of T's range, with a plain cast (undefined for
    // 4e48 -> int; found by learned_model_fuzz): only integers that fit are accepted.
    const bool fits = v.is_number_unsigned()  ? v.get<std::uint64_t>() <= static_cast<std::uint64_t>(std::numeric_limits<T>::max())
                      : v.is_number_integer() ? v.get<std::int64_t>() >= static_cast<std::int64_t>(std::numeric_limits<T>::min()) &&
                                                    v.get<std::int64_t>() <= static_cast<std::int64_t>(std::numeric_limits<T>::max())
                                              : false;
    if (!fits) fail(context, "field \"" + where + key + "\" must be an integer from " + std::to_string(std::numeric_limits<T>::min()) +
                                 " to " + std::to_string(std::numeric_limits<T>::max()));
    return v.is_number_unsigned() ? static_cast<T>(v.get<std::uint64_t>()) : static_cast<T>(v.get<std::int64_t>());
  }
  try {
    return v.get<T>();
  } catch (const nlohmann::json::exception&) {
    fail(context, "field \"" + where + key + "\" has the wrong type");
  }
}

std::vector<double> doubles(const nlohmann::json& j, const char* key, size_t expected, const std::string& context,
                            const std::string& where) {
  auto v = get<std::vector<double>>(j, key, context, where);
  if (v.size() != expected)
    fail(context, "field \"" + where + key + "\" has " + std::to_string(v.size()) + " values, expected " +
                      std::to_string(expected));
  return v;
}

nlohmann::json learnedModelToJson(const model::LearnedModel& m, const nlohmann::json& provenance) {
  const auto& g = m.grid();
  const auto& det = m.detection();
  nlohmann::json cell_samples = nlohmann::json::array(), p_no = nlohmann::json::array(),
                 weight = nlohmann::json::array(), fallback = nlohmann::json::array(), l1 = nlohmann::json::array();
  for (const auto& info : det.info) {
    cell_samples.push_back(info.samples);
    p_no.push_back(info.p_no_object);
    weight.push_back(info.object_weight);
    fallback.push_back(info.fallback);
    l1.push_back(info.step8_l1);
  }
  nlohmann::json payload;
  payload["grid"] = {{"image_rows", g.image_rows},
                     {"image_cols", g.image_cols},
                     {"cell_range_bins", g.cell_range_bins},
                     {"cell_beams", g.cell_beams}};
  payload["bin_edges"] = m.binning().edges();
  payload["floor"] = m.floor();
  payload["noise"] = {{"probabilities", m.noise().distribution.probabilities()}, {"samples", m.noise().samples}};
  payload["detection"] = {{"probabilities", det.distribution.probabilities()},
                          {"pooled", det.pooled},
                          {"cells_with_evidence", det.cells_with_evidence},
                          {"samples", cell_samples},
                          {"p_no_object", p_no},
                          {"object_weight", weight},
                          {"fallback", fallback},
                          {"step8_l1", l1}};
  payload["provenance"] = provenance.is_null() ? nlohmann::json::object() : provenance;
  nlohmann::json doc;
  doc["format"] = kLearnedModelFormat;
  doc["version"] = kLearnedModelVersion;
  doc["checksum"] = checksumOf(payload);
  doc["payload"] = std::move(payload);
  return doc;
}

LearnedModelFile learnedModelFromJson(const nlohmann::json& doc, const std::string& context) {
  if (!doc.is_object()) fail(context, "not a learned-model file (top level is not a JSON object)");
  if (!doc.contains("format") || doc.at("format") != kLearnedModelFormat)
    fail(context, std::string("not a learned-model file (\"format\" is not \"") + kLearnedModelFormat + "\")");
  const int version = get<int>(doc, "version", context, "");
  if (version != kLearnedModelVersion)
    fail(context, "unsupported learned-model version " + std::to_string(version) + " (this build reads " +
                      std::to_string(kLearnedModelVersion) + ")");
  const auto& payload = field(doc, "payload", context, "");
  const auto checksum = get<std::string>(doc, "checksum", context, "");
#ifndef SONARMAP_FUZZING  // fuzz builds skip the checksum so that mutated files reach the field checks
  if (checksum != checksumOf(payload))
    fail(context, "checksum mismatch: the file is corrupted or was edited (stored " + checksum + ", computed " +
                      checksumOf(payload) + ")");
#endif
  try {
    const auto& gj = field(payload, "grid", context, "payload.");
    model::CellGrid grid;
    grid.image_rows = get<int>(gj, "image_rows", context, "payload.grid.");
    grid.image_cols = get<int>(gj, "image_cols", context, "payload.grid.");
    grid.cell_range_bins = get<int>(gj, "cell_range_bins", context, "payload.grid.");
    grid.cell_beams = get<int>(gj, "cell_beams", context, "payload.grid.");
    try {
      grid.validate();  // before any per-cell table is read or allocated
    } catch (const std::invalid_argument& e) {
      fail(context, std::string("payload.grid: ") + e.what());
    }
    model::IntensityBinning binning(get<std::vector<double>>(payload, "bin_edges", context, "payload."));
    const auto cells = static_cast<size_t>(grid.cells());
    const auto nb = static_cast<size_t>(binning.bins());
    const double floor = get<double>(payload, "floor", context, "payload.");

    const auto& nj = field(payload, "noise", context, "payload.");
    model::NoiseModel noise;
    noise.distribution = model::CellDistributions(grid, binning, doubles(nj, "probabilities", cells * nb, context, "payload.noise."));
    noise.samples = doubles(nj, "samples", cells, context, "payload.noise.");

    const auto& dj = field(payload, "detection", context, "payload.");
    model::DetectionModel det;
    det.distribution = model::CellDistributions(grid, binning, doubles(dj, "probabilities", cells * nb, context, "payload.detection."));
    det.pooled = doubles(dj, "pooled", nb, context, "payload.detection.");
    det.cells_with_evidence = get<int>(dj, "cells_with_evidence", context, "payload.detection.");
    const auto s = doubles(dj, "samples", cells, context, "payload.detection.");
    const auto p = doubles(dj, "p_no_object", cells, context, "payload.detection.");
    const auto w = doubles(dj, "object_weight", cells, context, "payload.detection.");
    const auto l1 = doubles(dj, "step8_l1", cells, context, "payload.detection.");
    const auto fb = get<std::vector<bool>>(dj, "fallback", context, "payload.detection.");
    if (fb.size() != cells) fail(context, "field \"payload.detection.fallback\" has the wrong length");
    det.info.resize(cells);
    for (size_t c = 0; c < cells; ++c) det.info[c] = {s[c], p[c], w[c], static_cast<bool>(fb[c]), l1[c]};

    LearnedModelFile out{model::LearnedModel(std::move(noise), std::move(det), floor),
                         payload.contains("provenance") ? payload.at("provenance").dump() : std::string("{}")};
    return out;
  } catch (const std::invalid_argument& e) {
    fail(context, std::string("invalid model: ") + e.what());
  }
}

nlohmann::json provenanceObject(const std::string& text) {
  const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
  if (!j.is_object()) throw std::invalid_argument("learned-model provenance must be a JSON object, got: " + text);
  return j;
}

}  // namespace

std::string learnedModelToText(const model::LearnedModel& model, const std::string& provenance_json) {
  return learnedModelToJson(model, provenanceObject(provenance_json)).dump();
}

LearnedModelFile learnedModelFromText(const std::string& text, const std::string& context) {
  nlohmann::json doc;
  try {
    doc = nlohmann::json::parse(text);
  } catch (const nlohmann::json::exception& e) {  // parse_error, and out_of_range for a number beyond a double
    throw std::runtime_error(context + ": not valid JSON (truncated or corrupted learned-model file): " + e.what());
  }
  return learnedModelFromJson(doc, context);
}

void writeLearnedModel(const std::string& path, const model::LearnedModel& model, const std::string& provenance_json) {
  const std::string text = learnedModelToText(model, provenance_json);
  writeFileAtomically(path, [&](std::ostream& o) { o << text << "\n"; });
}

LearnedModelFile readLearnedModel(const std::string& path) {
  return learnedModelFromText(detail::readWholeFile(path, " learned-model file"), path);
}

std::vector<std::string> listPngFiles(const std::string& dir) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) throw std::runtime_error(dir + ": not a directory");
  std::vector<std::string> files;
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (!entry.is_regular_file()) continue;
    std::string ext = entry.path().extension().string();
    std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
    if (ext == ".png") files.push_back(entry.path().string());
  }
  if (files.empty()) throw std::runtime_error(dir + ": no .png images in this directory");
  std::sort(files.begin(), files.end());
  return files;
}

namespace {
std::vector<double> numberList(const std::string& text, const std::string& spec) {
  std::vector<double> v;
  std::stringstream ss(text);
  std::string item;
  while (std::getline(ss, item, ',')) {
    try {
      size_t used = 0;
      v.push_back(std::stod(item, &used));
      if (used != item.size()) throw std::invalid_argument(item);
    } catch (const std::exception&) {
      throw std::invalid_argument("--bins \"" + spec + "\": \"" + item + "\" is not a number");
    }
  }
  return v;
}
}  // namespace

std::pair<int, int> parseCellSize(const std::string& spec) {
  std::stringstream ss(spec);
  int r = 0, b = 0;
  char comma = 0;
  if (!(ss >> r >> comma >> b) || comma != ',' || !ss.eof() || r < 1 || b < 1)
    throw std::invalid_argument("--cell \"" + spec + "\": expected R,B (range bins, beams), both ≥ 1");
  return {r, b};
}

model::IntensityBinning parseBinning(const std::string& spec, int bit_depth) {
  const auto colon = spec.find(':');
  const std::string kind = spec.substr(0, colon);
  const std::string args = colon == std::string::npos ? "" : spec.substr(colon + 1);
  try {
    if (kind == "auto" && args.empty()) {
      if (bit_depth == 8) return model::IntensityBinning::uniform8Bit();
      if (bit_depth == 16) return model::IntensityBinning::sourceB16Bit();
      throw std::invalid_argument("no automatic layout for " + std::to_string(bit_depth) + "-bit images");
    }
    if (kind == "b16" && args.empty()) return model::IntensityBinning::sourceB16Bit();
    if (kind == "8bit") {
      if (args.empty()) return model::IntensityBinning::uniform8Bit();
      const auto n = numberList(args, spec);
      if (n.size() != 1 || n[0] != std::floor(n[0])) throw std::invalid_argument("8bit:N needs one whole number");
      return model::IntensityBinning::uniform8Bit(static_cast<int>(n[0]));
    }
    if (kind == "uniform") {
      const auto n = numberList(args, spec);
      if (n.size() != 3 || n[2] != std::floor(n[2])) throw std::invalid_argument("uniform:LO,HI,N needs three numbers");
      return model::IntensityBinning::uniform(n[0], n[1], static_cast<int>(n[2]));
    }
    if (kind == "edges") return model::IntensityBinning(numberList(args, spec));
  } catch (const std::invalid_argument& e) {
    const std::string what = e.what();
    if (what.rfind("--bins", 0) == 0) throw;
    throw std::invalid_argument("--bins \"" + spec + "\": " + what);
  }
  throw std::invalid_argument("--bins \"" + spec + "\": expected auto, 8bit[:N], b16, uniform:LO,HI,N or edges:E0,E1,...");
}

void addImageFiles(model::HistogramAccumulator& acc, const std::vector<std::string>& files, int bit_depth) {
  for (const auto& f : files) {
    GreyPng png = readGreyPng(f);  // throws naming the file
    if (bit_depth != 0 && png.bit_depth != bit_depth)
      throw std::runtime_error(f + ": " + std::to_string(png.bit_depth) + "-bit image, but the other images are " +
                               std::to_string(bit_depth) + "-bit");
    const auto& g = acc.grid();
    if (png.image.rows() != g.image_rows || png.image.cols() != g.image_cols)
      throw std::runtime_error(f + ": image is " + std::to_string(png.image.cols()) + " × " + std::to_string(png.image.rows()) +
                               " (beams × range bins), expected " + std::to_string(g.image_cols) + " × " +
                               std::to_string(g.image_rows) + " like the other images");
    acc.add(png.image);
  }
}

}  // namespace sonarmap::io
