#pragma once
// Rendering an EvaluationResult: JSON text (undefined values, NaN, become null) and a readable
// report. Text only: the JSON library (nlohmann) stays in report.cpp.
#include <string>

#include "sonarmap/eval/metrics.h"

namespace sonarmap::eval {

// One JSON object with every metric (the keys of docs/evaluation.md); `indent` as in JSON dumps
// (−1: one line).
std::string toJsonText(const EvaluationResult& result, int indent = 2);
std::string formatReport(const EvaluationResult& result);

}  // namespace sonarmap::eval
