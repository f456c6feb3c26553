#pragma once
// Return detection: which pixels of a (pooled) polar image are echoes and which are noise.
//
// The default detector sets its threshold from the frame's own noise statistics, so it needs no
// raw-unit parameter and works unchanged on 8- and 16-bit sonars, at any gain:
//
//   1. The rows are split into range bands of `band_rows` rows. In each band the noise is described
//      by a location m (the 50th percentile of its pixels) and a robust scale
//          s = (P90 − P50) / 1.2816
//      (the normal-equivalent σ of the upper half; P50/P90 stay on the noise as long as returns fill
//      less than ~10 % of the band). The upper half is used because sonar noise is one-sided and often
//      zero-inflated (DIDSON background: 63 % zeros, P50 = 0), where the MAD or the IQR collapse to 0.
//   2. The band's threshold is T = m + k·s, k = threshold_sigmas. For Rayleigh noise (the speckle of
//      an incoherent sum) k = 4.12 gives a per-pixel false-alarm probability Pfa = 1e-4, k = 3.36 gives
//      1e-3, k = 5.15 gives 1e-6 (closed form: P(X > x) = exp(−x²/2σ²)). On the real DIDSON background
//      frames, k = 3.5 is their 99.9th percentile (docs/detection.md).
//   3. Bands in which returns dominate (a seabed filling every beam at some ranges) give a threshold
//      that is far too high. Noise levels change slowly with range (receiver gain curves), echoes do
//      not, so the threshold profile is replaced by its lower envelope of bounded log-slope:
//          T'_b = min over b' of T_b' · g^|b − b'|,  g = max_band_ratio
//      A band's threshold can then exceed that of a band d bands away by at most g^d. Bands without
//      spread (P90 = P50: blanked rows, the black outside a fan) measure no noise and bound no other
//      band; they keep their own threshold only where no band with spread bounds them.
//   4. A pixel is a candidate iff its intensity is > T of its band (interpolated between band
//      centres) and > 0: an all-zero band yields no returns.
//   5. Echoes of surfaces are extended (several range bins and beams, after pooling too); noise
//      spikes are independent from pixel to pixel. A candidate is a return only if at least
//      `min_neighbours` of its 8 neighbours are candidates too (binary integration; 0 switches it
//      off). For noise with per-pixel probability p this cuts false alarms to ≈ 8p² (p = 1e-3:
//      8e-6), while a pixel of an extended echo detected with probability q keeps ≈ q·(1 − (1−q)^8).
//   6. Optional, off by default (docs/detection.md §9): returns in 8-connected groups of fewer than
//      `min_echo_pixels` pixels are dropped (an echo of a surface spans several beams and bins, a
//      noise or clutter speck a few pixels), and the leading edge of each echo is trimmed: along a
//      beam, an echo is a run of returns whose gaps are at most `echo_gap_rows` rows; its returns
//      before the first one whose excess over the noise location (v − m) reaches
//      `echo_onset_fraction` × the echo's peak excess are dropped (constant-fraction timing: the
//      first return is placed on the echo's core, not on its rising edge, at any gain or bit depth).
// The raw flooring of source A (ch. 4.1: intensity ≥ floor_threshold, raw units) stays available.
//
// The output keeps the intensity of every detected pixel and 0 elsewhere, so "non-zero = return"
// holds downstream (and intensity-weighted models still see the intensity).
#include <string>
#include <vector>

#include "sonarmap/image/polar_image.h"

