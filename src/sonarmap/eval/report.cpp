#include "sonarmap/eval/report.h"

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

}  // namespace

nlohmann::json toJson(const EvaluationResult& r) {
  nlohmann::json j;
  j["voxel_size_m"] = r.voxel_size;
  j["threshold"] = {{"rule", r.threshold_rule}, {"log_odds", r.threshold_log_odds}};
  j["observed_voxels"] = r.observed_voxels;
  j["frames"] = r.frames;
  j["surface_samples"] = r.surface_samples;
  j["surface_samples_in_view"] = r.surface_samples_in_view;
  const auto& c = r.classification;
  j["classification"] = {{"occupied", c.occupied},
                         {"true_positive", c.true_positive},
                         {"false_positive", c.false_positive},
                         {"interior_true_positive", c.interior_true_positive},
                         {"surface_voxels", c.surface_voxels},
                         {"surface_hits", c.surface_hits},
                         {"false_negative", c.false_negative},
                         {"precision", num(c.precision)},
                         {"recall", num(c.recall)},
                         {"f1", num(c.f1)}};
  j["artefacts"] = {{"count", r.artefacts.count}, {"fraction", num(r.artefacts.fraction)}};
  nlohmann::json objects = nlohmann::json::array();
  for (const auto& o : r.localisation.objects)
    objects.push_back({{"name", o.name},
                       {"reference", vec(o.reference)},
                       {"found", o.found},
                       {"in_view", o.in_view},
                       {"voxels", o.voxels},
                       {"centroid", o.found ? vec(o.centroid) : nlohmann::json(nullptr)},
                       {"horizontal_error_m", o.found ? num(o.horizontal_error) : nlohmann::json(nullptr)}});
  j["localisation"] = {{"objects", objects},
                       {"found", r.localisation.found},
                       {"mean_error_m", num(r.localisation.mean_error)},
                       {"max_error_m", num(r.localisation.max_error)},
                       {"missing", r.localisation.missing},
                       {"in_view", r.localisation.in_view},
                       {"missing_in_view", r.localisation.missing_in_view}};
  nlohmann::json extents = nlohmann::json::array();
  for (const auto& e : r.vertical_extent)
    extents.push_back({{"name", e.name},
                       {"found", e.found},
                       {"voxels", e.voxels},
                       {"bounds_bottom_m", num(e.bounds_bottom)},
                       {"bounds_top_m", num(e.bounds_top)},
                       {"true_bottom_m", num(e.true_bottom)},
                       {"true_top_m", num(e.true_top)},
                       {"map_bottom_m", num(e.map_bottom)},
                       {"map_top_m", num(e.map_top)},
                       {"bottom_error_m", num(e.bottom_error)},
                       {"top_error_m", num(e.top_error)},
                       {"extent_error_m", num(e.extent_error)}});
  j["vertical_extent"] = extents;
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : r.pr_curve.points)
    points.push_back({{"threshold", p.threshold}, {"occupied", p.occupied}, {"precision", num(p.precision)}, {"recall", num(p.recall)}});
  j["pr_curve"] = {{"points", points},
                   {"area", num(r.pr_curve.area)},
                   {"recall_min", num(r.pr_curve.recall_min)},
                   {"recall_max", num(r.pr_curve.recall_max)},
                   {"method", "trapezoid over points sorted by recall; held at the lowest-recall point's precision "
                              "down to recall 0; not extended past the highest recall"}};
  nlohmann::json water = nlohmann::json::array();
  for (const auto& w : r.open_water)
    water.push_back({{"name", w.name}, {"box", box(w.box)}, {"observed", w.observed}, {"occupied", w.occupied}, {"fraction", num(w.fraction)}});
  j["open_water"] = {{"regions", water},
                     {"observed", r.open_water_observed},
                     {"occupied", r.open_water_occupied},
                     {"fraction", num(r.open_water_fraction)}};
  return j;
}

std::string formatReport(const EvaluationResult& r) {
  std::ostringstream o;
  const auto& c = r.classification;
  o << "Map evaluation (voxel " << fmt(r.voxel_size, " m") << ", occupied = " << r.threshold_rule << ")\n";
  o << "  observed voxels      " << r.observed_voxels << ", occupied " << c.occupied << "\n";
  o << "  precision            " << fmt(c.precision) << "  (" << c.true_positive << " true / " << c.false_positive
    << " false positives; " << c.interior_true_positive << " inside solids)\n";
  o << "  recall               " << fmt(c.recall) << "  (" << c.surface_hits << " of " << c.surface_voxels
    << " surface voxels in view of " << r.frames << " frames)\n";
  o << "  F1                   " << fmt(c.f1) << "\n";
  o << "  artefacts            " << r.artefacts.count << " (" << pct(r.artefacts.fraction) << " of occupied)\n";
  o << "  PR-curve area        " << fmt(r.pr_curve.area) << "  (recall span " << fmt(r.pr_curve.recall_min) << " … "
    << fmt(r.pr_curve.recall_max) << ")\n";
  for (const auto& p : r.pr_curve.points)
    o << "    P >= " << fmt(p.threshold, "", 2) << ": precision " << fmt(p.precision) << ", recall " << fmt(p.recall)
      << " (" << p.occupied << " occupied)\n";
  if (!r.localisation.objects.empty()) {
    o << "  localisation         mean " << fmt(r.localisation.mean_error, " m", 2) << ", max "
      << fmt(r.localisation.max_error, " m", 2) << ", found " << r.localisation.found << " of "
      << r.localisation.objects.size() << " (" << r.localisation.in_view << " in view, "
      << r.localisation.missing_in_view.size() << " of them missing)\n";
    for (const auto& l : r.localisation.objects)
      o << "    " << l.name << ": "
        << (l.found ? fmt(l.horizontal_error, " m", 2) + " (" + std::to_string(l.voxels) + " voxels)"
                   : l.in_view ? "MISSING" : "MISSING (never in view)") << "\n";
  }
  if (!r.vertical_extent.empty()) {
    o << "  vertical extent      (map − truth: bottom / top / extent)\n";
    for (const auto& e : r.vertical_extent)
      o << "    " << e.name << ": "
        << (e.found ? fmt(e.bottom_error, " m", 2) + " / " + fmt(e.top_error, " m", 2) + " / " + fmt(e.extent_error, " m", 2)
                    : "MISSING")
        << "\n";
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
