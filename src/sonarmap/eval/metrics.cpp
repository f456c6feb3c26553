#include "sonarmap/eval/metrics.h"

#include <tbb/blocked_range.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <limits>
#include <map>
#include <memory>
#include <sstream>
#include <stdexcept>
#include <unordered_set>
#include <utility>

#include "sonarmap/model/sensor_model.h"
#include "sonarmap/parallel/parallel_for.h"

namespace sonarmap::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
constexpr double kDistanceTolerance = 1e-9;  // m, so a surface exactly at a band's edge is inside it
// Candidates are classified against the truth in batches of this many (in parallel), so the
// evaluation never holds more than one batch of the map.
constexpr size_t kBatch = size_t{1} << 18;
// How many of a surface voxel's in-view samples (nearest its centre first) are ray-cast before the
// voxel is declared hidden: bounds the cost of occluded voxels, which fail every frame.
constexpr size_t kLineOfSightSamplesPerVoxel = 3;

using map::Index3;
using map::Index3Hash;
using map::OccupancyVoxel;

double ratio(size_t num, size_t den) { return den == 0 ? kNaN : static_cast<double>(num) / static_cast<double>(den); }

AlignedBox intersect(const AlignedBox& a, const AlignedBox& b) {
  AlignedBox r;
  r.min = a.min.cwiseMax(b.min);
  r.max = a.max.cwiseMin(b.max);
  return r;
}

Index3 voxelOf(const Vec3& p, double s) {
  return Index3(static_cast<std::int64_t>(std::floor(p.x() / s)), static_cast<std::int64_t>(std::floor(p.y() / s)),
                static_cast<std::int64_t>(std::floor(p.z() / s)));
}
Vec3 centreOf(const Index3& v, double s) { return (v.cast<double>().array() + 0.5).matrix() * s; }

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

std::string formatNumber(double v) {
  std::ostringstream o;
  o.precision(4);
  o << v;
  return o.str();
}

struct SurfaceVoxels {
  std::unordered_set<Index3, Index3Hash> seen;  // in line of sight (or in view, without line of sight)
  size_t in_fov = 0;
  size_t samples = 0, samples_in_view = 0;
};

// The voxels holding an exposed surface sample that some frame saw. The frames' view box is
// processed in tiles of kTileVoxels voxels per edge, so memory stays bounded on long surveys and
// each sample is tested only against the frames whose box meets its tile. Tiles are half-open (the
// last along each axis closed): a sample on a shared face counts once.
SurfaceVoxels surfaceVoxels(const GroundTruthGeometry& truth, const FrameVisibility& vis, const MetricsConfig& config, double s) {
  SurfaceVoxels out;
  AlignedBox view_box = vis.viewBox();
  const bool use_region = !config.region.empty();
  if (use_region) view_box = intersect(view_box, config.region);
  if (vis.empty() || view_box.empty()) return out;
  const double spacing = config.surface_sample_fraction * s;
  const double exposure_eps = 0.25 * s;
  constexpr double kTileVoxels = 128;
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
        const std::vector<int> near = vis.framesMeeting(tb);
        if (near.empty()) continue;
        std::vector<Vec3> samples;
        for (const Vec3& p : truth.sampleSurfaces(spacing, tb)) {
          bool mine = tb.contains(p);
          for (int k = 0; k < 3 && mine; ++k) mine = last[k] || p[k] < tb.max[k];
          if (mine) samples.push_back(p);
        }
        out.samples += samples.size();
        // Exposed and in some field of view.
        std::vector<char> in_view(samples.size(), 0);
        parallel::parallelFor(tbb::blocked_range<size_t>(0, samples.size(), 1024), [&](const tbb::blocked_range<size_t>& range) {
          for (size_t i = range.begin(); i != range.end(); ++i)
            in_view[i] = (!use_region || config.region.contains(samples[i])) && vis.seenByAny(samples[i], false, &near) &&
                         exposed(truth, samples[i], exposure_eps);
        });
        // Group the in-view samples by voxel, nearest the voxel centre first.
        struct Keyed {
          Index3 voxel;
          double to_centre;
          size_t sample;
        };
        std::vector<Keyed> keyed;
        for (size_t i = 0; i < samples.size(); ++i) {
          if (!in_view[i]) continue;
          const Index3 v = voxelOf(samples[i], s);
          if (use_region && !config.region.contains(centreOf(v, s))) continue;
          keyed.push_back({v, (samples[i] - centreOf(v, s)).squaredNorm(), i});
        }
        out.samples_in_view += keyed.size();
        std::sort(keyed.begin(), keyed.end(), [](const Keyed& a, const Keyed& b) {
          if (a.voxel.x() != b.voxel.x()) return a.voxel.x() < b.voxel.x();
          if (a.voxel.y() != b.voxel.y()) return a.voxel.y() < b.voxel.y();
          if (a.voxel.z() != b.voxel.z()) return a.voxel.z() < b.voxel.z();
          return a.to_centre < b.to_centre;
        });
        std::vector<size_t> starts;
        for (size_t i = 0; i < keyed.size(); ++i)
          if (i == 0 || keyed[i].voxel != keyed[i - 1].voxel) starts.push_back(i);
        starts.push_back(keyed.size());
        const size_t voxels = starts.size() - 1;
        out.in_fov += voxels;
        std::vector<char> seen(voxels, 0);
        parallel::parallelFor(tbb::blocked_range<size_t>(0, voxels, 64), [&](const tbb::blocked_range<size_t>& range) {
          for (size_t v = range.begin(); v != range.end(); ++v) {
            if (!config.line_of_sight) {
              seen[v] = 1;
              continue;
            }
            const size_t end = std::min(starts[v + 1], starts[v] + kLineOfSightSamplesPerVoxel);
            for (size_t i = starts[v]; i < end && !seen[v]; ++i) seen[v] = vis.seenByAny(samples[keyed[i].sample], true, &near);
          }
        });
        for (size_t v = 0; v < voxels; ++v)
          if (seen[v]) out.seen.insert(keyed[starts[v]].voxel);
      }
  return out;
}

