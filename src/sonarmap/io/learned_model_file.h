#pragma once
// Learned noise/detection model files (sonarmap/model/learned_model.h).
//
// Format: one JSON document, version 1,
//   { "format": "sonarmap-learned-model", "version": 1,
//     "checksum": "fnv1a64:<16 hex digits>",   // of payload.dump() (compact, sorted keys)
//     "payload": { "grid": {image_rows, image_cols, cell_range_bins, cell_beams},
//                  "bin_edges": [...], "floor": 1e-4,
//                  "noise": {"probabilities": [cells × bins, bin fastest], "samples": [cells]},
//                  "detection": {"probabilities": [...], "pooled": [bins], "cells_with_evidence": n,
//                                "samples", "p_no_object", "object_weight", "fallback", "step8_l1": [cells]},
//                  "provenance": {...free-form: inputs, options...} } }
// Written atomically. Reading checks format, version, checksum (so a truncated or edited file is
// an error, not a silently different model), sizes and value ranges; every error names the file.
// Size: about 20 bytes per (cell, bin) and model, e.g. 96 × 512 pixels × 16 bins ≈ 32 MB per-pixel;
// use cells (--cell) for compact files.
//
// The JSON parser (nlohmann) stays in the .cpp: this header takes and gives text.
#include <string>
#include <utility>
#include <vector>

#include "sonarmap/model/learned_model.h"

namespace sonarmap::io {

inline constexpr const char* kLearnedModelFormat = "sonarmap-learned-model";
inline constexpr int kLearnedModelVersion = 1;

struct LearnedModelFile {
  model::LearnedModel model;
  std::string provenance_json;  // whatever the writer stored, as compact JSON text (an object; "{}" if none)
};

// The file's text. `provenance_json`: a JSON object as text (std::invalid_argument otherwise).
std::string learnedModelToText(const model::LearnedModel& model, const std::string& provenance_json = "{}");
// Parses a file's text; `context` names the source in error messages (e.g. the file name). Every
// error, invalid JSON included, is a std::runtime_error naming `context`.
LearnedModelFile learnedModelFromText(const std::string& text, const std::string& context);

void writeLearnedModel(const std::string& path, const model::LearnedModel& model, const std::string& provenance_json = "{}");
LearnedModelFile readLearnedModel(const std::string& path);

// --- Calibration inputs (shared by `sonarmap calibrate`, `sonarmap learned-eval` and tests) ---

// The *.png files directly in `dir` (not recursive), sorted by name. Throws std::runtime_error
// naming `dir` if it is not a directory or holds no PNG.
std::vector<std::string> listPngFiles(const std::string& dir);

// Bin layouts by name: "auto" (8-bit data → uniform8Bit(), 16-bit → sourceB16Bit()),
// "8bit" or "8bit:N" (N equal bins over 0…256), "b16" (sourceB16Bit), "uniform:LO,HI,N",
// "edges:E0,E1,…". Throws std::invalid_argument naming the spec.
model::IntensityBinning parseBinning(const std::string& spec, int bit_depth);

// A cell size "R,B" (range bins, beams; both >= 1), as the --cell option takes it. Throws
// std::invalid_argument naming the spec.
std::pair<int, int> parseCellSize(const std::string& spec);

// Reads every file as a grey PNG and adds it to `acc`. Throws std::runtime_error naming the file
// if it is unreadable, its size differs from the accumulator's grid, or its bit depth differs
// from `bit_depth` (0 = any).
void addImageFiles(model::HistogramAccumulator& acc, const std::vector<std::string>& files, int bit_depth = 0);

}  // namespace sonarmap::io
