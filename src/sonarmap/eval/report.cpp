#include "sonarmap/eval/report.h"

#include <nlohmann/json.hpp>

#include <cmath>
#include <cstdio>
#include <sstream>

namespace sonarmap::eval {

namespace {

nlohmann::json num(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }
nlohmann::json vec(const Vec3& v) { return {num(v.x()), num(v.y()), num(v.z())}; }
nlohmann::json box(const AlignedBox& b) {
  if (b.empty()) return nullptr;
  return {{"min", vec(b.min)}, {"max", vec(b.max)}};
}

std::string fmt(double v, const char* unit = "", int decimals = 3) {
  if (!std::isfinite(v)) return "n/a";
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*f%s", decimals, v, unit);
  return buf;
}
std::string pct(double v) { return std::isfinite(v) ? fmt(100.0 * v, " %", 1) : "n/a"; }

// A vertical-axis object's axis estimate; null for the others and when not found.
nlohmann::json axisJson(const ObjectLocalisation& o) {
  if (!o.vertical_axis || !o.found || o.structure) return nullptr;
  const AxisFit& a = o.axis;
  return {{"xy", {num(a.axis.x()), num(a.axis.y())}},
          {"outcome", toString(a.outcome)},
          {"radius_m", num(a.radius)},
          {"arc_deg", num(a.arc_deg)},
          {"spread_m", num(a.spread)},
          {"columns", a.columns},
          {"inliers", a.inliers}};
}

nlohmann::json toJson(const EvaluationResult& r) {
  nlohmann::json j;
  j["voxel_size_m"] = r.voxel_size;
  j["threshold"] = {{"rule", r.threshold_rule}, {"log_odds", r.threshold_log_odds}};
  j["observed_voxels"] = r.observed_voxels;
  j["frames"] = r.frames;
  j["surface_samples"] = r.surface_samples;
  j["surface_samples_in_view"] = r.surface_samples_in_view;
  const auto& c = r.classes;
  const auto& L = r.localisation;
  j["headline"] = {{"phantom_rate", num(c.phantom_rate)},
                   {"surface_precision", num(c.surface_precision)},
                   {"buried_fraction", num(c.buried_fraction)},
                   {"recall", num(r.recall.recall)},
                   {"objects_expected", L.in_view},
                   {"objects_missed", L.missing_in_view.size()},
                   {"false_objects", L.false_objects.size()},
                   {"pylon_mean_error_m", num(L.mean_error)}};
  j["classes"] = {{"occupied", c.occupied}, {"surface", c.surface},   {"near", c.near},
                  {"phantom", c.phantom},   {"buried", c.buried},     {"phantom_rate", num(c.phantom_rate)},
                  {"surface_precision", num(c.surface_precision)},    {"buried_fraction", num(c.buried_fraction)}};
  j["recall"] = {{"surface_voxels", r.recall.surface_voxels},
                 {"surface_voxels_in_fov", r.recall.surface_voxels_in_fov},
                 {"hits", r.recall.hits},
                 {"recall", num(r.recall.recall)}};
  const auto& si = r.solid_inclusive;
  j["solid_inclusive"] = {{"true_positive", si.true_positive},
                          {"false_positive", si.false_positive},
                          {"interior_true_positive", si.interior_true_positive},
                          {"precision_solids_correct", num(si.precision_solids_correct)},
                          {"f1_solids_correct", num(si.f1_solids_correct)}};
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& o : L.objects)
    objects.push_back({{"name", o.name},
                       {"reference", vec(o.reference)},
                       {"vertical_axis", o.vertical_axis},
                       {"structure", o.structure},
                       {"in_view", o.in_view},
                       {"found", o.found},
                       {"segments", o.segments},
                       {"voxels", o.voxels},
                       {"centroid", o.found ? vec(o.centroid) : nlohmann::json(nullptr)},
                       {"horizontal_error_m", num(o.horizontal_error)},
                       {"centroid_horizontal_error_m", num(o.centroid_horizontal_error)},
                       {"axis", axisJson(o)},
                       {"position_error_m", num(o.position_error)},
                       {"true_bottom_m", num(o.true_bottom)},
                       {"true_top_m", num(o.true_top)},
                       {"map_bottom_m", num(o.map_bottom)},
                       {"map_top_m", num(o.map_top)}});
  nlohmann::json false_objects = nlohmann::json::array();
  for (const auto& f : L.false_objects)
    false_objects.push_back({{"centroid", vec(f.centroid)},
                             {"voxels", f.voxels},
                             {"volume_m3", f.volume},
                             {"nearest", f.nearest},
                             {"nearest_distance_m", num(f.nearest_distance)}});
  j["localisation"] = {{"objects", objects},
                       {"segments", L.segments},
                       {"object_voxels", L.object_voxels},
                       {"in_view", L.in_view},
                       {"found", L.found},
                       {"missing", L.missing},
                       {"missing_in_view", L.missing_in_view},
                       {"false_objects", false_objects},
                       {"mean_error_m", num(L.mean_error)},
                       {"max_error_m", num(L.max_error)},
                       {"mean_centroid_error_m", num(L.mean_centroid_error)},
                       {"max_centroid_error_m", num(L.max_centroid_error)},
                       {"axes_fitted", L.axes_fitted},
                       {"mean_position_error_m", num(L.mean_position_error)},
                       {"max_position_error_m", num(L.max_position_error)}};
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : r.pr_curve.points)
    points.push_back({{"threshold", p.threshold},
                      {"occupied", p.occupied},
                      {"surface", p.surface},
                      {"phantom", p.phantom},
                      {"buried", p.buried},
                      {"precision", num(p.precision)},
                      {"phantom_rate", num(p.phantom_rate)},
                      {"recall", num(p.recall)}});
  j["pr_curve"] = {{"points", points},
                   {"area", num(r.pr_curve.area)},
                   {"recall_min", num(r.pr_curve.recall_min)},
                   {"recall_max", num(r.pr_curve.recall_max)},
                   {"method", "surface precision over recall; trapezoid over points sorted by recall; held at the "
                              "lowest-recall point's precision down to recall 0; not extended past the highest recall"}};
  nlohmann::json water = nlohmann::json::array();
  for (const auto& w : r.open_water)
    water.push_back({{"name", w.name}, {"box", box(w.box)}, {"observed", w.observed}, {"occupied", w.occupied}, {"fraction", num(w.fraction)}});
  j["open_water"] = {{"regions", water},
                     {"observed", r.open_water_observed},
                     {"occupied", r.open_water_occupied},
                     {"fraction", num(r.open_water_fraction)}};
  if (r.identifiability) {
    const auto& id = *r.identifiability;
    auto counts = [](const IdentifiabilityCounts& n) {
      return nlohmann::json{{"free_space", n.free_space},         {"silent_arc", n.silent_arc}, {"silent_beyond_last", n.silent_beyond},
                            {"shared", n.shared},                 {"hidden", n.hidden},
                            {"unseen", n.unseen},                 {"identifiable", n.identifiable()},
                            {"unidentifiable", n.unidentifiable()}, {"best_phantom_rate", num(n.best_phantom_rate)}};
    };
    nlohmann::json sweep = nlohmann::json::array();
    for (size_t k = 0; k < id.sweep.size() && k < r.pr_curve.points.size(); ++k) {
      nlohmann::json e = counts(id.sweep[k]);
      e["threshold"] = r.pr_curve.points[k].threshold;
      e["recall"] = num(r.pr_curve.points[k].recall);
      e["phantom_rate"] = num(r.pr_curve.points[k].phantom_rate);
      sweep.push_back(e);
    }
    j["identifiability"] = {{"pooling", id.config.pooling},
                            {"azimuth_rays_per_beam", id.config.azimuth_rays_per_beam},
                            {"elevation_rays", id.elevation_rays},
                            {"refinement_depth", id.config.refinement_depth},
                            {"rays_cast", id.rays_cast},
                            {"phantoms", counts(id.at_threshold)},
                            {"sweep", sweep}};
  }
  return j;
}

}  // namespace

