#pragma once
// A SPEC §8 dataset directory as the engine's MappingSource: its sensors, poses and frames (as read by
// readDataset) and its PNG images, read when the engine asks for them.
#include <string>
#include <vector>

#include "sonarmap/engine/mapping_run.h"
#include "sonarmap/io/dataset.h"

namespace sonarmap::io {

class DatasetSource : public engine::MappingSource {
 public:
  // `dataset` must outlive the source. Reads frames.csv's line numbers once, for messages.
  explicit DatasetSource(const Dataset& dataset);

  const std::vector<SonarDescription>& sensors() const override { return dataset_.sensors; }
  const PoseRecord& poses() const override { return dataset_.poses; }
  std::size_t frameCount() const override { return dataset_.frames.size(); }
  engine::SourceFrame frame(std::size_t i) const override;
  std::string name() const override { return "the dataset '" + dataset_.directory + "'"; }
  std::string framesName() const override { return frames_path_; }
  std::string where(std::size_t i) const override;
  // The PNG, whose size must be the sensor's (beams × range bins) and whose bit depth must fit its
  // intensity_bits; std::runtime_error names the image and where(i).
  PolarImage readImage(std::size_t i, const SonarDescription& sonar) override;
  // The root mean square of poses.csv's std columns over the pose samples; none without them.
  std::optional<model::PoseUncertainty> poseUncertainty() const override;

 private:
  const Dataset& dataset_;
  std::string frames_path_;
  std::vector<int> lines_;  // frames.csv line of every frame; empty if the file no longer matches
};

}  // namespace sonarmap::io
