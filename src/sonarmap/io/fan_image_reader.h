#pragma once
// Cartesian fan images, as sonar GUIs export them (a picture of the fan, not the beams), read as
// polar frames: each image is resampled through the sensor's bearing table (image/fan_resample.h),
// so `sonarmap convert` turns such a folder into a dataset like any recording.
//
//   <dir>/fan.yaml     format: sonarmap-fan-images/1
//                      sensor: {a dataset.yaml sensor entry: the polar geometry to resample to}
//                      fan:    {metres_per_pixel: M, apex_row: R, apex_col: C}
//                              (apex_row and apex_col together, or neither: then the image must
//                              be exactly FanGeometry::enclosing(sensor, M), the smallest image
//                              that holds the fan)
//                      frames: frames.csv   (optional; this is the default)
//   <dir>/frames.csv   t,image — time (s) and the PNG's path relative to <dir>, one row per frame
//
// The PNGs are grey (8 or 16 bit, docs/bad_input.md's rules) at the sensor's `intensity_bits`;
// every image has the same size. Polar cells whose bin centre and bearing fall outside the image
// read 0 (no return).
#include <string>
#include <vector>

#include "sonarmap/image/fan_resample.h"
#include "sonarmap/io/sonar_reader.h"

namespace sonarmap::io {

// True if `dir` is a directory holding a fan.yaml.
bool isFanImageDirectory(const std::string& dir);

class FanImageReader : public SonarReader {
 public:
  // Reads fan.yaml and the frame list; errors name the file, line and field.
  explicit FanImageReader(const std::string& dir);
  bool next(SonarFrame& frame) override;
  std::string format() const override { return "fan"; }
  std::size_t size() const { return frames_.size(); }
  const SonarDescription& sonar() const { return sonar_; }

 private:
  struct Entry {
    double time;
    std::string png;
    int line;  // in frames.csv, for errors
  };
  // geometry_ for an image of `rows` × `cols`; throws naming `png` if it does not fit fan.yaml.
  FanGeometry geometryFor(int rows, int cols, const std::string& png) const;

  std::string yaml_path_, frames_path_;
  SonarDescription sonar_;
  double metres_per_pixel_ = 0.0;
  bool has_apex_ = false;
  // With an apex: its apex and scale (each image gives rows and cols); without: the enclosing fan.
  FanGeometry geometry_;
  std::vector<Entry> frames_;
  std::size_t next_ = 0;
};

}  // namespace sonarmap::io
