// OMPL's planners (sonarmap::plan_ompl) on the grid planner's closed-form scene: the wall with a
// window. Their paths must keep the true clearance ≥ R and R + margin in the ESDF, like A*'s; a
// closed wall is "no path", and bad endpoints get the grid planner's messages.
#include <gtest/gtest.h>

#include "plan_wall_scene.h"
#include "sonarmap/plan/ompl/ompl_planner.h"

namespace sonarmap {
namespace {

using test::trueMinClearance;
using test::WallField;
using test::windowVehicle;
using test::WallScene;

class OmplPlanner : public ::testing::TestWithParam<plan::OmplAlgorithm> {};

TEST_P(OmplPlanner, GoesThroughTheWindowAndKeepsTheRadius) {
  const WallScene scene;
  const WallField wall(scene);
  const esdf::EsdfMap& field = wall.field;
  const plan::PlannerConfig pc = windowVehicle();
  plan::OmplPlannerConfig oc;
  oc.algorithm = GetParam();
  oc.time_limit_s = 2.0;
  const Vec3 start(1.0, 1.0, 1.0), goal(5.0, 1.2, 1.1);
  const plan::PlanResult r = plan::planPathOmpl(field, start, goal, pc, oc);
  ASSERT_TRUE(r.success()) << r.message;
  EXPECT_EQ(r.path.front(), start);
  EXPECT_EQ(r.path.back(), goal);
  EXPECT_NEAR(r.length, plan::pathLength(r.path), 1e-9);
  EXPECT_GT(r.length, r.straight_line_length);  // the straight line hits the wall
  for (size_t i = 1; i < r.path.size(); ++i)
    EXPECT_TRUE(plan::isValidSegment(field, r.path[i - 1], r.path[i], pc.radius + pc.margin)) << "segment " << i;
  const double true_min = trueMinClearance(scene, r.path);
  EXPECT_GE(true_min, pc.radius) << "true clearance";
  EXPECT_GE(r.clearance.min, pc.radius + pc.margin);
}

INSTANTIATE_TEST_SUITE_P(Algorithms, OmplPlanner,
                         ::testing::Values(plan::OmplAlgorithm::kRrtConnect, plan::OmplAlgorithm::kRrtStar,
                                           plan::OmplAlgorithm::kInformedRrtStar, plan::OmplAlgorithm::kBitStar),
                         [](const auto& param_info) { return plan::toString(param_info.param); });

TEST(OmplPlannerProblem, ClosedWallIsNoPathAndBadEndpointsAreErrors) {
  WallScene scene;
  scene.window = false;
  const WallField wall(scene);
  const esdf::EsdfMap& field = wall.field;
  plan::OmplPlannerConfig oc;
  oc.algorithm = plan::OmplAlgorithm::kRrtConnect;
  oc.time_limit_s = 0.3;
  const plan::PlanResult r = plan::planPathOmpl(field, Vec3(1, 2, 2), Vec3(5, 2, 2), {}, oc);
  EXPECT_FALSE(r.success());
  EXPECT_TRUE(r.path.empty());
  EXPECT_NE(r.message.find("rrt_connect"), std::string::npos) << r.message;
  // Inside the wall: the same message as the grid planner's.
  const Vec3 in_wall(3.0, 2.0, 2.0);
  try {
    plan::planPathOmpl(field, in_wall, Vec3(5, 2, 2), {}, oc);
    ADD_FAILURE() << "no error for a start inside the wall";
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()), plan::checkEndpoint(field, in_wall, {}, "start"));
  }
  oc.time_limit_s = 0;
  EXPECT_THROW(plan::planPathOmpl(field, Vec3(1, 2, 2), Vec3(1.5, 2, 2), {}, oc), std::invalid_argument);
  EXPECT_THROW(plan::omplAlgorithmFromString("prm"), std::invalid_argument);
  EXPECT_EQ(plan::omplAlgorithmFromString("bit_star"), plan::OmplAlgorithm::kBitStar);
}

}  // namespace
}  // namespace sonarmap
