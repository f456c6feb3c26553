#pragma once
// Counts of bad and lost input by kind, each logged once (the first time) and then only counted and
// reported in /diagnostics and ~stats — never one log line per message, never silently dropped.
#include <array>
#include <cstdint>
#include <mutex>
#include <string>

namespace sonarmap::ros1 {

enum class InputProblem {
  kSizeMismatch,     // image size differs from the sensor description
  kUnknownSensor,    // header.frame_id names no configured sensor of that topic
  kBadPose,          // NaN/inf or non-unit quaternion
  kFrameTimeBackwards,
  kPoseTimeBackwards,
  kUndecodable,      // unsupported encoding/dtype, inconsistent fields
  kPoseLookupFailed, // tf could not give world → vehicle at a stamp
  kTransportGap,     // messages missing before the node saw them (header.seq gaps)
  kRejected,         // the Mapper refused it for another reason
  kCount
};

const char* toString(InputProblem p);

class InputCounters {
 public:
  // Counts `n` occurrences; returns true the first time a kind is seen (the caller logs `detail` then).
  bool add(InputProblem p, std::uint64_t n = 1);
  std::uint64_t get(InputProblem p) const;
  std::uint64_t total() const;

 private:
  mutable std::mutex mutex_;
  std::array<std::uint64_t, static_cast<std::size_t>(InputProblem::kCount)> counts_{};
};

}  // namespace sonarmap::ros1
