#include "input_counters.h"

namespace sonarmap::ros1 {

const char* toString(InputProblem p) {
  switch (p) {
    case InputProblem::kSizeMismatch: return "size_mismatch";
    case InputProblem::kUnknownSensor: return "unknown_sensor";
    case InputProblem::kBadPose: return "bad_pose";
    case InputProblem::kFrameTimeBackwards: return "frame_time_backwards";
    case InputProblem::kPoseTimeBackwards: return "pose_time_backwards";
    case InputProblem::kUndecodable: return "undecodable";
    case InputProblem::kPoseLookupFailed: return "pose_lookup_failed";
    case InputProblem::kTransportGap: return "transport_gap";
    case InputProblem::kRejected: return "rejected";
    case InputProblem::kCount: break;
  }
  return "?";
}

bool InputCounters::add(InputProblem p, std::uint64_t n) {
  const std::lock_guard lock(mutex_);
  auto& c = counts_[static_cast<std::size_t>(p)];
  const bool first = c == 0;
  c += n;
  return first;
}

std::uint64_t InputCounters::get(InputProblem p) const {
  const std::lock_guard lock(mutex_);
  return counts_[static_cast<std::size_t>(p)];
}

std::uint64_t InputCounters::total() const {
  const std::lock_guard lock(mutex_);
  std::uint64_t t = 0;
  for (std::size_t i = 0; i < counts_.size(); ++i)
    if (static_cast<InputProblem>(i) != InputProblem::kTransportGap) t += counts_[i];
  return t;
}

}  // namespace sonarmap::ros1
