#include "sonarmap/eval/visibility.h"

#include "sonarmap/geometry/spherical.h"

namespace sonarmap::eval {

namespace {

bool boxesMeet(const AlignedBox& a, const AlignedBox& b) {
  return !a.empty() && !b.empty() && (a.min.array() <= b.max.array()).all() && (b.min.array() <= a.max.array()).all();
}

}  // namespace

FrameVisibility::FrameVisibility(const std::vector<FrameView>& frames, const GroundTruthGeometry& truth, double occlusion_tolerance)
    : truth_(truth), tolerance_(occlusion_tolerance) {
  frames_.reserve(frames.size());
  for (const auto& f : frames) {
    frames_.push_back({&f.sonar, f.world_from_sonar.inverse(), f.world_from_sonar.position(), f.sonar.fieldOfViewBox(f.world_from_sonar)});
    view_box_.extend(frames_.back().box);
  }
}

std::vector<int> FrameVisibility::framesMeeting(const AlignedBox& box) const {
  std::vector<int> out;
  for (size_t f = 0; f < frames_.size(); ++f)
    if (boxesMeet(frames_[f].box, box)) out.push_back(static_cast<int>(f));
  return out;
}

bool FrameVisibility::inFieldOfView(int f, const Vec3& p) const {
  const Frame& fr = frames_[static_cast<size_t>(f)];
  return fr.box.contains(p) && fr.sonar->inFieldOfView(toSpherical(fr.sonar_from_world * p));
}

bool FrameVisibility::inLineOfSight(int f, const Vec3& p) const {
  if (!inFieldOfView(f, p)) return false;
  const Vec3& o = frames_[static_cast<size_t>(f)].origin;
  const Vec3 d = p - o;
  const double range = d.norm();
  if (!(range > tolerance_)) return true;
  const auto hit = truth_.firstHit(o, d / range, range - tolerance_);
  return !hit.has_value();
}

bool FrameVisibility::seenByAny(const Vec3& p, bool line_of_sight, const std::vector<int>* subset) const {
  auto test = [&](int f) { return line_of_sight ? inLineOfSight(f, p) : inFieldOfView(f, p); };
  if (subset) {
    for (int f : *subset)
      if (test(f)) return true;
    return false;
  }
  for (size_t f = 0; f < frames_.size(); ++f)
    if (test(static_cast<int>(f))) return true;
  return false;
}

}  // namespace sonarmap::eval
