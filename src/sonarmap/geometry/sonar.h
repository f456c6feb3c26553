#pragma once
// Description of one forward-looking imaging sonar: its beams (bearing table), range bins,
// vertical aperture, intensity depth and mounting on the vehicle (SPEC §1, §8).
//
// Image layout everywhere in sonarmap: a polar image has rows = range bins (row 0 nearest) and
// columns = beams (column 0 = most negative azimuth, i.e. towards −y).
// Index conventions (fractional indices are what interpolation uses):
//   * range bin i covers [r_min + iΔr, r_min + (i+1)Δr]; its centre has fractional index i.
//   * beam b points at bearings[b]; between two beams the fractional index is linear in azimuth.
#include <string>
#include <vector>

#include "sonarmap/geometry/aabb.h"
#include "sonarmap/geometry/pose.h"
#include "sonarmap/geometry/spherical.h"

namespace sonarmap {

// Largest image a sonar description may declare: far above real sonars (the M1200d's 703 × 256,
// ARIS 3000's 4000 × 128), small enough that one image (2^26 pixels = 256 MiB as float) never
// exhausts memory. A description beyond them is refused before anything is allocated.
inline constexpr int kMaxSonarBeams = 65535;
inline constexpr int kMaxSonarRangeBins = 65535;
inline constexpr long long kMaxSonarPixels = 1LL << 26;

struct SonarDescription {
  std::string id = "sonar";
  int beams = 0;
  int range_bins = 0;
  double range_min = 0.0;  // m
  double range_max = 0.0;  // m
  std::vector<double> bearings;  // rad, one per beam, strictly increasing
  double elevation_aperture = 0.0;  // rad, full vertical opening angle
  int intensity_bits = 8;
  Pose mounting;  // H_RS

  // A sonar with `beams` beams spread uniformly over `fov` (centred: column 0 at −fov/2 + half a beam).
  static SonarDescription Uniform(std::string id, int beams, double fov, int range_bins, double range_min,
                                  double range_max, double elevation_aperture, int intensity_bits = 8,
                                  const Pose& mounting = Pose());

  // Throws std::invalid_argument naming the offending field.
  void validate() const;

  double binSize() const { return (range_max - range_min) / range_bins; }
  double binCentre(int bin) const { return range_min + (bin + 0.5) * binSize(); }
  double rangeToBin(double range) const { return (range - range_min) / binSize() - 0.5; }
  double binToRange(double fractional_bin) const { return range_min + (fractional_bin + 0.5) * binSize(); }

  // Azimuth limits of the field of view: the outer beams' edges (half a spacing beyond their centres).
  double azimuthMin() const;
  double azimuthMax() const;
  double fieldOfView() const { return azimuthMax() - azimuthMin(); }
  double meanBeamSpacing() const { return fieldOfView() / beams; }
  double halfAperture() const { return 0.5 * elevation_aperture; }

  // Fractional beam index of an azimuth through the bearing table (binary search); values outside the
  // table extrapolate linearly from the outer spacing.
  double azimuthToBeam(double azimuth) const;
  double beamToAzimuth(double fractional_beam) const;

  bool inFieldOfView(const Spherical& s) const {
    return s.range >= range_min && s.range <= range_max && s.azimuth >= azimuthMin() && s.azimuth <= azimuthMax() &&
           std::abs(s.elevation) <= halfAperture();
  }

  // Conservative world-frame box around the field of view for the sonar at world pose H_IS.
  AlignedBox fieldOfViewBox(const Pose& world_from_sonar) const;

  // The same sonar after k × k pooling of its images (ragged edges: the last partial block counts).
  SonarDescription downsampled(int factor) const;
};

}  // namespace sonarmap
