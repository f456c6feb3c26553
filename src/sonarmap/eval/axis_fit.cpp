#include "sonarmap/eval/axis_fit.h"

#include <algorithm>
#include <cmath>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <string>

#include <Eigen/Dense>

namespace sonarmap::eval {

namespace {

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();
// Smallest eigenvalue over the largest of a normal matrix below which the system is taken as
// singular (coordinates are normalised to unit RMS radius, so this is scale-free).
constexpr double kMinConditioning = 1e-10;
constexpr int kMaxIterations = 100;
constexpr int kReweightingIterations = 20;  // of them, the first that update the inliers

bool wellConditioned(const Eigen::Matrix3d& m) {
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(m, Eigen::EigenvaluesOnly);
  const Eigen::Vector3d ev = eig.eigenvalues();  // ascending
  return std::isfinite(ev(0)) && ev(2) > 0.0 && ev(0) > kMinConditioning * ev(2);
}

// Weighted median of |r| over the entries with weight > 0.
double weightedMedianAbs(const std::vector<double>& r, const std::vector<double>& w) {
  std::vector<std::pair<double, double>> v;
  double total = 0.0;
  for (size_t i = 0; i < r.size(); ++i)
    if (w[i] > 0.0) {
      v.emplace_back(std::abs(r[i]), w[i]);
      total += w[i];
    }
  if (v.empty()) return kNaN;
  std::sort(v.begin(), v.end());
  double acc = 0.0;
  for (const auto& [a, wi] : v) {
    acc += wi;
    if (acc >= 0.5 * total) return a;
  }
  return v.back().first;
}

}  // namespace

void AxisFitConfig::validate() const {
  auto bad = [](const std::string& field, const std::string& why) { throw std::invalid_argument("axis_fit." + field + ": " + why); };
  if (min_columns < 3) bad("min_columns", "must be at least 3 (a circle has 3 unknowns)");
  if (!(min_arc_deg >= 0.0 && min_arc_deg <= 360.0)) bad("min_arc_deg", "must be in [0, 360]");
  if (!(min_depth_voxels >= 0.0) || !std::isfinite(min_depth_voxels)) bad("min_depth_voxels", "must be non-negative and finite");
  if (!(max_spread > 0.0) || !std::isfinite(max_spread)) bad("max_spread", "must be positive and finite");
  if (!(min_inlier_fraction >= 0.0 && min_inlier_fraction <= 1.0)) bad("min_inlier_fraction", "must be in [0, 1]");
  if (!(outlier_sigmas > 0.0) || !std::isfinite(outlier_sigmas)) bad("outlier_sigmas", "must be positive and finite");
}

const char* toString(AxisFitOutcome outcome) {
  switch (outcome) {
    case AxisFitOutcome::kFitted: return "fitted";
    case AxisFitOutcome::kTooFewColumns: return "too_few_columns";
    case AxisFitOutcome::kIllConditioned: return "ill_conditioned";
    case AxisFitOutcome::kArcTooShort: return "arc_too_short";
    case AxisFitOutcome::kArcTooShallow: return "arc_too_shallow";
    case AxisFitOutcome::kTooScattered: return "too_scattered";
  }
  return "unknown";
}

AxisFit fitVerticalAxis(const std::vector<AxisColumn>& columns, double voxel_size, const AxisFitConfig& config) {
  config.validate();
  if (!(voxel_size > 0.0) || !std::isfinite(voxel_size)) throw std::invalid_argument("fitVerticalAxis: voxel_size must be positive");
  AxisFit fit;
  fit.columns = columns.size();
  fit.radius = fit.arc_deg = fit.spread = kNaN;
  double total = 0.0;
  for (const AxisColumn& c : columns) {
    if (!(c.weight > 0.0) || !std::isfinite(c.weight) || !c.xy.allFinite())
      throw std::invalid_argument("fitVerticalAxis: column weights must be positive and positions finite");
    fit.centroid += c.weight * c.xy;
    total += c.weight;
  }
  if (columns.empty()) return fit;
  fit.centroid /= total;
  fit.axis = fit.centroid;
  if (columns.size() < config.min_columns) return fit;
  fit.outcome = AxisFitOutcome::kIllConditioned;

  // Normalised coordinates: centred on the centroid, unit weighted RMS radius.
  const size_t n = columns.size();
  std::vector<Eigen::Vector2d> u(n);
  double ms = 0.0;
  for (size_t i = 0; i < n; ++i) {
    u[i] = columns[i].xy - fit.centroid;
    ms += columns[i].weight * u[i].squaredNorm();
  }
  const double scale = std::sqrt(ms / total);
  if (!(scale > 0.0)) return fit;
  for (auto& p : u) p /= scale;

  // 1. Kåsa: x² + y² + D x + E y + F = 0 in the least-squares sense.
  Eigen::Matrix3d m = Eigen::Matrix3d::Zero();
  Eigen::Vector3d b = Eigen::Vector3d::Zero();
  for (size_t i = 0; i < n; ++i) {
    const Eigen::Vector3d a(u[i].x(), u[i].y(), 1.0);
    m += columns[i].weight * a * a.transpose();
    b -= columns[i].weight * u[i].squaredNorm() * a;
  }
  if (!wellConditioned(m)) return fit;
  const Eigen::Vector3d def = m.ldlt().solve(b);
  Eigen::Vector2d c(-0.5 * def(0), -0.5 * def(1));
  const double r2 = c.squaredNorm() - def(2);
  if (!(r2 > 0.0) || !std::isfinite(r2)) return fit;
  double r = std::sqrt(r2);

  // 2. Geometric refinement with outlier rejection.
  const double sigma_floor = voxel_size / std::sqrt(12.0) / scale;  // quantisation of a column centre
  std::vector<double> res(n), w(n), all_w(n);
  for (size_t i = 0; i < n; ++i) all_w[i] = w[i] = columns[i].weight;
  double sigma = kNaN;
  bool converged = false;
  for (int it = 0; it < kMaxIterations && !converged; ++it) {
    for (size_t i = 0; i < n; ++i) res[i] = (u[i] - c).norm() - r;
    // Robust sigma over all columns (inliers or not), so that a rejected column can come back; the
    // inliers are then frozen, so that Gauss–Newton converges even where a column sits on the bound.
    if (it < kReweightingIterations) {
      sigma = std::max(1.4826 * weightedMedianAbs(res, all_w), sigma_floor);
      for (size_t i = 0; i < n; ++i) w[i] = std::abs(res[i]) <= config.outlier_sigmas * sigma ? columns[i].weight : 0.0;
    }
    Eigen::Matrix3d jtj = Eigen::Matrix3d::Zero();
    Eigen::Vector3d jtr = Eigen::Vector3d::Zero();
    for (size_t i = 0; i < n; ++i) {
      if (w[i] == 0.0) continue;
      const Eigen::Vector2d d = u[i] - c;
      const double dn = d.norm();
      if (!(dn > 0.0)) continue;  // a column on the centre: no direction, no information on c
      const Eigen::Vector3d j(-d.x() / dn, -d.y() / dn, -1.0);
      jtj += w[i] * j * j.transpose();
      jtr += w[i] * j * res[i];
    }
    if (!wellConditioned(jtj)) return fit;
    const Eigen::Vector3d step = -jtj.ldlt().solve(jtr);
    c += step.head<2>();
    r += step(2);
    if (!(r > 0.0) || !c.allFinite()) return fit;
    converged = step.norm() < 1e-10;
  }
  if (!converged) return fit;
  // The final residuals and inliers of the converged circle.
  for (size_t i = 0; i < n; ++i) res[i] = (u[i] - c).norm() - r;

  fit.axis = fit.centroid + scale * c;
  fit.radius = scale * r;
  fit.spread = scale * sigma;
  std::vector<double> angles;
  double inlier_weight = 0.0;
  for (size_t i = 0; i < n; ++i)
    if (w[i] > 0.0) {
      angles.push_back(std::atan2(u[i].y() - c.y(), u[i].x() - c.x()));
      inlier_weight += w[i];
    }
  fit.inliers = angles.size();
  std::sort(angles.begin(), angles.end());
  double largest_gap = angles.empty() ? 2.0 * std::numbers::pi : 2.0 * std::numbers::pi - (angles.back() - angles.front());
  for (size_t i = 1; i < angles.size(); ++i) largest_gap = std::max(largest_gap, angles[i] - angles[i - 1]);
  const double span = 2.0 * std::numbers::pi - largest_gap;
  fit.arc_deg = span * 180.0 / std::numbers::pi;
  const double depth = fit.radius * (1.0 - std::cos(0.5 * span));

  fit.outcome = AxisFitOutcome::kFitted;
  if (fit.spread > config.max_spread * fit.radius || inlier_weight < config.min_inlier_fraction * total)
    fit.outcome = AxisFitOutcome::kTooScattered;
  else if (fit.arc_deg < config.min_arc_deg)
    fit.outcome = AxisFitOutcome::kArcTooShort;
  else if (depth < config.min_depth_voxels * voxel_size || depth < config.outlier_sigmas * fit.spread)
    fit.outcome = AxisFitOutcome::kArcTooShallow;
  if (!fit.fitted()) fit.axis = fit.centroid;
  return fit;
}

}  // namespace sonarmap::eval