// An observed voxel that some threshold of the evaluation may call occupied.
struct Candidate {
  Index3 index;
  Vec3 centre;
  float log_odds;
  bool occupied;  // at the main threshold
  VoxelClass cls;
  bool truth;     // solid-inclusive truth
  bool near_surface;
  ArcVerdict verdict;  // phantoms, with MetricsConfig::identifiability
};

void countVerdict(IdentifiabilityCounts& c, ArcVerdict v) {
  switch (v) {
    case ArcVerdict::kFreeSpace: ++c.free_space; break;
    case ArcVerdict::kSilentArc: ++c.silent_arc; break;
    case ArcVerdict::kSilentBeyond: ++c.silent_beyond; break;
    case ArcVerdict::kShared: ++c.shared; break;
    case ArcVerdict::kHidden: ++c.hidden; break;
    case ArcVerdict::kUnseen: ++c.unseen; break;
  }
}

// The columns of several segments as one projection: a column shared by two of them (one above the
// other) counts once, with the voxels of both.
std::vector<AxisColumn> mergedColumns(const std::vector<const Segment*>& segments) {
  if (segments.size() == 1) return segments.front()->columns;
  std::map<std::pair<double, double>, double> weight;
  for (const Segment* g : segments)
    for (const AxisColumn& c : g->columns) weight[{c.xy.x(), c.xy.y()}] += c.weight;
  std::vector<AxisColumn> out;
  out.reserve(weight.size());
  for (const auto& [xy, w] : weight) out.push_back({Eigen::Vector2d(xy.first, xy.second), w});
  return out;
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
  if (!(surface_band > 0.0) || !std::isfinite(surface_band)) bad("surface_band", "must be positive and finite");
  if (!(near_band > surface_band) || !std::isfinite(near_band)) bad("near_band", "must be finite and larger than surface_band");
  if (!(surface_sample_fraction > 0.0 && surface_sample_fraction <= 0.5))
    bad("surface_sample_fraction", "must be in (0, 0.5] so every voxel a surface crosses gets a sample");
  if (!(occlusion_tolerance_voxels >= 0.0) || !std::isfinite(occlusion_tolerance_voxels))
    bad("occlusion_tolerance_voxels", "must be non-negative and finite");
  segmentation.validate();
  if (!(match_radius > 0.0) || !std::isfinite(match_radius)) bad("match_radius", "must be positive and finite");
  if (!(structure_extent > 0.0)) bad("structure_extent", "must be positive");
  if (identifiability) identifiability->validate();
  for (double t : sweep_thresholds)
    if (!(t > 0.5 && t < 1.0)) bad("sweep_thresholds", "every threshold must be in (0.5, 1), got " + formatNumber(t));
  for (const auto& r : open_water)
    if (r.box.empty()) bad("open_water", "region '" + r.name + "' is an empty box");
}

