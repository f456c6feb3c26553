#pragma once
// A time-stamped vehicle pose record (H_IR over time) and its interpolation to sonar frame times:
// linear in position, spherical-linear in attitude (SPEC §6).
#include <stdexcept>
#include <string>
#include <vector>

#include "sonarmap/geometry/pose.h"

namespace sonarmap {

struct TimedPose {
  double time = 0.0;  // s
  Pose pose;
};

class PoseLookupError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

class PoseRecord {
 public:
  PoseRecord() = default;
  // Throws std::invalid_argument unless times are finite and strictly increasing.
  explicit PoseRecord(std::vector<TimedPose> samples);

  const std::vector<TimedPose>& samples() const { return samples_; }
  bool empty() const { return samples_.empty(); }
  double startTime() const { return samples_.front().time; }
  double endTime() const { return samples_.back().time; }

  // Appends a sample after the last one. Throws std::invalid_argument (and leaves the record as it
  // was) unless its time is finite and later than endTime().
  void append(const TimedPose& sample);
  // Forgets the samples that no lookup at or after `time` needs: every sample before the last one
  // at or before `time` (that one is kept as the left end of the interval around `time`).
  void eraseBefore(double time);

  // The pose at `time`. Throws PoseLookupError when the time is outside the record, or when the two
  // samples around it are more than `max_gap` seconds apart (a gap in the navigation data).
  Pose at(double time, double max_gap) const;

 private:
  std::vector<TimedPose> samples_;
};

}  // namespace sonarmap
