#pragma once
// One sensor's chain from a raw polar image to a map update, chosen per sensor by the mapping config
// (`model.kind`):
//   * kTensor (default): source A — preprocessing, the B-spline probability tensor and the voxel
//     update of TensorIntegrator (integrate/tensor_integrator.h).
//   * kLearned: source B — the learned per-pixel noise and detection models (model/learned_model.h)
//     give P(I | occupied) and P(I | empty) for every pixel of the RAW image (their ratio is the
//     Bayesian image [B 3-7]); forward projection (integrate/forward_projection.h) spreads each pixel
//     over its unresolved angle and gives every touched cell the Elfes update [B 4-4]. The tensor
//     chain's preprocessing, sensor model and free-space settings do not apply: B has no threshold
//     and no separate free-space step (noise-like pixels lower the cells they reach).
// Both chains split into prepare (no map, no pose: runs on the streaming mapper's preparation thread)
// and apply (everything that touches the map), and integrate = apply(prepare).
#include <memory>
#include <string>

#include "sonarmap/integrate/forward_projection.h"
#include "sonarmap/integrate/tensor_integrator.h"
#include "sonarmap/model/learned_model.h"

namespace sonarmap::integrate {

enum class ModelKind { kTensor, kLearned };
std::string toString(ModelKind kind);                 // "tensor" | "learned"
ModelKind modelKindFromString(const std::string& s);  // throws std::invalid_argument("model.kind: …")

struct SensorChainConfig {
  ModelKind kind = ModelKind::kTensor;  // source A's model unless a learned model is asked for
  // kLearned: the model file (`sonarmap calibrate -o`), as written in the config (for messages; a
  // relative path is resolved against the config file's directory by io::loadLearnedModels).
  std::string learned_model_file;
  // kLearned: the model itself, loaded from learned_model_file by io::loadLearnedModels (the core
  // reads no files). Shared: sensors naming the same file share one copy.
  std::shared_ptr<const model::LearnedModel> learned_model;
  // kLearned: the spread and cell selection of the forward projection. unresolved_half_width ≤ 0
  // means half the sonar's elevation aperture (B used ±7°, matched to its other sonar; for one
  // sonar the unresolved angle spans its aperture). See ForwardProjectionConfig for the rest.
  ForwardProjectionConfig forward_projection = defaultForwardProjection();

  static ForwardProjectionConfig defaultForwardProjection() {
    ForwardProjectionConfig c;
    c.unresolved_half_width = 0.0;  // half the aperture
    return c;
  }
  // The forward projection for `sonar` (the half-width resolved).
  ForwardProjectionConfig projectionFor(const SonarDescription& sonar) const;
  // Throws std::invalid_argument naming the field (model.learned_model_file, forward_projection.…).
  void validate() const;
};

// A learned model must describe the sonar's raw image: model.grid() image_rows × image_cols =
// range bins × beams. Throws std::invalid_argument naming `model_file`, the model's and the sonar's size
// (callers prefix the config field).
void checkLearnedModelFits(const model::LearnedModel& model, const SonarDescription& sonar, const std::string& model_file);

// A frame after the map-independent part of its chain.
struct ChainPreparedFrame {
  ModelKind kind = ModelKind::kTensor;
  PreparedFrame tensor;                     // kTensor
  PolarImage detection_probability;        // kLearned: P(I | occupied) per pixel
  PolarImage noise_probability;            // kLearned: P(I | empty) per pixel
  std::uint64_t returns = 0;               // kLearned: pixels whose Bayesian image exceeds ½
  double lookup_s = 0;                     // kLearned: the two lookups, wall clock
};

// The learned chain's returns, at the raw image's resolution: 1 where the Bayesian image [B 3-7]
// exceeds ½ (P(I | occupied) > P(I | empty)), 0 elsewhere — what ChainPreparedFrame::returns counts
// and what `sonarmap detect` writes for model.kind learned. Throws std::invalid_argument for a frame
// prepared by the tensor chain (its returns are the preprocessed image's, see preprocessImage).
PolarImage learnedReturnMask(const ChainPreparedFrame& prepared);

class SensorChain {
 public:
  // Throws std::invalid_argument for a bad config, or kLearned without a loaded model (naming the file).
  SensorChain(const TensorIntegratorConfig& tensor, const SensorChainConfig& chain = {});

  ModelKind kind() const { return chain_.kind; }
  const SensorChainConfig& chainConfig() const { return chain_; }
  const TensorIntegrator& tensorIntegrator() const { return tensor_; }

  // prepare throws std::invalid_argument if the image does not match `sonar` (or, learned, the model).
  ChainPreparedFrame prepare(const SonarDescription& sonar, const PolarImage& raw_image) const;
  // FrameStats for the learned chain: preprocess_s = the lookups, tensor_s = the projection,
  // update_s = the Elfes updates; voxels_updated = cells updated; touched_blocks = their blocks.
  FrameStats apply(map::OccupancyMap& map, const SonarDescription& sonar, const Pose& world_from_sonar,
                   ChainPreparedFrame prepared) const;
  FrameStats integrate(map::OccupancyMap& map, const SonarDescription& sonar, const Pose& world_from_sonar,
                       const PolarImage& raw_image) const;

 private:
  TensorIntegrator tensor_;
  SensorChainConfig chain_;
};

}  // namespace sonarmap::integrate
