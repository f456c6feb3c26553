#include "sonarmap/eval/metrics.h"

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>
#include <unordered_map>
#include <unordered_set>

#include "sonarmap/model/sensor_model.h"

namespace sonarmap::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDistanceTolerance = 1e-9;  // m, so a surface exactly at half a diagonal counts

using map::Index3;
using map::Index3Hash;
using map::Occupancy;
using map::OccupancyVoxel;

double ratio(size_t num, size_t den) { return den == 0 ? kNaN : static_cast<double>(num) / static_cast<double>(den); }

AlignedBox intersect(const AlignedBox& a, const AlignedBox& b) {
  AlignedBox r;
  r.min = a.min.cwiseMax(b.min);
  r.max = a.max.cwiseMin(b.max);
  return r;
}

AlignedBox inflate(const AlignedBox& b, double by) {
  AlignedBox r = b;
  r.min.array() -= by;
  r.max.array() += by;
  return r;
}

// An observed voxel that some threshold of the evaluation may call occupied.
struct Candidate {
  Vec3 centre;
  float log_odds;
  bool occupied;  // at the main threshold
  double distance;
  bool inside;
  bool near_surface;
  bool truth;
};

// A surface sample is exposed (could be seen) unless it is buried: every point a little way from it
// along ±x, ±y, ±z is inside some solid. This removes buried surfaces (a pylon below the floor) even
// when a GroundTruthGeometry's sampleSurfaces returns them.
bool exposed(const GroundTruthGeometry& truth, const Vec3& p, double eps) {
  for (int k : {2, 0, 1})  // z first: most visible surface is floor, open upwards
    for (double sign : {1.0, -1.0}) {
      Vec3 q = p;
      q[k] += sign * eps;
      if (!truth.insideSolid(q)) return true;
    }
  return false;
}

// Surface samples labelled own/other, bucketed in cubic cells, for "is the nearest sample an own
// one?" queries by growing shells of cells (stops as soon as the nearest sample is certain).
class LabelledPointGrid {
 public:
  explicit LabelledPointGrid(double cell) : cell_(cell) {}
  void add(const Vec3& p, bool own) {
    cells_[key(p)].push_back({p, own});
    box_.extend(p);
  }
  bool empty() const { return cells_.empty(); }
  // True if the nearest own sample is at least as close to q as the nearest other sample.
  bool nearestIsOwn(const Vec3& q) const {
    double own = std::numeric_limits<double>::infinity(), other = own;
    if (cells_.empty()) return false;
    const double reach = (box_.max - box_.min).norm() + (q - box_.min).norm();
    const long max_ring = static_cast<long>(std::ceil(reach / cell_)) + 1;
    const Index3 c = key(q);
    for (long k = 0; k <= max_ring; ++k) {
      if (k > 0) {
        const double lower = static_cast<double>(k - 1) * cell_;  // no sample in ring ≥ k is nearer
        if (std::min(own, other) < lower * lower) break;
      }
      for (long dz = -k; dz <= k; ++dz)
        for (long dy = -k; dy <= k; ++dy)
          for (long dx = -k; dx <= k; dx += (k == 0 || std::abs(dz) == k || std::abs(dy) == k) ? 1 : 2 * k) {
            const auto it = cells_.find(Index3(c.x() + dx, c.y() + dy, c.z() + dz));
            if (it == cells_.end()) continue;
            for (const auto& [p, is_own] : it->second) {
              double& best = is_own ? own : other;
              best = std::min(best, (p - q).squaredNorm());
            }
          }
    }
    return own <= other;
  }

 private:
  Index3 key(const Vec3& p) const {
    return Index3(static_cast<std::int64_t>(std::floor(p.x() / cell_)), static_cast<std::int64_t>(std::floor(p.y() / cell_)),
                  static_cast<std::int64_t>(std::floor(p.z() / cell_)));
  }
  double cell_;
  AlignedBox box_;
  std::unordered_map<Index3, std::vector<std::pair<Vec3, bool>>, Index3Hash> cells_;
};

std::string formatNumber(double v) {
  std::ostringstream o;
  o.precision(4);
  o << v;
  return o.str();
}

}  // namespace

std::vector<double> defaultSweepThresholds() {
  std::vector<double> t;
  for (int i = 11; i <= 19; ++i) t.push_back(i * 0.05);
  t.push_back(0.99);
  return t;
}

