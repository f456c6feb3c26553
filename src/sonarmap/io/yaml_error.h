#pragma once
// The error of every YAML reader (configs, datasets, sensors, scenes): a std::runtime_error whose
// message names the file (or context), the line and the field. No parser types here.
#include <stdexcept>

namespace sonarmap::io {

class YamlError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

}  // namespace sonarmap::io
