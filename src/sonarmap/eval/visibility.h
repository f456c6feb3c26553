#pragma once
// Which ground-truth points the frames of a map could have seen: inside some frame's field of view
// and, optionally, in its line of sight (not hidden behind another surface). Recall and the expected
// objects are defined over these points (docs/evaluation.md).
#include <vector>

#include "sonarmap/eval/ground_truth.h"
#include "sonarmap/geometry/sonar.h"

namespace sonarmap::eval {

// One frame that went into the map: which sonar, and where it was (H_IS = H_IR · H_RS).
struct FrameView {
  SonarDescription sonar;
  Pose world_from_sonar;
};

class FrameVisibility {
 public:
  // `frames` must outlive this object. `occlusion_tolerance` (m): a surface met less than this in
  // front of a point does not hide it (the point's own surface, seen at grazing incidence, and
  // facets of the ray caster's triangulation are within it).
  FrameVisibility(const std::vector<FrameView>& frames, const GroundTruthGeometry& truth, double occlusion_tolerance);

  bool empty() const { return frames_.empty(); }
  // The union of the frames' field-of-view boxes (empty if there is no frame).
  const AlignedBox& viewBox() const { return view_box_; }
  // Indices of the frames whose field-of-view box meets `box`.
  std::vector<int> framesMeeting(const AlignedBox& box) const;

  // p lies inside frame f's field of view (range, azimuth, elevation).
  bool inFieldOfView(int f, const Vec3& p) const;
  // ... and the ray from frame f's sonar to p meets no surface more than the tolerance before p.
  bool inLineOfSight(int f, const Vec3& p) const;
  // Over a list of frames (all frames if `subset` is null).
  bool seenByAny(const Vec3& p, bool line_of_sight, const std::vector<int>* subset = nullptr) const;

 private:
  struct Frame {
    const SonarDescription* sonar;
    Pose sonar_from_world;
    Vec3 origin;
    AlignedBox box;
  };
  const GroundTruthGeometry& truth_;
  double tolerance_;
  std::vector<Frame> frames_;
  AlignedBox view_box_;
};

}  // namespace sonarmap::eval