void MetricsConfig::validate() const {
  auto bad = [](const std::string& field, const std::string& why) {
    throw std::invalid_argument("metrics." + field + ": " + why);
  };
  if (probability_threshold && !(*probability_threshold > 0.5 && *probability_threshold < 1.0))
    bad("probability_threshold", "must be in (0.5, 1), got " + formatNumber(*probability_threshold));
  if (!(surface_sample_fraction > 0.0 && surface_sample_fraction <= 0.5))
    bad("surface_sample_fraction", "must be in (0, 0.5] so every voxel a surface crosses gets a sample");
  if (!(artefact_distance > 0.0) || !std::isfinite(artefact_distance)) bad("artefact_distance", "must be positive and finite");
  if (!(localisation_radius > 0.0) || !std::isfinite(localisation_radius))
    bad("localisation_radius", "must be positive and finite");
  for (double t : sweep_thresholds)
    if (!(t > 0.5 && t < 1.0)) bad("sweep_thresholds", "every threshold must be in (0.5, 1), got " + formatNumber(t));
  for (const auto& r : open_water)
    if (r.box.empty()) bad("open_water", "region '" + r.name + "' is an empty box");
}

bool trulyOccupied(const GroundTruthGeometry& truth, const Vec3& centre, double voxel_size) {
  return truth.distanceToSurface(centre) <= std::sqrt(3.0) * voxel_size / 2.0 + kDistanceTolerance ||
         truth.insideSolid(centre);
}

double prCurveArea(const std::vector<PrPoint>& points) {
  std::vector<PrPoint> p;
  for (const auto& q : points)
    if (std::isfinite(q.precision) && std::isfinite(q.recall)) p.push_back(q);
  if (p.empty()) return kNaN;
  std::sort(p.begin(), p.end(), [](const PrPoint& a, const PrPoint& b) {
    return a.recall != b.recall ? a.recall < b.recall : a.precision > b.precision;
  });
  double area = p.front().recall * p.front().precision;  // held from recall 0
  for (size_t i = 1; i < p.size(); ++i)
    area += (p[i].recall - p[i - 1].recall) * 0.5 * (p[i].precision + p[i - 1].precision);
  return area;
}

