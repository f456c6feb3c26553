#include "sonarmap/eval/first_return_score.h"

#include <stdexcept>
#include <string>

namespace sonarmap::eval {

FirstReturnScore& FirstReturnScore::operator+=(const FirstReturnScore& o) {
  annotated_beams += o.annotated_beams;
  detected += o.detected;
  early += o.early;
  missed += o.missed;
  front_pixels += o.front_pixels;
  front_false_alarms += o.front_false_alarms;
  unannotated_beams += o.unannotated_beams;
  unannotated_with_detection += o.unannotated_with_detection;
  return *this;
}

FirstReturnScore scoreFirstReturns(const PolarImage& detector, double threshold, const std::vector<int>& annotated_row,
                                   int tolerance) {
  if (static_cast<int>(annotated_row.size()) != detector.cols())
    throw std::invalid_argument("scoreFirstReturns: " + std::to_string(annotated_row.size()) + " annotations for " +
                                std::to_string(detector.cols()) + " beams");
  if (tolerance < 0) throw std::invalid_argument("scoreFirstReturns: negative tolerance");
  FirstReturnScore s;
  for (int j = 0; j < detector.cols(); ++j) {
    int first = -1;
    for (int i = 0; i < detector.rows() && first < 0; ++i)
      if (detector.at(i, j) >= threshold) first = i;
    const int a = annotated_row[static_cast<size_t>(j)];
    if (a < 0) {
      ++s.unannotated_beams;
      s.unannotated_with_detection += first >= 0;
      continue;
    }
    ++s.annotated_beams;
    if (first >= 0 && std::abs(first - a) <= tolerance)
      ++s.detected;
    else if (first >= 0 && first < a - tolerance)
      ++s.early;
    else
      ++s.missed;
    for (int i = 0; i < std::min(a - tolerance, detector.rows()); ++i) {
      ++s.front_pixels;
      s.front_false_alarms += detector.at(i, j) >= threshold;
    }
  }
  return s;
}

std::vector<int> firstNonZeroRowPerColumn(const PolarImage& mask) {
  std::vector<int> rows(static_cast<size_t>(mask.cols()), -1);
  for (int j = 0; j < mask.cols(); ++j)
    for (int i = 0; i < mask.rows(); ++i)
      if (mask.at(i, j) != 0.0f) {
        rows[static_cast<size_t>(j)] = i;
        break;
      }
  return rows;
}

}  // namespace sonarmap::eval
