#pragma once
// A polar sonar image: rows = range bins (row 0 nearest), columns = beams (column 0 = most
// negative azimuth). Intensities are stored as float whatever the sensor's bit depth, so 8- and
// 16-bit data, pooled averages and probabilities share one type.
#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace sonarmap {

class PolarImage {
 public:
  PolarImage() = default;
  PolarImage(int rows, int cols, float fill = 0.0f)
      : rows_(rows), cols_(cols), data_(checkedSize(rows, cols), fill) {}

  int rows() const { return rows_; }
  int cols() const { return cols_; }
  bool empty() const { return data_.empty(); }

  float& at(int row, int col) { return data_[index(row, col)]; }
  float at(int row, int col) const { return data_[index(row, col)]; }
  float* rowData(int row) { return data_.data() + index(row, 0); }
  const float* rowData(int row) const { return data_.data() + index(row, 0); }
  std::vector<float>& data() { return data_; }
  const std::vector<float>& data() const { return data_; }

  size_t countNonZero() const {
    size_t n = 0;
    for (float v : data_) n += v != 0.0f;
    return n;
  }

  // Spelled out (not `= default`) so the header stays valid C++17: ROS 1's message headers do not
  // compile as C++20, and ros/ includes this header from C++17 translation units.
  bool operator==(const PolarImage& o) const { return rows_ == o.rows_ && cols_ == o.cols_ && data_ == o.data_; }
  bool operator!=(const PolarImage& o) const { return !(*this == o); }

 private:
  static size_t checkedSize(int rows, int cols) {
    if (rows < 0 || cols < 0) throw std::invalid_argument("PolarImage: negative size");
    return static_cast<size_t>(rows) * static_cast<size_t>(cols);
  }
  size_t index(int row, int col) const { return static_cast<size_t>(row) * static_cast<size_t>(cols_) + static_cast<size_t>(col); }

  int rows_ = 0;
  int cols_ = 0;
  std::vector<float> data_;
};

}  // namespace sonarmap
