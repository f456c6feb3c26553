#pragma once
// Learned per-pixel noise and detection models of source B (ch. III.D, appendix "ProbImages",
// eq. 3-5…3-7; SPEC §5). Core code: no file I/O here (files: sonarmap/io/learned_model_file.h).
//
// Pipeline:
//   1. HistogramAccumulator over noise-only images    → NoiseModel      P(value | no object)
//   2. HistogramAccumulator over images with objects  → DetectionModel  P(value | object)
//      (B's eight steps, buildDetectionModel)
//   3. LearnedModel::detectionProbability / noiseProbability turn an image into per-pixel
//      likelihood images P(I | det), P(I | noise) (B's ProbImages), and bayesianImage gives
//      P(I|det) / (P(I|det) + P(I|noise)) [B 3-7].
//
// Image layout is PolarImage's: rows = range bins (row 0 nearest), columns = beams. Histograms
// are kept per *cell*: a block of `cell_range_bins × cell_beams` pixels (1 × 1 = per pixel, as in
// B). Cells at the far/right edge are partial when the image size is not a multiple of the cell
// size; they pool the pixels that exist.
#include <cstdint>
#include <string>
#include <vector>

#include "sonarmap/image/polar_image.h"

namespace sonarmap::model {

// Intensity bins given by strictly increasing edges e_0 < e_1 < … < e_n: bin i holds
// e_i ≤ v < e_{i+1}; the last bin also holds v = e_n. Values outside [e_0, e_n] (and NaN) have
// no bin (binOf returns -1) and get the probability floor on lookup, as in B's ProbImages.
class IntensityBinning {
 public:
  IntensityBinning() = default;
  explicit IntensityBinning(std::vector<double> edges);  // throws std::invalid_argument

  // Source B's 16-bit layout [B III.D.1]: 25 bins, first bin 0–80, last bin 3920–65535.
  // B's text also says "spacing 160", which cannot hold together with the other three facts
  // (0–80 and 3920–65535 with 160-wide bins in between would be 26 bins). B's own code
  // (hist with centres linspace(0, 4000, 25): first bin up to 83.3, width 166.7, last bin from
  // 3916.7) is what the text rounds. We keep the count and both quoted end bins, and split
  // 80…3920 into 23 equal bins of 3840/23 ≈ 166.96 (within 0.2 % of B's code). For B's code
  // exactly, use fromCentres(linspace(0, 4000, 25), 0, 65535).
  static IntensityBinning sourceB16Bit();
  // Default for 8-bit data: 16 bins of width 16 over 0…256 (bin 0 = 0…15, bin 15 = 240…255).
  // Equal-width like B's; 16 keeps ≥ 3 bins inside the noise range of the real DIDSON data
  // (noise ≤ ≈50) while bright returns (50…255) still spread over 13 bins.
  static IntensityBinning uniform8Bit(int bins = 16);
  // `bins` equal bins over [lo, hi].
  static IntensityBinning uniform(double lo, double hi, int bins);
  // MATLAB hist(x, centres) semantics: edges at the midpoints between centres, first bin from
  // `lo`, last bin up to `hi` (lo ≤ centres.front(), centres.back() < hi).
  static IntensityBinning fromCentres(const std::vector<double>& centres, double lo, double hi);

  int bins() const { return static_cast<int>(edges_.size()) - 1; }
  const std::vector<double>& edges() const { return edges_; }
  int binOf(double value) const;  // -1 = no bin
  bool operator==(const IntensityBinning&) const = default;

 private:
  std::vector<double> edges_;
};

// How the image is divided into cells that share one histogram.
struct CellGrid {
  int image_rows = 0;       // range bins of the images the model is for
  int image_cols = 0;       // beams
  int cell_range_bins = 1;  // cell height in range bins; 1 = per pixel (B)
  int cell_beams = 1;       // cell width in beams; 1 = per pixel (B)

