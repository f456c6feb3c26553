#pragma once
// Per-beam scoring of a return detector against annotated first returns (real DIDSON frames).
#include <vector>

#include "sonarmap/image/polar_image.h"

namespace sonarmap::eval {

// ---------------------------------------------------------------------------------------------
// Scoring a detector image against hand-annotated first returns (used by `sonarmap learned-eval`
// and the real-data tests; pure computation, here so both share one definition). An evaluation
// type: it lives in eval, not in the model it scores.
//
// A detector is an image plus a threshold: pixel (i, j) is a detection when value ≥ threshold.
// Along beam j (column), the first detection is the smallest row i (nearest range) detected.
// For a beam with an annotated first return at row a:
//   detected     first detection within ±tolerance rows of a;
//   early        first detection more than `tolerance` rows before a (a false alarm in the water
//                column in front of the return: the detector would report an obstacle too close);
//   missed       no detection, or the first one more than `tolerance` rows after a.
// Pixel false alarms: among the pixels of annotated beams in front of the return (rows < a −
// tolerance, which by the annotation's definition are water), the ones detected.
// Beams without an annotation are counted apart (we cannot tell whether they are empty or simply
// not annotated).
struct FirstReturnScore {
  long annotated_beams = 0;
  long detected = 0;
  long early = 0;
  long missed = 0;
  long front_pixels = 0;           // pixels in front of the annotated returns
  long front_false_alarms = 0;     // of those, detected
  long unannotated_beams = 0;
  long unannotated_with_detection = 0;

  double detectionRate() const { return annotated_beams ? static_cast<double>(detected) / static_cast<double>(annotated_beams) : 0.0; }
  double earlyRate() const { return annotated_beams ? static_cast<double>(early) / static_cast<double>(annotated_beams) : 0.0; }
  double pixelFalseAlarmRate() const { return front_pixels ? static_cast<double>(front_false_alarms) / static_cast<double>(front_pixels) : 0.0; }
  FirstReturnScore& operator+=(const FirstReturnScore& o);
};

// annotated_row[j] = the annotated first-return row of beam j, or -1 for none
// (annotated_row.size() must equal detector.cols()).
FirstReturnScore scoreFirstReturns(const PolarImage& detector, double threshold, const std::vector<int>& annotated_row,
                                   int tolerance = 3);
// The first row of each column whose mask value is non-zero, -1 where none.
std::vector<int> firstNonZeroRowPerColumn(const PolarImage& mask);

}  // namespace sonarmap::eval
