#include "sonarmap/io/dataset_source.h"

#include <cmath>
#include <stdexcept>

#include "sonarmap/io/csv.h"
#include "sonarmap/io/png_image.h"

namespace sonarmap::io {
namespace {

// frames.csv line of every frame (readDataset keeps file order), for error messages.
std::vector<int> frameLines(const Dataset& dataset) {
  try {
    const CsvTable t = readCsv(dataset.directory + "/" + dataset.frames_file);
    if (t.lines.size() == dataset.frames.size()) return t.lines;
  } catch (const std::exception&) {
  }
  return {};
}

}  // namespace

DatasetSource::DatasetSource(const Dataset& dataset)
    : dataset_(dataset), frames_path_(dataset.directory + "/" + dataset.frames_file), lines_(frameLines(dataset)) {}

engine::SourceFrame DatasetSource::frame(std::size_t i) const {
  const FrameEntry& f = dataset_.frames.at(i);
  return {f.time, f.sensor, f.image};
}

std::string DatasetSource::where(std::size_t i) const {
  const FrameEntry& f = dataset_.frames.at(i);
  return frames_path_ + ": " + (lines_.empty() ? "frame " + std::to_string(i + 1) : "line " + std::to_string(lines_[i])) +
         " (t = " + std::to_string(f.time) + " s, sensor '" + f.sensor + "', " + f.image + ")";
}

PolarImage DatasetSource::readImage(std::size_t i, const SonarDescription& sonar) {
  const std::string image_path = dataset_.imagePath(dataset_.frames.at(i));
  GreyPng png = readGreyPng(image_path);
  if (png.image.rows() != sonar.range_bins || png.image.cols() != sonar.beams)
    throw std::runtime_error(image_path + ": image is " + std::to_string(png.image.cols()) + " × " +
                             std::to_string(png.image.rows()) + " (beams × range bins) but sensor '" + sonar.id +
                             "' has " + std::to_string(sonar.beams) + " × " + std::to_string(sonar.range_bins) +
                             " (" + where(i) + ")");
  try {
    requireSensorBitDepth(png, image_path, sonar);
  } catch (const std::runtime_error& e) {
    throw std::runtime_error(std::string(e.what()) + " (" + where(i) + ")");
  }
  return std::move(png.image);
}

std::optional<model::PoseUncertainty> DatasetSource::poseUncertainty() const {
  const auto& u = dataset_.pose_uncertainty;
  if (u.empty()) return std::nullopt;
  model::PoseUncertainty rms;
  for (const auto& p : u) {
    rms.position += p.position * p.position;
    rms.yaw += p.yaw * p.yaw;
    rms.pitch_roll += p.pitch_roll * p.pitch_roll;
  }
  const double n = static_cast<double>(u.size());
  rms.position = std::sqrt(rms.position / n);
  rms.yaw = std::sqrt(rms.yaw / n);
  rms.pitch_roll = std::sqrt(rms.pitch_roll / n);
  return rms;
}

}  // namespace sonarmap::io
