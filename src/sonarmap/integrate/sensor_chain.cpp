#include "sonarmap/integrate/sensor_chain.h"

#include <chrono>
#include <stdexcept>

namespace sonarmap::integrate {
namespace {
using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }
}  // namespace

std::string toString(ModelKind kind) { return kind == ModelKind::kLearned ? "learned" : "tensor"; }

ModelKind modelKindFromString(const std::string& s) {
  if (s == "tensor") return ModelKind::kTensor;
  if (s == "learned") return ModelKind::kLearned;
  throw std::invalid_argument("model.kind: expected 'tensor' (source A) or 'learned' (source B), got '" + s + "'");
}

ForwardProjectionConfig SensorChainConfig::projectionFor(const SonarDescription& sonar) const {
  ForwardProjectionConfig c = forward_projection;
  if (!(c.unresolved_half_width > 0.0)) c.unresolved_half_width = sonar.halfAperture();
  return c;
}

void SensorChainConfig::validate() const {
  if (kind == ModelKind::kLearned && learned_model_file.empty())
    throw std::invalid_argument("model.learned_model_file: model.kind learned needs a model file (`sonarmap calibrate -o`)");
  ForwardProjectionConfig c = forward_projection;
  if (!(c.unresolved_half_width > 0.0)) c.unresolved_half_width = 0.0;  // "half the aperture": valid
  c.validate();
}

void checkLearnedModelFits(const model::LearnedModel& model, const SonarDescription& sonar, const std::string& model_file) {
  const model::CellGrid& g = model.grid();
  if (g.image_rows != sonar.range_bins || g.image_cols != sonar.beams)
    throw std::invalid_argument("the learned model '" + model_file + "' is for images of " +
                                std::to_string(g.image_cols) + " beams × " + std::to_string(g.image_rows) +
                                " range bins, but sensor '" + sonar.id + "' has " + std::to_string(sonar.beams) +
                                " beams × " + std::to_string(sonar.range_bins) + " range bins");
}

SensorChain::SensorChain(const TensorIntegratorConfig& tensor, const SensorChainConfig& chain) : tensor_(tensor), chain_(chain) {
  chain_.validate();
  if (chain_.kind == ModelKind::kLearned && !chain_.learned_model)
    throw std::invalid_argument("model.learned_model_file '" + chain_.learned_model_file +
                                "': the model was not loaded (io::loadLearnedModels reads the files of a config)");
}

ChainPreparedFrame SensorChain::prepare(const SonarDescription& sonar, const PolarImage& raw_image) const {
  ChainPreparedFrame out;
  out.kind = chain_.kind;
  if (chain_.kind == ModelKind::kTensor) {
    out.tensor = tensor_.prepare(sonar, raw_image);
    return out;
  }
  if (raw_image.rows() != sonar.range_bins || raw_image.cols() != sonar.beams)
    throw std::invalid_argument("image is " + std::to_string(raw_image.cols()) + " × " + std::to_string(raw_image.rows()) +
                                " (beams × range bins) but sonar '" + sonar.id + "' has " + std::to_string(sonar.beams) +
                                " × " + std::to_string(sonar.range_bins));
  checkLearnedModelFits(*chain_.learned_model, sonar, chain_.learned_model_file);
  const auto t0 = Clock::now();
  out.detection_probability = chain_.learned_model->detectionProbability(raw_image);
  out.noise_probability = chain_.learned_model->noiseProbability(raw_image);
  out.lookup_s = since(t0);
  out.returns = learnedReturnMask(out).countNonZero();
  return out;
}

PolarImage learnedReturnMask(const ChainPreparedFrame& prepared) {
  if (prepared.kind != ModelKind::kLearned)
    throw std::invalid_argument("learnedReturnMask: the frame was prepared by the tensor chain (model.kind tensor)");
  const PolarImage& det = prepared.detection_probability;
  const PolarImage& noise = prepared.noise_probability;
  if (det.rows() != noise.rows() || det.cols() != noise.cols())
    throw std::invalid_argument("learnedReturnMask: detection and noise probabilities differ in size");
  PolarImage mask(det.rows(), det.cols());
  // A "return" of the learned chain: a pixel the Bayesian image calls more likely an object.
  for (size_t i = 0; i < det.data().size(); ++i) mask.data()[i] = det.data()[i] > noise.data()[i] ? 1.0f : 0.0f;
  return mask;
}

FrameStats SensorChain::apply(map::OccupancyMap& map, const SonarDescription& sonar, const Pose& world_from_sonar,
                              ChainPreparedFrame prepared) const {
  if (prepared.kind != chain_.kind) throw std::invalid_argument("SensorChain::apply: the frame was prepared by another chain");
  if (chain_.kind == ModelKind::kTensor) return tensor_.apply(map, sonar, world_from_sonar, std::move(prepared.tensor));
  const ForwardProjectionIntegrator projector(chain_.projectionFor(sonar));
  ForwardProjectionStats p =
      projector.integrate(map, sonar, world_from_sonar, prepared.detection_probability, prepared.noise_probability);
  FrameStats stats;
  stats.preprocess_s = prepared.lookup_s;
  stats.tensor_s = p.project_s;
  stats.update_s = p.update_s;
  stats.returns = prepared.returns;
  stats.voxels_updated = p.cells_updated;
  stats.blocks_touched = p.touched_blocks.size();
  stats.touched_blocks = std::move(p.touched_blocks);
  return stats;
}

FrameStats SensorChain::integrate(map::OccupancyMap& map, const SonarDescription& sonar, const Pose& world_from_sonar,
                                  const PolarImage& raw_image) const {
  return apply(map, sonar, world_from_sonar, prepare(sonar, raw_image));
}

}  // namespace sonarmap::integrate
