#pragma once
// Options shared by `sonarmap esdf`, `sonarmap plan` and `sonarmap map --esdf`: the ESDF parameters
// and the vehicle track.
#include <CLI/CLI.hpp>
#include <string>
#include <vector>

#include "sonarmap/esdf/esdf_map.h"

namespace sonarmap::cli {

struct EsdfOptions {
  esdf::EsdfConfig config;
  bool unknown_free = false;
  std::string track;  // a track.csv; empty: MAP's folder's track.csv if there is one
  bool no_track = false;
  CLI::Option* max_distance_option = nullptr;  // to tell a given flag from its default
  CLI::Option* max_negative_distance_option = nullptr;
  CLI::Option* track_radius_option = nullptr;
  CLI::Option* local_radius_option = nullptr;

  void add(CLI::App& sub, bool with_track);
  // `base` (e.g. the config file's esdf section) with the flags that were given applied, validated.
  esdf::EsdfConfig resolved(const esdf::EsdfConfig& base = {}) const;
  // The track for MAP: --track, else track.csv beside MAP (if present), none with --no-track.
  std::vector<Vec3> loadTrack(const std::string& map_path) const;
};

// Adds every segment of the track (a single point: a zero-length segment).
void addTrack(esdf::EsdfMap& esdf, const std::vector<Vec3>& track);

// "x,y,z" → point; throws std::invalid_argument naming the option.
Vec3 parsePoint(const std::string& text, const std::string& option);

}  // namespace sonarmap::cli
