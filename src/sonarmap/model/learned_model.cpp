#include "sonarmap/model/learned_model.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

#include "sonarmap/geometry/sonar.h"

namespace sonarmap::model {

// ---------------------------------------------------------------------------------------------
// IntensityBinning

IntensityBinning::IntensityBinning(std::vector<double> edges) : edges_(std::move(edges)) {
  if (edges_.size() < 2) throw std::invalid_argument("IntensityBinning: need at least 2 edges (1 bin)");
  for (size_t i = 0; i < edges_.size(); ++i) {
    if (!std::isfinite(edges_[i]))
      throw std::invalid_argument("IntensityBinning: edge " + std::to_string(i) + " is not finite");
    if (i > 0 && !(edges_[i] > edges_[i - 1]))
      throw std::invalid_argument("IntensityBinning: edges must increase strictly (edge " + std::to_string(i) + ")");
  }
}

IntensityBinning IntensityBinning::sourceB16Bit() {
  std::vector<double> e{0.0, 80.0};
  const int interior = 23;
  for (int k = 1; k < interior; ++k) e.push_back(80.0 + (3920.0 - 80.0) * k / interior);
  e.push_back(3920.0);
  e.push_back(65535.0);
  return IntensityBinning(std::move(e));
}

IntensityBinning IntensityBinning::uniform8Bit(int bins) { return uniform(0.0, 256.0, bins); }

IntensityBinning IntensityBinning::uniform(double lo, double hi, int bins) {
  if (bins < 1) throw std::invalid_argument("IntensityBinning::uniform: bins must be ≥ 1");
  if (!(hi > lo)) throw std::invalid_argument("IntensityBinning::uniform: need hi > lo");
  std::vector<double> e;
  for (int i = 0; i <= bins; ++i) e.push_back(i == bins ? hi : lo + (hi - lo) * i / bins);
  return IntensityBinning(std::move(e));
}

IntensityBinning IntensityBinning::fromCentres(const std::vector<double>& centres, double lo, double hi) {
  if (centres.empty()) throw std::invalid_argument("IntensityBinning::fromCentres: no centres");
  if (!(lo <= centres.front()))
    throw std::invalid_argument("IntensityBinning::fromCentres: lo must not exceed the first centre");
  if (!(hi > centres.back())) throw std::invalid_argument("IntensityBinning::fromCentres: hi must exceed the last centre");
  std::vector<double> e{lo};
  for (size_t i = 1; i < centres.size(); ++i) e.push_back(0.5 * (centres[i - 1] + centres[i]));
  e.push_back(hi);
  return IntensityBinning(std::move(e));
}

int IntensityBinning::binOf(double value) const {
  if (edges_.size() < 2 || !(value >= edges_.front()) || !(value <= edges_.back())) return -1;
  if (value == edges_.back()) return bins() - 1;
  // First edge greater than value; the bin is the one before it.
  const auto it = std::upper_bound(edges_.begin(), edges_.end(), value);
  return static_cast<int>(it - edges_.begin()) - 1;
}

// ---------------------------------------------------------------------------------------------
// CellGrid, accumulator, distributions

void CellGrid::validate() const {
  if (image_rows < 1 || image_cols < 1)
    throw std::invalid_argument("CellGrid: image size must be positive (got " + std::to_string(image_rows) + " × " +
                                std::to_string(image_cols) + ")");
  if (cell_range_bins < 1 || cell_beams < 1)
    throw std::invalid_argument("CellGrid: cell size must be ≥ 1 × 1 (got " + std::to_string(cell_range_bins) + " × " +
                                std::to_string(cell_beams) + ")");
  // The sonar image limits (geometry/sonar.h), checked before any per-cell table is allocated; they
  // also keep cellRows() · cellCols() inside int.
  if (image_rows > kMaxSonarRangeBins || image_cols > kMaxSonarBeams ||
      static_cast<long long>(image_rows) * image_cols > kMaxSonarPixels)
    throw std::invalid_argument("CellGrid: image size " + std::to_string(image_rows) + " × " + std::to_string(image_cols) +
                                " exceeds the sonar image limits (" + std::to_string(kMaxSonarRangeBins) + " range bins, " +
                                std::to_string(kMaxSonarBeams) + " beams, " + std::to_string(kMaxSonarPixels) + " pixels)");
  if (cell_range_bins > kMaxSonarRangeBins || cell_beams > kMaxSonarBeams)
    throw std::invalid_argument("CellGrid: cell size " + std::to_string(cell_range_bins) + " × " + std::to_string(cell_beams) +
                                " exceeds the sonar image limits");
}

HistogramAccumulator::HistogramAccumulator(CellGrid grid, IntensityBinning binning)
    : grid_(grid), binning_(std::move(binning)) {
  grid_.validate();
  if (binning_.bins() < 1) throw std::invalid_argument("HistogramAccumulator: empty binning");
  counts_.assign(static_cast<size_t>(grid_.cells()) * static_cast<size_t>(binning_.bins()), 0.0);
}

void HistogramAccumulator::add(const PolarImage& image) {
  if (image.rows() != grid_.image_rows || image.cols() != grid_.image_cols)
    throw std::invalid_argument("image is " + std::to_string(image.rows()) + " × " + std::to_string(image.cols()) +
                                " (range bins × beams) but the model grid is " + std::to_string(grid_.image_rows) +
                                " × " + std::to_string(grid_.image_cols));
  for (int r = 0; r < image.rows(); ++r) {
    const float* row = image.rowData(r);
    for (int c = 0; c < image.cols(); ++c) {
      const int bin = binning_.binOf(row[c]);
      if (bin < 0) {
        ++out_of_range_;
        continue;
      }
      counts_[index(grid_.cellOf(r, c), bin)] += 1.0;
    }
  }
  ++images_;
}

double HistogramAccumulator::cellTotal(int cell) const {
  const auto begin = counts_.begin() + static_cast<std::ptrdiff_t>(index(cell, 0));
  return std::accumulate(begin, begin + binning_.bins(), 0.0);
}

CellDistributions::CellDistributions(CellGrid grid, IntensityBinning binning, std::vector<double> probabilities)
    : grid_(grid), binning_(std::move(binning)), p_(std::move(probabilities)) {
  grid_.validate();
  const size_t expected = static_cast<size_t>(grid_.cells()) * static_cast<size_t>(binning_.bins());
  if (p_.size() != expected)
    throw std::invalid_argument("CellDistributions: " + std::to_string(p_.size()) + " probabilities, expected " +
                                std::to_string(expected) + " (cells × bins)");
  for (double v : p_)
    if (!(v >= 0.0 && v <= 1.0 + 1e-9)) throw std::invalid_argument("CellDistributions: probability outside [0, 1]");
}

std::vector<double> CellDistributions::cellHistogram(int cell) const {
  const auto begin = p_.begin() + static_cast<std::ptrdiff_t>(cell) * binning_.bins();
  return {begin, begin + binning_.bins()};
}

namespace {

std::vector<double> normalized(std::vector<double> h) {
  const double s = std::accumulate(h.begin(), h.end(), 0.0);
  if (s > 0.0)
    for (double& v : h) v /= s;
  return h;
}

std::vector<double> cellCounts(const HistogramAccumulator& acc, int cell) {
  std::vector<double> h(static_cast<size_t>(acc.binning().bins()));
  for (int b = 0; b < acc.binning().bins(); ++b) h[static_cast<size_t>(b)] = acc.count(cell, b);
  return h;
}

}  // namespace

// ---------------------------------------------------------------------------------------------
// Noise model [B III.D.1]

NoiseModel buildNoiseModel(const HistogramAccumulator& noise_counts) {
  const int cells = noise_counts.grid().cells();
  const int bins = noise_counts.binning().bins();
  std::vector<double> p(static_cast<size_t>(cells) * static_cast<size_t>(bins), 0.0);
  NoiseModel m;
  m.samples.resize(static_cast<size_t>(cells));
  for (int c = 0; c < cells; ++c) {
    const auto h = cellCounts(noise_counts, c);
    m.samples[static_cast<size_t>(c)] = std::accumulate(h.begin(), h.end(), 0.0);
    const auto n = normalized(h);
    std::copy(n.begin(), n.end(), p.begin() + static_cast<std::ptrdiff_t>(c) * bins);
  }
  m.distribution = CellDistributions(noise_counts.grid(), noise_counts.binning(), std::move(p));
  return m;
}

// ---------------------------------------------------------------------------------------------
// Detection model [B III.D.2]

std::string toString(NegativeHandling h) { return h == NegativeHandling::kClamp ? "clamp" : "shift"; }
std::string toString(DetectionFallback f) { return f == DetectionFallback::kPooled ? "pooled" : "uniform"; }
NegativeHandling negativeHandlingFromString(const std::string& s) {
  if (s == "clamp") return NegativeHandling::kClamp;
  if (s == "shift") return NegativeHandling::kShift;
  throw std::invalid_argument("negative handling must be \"clamp\" or \"shift\", got \"" + s + "\"");
}
DetectionFallback detectionFallbackFromString(const std::string& s) {
  if (s == "pooled") return DetectionFallback::kPooled;
  if (s == "uniform") return DetectionFallback::kUniform;
  throw std::invalid_argument("detection fallback must be \"pooled\" or \"uniform\", got \"" + s + "\"");
}

void DetectionConfig::validate() const {
  if (!(prior_weight >= 0.0) || !std::isfinite(prior_weight))
    throw std::invalid_argument("DetectionConfig: prior_weight must be finite and ≥ 0");
}

DetectionModel buildDetectionModel(const HistogramAccumulator& object_counts, const NoiseModel& noise,
                                   const DetectionConfig& config) {
  config.validate();
  const CellDistributions& nd = noise.distribution;
  if (!(object_counts.grid() == nd.grid()))
    throw std::invalid_argument("buildDetectionModel: object and noise histograms have different cell grids");
  if (!(object_counts.binning() == nd.binning()))
    throw std::invalid_argument("buildDetectionModel: object and noise histograms have different bins");
  const int cells = nd.grid().cells();
  const int bins = nd.binning().bins();
  const auto nb = static_cast<size_t>(bins);

  DetectionModel m;
  m.info.resize(static_cast<size_t>(cells));
  // Un-normalized step-6 results, kept so cells can be normalized (step 7) and pooled.
  std::vector<std::vector<double>> residual(static_cast<size_t>(cells));
  std::vector<double> pooled(nb, 0.0);

  for (int c = 0; c < cells; ++c) {
    DetectionCellInfo& info = m.info[static_cast<size_t>(c)];
    // Steps 1–2: P(value | no object), the noise histogram of this cell, normalized (NoiseModel).
    const std::vector<double> n = nd.cellHistogram(c);
    // Step 3: P(value), the histogram of the object images in this cell, normalized.
    const std::vector<double> raw = cellCounts(object_counts, c);
    info.samples = std::accumulate(raw.begin(), raw.end(), 0.0);
    if (info.samples <= 0.0) continue;  // no evidence at all → fallback
    const std::vector<double> s = normalized(raw);
    // Step 4: estimate P(no object) as the share of P(value) in the bins where the noise histogram
    // is non-zero (B's code: s / sum(s .* (n > 0))), then eq. 3-6:
    //   P(value|obj)·k = P(value) / P(no obj) − P(value|no obj),  k = P(obj) / P(no obj).
    double p_no = 0.0;
    for (size_t b = 0; b < nb; ++b)
      if (n[b] > 0.0) p_no += s[b];
    info.p_no_object = p_no;
    std::vector<double> r(nb);
    for (size_t b = 0; b < nb; ++b)
      // P(no obj) = 0: no sample looked like noise, so noise explains nothing and P(value) is all object.
      r[b] = p_no > 0.0 ? s[b] / p_no - n[b] : s[b];
    // Step 5 is B's figure of this intermediate (P(value|obj)·k), nothing to compute.
    // Step 6: no negative values. kClamp lifts each negative bin to 0 (SPEC §5); kShift raises
    // every bin by the most negative value (B's text and code).
    if (config.negatives == NegativeHandling::kClamp) {
      for (double& v : r) v = std::max(v, 0.0);
    } else {
      const double lowest = *std::min_element(r.begin(), r.end());
      if (lowest < 0.0)
        for (double& v : r) v -= lowest;
    }
    if (config.object_bins_outside_noise)
      for (size_t b = 0; b < nb; ++b)
        if (n[b] > 0.0) r[b] = 0.0;
    // Clean up rounding dust (s/p_no − n of two equal histograms is ±1e-17, not 0).
    for (double& v : r)
      if (v < 1e-12) v = 0.0;
    info.object_weight = std::accumulate(r.begin(), r.end(), 0.0);
    if (info.object_weight <= 0.0) continue;  // P(value) entirely explained by noise → fallback
    info.fallback = false;
    ++m.cells_with_evidence;
    // Pool weighted by the cell's estimated number of object samples.
    const double w = info.samples * (1.0 - p_no);
    const std::vector<double> rn = normalized(r);
    for (size_t b = 0; b < nb; ++b) pooled[b] += (w > 0.0 ? w : info.samples) * rn[b];
    residual[static_cast<size_t>(c)] = std::move(r);
  }

  // The fallback histogram for cells without evidence.
  if (config.fallback == DetectionFallback::kPooled && m.cells_with_evidence > 0)
    m.pooled = normalized(pooled);
  else
    m.pooled.assign(nb, 1.0 / bins);

  std::vector<double> p(static_cast<size_t>(cells) * nb, 0.0);
  for (int c = 0; c < cells; ++c) {
    DetectionCellInfo& info = m.info[static_cast<size_t>(c)];
    std::vector<double> d;
    if (info.fallback) {
      d = m.pooled;
    } else {
      // Step 7: assume k constant and normalize → P(value | object).
      d = normalized(residual[static_cast<size_t>(c)]);
      if (config.prior_weight > 0.0) {
        const double w = std::max(info.samples * (1.0 - info.p_no_object), 0.0);
        for (size_t b = 0; b < nb; ++b) d[b] = (w * d[b] + config.prior_weight * m.pooled[b]) / (w + config.prior_weight);
      }
      // Step 8: check that P(no obj)·P(v|no obj) + (1 − P(no obj))·P(v|obj) reproduces P(value).
      const std::vector<double> s = normalized(cellCounts(object_counts, c));
      const std::vector<double> n = nd.cellHistogram(c);
      const double p_no = std::min(info.p_no_object, 1.0);
      double l1 = 0.0;
      for (size_t b = 0; b < nb; ++b) l1 += std::abs(s[b] - (p_no * n[b] + (1.0 - p_no) * d[b]));
      info.step8_l1 = l1;
    }
    std::copy(d.begin(), d.end(), p.begin() + static_cast<std::ptrdiff_t>(c) * bins);
  }
  m.distribution = CellDistributions(nd.grid(), nd.binning(), std::move(p));
  return m;
}

// ---------------------------------------------------------------------------------------------
// Lookup [B appendix ProbImages] and the Bayesian image [B 3-7]

LearnedModel::LearnedModel(NoiseModel noise, DetectionModel detection, double floor)
    : noise_(std::move(noise)), detection_(std::move(detection)), floor_(floor) {
  if (!(floor_ > 0.0 && floor_ < 1.0)) throw std::invalid_argument("LearnedModel: floor must be in (0, 1)");
  if (!(noise_.distribution.grid() == detection_.distribution.grid()) ||
      !(noise_.distribution.binning() == detection_.distribution.binning()))
    throw std::invalid_argument("LearnedModel: noise and detection models have different grids or bins");
}

void LearnedModel::checkImage(const PolarImage& image) const {
  if (image.rows() != grid().image_rows || image.cols() != grid().image_cols)
    throw std::invalid_argument("image is " + std::to_string(image.rows()) + " × " + std::to_string(image.cols()) +
                                " (range bins × beams) but the model is for " + std::to_string(grid().image_rows) +
                                " × " + std::to_string(grid().image_cols));
}

namespace {
double lookup(const CellDistributions& d, int cell, double value, double floor) {
  const int bin = d.binning().binOf(value);
  if (bin < 0) return floor;
  return std::max(d.probability(cell, bin), floor);
}

PolarImage lookupImage(const CellDistributions& d, const PolarImage& image, double floor) {
  PolarImage out(image.rows(), image.cols());
  for (int r = 0; r < image.rows(); ++r)
    for (int c = 0; c < image.cols(); ++c)
      out.at(r, c) = static_cast<float>(lookup(d, d.grid().cellOf(r, c), image.at(r, c), floor));
  return out;
}
}  // namespace

double LearnedModel::detectionProbabilityAt(int row, int col, double value) const {
  return lookup(detection_.distribution, grid().cellOf(row, col), value, floor_);
}
double LearnedModel::noiseProbabilityAt(int row, int col, double value) const {
  return lookup(noise_.distribution, grid().cellOf(row, col), value, floor_);
}

PolarImage LearnedModel::detectionProbability(const PolarImage& image) const {
  checkImage(image);
  return lookupImage(detection_.distribution, image, floor_);
}

PolarImage LearnedModel::noiseProbability(const PolarImage& image) const {
  checkImage(image);
  return lookupImage(noise_.distribution, image, floor_);
}

PolarImage LearnedModel::bayesianImage(const PolarImage& image) const {
  return model::bayesianImage(detectionProbability(image), noiseProbability(image));
}

PolarImage bayesianImage(const PolarImage& detection_probability, const PolarImage& noise_probability) {
  if (detection_probability.rows() != noise_probability.rows() || detection_probability.cols() != noise_probability.cols())
    throw std::invalid_argument("bayesianImage: detection and noise probability images differ in size");
  PolarImage out(detection_probability.rows(), detection_probability.cols());
  const auto& d = detection_probability.data();
  const auto& n = noise_probability.data();
  auto& o = out.data();
  for (size_t i = 0; i < o.size(); ++i) {
    const double sum = static_cast<double>(d[i]) + static_cast<double>(n[i]);
    o[i] = sum > 0.0 ? static_cast<float>(d[i] / sum) : 0.5f;  // both zero: no information
  }
  return out;
}

}  // namespace sonarmap::model
