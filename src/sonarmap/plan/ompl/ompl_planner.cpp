#include "sonarmap/plan/ompl/ompl_planner.h"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <limits>
#include <memory>
#include <stdexcept>

// OMPL's headers come in as system headers (src/CMakeLists.txt): their warnings are not ours.
#include <ompl/base/objectives/PathLengthOptimizationObjective.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/geometric/planners/informedtrees/BITstar.h>
#include <ompl/geometric/planners/rrt/InformedRRTstar.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/geometric/planners/rrt/RRTstar.h>
#include <ompl/util/Console.h>
#include <ompl/util/RandomNumbers.h>

namespace sonarmap::plan {
namespace {

namespace ob = ompl::base;
namespace og = ompl::geometric;

Vec3 toVec(const ob::State* s) {
  const auto* r = s->as<ob::RealVectorStateSpace::StateType>();
  return {r->values[0], r->values[1], r->values[2]};
}

// Motions checked exactly as the grid planner's shortcuts are: every half voxel along the segment.
class SegmentValidator : public ob::MotionValidator {
 public:
  SegmentValidator(const ob::SpaceInformationPtr& si, const esdf::EsdfMap& esdf, double required)
      : ob::MotionValidator(si), esdf_(esdf), required_(required) {}
  bool checkMotion(const ob::State* a, const ob::State* b) const override {
    const bool ok = isValidSegment(esdf_, toVec(a), toVec(b), required_);
    ok ? ++valid_ : ++invalid_;
    return ok;
  }
  bool checkMotion(const ob::State* a, const ob::State* b, std::pair<ob::State*, double>& last_valid) const override {
    // The last valid state along the motion, for planners that extend towards a sample.
    const Vec3 pa = toVec(a), d = toVec(b) - pa;
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / (0.5 * esdf_.voxelSize()))));
    for (int k = 1; k <= n; ++k) {
      if (!isValidPoint(esdf_, pa + d * (static_cast<double>(k) / n), required_)) {
        last_valid.second = static_cast<double>(k - 1) / n;
        if (last_valid.first) si_->getStateSpace()->interpolate(a, b, last_valid.second, last_valid.first);
        ++invalid_;
        return false;
      }
    }
    ++valid_;
    return true;
  }

 private:
  const esdf::EsdfMap& esdf_;
  double required_;
};

ob::PlannerPtr makePlanner(OmplAlgorithm a, const ob::SpaceInformationPtr& si) {
  switch (a) {
    case OmplAlgorithm::kRrtConnect: return std::make_shared<og::RRTConnect>(si);
    case OmplAlgorithm::kRrtStar: return std::make_shared<og::RRTstar>(si);
    case OmplAlgorithm::kInformedRrtStar: return std::make_shared<og::InformedRRTstar>(si);
    case OmplAlgorithm::kBitStar: return std::make_shared<og::BITstar>(si);
  }
  throw std::invalid_argument("plan.ompl.algorithm: unknown");
}

}  // namespace

std::string toString(OmplAlgorithm a) {
  switch (a) {
    case OmplAlgorithm::kRrtConnect: return "rrt_connect";
    case OmplAlgorithm::kRrtStar: return "rrt_star";
    case OmplAlgorithm::kInformedRrtStar: return "informed_rrt_star";
    case OmplAlgorithm::kBitStar: return "bit_star";
  }
  return "?";
}

OmplAlgorithm omplAlgorithmFromString(const std::string& name) {
  for (OmplAlgorithm a : {OmplAlgorithm::kRrtConnect, OmplAlgorithm::kRrtStar, OmplAlgorithm::kInformedRrtStar, OmplAlgorithm::kBitStar})
    if (toString(a) == name) return a;
  throw std::invalid_argument("plan.ompl.algorithm: '" + name + "' is not one of rrt_connect, rrt_star, informed_rrt_star, bit_star");
}