namespace sonarmap {

enum class DetectorKind {
  kNoiseFloor,  // thresholds from the frame's noise statistics (default)
  kFloor,       // fixed raw-unit threshold [A 4.1]
};

std::string toString(DetectorKind kind);                   // "noise_floor" | "floor"
DetectorKind detectorKindFromString(const std::string& s);  // throws std::invalid_argument

struct DetectionConfig {
  // Default: the noise floor, in sigmas, so that one default holds on 8- and 16-bit sonars and any
  // gain: source A's raw floor of 30 marked every observed voxel of the 16-bit bridge occupied and
  // kept 69 % of the real Oculus pixels (the noise floor keeps 31 %; docs/detection.md §7).
  DetectorKind detector = DetectorKind::kNoiseFloor;
  // kFloor: intensities below it are not returns; raw units (bit-depth dependent): 30 suits the 8-bit
  // simulated lakebed (Rayleigh noise of mean 7.7 exceeds it in ~6e-6 of the pixels); a 16-bit sonar
  // needs its own (e.g. 30·257 = 7710) or `detector: noise_floor`.
  double floor_threshold = 30.0;
  // kNoiseFloor: threshold in robust noise sigmas above the noise location (see the header comment;
  // 4.12 ⇔ Pfa 1e-4 for Rayleigh noise at full resolution). 3 on the default 2 × 2 AVERAGE-pooled
  // image, whose speckle spread is halved: chosen on the lakebed and the bridge, validated on the
  // harbour and the real Oculus pings (docs/detection.md §7; 4 lost recall, 1.05 band ratio kept
  // 60–65 % of the Oculus pixels).
  double threshold_sigmas = 3.0;
  // Rows per range band of the noise statistics (of the image the detector sees, i.e. after
  // pooling). 16 pooled rows × ~100–500 beams give thousands of samples per band, enough for a
  // stable 90th percentile, while gain curves barely change over them.
  int band_rows = 16;
  // g of the lower envelope: largest ratio between the thresholds of adjacent bands. 1.1 allows
  // the noise to vary by 1.1^16 ≈ 4.6× over 16 bands (the DIDSON background's 99.9th percentile
  // halves over its range) while a seabed that fills the far half of the image is thresholded at
  // most 1.1^d above the last noise band d bands before it, not at its own level.
  double max_band_ratio = 1.1;
  // Candidates among the 8 neighbours a return needs (step 5); 0 = no spatial test.
  int min_neighbours = 1;
  // Step 3's envelope in both directions (true, the default: T'_b = min over every b' of
  // T_b'·g^|b−b'|) or outward only (false: min over b' ≤ b, so thresholds may fall freely with range
  // but rise by at most g per band). Outward only keeps a near field noisier than the far range at
  // its own threshold (DIDSON's near-field clutter: docs/detection.md §9); a band filled with returns
  // is still bounded by the nearer noise bands, though no longer by farther ones.
  bool envelope_from_farther_bands = true;
  // Step 6, 0 = off (the default): the fraction of an echo's peak excess over the noise location at
  // which the echo starts (0.8 chosen leave-one-frame-out on the annotated DIDSON frames, §9). A ratio
  // of intensities above the noise location: independent of gain, offset and bit depth.
  double echo_onset_fraction = 0.0;
  // Step 6: largest gap, in rows of non-returns, inside one echo along a beam (speckle leaves holes
  // in an echo; 2 pooled rows bridge the holes of the DIDSON hull echo, §9).
  int echo_gap_rows = 2;
  // Step 6: smallest 8-connected group of returns kept, in pixels of the detector's image; 0 or 1 =
  // off (the default). 8 chosen on the DIDSON frames (§9).
  int min_echo_pixels = 0;

  void validate() const;  // throws std::invalid_argument naming the field ("detection.…")
};

// Per-band noise statistics and the final per-row thresholds of one image.
struct NoiseProfile {
  std::vector<double> band_location, band_scale, band_threshold;  // per band, before the envelope
  std::vector<double> row_threshold;                               // per row, after the envelope
  std::vector<double> row_location;                                // per row, band_location interpolated alike
};

NoiseProfile estimateNoiseProfile(const PolarImage& image, const DetectionConfig& config);

// Detected returns of `image` (see the header comment): intensity where detected, 0 elsewhere.
PolarImage detectReturns(const PolarImage& image, const DetectionConfig& config);

// A k × k pooled mask back at the full resolution (rows × cols): every full-resolution pixel takes
// the value of the pooled pixel that covers it (ragged last blocks included).
PolarImage upsampleMask(const PolarImage& pooled, int factor, int rows, int cols);

}  // namespace sonarmap