  void validate() const;  // throws std::invalid_argument
  int cellRows() const { return (image_rows + cell_range_bins - 1) / cell_range_bins; }
  int cellCols() const { return (image_cols + cell_beams - 1) / cell_beams; }
  int cells() const { return cellRows() * cellCols(); }
  int cellOf(int row, int col) const { return (row / cell_range_bins) * cellCols() + col / cell_beams; }
  bool operator==(const CellGrid&) const = default;
};

// Raw counts per (cell, bin), plus counts of values that fell in no bin.
class HistogramAccumulator {
 public:
  HistogramAccumulator(CellGrid grid, IntensityBinning binning);

  // Adds every pixel of `image`; throws std::invalid_argument if its size is not the grid's.
  void add(const PolarImage& image);

  const CellGrid& grid() const { return grid_; }
  const IntensityBinning& binning() const { return binning_; }
  int images() const { return images_; }
  double count(int cell, int bin) const { return counts_[index(cell, bin)]; }
  double cellTotal(int cell) const;               // samples that fell in a bin
  std::uint64_t outOfRange() const { return out_of_range_; }  // samples that fell in no bin
  const std::vector<double>& counts() const { return counts_; }  // cells × bins, bin fastest

 private:
  size_t index(int cell, int bin) const { return static_cast<size_t>(cell) * static_cast<size_t>(binning_.bins()) + static_cast<size_t>(bin); }
  CellGrid grid_;
  IntensityBinning binning_;
  std::vector<double> counts_;
  int images_ = 0;
  std::uint64_t out_of_range_ = 0;
};

// A normalized histogram per cell: probability(cell, bin), each cell summing to 1 (or to 0 for a
// cell without any sample, whose lookups then all return the floor).
class CellDistributions {
 public:
  CellDistributions() = default;
  CellDistributions(CellGrid grid, IntensityBinning binning, std::vector<double> probabilities);  // validates sizes

  const CellGrid& grid() const { return grid_; }
  const IntensityBinning& binning() const { return binning_; }
  double probability(int cell, int bin) const { return p_[static_cast<size_t>(cell) * static_cast<size_t>(binning_.bins()) + static_cast<size_t>(bin)]; }
  const std::vector<double>& probabilities() const { return p_; }  // cells × bins, bin fastest
  std::vector<double> cellHistogram(int cell) const;

 private:
  CellGrid grid_;
  IntensityBinning binning_;
  std::vector<double> p_;
};

// P(value | no object) per cell [B III.D.1]: the normalized histogram of noise-only images.
struct NoiseModel {
  CellDistributions distribution;
  std::vector<double> samples;  // per cell: number of noise samples behind the histogram
};
NoiseModel buildNoiseModel(const HistogramAccumulator& noise_counts);

// Step 6 of B: what to do with negative values of P(value|obj)·k.
enum class NegativeHandling {
  kClamp,  // set them to 0 (SPEC §5 "lift negatives to zero"; the default — see buildDetectionModel)
  kShift,  // B's text and code: raise every bin by the most negative value
};
// Cells where the object images carry no evidence of an object (no samples, or P(value)
// entirely explained by noise so that step 6 leaves nothing).
enum class DetectionFallback {
  kPooled,   // the pooled detection histogram of all cells with evidence (default)
  kUniform,  // 1 / bins in every bin
};
std::string toString(NegativeHandling h);
std::string toString(DetectionFallback f);
NegativeHandling negativeHandlingFromString(const std::string& s);  // "clamp" | "shift"
DetectionFallback detectionFallbackFromString(const std::string& s);  // "pooled" | "uniform"

struct DetectionConfig {
  // Step 6. Default kClamp: SPEC §5 says lift negatives to zero. B's shift adds mass to every
  // bin including the noise bins, which makes noise look like detections.
  NegativeHandling negatives = NegativeHandling::kClamp;
  // Default kPooled: a cell that never saw an object should still expect objects to look like
  // objects elsewhere in the image (bright), not like "any value equally" — a uniform prior
  // would give noise values as much detection likelihood as bright ones.
  DetectionFallback fallback = DetectionFallback::kPooled;
  // Weight (in pseudo-samples) of the fallback histogram mixed into cells *with* evidence:
  // P(v|obj) = (w_cell·d_cell + prior_weight·d_pooled) / (w_cell + prior_weight), where w_cell
  // is the cell's estimated number of object samples. 0 (default) is B: a cell's detection
  // histogram is its own evidence only. > 0 helps when cells have few samples.
  double prior_weight = 0.0;
  // Not in B (off by default). Step 4 estimates P(no object) as the mass of P(value) in the bins
  // the noise histogram has, which is exact only if objects never produce values in those bins.
  // Under that same assumption P(value|obj) is 0 there; with this flag step 6 also zeroes those
  // bins, so a noise floor that differs slightly between the noise and the object images (the
  // DIDSON case, docs/learned_models.md) is not mistaken for object evidence.
  bool object_bins_outside_noise = false;