EvaluationResult evaluateMap(const map::OccupancyMap& map, const GroundTruthGeometry& truth,
                             const std::vector<FrameView>& frames, const MetricsConfig& config) {
  config.validate();
  const auto& layer = map.layer();
  const double s = layer.voxelSize();
  const bool use_region = !config.region.empty();
  auto inRegion = [&](const Vec3& c) { return !use_region || config.region.contains(c); };

  EvaluationResult result;
  result.voxel_size = s;
  result.frames = frames.size();

  // --- the occupancy decision -------------------------------------------------------------------
  const bool explicit_threshold = config.probability_threshold.has_value();
  const float main_l = explicit_threshold ? static_cast<float>(model::logit(*config.probability_threshold))
                                          : map.occupiedLogOdds();
  auto isOccupied = [&](const OccupancyVoxel& v) {
    return explicit_threshold ? v.observations > 0 && v.log_odds >= main_l : map.classify(v) == Occupancy::kOccupied;
  };
  result.threshold_log_odds = main_l;
  result.threshold_rule = explicit_threshold ? "P >= " + formatNumber(*config.probability_threshold)
                                             : "map classify (log-odds >= " + formatNumber(main_l) + ")";
  std::vector<float> sweep_l;
  for (double t : config.sweep_thresholds) sweep_l.push_back(static_cast<float>(model::logit(t)));
  float candidate_l = main_l;
  for (float l : sweep_l) candidate_l = std::min(candidate_l, l);

  // --- one pass over the map: observed voxels, open water, candidates ---------------------------
  result.open_water.resize(config.open_water.size());
  for (size_t r = 0; r < config.open_water.size(); ++r) {
    result.open_water[r].name = config.open_water[r].name;
    result.open_water[r].box = config.open_water[r].box;
  }
  std::vector<Candidate> candidates;
  layer.forEachVoxel([&](const Index3& index, const OccupancyVoxel& v) {
    if (v.observations == 0) return;
    const Vec3 c = layer.voxelCentre(index);
    if (!inRegion(c)) return;
    ++result.observed_voxels;
    const bool occ = isOccupied(v);
    for (size_t r = 0; r < config.open_water.size(); ++r)
      if (config.open_water[r].box.contains(c)) {
        ++result.open_water[r].observed;
        result.open_water[r].occupied += occ;
      }
    if (v.log_odds >= candidate_l || occ) candidates.push_back({c, v.log_odds, occ, 0.0, false, false, false});
  });
  for (auto& w : result.open_water) {
    w.fraction = ratio(w.occupied, w.observed);
    result.open_water_observed += w.observed;
    result.open_water_occupied += w.occupied;
  }
  result.open_water_fraction = ratio(result.open_water_occupied, result.open_water_observed);

  // --- truth of every candidate -------------------------------------------------------------------
  const double half_diagonal = std::sqrt(3.0) * s / 2.0;
  for (auto& c : candidates) {
    c.distance = truth.distanceToSurface(c.centre);
    c.inside = truth.insideSolid(c.centre);
    c.near_surface = c.distance <= half_diagonal + kDistanceTolerance;
    c.truth = c.near_surface || c.inside;
  }

  // --- precision and artefacts -----------------------------------------------------------------
  auto& cm = result.classification;
  for (const auto& c : candidates) {
    if (!c.occupied) continue;
    ++cm.occupied;
    if (c.truth) {
      ++cm.true_positive;
      cm.interior_true_positive += !c.near_surface;
    } else {
      ++cm.false_positive;
    }
    result.artefacts.count += !c.inside && c.distance > config.artefact_distance;
  }
  cm.precision = ratio(cm.true_positive, cm.occupied);
  result.artefacts.fraction = ratio(result.artefacts.count, cm.occupied);

  // --- recall, restricted to what some frame's field of view covered -------------------------------
  const double spacing = config.surface_sample_fraction * s;
  const double exposure_eps = 0.25 * s;
  std::vector<float> surface_l;  // log-odds of each surface voxel (−inf if never observed)
  struct FrameCheck {
    const SonarDescription* sonar;
    Pose sonar_from_world;
    AlignedBox box;
    bool sees(const Vec3& p) const { return box.contains(p) && sonar->inFieldOfView(toSpherical(sonar_from_world * p)); }
  };
  std::vector<FrameCheck> checks;
  AlignedBox view_box;
  for (const auto& f : frames) {
    checks.push_back({&f.sonar, f.world_from_sonar.inverse(), f.sonar.fieldOfViewBox(f.world_from_sonar)});
    view_box.extend(checks.back().box);
  }
  if (!frames.empty()) {
    if (use_region) view_box = intersect(view_box, config.region);
    // The view box is processed in tiles of kTileVoxels voxels per edge, so memory stays bounded on
    // long surveys and each sample is tested only against the frames whose box meets its tile.
    // Tiles are half-open (the last along each axis closed): a sample on a shared face counts once.
    constexpr double kTileVoxels = 128;
    std::unordered_set<Index3, Index3Hash> surface;
    if (!view_box.empty()) {
      const double tile = kTileVoxels * s;
      const Vec3 extent = view_box.max - view_box.min;
      long n[3];
      for (int k = 0; k < 3; ++k) n[k] = std::max(1L, static_cast<long>(std::ceil(extent[k] / tile)));
      for (long tz = 0; tz < n[2]; ++tz)
        for (long ty = 0; ty < n[1]; ++ty)
          for (long tx = 0; tx < n[0]; ++tx) {
            const long t[3] = {tx, ty, tz};
            AlignedBox tb;
            bool last[3];
            for (int k = 0; k < 3; ++k) {
              tb.min[k] = view_box.min[k] + static_cast<double>(t[k]) * tile;
              last[k] = t[k] == n[k] - 1;
              tb.max[k] = last[k] ? view_box.max[k] : tb.min[k] + tile;
            }
            std::vector<const FrameCheck*> near;
            for (const auto& f : checks)
              if (!intersect(f.box, tb).empty()) near.push_back(&f);
            if (near.empty()) continue;
            std::vector<Vec3> samples;
            for (const Vec3& p : truth.sampleSurfaces(spacing, tb)) {
              bool mine = tb.contains(p);
              for (int k = 0; k < 3 && mine; ++k) mine = last[k] || p[k] < tb.max[k];
              if (mine) samples.push_back(p);
            }
            result.surface_samples += samples.size();
            std::vector<char> seen(samples.size(), 0);
            tbb::parallel_for(tbb::blocked_range<size_t>(0, samples.size(), 1024), [&](const tbb::blocked_range<size_t>& range) {
              for (size_t i = range.begin(); i != range.end(); ++i) {
                const Vec3& p = samples[i];
                if (!inRegion(p)) continue;
                for (const FrameCheck* f : near)
                  if (f->sees(p)) {
                    seen[i] = 1;
                    break;
                  }
              }
            });
            for (size_t i = 0; i < samples.size(); ++i)
              if (seen[i] && exposed(truth, samples[i], exposure_eps)) {
                ++result.surface_samples_in_view;
                const Index3 v = layer.pointToVoxel(samples[i]);
                if (inRegion(layer.voxelCentre(v))) surface.insert(v);
              }
          }
    }
    for (const Index3& v : surface) {
      const OccupancyVoxel* voxel = layer.findVoxel(v);
      const bool observed = voxel && voxel->observations > 0;
      surface_l.push_back(observed ? voxel->log_odds : -std::numeric_limits<float>::infinity());
      cm.surface_hits += voxel && isOccupied(*voxel);
    }
    cm.surface_voxels = surface.size();
    cm.false_negative = cm.surface_voxels - cm.surface_hits;
  }
  cm.recall = ratio(cm.surface_hits, cm.surface_voxels);
  if (std::isnan(cm.precision) || std::isnan(cm.recall))
    cm.f1 = kNaN;
  else
    cm.f1 = cm.precision + cm.recall > 0.0 ? 2.0 * cm.precision * cm.recall / (cm.precision + cm.recall) : 0.0;

  // --- precision–recall sweep -----------------------------------------------------------------------
  for (size_t k = 0; k < config.sweep_thresholds.size(); ++k) {
    PrPoint pt;
    pt.threshold = config.sweep_thresholds[k];
    size_t tp = 0, hits = 0;
    for (const auto& c : candidates)
      if (c.log_odds >= sweep_l[k]) {
        ++pt.occupied;
        tp += c.truth;
      }
    for (float l : surface_l) hits += l >= sweep_l[k];
    pt.precision = ratio(tp, pt.occupied);
    pt.recall = ratio(hits, surface_l.size());
    result.pr_curve.points.push_back(pt);
  }
  result.pr_curve.area = prCurveArea(result.pr_curve.points);
  result.pr_curve.recall_min = kNaN;
  result.pr_curve.recall_max = kNaN;
  for (const auto& pt : result.pr_curve.points)
    if (std::isfinite(pt.precision) && std::isfinite(pt.recall)) {
      result.pr_curve.recall_min = std::isnan(result.pr_curve.recall_min) ? pt.recall : std::min(result.pr_curve.recall_min, pt.recall);
      result.pr_curve.recall_max = std::isnan(result.pr_curve.recall_max) ? pt.recall : std::max(result.pr_curve.recall_max, pt.recall);
    }

  // --- objects ----------------------------------------------------------------------------------------
  // Occupied candidates passing `filter`, minus those nearer to another surface than to the object's
  // own (samples inside its bounds inflated by half a voxel), when attribution is on.
  const AlignedBox map_box = layer.allocatedBox();
  auto objectVoxels = [&](const GroundTruthObject& o, const AlignedBox& search, auto&& filter) {
    std::vector<const Candidate*> picked;
    for (const auto& c : candidates)
      if (c.occupied && filter(c)) picked.push_back(&c);
    if (!config.attribute_to_nearest_surface || picked.empty() || search.empty()) return picked;
    const AlignedBox own_box = inflate(o.bounds, 0.5 * s);
    LabelledPointGrid grid(s);
    bool any_other = false;
    for (const Vec3& p : truth.sampleSurfaces(spacing, search))
      if (exposed(truth, p, exposure_eps)) {
        const bool own = own_box.contains(p);
        grid.add(p, own);
        any_other |= !own;
      }
    if (!any_other) return picked;
    std::erase_if(picked, [&](const Candidate* c) { return !grid.nearestIsOwn(c->centre); });
    return picked;
  };

  const auto objects = truth.objects();
  auto& loc = result.localisation;
  double error_sum = 0.0;
  loc.max_error = kNaN;
  for (const auto& o : objects) {
    if (!o.vertical_axis) continue;
    ObjectLocalisation ol;
    ol.name = o.name;
    ol.reference = o.reference;
    const double z_lo = o.bounds.empty() ? map_box.min.z() : o.bounds.min.z() - s;
    const double z_hi = o.bounds.empty() ? map_box.max.z() : o.bounds.max.z() + s;
    const double reach = config.localisation_radius + s;
    AlignedBox search;
    search.extend(Vec3(o.reference.x() - reach, o.reference.y() - reach, z_lo - s));
    search.extend(Vec3(o.reference.x() + reach, o.reference.y() + reach, z_hi + s));
    if (use_region) search = intersect(search, config.region);
    const auto voxels = objectVoxels(o, search, [&](const Candidate& c) {
      return std::hypot(c.centre.x() - o.reference.x(), c.centre.y() - o.reference.y()) <= config.localisation_radius &&
             c.centre.z() >= z_lo && c.centre.z() <= z_hi;
    });
    ol.voxels = voxels.size();
    ol.found = !voxels.empty();
    // In view: some exposed surface sample of the object lay inside some frame's field of view
    // (without frames this cannot be told, and every object counts as in view).
    ol.in_view = frames.empty();
    if (!ol.in_view && !o.bounds.empty())
      for (const Vec3& p : truth.sampleSurfaces(spacing, o.bounds)) {
        if (!exposed(truth, p, exposure_eps)) continue;
        ol.in_view = std::any_of(checks.begin(), checks.end(), [&](const FrameCheck& f) { return f.sees(p); });
        if (ol.in_view) break;
      }
    loc.in_view += ol.in_view;
    if (ol.found) {
      Vec3 sum = Vec3::Zero();
      for (const Candidate* c : voxels) sum += c->centre;
      ol.centroid = sum / static_cast<double>(voxels.size());
      ol.horizontal_error = std::hypot(ol.centroid.x() - o.reference.x(), ol.centroid.y() - o.reference.y());
      ++loc.found;
      error_sum += ol.horizontal_error;
      loc.max_error = std::isnan(loc.max_error) ? ol.horizontal_error : std::max(loc.max_error, ol.horizontal_error);
    } else {
      loc.missing.push_back(o.name);
      if (ol.in_view) loc.missing_in_view.push_back(o.name);
    }
    loc.objects.push_back(ol);
  }
  loc.mean_error = loc.found ? error_sum / static_cast<double>(loc.found) : kNaN;

  for (const auto& o : objects) {
    VerticalExtent ve;
    ve.name = o.name;
    if (o.bounds.empty()) {
      ve.true_bottom = ve.true_top = ve.bounds_bottom = ve.bounds_top = kNaN;
    } else {
      ve.bounds_bottom = ve.true_bottom = o.bounds.min.z();
      ve.bounds_top = ve.true_top = o.bounds.max.z();
      // The visible part: the z-range of the exposed surface samples in the bounds (a pylon's
      // bounds may reach below the floor), clipped to the bounds.
      double visible_lo = std::numeric_limits<double>::infinity(), visible_hi = -visible_lo;
      for (const Vec3& p : truth.sampleSurfaces(spacing, o.bounds))
        if (exposed(truth, p, exposure_eps)) {
          visible_lo = std::min(visible_lo, p.z());
          visible_hi = std::max(visible_hi, p.z());
        }
      if (visible_lo <= visible_hi) {
        ve.true_bottom = std::clamp(visible_lo, o.bounds.min.z(), o.bounds.max.z());
        ve.true_top = std::clamp(visible_hi, o.bounds.min.z(), o.bounds.max.z());
      }
      const AlignedBox within = inflate(o.bounds, s);
      AlignedBox search = inflate(o.bounds, 2.0 * s);
      if (use_region) search = intersect(search, config.region);
      const auto voxels = objectVoxels(o, search, [&](const Candidate& c) { return within.contains(c.centre); });
      ve.voxels = voxels.size();
      ve.found = !voxels.empty();
      if (ve.found) {
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (const Candidate* c : voxels) {
          lo = std::min(lo, c->centre.z() - 0.5 * s);
          hi = std::max(hi, c->centre.z() + 0.5 * s);
        }
        ve.map_bottom = lo;
        ve.map_top = hi;
        ve.bottom_error = lo - ve.true_bottom;
        ve.top_error = hi - ve.true_top;
        ve.extent_error = (hi - lo) - (ve.true_top - ve.true_bottom);
      }
    }
    if (!ve.found) ve.map_bottom = ve.map_top = ve.bottom_error = ve.top_error = ve.extent_error = kNaN;
    result.vertical_extent.push_back(ve);
  }
  return result;
}

}  // namespace sonarmap::eval
