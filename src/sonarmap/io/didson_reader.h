#pragma once
// DIDSON frames stored as polar PNG + per-frame JSON, the layout of the public
// pvazteixeira/multibeam data (tests/data/didson_hull):
//
//   <dir>/<t>.png or <t>_raw.png   8-bit grey, num_beams columns × num_bins rows
//   <dir>/<t>.json                  {fov (rad), min_range, max_range (m), num_beams, num_bins,
//                                    noise, rx_gain, psf[], taper[]}
//   <dir>/didson.json or <dir>/../didson.json (optional): the sensor file, same keys plus
//                                    `azimuths` (rad, one per beam) — the bearing table
//   <t> = acquisition time in microseconds since 1970 (e.g. 1468966397006010 = 2016-07-19).
//
// Conventions (docs/formats.md): row 0 = nearest bin (min_range), columns in beam order with
// column 0 = beam 0 = the most negative azimuth (azimuths[0] = −0.2569 rad); DIDSON, like ARIS,
// numbers beams from right to left, which matches sonarmap's column 0 = towards −y. Without an
// azimuth table the beams are spread uniformly over `fov`. Elevation aperture: 14° (DIDSON 300
// data sheet), overridable.
#include <string>
#include <vector>

#include "sonarmap/io/sonar_reader.h"

namespace sonarmap::io {

// True if `dir` holds at least one <digits>[_raw].png with a matching <digits>.json.
bool isDidsonDirectory(const std::string& dir);

struct DidsonOptions {
  double elevation_aperture = 0.24434609527920614;  // rad = 14°, DIDSON vertical beam width
  std::string sensor_id = "didson";
};

// Sensor description from a DIDSON JSON object (per-frame or didson.json); `azimuths` is used when
// present with num_beams entries. Throws std::runtime_error naming `context` and the field.
SonarDescription parseDidsonSensor(const std::string& json_text, const std::string& context, const DidsonOptions& options = {});

class DidsonReader : public SonarReader {
 public:
  explicit DidsonReader(const std::string& dir, DidsonOptions options = {});
  bool next(SonarFrame& frame) override;
  std::string format() const override { return "didson"; }
  std::size_t size() const { return frames_.size(); }

 private:
  struct Entry {
    std::string png, json;
    double time;
  };
  std::vector<Entry> frames_;
  std::vector<double> azimuths_;  // from didson.json, may be empty
  DidsonOptions options_;
  std::size_t next_ = 0;
};

}  // namespace sonarmap::io