  void validate() const;
};

// Per-cell diagnostics of the eight steps.
struct DetectionCellInfo {
  double samples = 0.0;       // object-image samples in the cell (step 3)
  double p_no_object = 1.0;   // step 4 estimate of P(no object)
  double object_weight = 0.0; // Σ_v P(value|obj)·k after step 6 (= k = P(obj)/P(no obj) when clamping is exact)
  bool fallback = true;       // the cell uses the fallback histogram
  double step8_l1 = 0.0;      // step 8: L1 distance between P(value) and P(no obj)·P(v|no obj) + (1 − P(no obj))·P(v|obj)
};

struct DetectionModel {
  CellDistributions distribution;      // P(value | object) per cell
  std::vector<DetectionCellInfo> info; // per cell
  std::vector<double> pooled;          // the pooled detection histogram (bins); uniform if no cell had evidence
  int cells_with_evidence = 0;
};
// B's eight steps [B III.D.2], per cell. `object_counts` and `noise` must share grid and binning.
DetectionModel buildDetectionModel(const HistogramAccumulator& object_counts, const NoiseModel& noise,
                                   const DetectionConfig& config = {});

// The pair of models and the per-pixel lookup [B appendix ProbImages].
class LearnedModel {
 public:
  LearnedModel() = default;
  // `floor`: the smallest probability a lookup returns (B: 1e-4). Every looked-up probability is
  // max(p, floor): values outside all bins and bins the histogram never saw get the floor, so the
  // Bayesian image is ½ where both models know nothing and never 0/0.
  LearnedModel(NoiseModel noise, DetectionModel detection, double floor = 1e-4);

  const CellGrid& grid() const { return noise_.distribution.grid(); }
  const IntensityBinning& binning() const { return noise_.distribution.binning(); }
  const NoiseModel& noise() const { return noise_; }
  const DetectionModel& detection() const { return detection_; }
  double floor() const { return floor_; }

  // Per pixel: P(I | detection) and P(I | noise), each max(histogram value of the pixel's cell
  // and bin, floor). The image must have the grid's size (std::invalid_argument otherwise).
  PolarImage detectionProbability(const PolarImage& image) const;
  PolarImage noiseProbability(const PolarImage& image) const;
  // [B 3-7] P(I|det) / (P(I|det) + P(I|noise)), in [0, 1].
  PolarImage bayesianImage(const PolarImage& image) const;

  double detectionProbabilityAt(int row, int col, double value) const;
  double noiseProbabilityAt(int row, int col, double value) const;

 private:
  void checkImage(const PolarImage& image) const;
  NoiseModel noise_;
  DetectionModel detection_;
  double floor_ = 1e-4;
};

// Convenience: [B 3-7] from two likelihood images of equal size.
PolarImage bayesianImage(const PolarImage& detection_probability, const PolarImage& noise_probability);

}  // namespace sonarmap::model