VoxelClass classifyVoxel(const GroundTruthGeometry& truth, const Vec3& centre, const MetricsConfig& config) {
  const double d = truth.distanceToSurface(centre);
  if (d <= config.surface_band + kDistanceTolerance) return VoxelClass::kSurface;
  if (d <= config.near_band + kDistanceTolerance) return VoxelClass::kNear;
  return truth.insideSolid(centre) ? VoxelClass::kBuried : VoxelClass::kPhantom;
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

EvaluationResult evaluateMap(const VoxelSource& source, const GroundTruthGeometry& truth, const std::vector<FrameView>& frames,
                             const MetricsConfig& config) {
  config.validate();
  const map::OccupancyMap params(source.config());  // an empty map: its threshold and classify()
  const double s = source.config().voxel_size;
  const bool use_region = !config.region.empty();
  auto inRegion = [&](const Vec3& c) { return !use_region || config.region.contains(c); };

  EvaluationResult result;
  result.voxel_size = s;
  result.frames = frames.size();

  // --- the occupancy decision -------------------------------------------------------------------
  const bool explicit_threshold = config.probability_threshold.has_value();
  const float main_l = explicit_threshold ? static_cast<float>(model::logit(*config.probability_threshold))
                                          : params.occupiedLogOdds();
  auto isOccupied = [&](const OccupancyVoxel& v) {
    return explicit_threshold ? v.observations > 0 && v.log_odds >= main_l : params.classify(v) == map::Occupancy::kOccupied;
  };
  result.threshold_log_odds = main_l;
  result.threshold_rule = explicit_threshold ? "P >= " + formatNumber(*config.probability_threshold)
                                             : "map classify (log-odds >= " + formatNumber(main_l) + ")";
  std::vector<float> sweep_l;
  for (double t : config.sweep_thresholds) sweep_l.push_back(static_cast<float>(model::logit(t)));
  float candidate_l = main_l;
  for (float l : sweep_l) candidate_l = std::min(candidate_l, l);

  // --- the surface the frames saw (independent of the map) ----------------------------------------
  const FrameVisibility vis(frames, truth, config.occlusion_tolerance_voxels * s);
  const SurfaceVoxels surface = surfaceVoxels(truth, vis, config, s);
  std::unique_ptr<ArcIdentifiability> arcs;
  if (config.identifiability) {
    arcs = std::make_unique<ArcIdentifiability>(frames, truth, s, *config.identifiability);
    result.identifiability.emplace();
    result.identifiability->config = *config.identifiability;
    result.identifiability->elevation_rays = arcs->elevationRays();
    result.identifiability->rays_cast = arcs->raysCast();
  }
  result.surface_samples = surface.samples;
  result.surface_samples_in_view = surface.samples_in_view;
  result.recall.surface_voxels = surface.seen.size();
  result.recall.surface_voxels_in_fov = surface.in_fov;

  // --- pass 1 over the map: observed voxels, open water, classes, hits ------------------------------
  result.open_water.resize(config.open_water.size());
  for (size_t r = 0; r < config.open_water.size(); ++r) {
    result.open_water[r].name = config.open_water[r].name;
    result.open_water[r].box = config.open_water[r].box;
  }
  const size_t sweeps = config.sweep_thresholds.size();
  struct SweepCounts {
    size_t occupied = 0, surface = 0, phantom = 0, buried = 0, hits = 0;
  };
  std::vector<SweepCounts> sweep(sweeps);
  std::vector<IdentifiabilityCounts> sweep_arcs(sweeps);
  IdentifiabilityCounts main_arcs;
  auto& vc = result.classes;
  auto& si = result.solid_inclusive;
  const double half_diagonal = std::sqrt(3.0) * s / 2.0;
  std::vector<Candidate> batch;
  batch.reserve(kBatch);
  auto flush = [&] {
    parallel::parallelFor(tbb::blocked_range<size_t>(0, batch.size(), 256), [&](const tbb::blocked_range<size_t>& range) {
      for (size_t i = range.begin(); i != range.end(); ++i) {
        Candidate& c = batch[i];
        const double d = truth.distanceToSurface(c.centre);
        const bool inside = truth.insideSolid(c.centre);
        c.cls = d <= config.surface_band + kDistanceTolerance  ? VoxelClass::kSurface
                : d <= config.near_band + kDistanceTolerance ? VoxelClass::kNear
                : inside                                      ? VoxelClass::kBuried
                                                              : VoxelClass::kPhantom;
        c.near_surface = d <= half_diagonal + kDistanceTolerance;
        c.truth = c.near_surface || inside;
        if (arcs && c.cls == VoxelClass::kPhantom) c.verdict = arcs->classify(c.centre);
      }
    });
    for (const Candidate& c : batch) {
      const bool hit = surface.seen.count(c.index) > 0;
      if (c.occupied) {
        ++vc.occupied;
        vc.surface += c.cls == VoxelClass::kSurface;
        vc.near += c.cls == VoxelClass::kNear;
        vc.phantom += c.cls == VoxelClass::kPhantom;
        vc.buried += c.cls == VoxelClass::kBuried;
        si.true_positive += c.truth;
        si.false_positive += !c.truth;
        si.interior_true_positive += c.truth && !c.near_surface;
        result.recall.hits += hit;
        if (arcs && c.cls == VoxelClass::kPhantom) countVerdict(main_arcs, c.verdict);
      }
      for (size_t k = 0; k < sweeps; ++k) {
        if (c.log_odds < sweep_l[k]) continue;
        auto& w = sweep[k];
        ++w.occupied;
        w.surface += c.cls == VoxelClass::kSurface;
        w.phantom += c.cls == VoxelClass::kPhantom;
        w.buried += c.cls == VoxelClass::kBuried;
        w.hits += hit;
        if (arcs && c.cls == VoxelClass::kPhantom) countVerdict(sweep_arcs[k], c.verdict);
      }
    }
    batch.clear();
  };
  source.forEachObserved([&](const Index3& index, const OccupancyVoxel& v) {
    const Vec3 c = centreOf(index, s);
    if (!inRegion(c)) return;
    ++result.observed_voxels;
    const bool occ = isOccupied(v);
    for (size_t r = 0; r < config.open_water.size(); ++r)
      if (config.open_water[r].box.contains(c)) {
        ++result.open_water[r].observed;
        result.open_water[r].occupied += occ;
      }
    if (v.log_odds >= candidate_l || occ) {
      batch.push_back({index, c, v.log_odds, occ, VoxelClass::kSurface, false, false, ArcVerdict::kUnseen});
      if (batch.size() == kBatch) flush();
    }
  });
  flush();
  batch.shrink_to_fit();
  for (auto& w : result.open_water) {
    w.fraction = ratio(w.occupied, w.observed);
    result.open_water_observed += w.observed;
    result.open_water_occupied += w.occupied;
  }
  result.open_water_fraction = ratio(result.open_water_occupied, result.open_water_observed);
  vc.phantom_rate = ratio(vc.phantom, vc.occupied - vc.buried);
  vc.surface_precision = ratio(vc.surface, vc.occupied);
  vc.buried_fraction = ratio(vc.buried, vc.occupied);
  result.recall.recall = ratio(result.recall.hits, result.recall.surface_voxels);
  si.precision_solids_correct = ratio(si.true_positive, vc.occupied);
  {
    const double p = si.precision_solids_correct, r = result.recall.recall;
    si.f1_solids_correct = std::isnan(p) || std::isnan(r) ? kNaN : p + r > 0.0 ? 2.0 * p * r / (p + r) : 0.0;
  }

  // --- precision–recall sweep -----------------------------------------------------------------------
  for (size_t k = 0; k < sweeps; ++k) {
    PrPoint pt;
    pt.threshold = config.sweep_thresholds[k];
    pt.occupied = sweep[k].occupied;
    pt.surface = sweep[k].surface;
    pt.phantom = sweep[k].phantom;
    pt.buried = sweep[k].buried;
    pt.precision = ratio(pt.surface, pt.occupied);
    pt.phantom_rate = ratio(pt.phantom, pt.occupied - pt.buried);
    pt.recall = ratio(sweep[k].hits, surface.seen.size());
    result.pr_curve.points.push_back(pt);
  }
  result.pr_curve.area = prCurveArea(result.pr_curve.points);
  if (arcs) {
    auto best = [](IdentifiabilityCounts c, size_t occupied, size_t buried) {
      c.best_phantom_rate = ratio(c.unidentifiable(), occupied - buried - c.identifiable());
      return c;
    };
    result.identifiability->at_threshold = best(main_arcs, vc.occupied, vc.buried);
    for (size_t k = 0; k < sweeps; ++k)
      result.identifiability->sweep.push_back(best(sweep_arcs[k], sweep[k].occupied, sweep[k].buried));
  }
  result.pr_curve.recall_min = kNaN;
  result.pr_curve.recall_max = kNaN;
  for (const auto& pt : result.pr_curve.points)
    if (std::isfinite(pt.precision) && std::isfinite(pt.recall)) {
      result.pr_curve.recall_min = std::isnan(result.pr_curve.recall_min) ? pt.recall : std::min(result.pr_curve.recall_min, pt.recall);
      result.pr_curve.recall_max = std::isnan(result.pr_curve.recall_max) ? pt.recall : std::max(result.pr_curve.recall_max, pt.recall);
    }

  // --- passes 2 and 3: truth-free segments, then matched to the true objects ------------------------
  const SegmentationResult seg = segmentObjects(
      [&](const std::function<void(const Index3&)>& visit) {
        source.forEachObserved([&](const Index3& index, const OccupancyVoxel& v) {
          if (isOccupied(v) && inRegion(centreOf(index, s))) visit(index);
        });
      },
      s, config.segmentation);
  auto& loc = result.localisation;
  loc.segments = seg.segments.size();
  loc.object_voxels = seg.object_voxels;

  const auto objects = truth.objects();
  const double spacing = config.surface_sample_fraction * s;
  const double exposure_eps = 0.25 * s;
  // Match distance of a segment centroid to an object (see MetricsConfig::match_radius).
  auto matchDistance = [&](const GroundTruthObject& o, const Vec3& c) {
    if (o.vertical_axis) {
      if (!o.bounds.empty() && (c.z() < o.bounds.min.z() - config.match_radius || c.z() > o.bounds.max.z() + config.match_radius))
        return std::numeric_limits<double>::infinity();
      return std::hypot(c.x() - o.reference.x(), c.y() - o.reference.y());
    }
    if (o.bounds.empty()) return (c - o.reference).norm();
    return (c - c.cwiseMax(o.bounds.min).cwiseMin(o.bounds.max)).norm();
  };
  std::vector<std::vector<const Segment*>> matched(objects.size());
  for (const Segment& g : seg.segments) {
    size_t best = objects.size();
    double best_d = std::numeric_limits<double>::infinity();
    for (size_t i = 0; i < objects.size(); ++i) {
      const double d = matchDistance(objects[i], g.centroid);
      if (d < best_d) {
        best_d = d;
        best = i;
      }
    }
    if (best < objects.size() && best_d <= config.match_radius + kDistanceTolerance) {
      matched[best].push_back(&g);
    } else {
      FalseObject f{g.centroid, g.voxels, g.volume, best < objects.size() ? objects[best].name : "", best_d};
      if (best == objects.size()) f.nearest_distance = kNaN;
      loc.false_objects.push_back(f);
    }
  }

  double error_sum = 0.0, centroid_error_sum = 0.0, position_sum = 0.0;
  size_t axis_found = 0, compact_found = 0;
  loc.max_error = loc.max_centroid_error = loc.max_position_error = kNaN;
  auto maxOf = [](double a, double b) { return std::isnan(a) ? b : std::max(a, b); };
  for (size_t i = 0; i < objects.size(); ++i) {
    const GroundTruthObject& o = objects[i];
    ObjectLocalisation ol;
    ol.name = o.name;
    ol.reference = o.reference;
    ol.vertical_axis = o.vertical_axis;
    ol.structure = !o.bounds.empty() && std::max(o.bounds.max.x() - o.bounds.min.x(), o.bounds.max.y() - o.bounds.min.y()) >
                                            config.structure_extent;
    // Expected: an exposed surface sample of it in line of sight of some frame (every object
    // counts without frames: nothing can be told).
    AlignedBox probe = o.bounds;
    if (use_region) probe = intersect(probe, config.region);
    ol.in_view = frames.empty();
    double visible_lo = std::numeric_limits<double>::infinity(), visible_hi = -visible_lo;
    if (!probe.empty()) {
      std::vector<Vec3> samples = truth.sampleSurfaces(spacing, probe);
      if (o.vertical_axis && !o.bounds.empty()) {
        // A pile's own surface, not the bed in the corners of its box (at √2 × its radius). The
        // bounds may come from a triangulation inscribed in the true circle: 10 % of margin.
        const double r = 0.55 * std::max(o.bounds.max.x() - o.bounds.min.x(), o.bounds.max.y() - o.bounds.min.y());
        std::erase_if(samples, [&](const Vec3& p) { return std::hypot(p.x() - o.reference.x(), p.y() - o.reference.y()) > r; });
      }
      std::vector<char> ok(samples.size(), 0);
      parallel::parallelFor(tbb::blocked_range<size_t>(0, samples.size(), 256), [&](const tbb::blocked_range<size_t>& range) {
        for (size_t k = range.begin(); k != range.end(); ++k) ok[k] = exposed(truth, samples[k], exposure_eps);
      });
      std::atomic<bool> seen{ol.in_view};
      for (size_t k = 0; k < samples.size(); ++k)
        if (ok[k]) {
          visible_lo = std::min(visible_lo, samples[k].z());
          visible_hi = std::max(visible_hi, samples[k].z());
        }
      if (!seen)
        parallel::parallelFor(tbb::blocked_range<size_t>(0, samples.size(), 64), [&](const tbb::blocked_range<size_t>& range) {
          for (size_t k = range.begin(); k != range.end() && !seen.load(std::memory_order_relaxed); ++k)
            if (ok[k] && vis.seenByAny(samples[k], config.line_of_sight)) seen = true;
        });
      ol.in_view = seen;
    }
    if (visible_lo <= visible_hi) {
      ol.true_bottom = std::clamp(visible_lo, o.bounds.min.z(), o.bounds.max.z());
      ol.true_top = std::clamp(visible_hi, o.bounds.min.z(), o.bounds.max.z());
    } else {
      ol.true_bottom = o.bounds.empty() ? kNaN : o.bounds.min.z();
      ol.true_top = o.bounds.empty() ? kNaN : o.bounds.max.z();
    }
    loc.in_view += ol.in_view;

    ol.segments = matched[i].size();
    ol.found = !matched[i].empty();
    ol.horizontal_error = ol.centroid_horizontal_error = ol.position_error = kNaN;
    ol.map_bottom = ol.map_top = kNaN;
    if (ol.found) {
      Vec3 sum = Vec3::Zero();
      double lo = std::numeric_limits<double>::infinity(), hi = -lo;
      for (const Segment* g : matched[i]) {
        sum += g->centroid * static_cast<double>(g->voxels);
        ol.voxels += g->voxels;
        lo = std::min(lo, g->box.min.z());
        hi = std::max(hi, g->box.max.z());
      }
      ol.centroid = sum / static_cast<double>(ol.voxels);
      ol.map_bottom = lo;
      ol.map_top = hi;
      ol.axis.centroid = ol.axis.axis = ol.centroid.head<2>();
      ++loc.found;
      if (!ol.structure) {
        ol.centroid_horizontal_error = std::hypot(ol.centroid.x() - o.reference.x(), ol.centroid.y() - o.reference.y());
        ol.horizontal_error = ol.centroid_horizontal_error;
        ol.position_error = (ol.centroid - o.reference).norm();
        if (o.vertical_axis) {
          // The axis from the columns of all its segments (one pylon cut in two by a gap is one circle).
          ol.axis = fitVerticalAxis(mergedColumns(matched[i]), s, config.segmentation.axis_fit);
          ol.horizontal_error = (ol.axis.axis - o.reference.head<2>()).norm();
          ++axis_found;
          loc.axes_fitted += ol.axis.fitted();
          error_sum += ol.horizontal_error;
          centroid_error_sum += ol.centroid_horizontal_error;
          loc.max_error = maxOf(loc.max_error, ol.horizontal_error);
          loc.max_centroid_error = maxOf(loc.max_centroid_error, ol.centroid_horizontal_error);
        } else {
          ++compact_found;
          position_sum += ol.position_error;
          loc.max_position_error = maxOf(loc.max_position_error, ol.position_error);
        }
      }
    } else {
      loc.missing.push_back(o.name);
      if (ol.in_view) loc.missing_in_view.push_back(o.name);
    }
    loc.objects.push_back(ol);
  }
  loc.mean_error = axis_found ? error_sum / static_cast<double>(axis_found) : kNaN;
  loc.mean_centroid_error = axis_found ? centroid_error_sum / static_cast<double>(axis_found) : kNaN;
  loc.mean_position_error = compact_found ? position_sum / static_cast<double>(compact_found) : kNaN;
  return result;
}

}  // namespace sonarmap::eval