void setOmplSeed(std::uint32_t seed) { ompl::RNG::setSeed(seed); }

void OmplPlannerConfig::validate() const {
  if (!(time_limit_s > 0.0) || !std::isfinite(time_limit_s)) throw std::invalid_argument("plan.ompl.time_limit_s: must be positive and finite");
}

PlanResult planPathOmpl(const esdf::EsdfMap& esdf, const Vec3& start, const Vec3& goal, const PlannerConfig& config,
                        const OmplPlannerConfig& ompl) {
  config.validate();
  ompl.validate();
  for (const auto& [p, what] : {std::pair{start, "start"}, std::pair{goal, "goal"}})
    if (std::string why = checkEndpoint(esdf, p, config, what); !why.empty()) throw std::invalid_argument(why);
  const auto t0 = std::chrono::steady_clock::now();
  const double required = config.radius + config.margin;

  // Bounds: the allocated blocks (outside them nothing is valid anyway).
  const auto& layer = esdf.layer();
  Vec3 lo = Vec3::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
  const double block_m = layer.voxelSize() * layer.blockSize();
  for (const auto& [index, block] : layer.blocks()) {
    const Vec3 corner = index.cast<double>() * block_m;
    lo = lo.cwiseMin(corner);
    hi = hi.cwiseMax(corner + Vec3::Constant(block_m));
  }
  auto space = std::make_shared<ob::RealVectorStateSpace>(3);
  ob::RealVectorBounds bounds(3);
  for (int i = 0; i < 3; ++i) {
    bounds.setLow(static_cast<unsigned>(i), lo[i]);
    bounds.setHigh(static_cast<unsigned>(i), hi[i]);
  }
  space->setBounds(bounds);

  ompl::msg::setLogLevel(ompl::msg::LOG_ERROR);  // not BIT*'s notice that its k-nearest variant is renamed
  og::SimpleSetup setup(space);
  const ob::SpaceInformationPtr si = setup.getSpaceInformation();
  setup.setStateValidityChecker([&esdf, required](const ob::State* s) { return isValidPoint(esdf, toVec(s), required); });
  si->setMotionValidator(std::make_shared<SegmentValidator>(si, esdf, required));
  si->setStateValidityCheckingResolution(0.5 * esdf.voxelSize() / space->getMaximumExtent());
  ob::ScopedState<> s(space), g(space);
  for (unsigned i = 0; i < 3; ++i) {
    s[i] = start[static_cast<int>(i)];
    g[i] = goal[static_cast<int>(i)];
  }
  setup.setStartAndGoalStates(s, g, 1e-9);
  setup.getProblemDefinition()->setOptimizationObjective(std::make_shared<ob::PathLengthOptimizationObjective>(si));
  setup.setPlanner(makePlanner(ompl.algorithm, si));

  PlanResult r;
  r.straight_line_length = (goal - start).norm();
  const ob::PlannerStatus status = setup.solve(ompl.time_limit_s);
  if (status == ob::PlannerStatus::EXACT_SOLUTION) {
    if (ompl.simplify) setup.simplifySolution();
    const og::PathGeometric& path = setup.getSolutionPath();
    for (std::size_t i = 0; i < path.getStateCount(); ++i) r.path.push_back(toVec(path.getState(i)));
    r.path.front() = start;
    r.path.back() = goal;
    r.raw_waypoints = r.path.size();
    r.status = PlanStatus::kSuccess;
    r.message = "path found by OMPL " + toString(ompl.algorithm);
    r.length = pathLength(r.path);
    r.clearance = pathClearance(esdf, r.path, 0.5 * esdf.voxelSize());
  } else {
    r.status = PlanStatus::kNoPath;
    r.message = "OMPL " + toString(ompl.algorithm) + ": " + status.asString() + " within " + std::to_string(ompl.time_limit_s) + " s";
  }
  r.planning_time_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  return r;
}

}  // namespace sonarmap::plan
