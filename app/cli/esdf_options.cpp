#include "esdf_options.h"

#include <filesystem>
#include <sstream>

#include "sonarmap/io/esdf_file.h"

namespace sonarmap::cli {

void EsdfOptions::add(CLI::App& sub, bool with_track) {
  max_distance_option = sub.add_option("--max-distance", config.max_distance, "esdf.max_distance_m: distances are computed up to this (m)")->capture_default_str();
  max_negative_distance_option =
      sub.add_option("--max-negative-distance", config.max_negative_distance,
                     "esdf.max_negative_distance_m: inside obstacles and unknown space distances are computed only up to this "
                     "(m, at most --max-distance; the sign is exact everywhere)")
          ->capture_default_str();
  sub.add_flag("--unknown-free", unknown_free,
               "esdf.unknown_is_occupied = false: unknown space counts as free (default: as an obstacle)");
  track_radius_option = sub.add_option("--track-radius", config.track_radius, "esdf.track_radius_m: voxels this close to the vehicle track are free (m)")
      ->capture_default_str();
  if (!with_track) {
    local_radius_option = sub.add_option("--local-radius", config.local_radius,
                   "esdf.local_radius_m: > 0 updates the ESDF only within this distance of the vehicle (m); the rest before writing")
        ->capture_default_str();
    return;
  }
  sub.add_option("--track", track, "Vehicle track CSV (x,y,z); default: track.csv beside MAP (written by `sonarmap map`)");
  sub.add_flag("--no-track", no_track, "Use no vehicle track");
}

esdf::EsdfConfig EsdfOptions::resolved(const esdf::EsdfConfig& base) const {
  esdf::EsdfConfig c = base;
  const auto given = [](const CLI::Option* o) { return o && o->count() > 0; };
  if (given(max_distance_option)) c.max_distance = config.max_distance;
  if (given(max_negative_distance_option)) c.max_negative_distance = config.max_negative_distance;
  if (given(track_radius_option)) c.track_radius = config.track_radius;
  if (given(local_radius_option)) c.local_radius = config.local_radius;
  if (unknown_free) c.unknown_is_occupied = false;
  c.validate();
  return c;
}

std::vector<Vec3> EsdfOptions::loadTrack(const std::string& map_path) const {
  if (no_track) return {};
  if (!track.empty()) return io::readTrackCsv(track);
  const std::filesystem::path beside = std::filesystem::path(map_path).parent_path() / "track.csv";
  if (std::filesystem::is_regular_file(beside)) return io::readTrackCsv(beside.string());
  return {};
}

void addTrack(esdf::EsdfMap& esdf, const std::vector<Vec3>& track) {
  if (track.size() == 1) esdf.addTrackSegment(track[0], track[0]);
  for (size_t i = 1; i < track.size(); ++i) esdf.addTrackSegment(track[i - 1], track[i]);
}

Vec3 parsePoint(const std::string& text, const std::string& option) {
  std::istringstream in(text);
  Vec3 p;
  char c1 = 0, c2 = 0;
  if (!(in >> p.x() >> c1 >> p.y() >> c2 >> p.z()) || c1 != ',' || c2 != ',' || !(in >> std::ws).eof() || !p.allFinite())
    throw std::invalid_argument(option + " '" + text + "': expected x,y,z in metres (e.g. 10,6.25,-3.5)");
  return p;
}

}  // namespace sonarmap::cli
