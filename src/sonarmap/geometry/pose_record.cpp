#include "sonarmap/geometry/pose_record.h"

#include <algorithm>
#include <cmath>
#include <sstream>

namespace sonarmap {

PoseRecord::PoseRecord(std::vector<TimedPose> samples) : samples_(std::move(samples)) {
  for (size_t i = 0; i < samples_.size(); ++i) {
    if (!std::isfinite(samples_[i].time)) throw std::invalid_argument("pose " + std::to_string(i) + ": time is not finite");
    if (i > 0 && !(samples_[i].time > samples_[i - 1].time))
      throw std::invalid_argument("pose " + std::to_string(i) + ": times must be strictly increasing");
  }
}

void PoseRecord::append(const TimedPose& sample) {
  if (!std::isfinite(sample.time)) throw std::invalid_argument("pose: time is not finite");
  if (!samples_.empty() && !(sample.time > samples_.back().time)) {
    std::ostringstream s;
    s.precision(12);
    s << "pose: time " << sample.time << " s is not after the last pose (" << samples_.back().time
      << " s); times must be strictly increasing";
    throw std::invalid_argument(s.str());
  }
  samples_.push_back(sample);
}

void PoseRecord::eraseBefore(double time) {
  // First sample after `time`; the one before it stays.
  auto it = std::upper_bound(samples_.begin(), samples_.end(), time,
                             [](double t, const TimedPose& p) { return t < p.time; });
  if (it == samples_.begin()) return;
  samples_.erase(samples_.begin(), it - 1);
}

Pose PoseRecord::at(double time, double max_gap) const {
  auto fmt = [](double v) {
    std::ostringstream s;
    s.precision(12);
    s << v;
    return s.str();
  };
  if (samples_.empty()) throw PoseLookupError("no poses in the record");
  if (!(time >= startTime() && time <= endTime()))
    throw PoseLookupError("time " + fmt(time) + " s is outside the pose record [" + fmt(startTime()) + ", " +
                          fmt(endTime()) + "] s");
  const auto it = std::lower_bound(samples_.begin(), samples_.end(), time,
                                   [](const TimedPose& p, double t) { return p.time < t; });
  if (it->time == time) return it->pose;
  const TimedPose& b = *it;
  const TimedPose& a = *(it - 1);
  if (b.time - a.time > max_gap)
    throw PoseLookupError("time " + fmt(time) + " s falls in a gap of " + fmt(b.time - a.time) +
                          " s in the pose record (limit " + fmt(max_gap) + " s)");
  return Pose::Interpolate(a.pose, b.pose, (time - a.time) / (b.time - a.time));
}

}  // namespace sonarmap