std::string toJsonText(const EvaluationResult& result, int indent) { return toJson(result).dump(indent); }

std::string formatReport(const EvaluationResult& r) {
  std::ostringstream o;
  const auto& c = r.classes;
  const auto& L = r.localisation;
  o << "Map evaluation (voxel " << fmt(r.voxel_size, " m") << ", occupied = " << r.threshold_rule << ")\n";
  o << "  observed voxels      " << r.observed_voxels << ", occupied " << c.occupied << "\n";
  o << "  phantom rate         " << pct(c.phantom_rate) << "  (" << c.phantom << " phantom of " << c.occupied - c.buried
    << " occupied outside buried)\n";
  o << "  surface precision    " << fmt(c.surface_precision) << "  (" << c.surface << " surface, " << c.near << " near, "
    << c.phantom << " phantom, " << c.buried << " buried)\n";
  o << "  buried fraction      " << pct(c.buried_fraction) << "\n";
  o << "  recall               " << fmt(r.recall.recall) << "  (" << r.recall.hits << " of " << r.recall.surface_voxels
    << " surface voxels in line of sight of " << r.frames << " frames; " << r.recall.surface_voxels_in_fov << " in view)\n";
  o << "  objects              " << L.in_view << " expected, " << L.missing_in_view.size() << " missed, "
    << L.false_objects.size() << " false (" << L.segments << " segments)\n";
  for (const auto& l : L.objects) {
    o << "    " << l.name << ": ";
    if (!l.found)
      o << (l.in_view ? "MISSED" : "not found (never in line of sight)");
    else if (l.structure)
      o << "found (structure, " << l.voxels << " voxels)";
    else if (l.vertical_axis) {
      o << fmt(l.horizontal_error, " m", 2) << " horizontal (" << l.voxels << " voxels; ";
      if (l.axis.fitted())
        o << "axis of a circle r " << fmt(l.axis.radius, " m", 2) << " over " << fmt(l.axis.arc_deg, "°", 0) << ", centroid "
          << fmt(l.centroid_horizontal_error, " m", 2) << ")";
      else
        o << "centroid: " << toString(l.axis.outcome) << ")";
    }
    else
      o << fmt(l.position_error, " m", 2) << " (" << l.voxels << " voxels)";
    if (l.found) o << ", top " << fmt(l.map_top - l.true_top, " m", 2) << " vs truth";
    o << "\n";
  }
  if (L.found)
    o << "  localisation         pylons/piles mean " << fmt(L.mean_error, " m", 2) << ", max " << fmt(L.max_error, " m", 2)
      << " (" << L.axes_fitted << " axes fitted; by centroids " << fmt(L.mean_centroid_error, " m", 2)
      << "); other objects mean " << fmt(L.mean_position_error, " m", 2) << "\n";
  o << "  solid-inclusive      precision counting solids as correct " << fmt(r.solid_inclusive.precision_solids_correct)
    << ", F1 " << fmt(r.solid_inclusive.f1_solids_correct) << " (not a headline figure)\n";
  o << "  PR-curve area        " << fmt(r.pr_curve.area) << "  (surface precision; recall span " << fmt(r.pr_curve.recall_min)
    << " … " << fmt(r.pr_curve.recall_max) << ")\n";
  if (r.identifiability) {
    const auto& a = r.identifiability->at_threshold;
    o << "  identifiability      of " << c.phantom << " phantoms: " << a.identifiable() << " identifiable (" << a.free_space
      << " by first-return free space, " << a.silent_arc << " by a silent arc before the last surface, " << a.silent_beyond
      << " only beyond it), " << a.unidentifiable()
      << " not (" << a.shared << " share every arc with a surface, " << a.hidden << " hidden, " << a.unseen
      << " unseen); best phantom rate at this recall " << pct(a.best_phantom_rate) << "\n";
  }
  if (!r.open_water.empty()) {
    o << "  open water           " << r.open_water_occupied << " occupied of " << r.open_water_observed << " observed ("
      << pct(r.open_water_fraction) << ")\n";
    for (const auto& w : r.open_water)
      o << "    " << w.name << ": " << w.occupied << " of " << w.observed << " (" << pct(w.fraction) << ")\n";
  }
  return o.str();
}

}  // namespace sonarmap::eval
