#include "agents/planning_model.hpp"

#include <gtest/gtest.h>

#include "agents/environment.hpp"

namespace quadplan {
namespace {

PlanningContext context_with_sphere(const Eigen::Vector3d& c, const Eigen::Vector3d& v, double r) {
  PlanningContext ctx;
  ctx.model = DiscreteModel::exact({0.3, 0.3, 0.3}, 1.0, 0.2);
  ctx.period = 0.2;
  ctx.goal = {5, 0, 0};
  ctx.inner_bounds.min = {-10, -10, -10};
  ctx.inner_bounds.max = {10, 10, 10};
  ctx.vehicle_radius = 0.3;
  ctx.cx = {static_cast<float>(c.x())};
  ctx.cy = {static_cast<float>(c.y())};
  ctx.cz = {static_cast<float>(c.z())};
  ctx.vx = {static_cast<float>(v.x())};
  ctx.vy = {static_cast<float>(v.y())};
  ctx.vz = {static_cast<float>(v.z())};
  ctx.reach = {static_cast<float>(r + ctx.vehicle_radius)};
  return ctx;
}

TEST(PlanningModel, RewardIsInverseDistanceInFreeSpace) {
  const PlanningContext ctx = context_with_sphere({0, 9, 0}, Eigen::Vector3d::Zero(), 0.5);
  PlanningModel m(&ctx, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  const double r = m.step(kPlusX);
  EXPECT_NEAR(r, 1.0 / (1.0 + (m.position() - ctx.goal).norm()), 1e-12);
  EXPECT_NEAR(m.time(), 0.2, 1e-12);
  EXPECT_FALSE(m.terminal());
}

TEST(PlanningModel, PredictsMovingSphereAtConstantVelocity) {
  // A sphere 3 m away closing at 5 m/s reaches the hovering vehicle within 0.6 s.
  const PlanningContext ctx = context_with_sphere({3, 0, 0}, {-5, 0, 0}, 0.5);
  PlanningModel m(&ctx, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_NEAR(m.clearance(), 3 - 0.8, 1e-6);
  m.step(kHover);
  EXPECT_NEAR(m.clearance(), 2 - 0.8, 1e-6);
  EXPECT_EQ(m.step(kHover), 0.0);  // within the safety distance
  m.step(kHover);
  EXPECT_EQ(m.status(), PlanningModel::Status::kCrashed);
  EXPECT_EQ(m.step(kPlusX), 0.0);  // crashed is absorbing
}

// Inside the safety distance the seed's reward is 0 whatever the clearance; a planner that asks
// for the ramp gets the seed's reward scaled by clearance / safety_distance there instead, and
// the same reward outside.
TEST(PlanningModel, TheRampInsideTheSafetyDistanceScalesByClearance) {
  PlanningContext ctx = context_with_sphere({1.3, 0, 0}, Eigen::Vector3d::Zero(), 0.5);
  PlanningModel seed(&ctx, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_EQ(seed.step(kHover), 0.0);  // clearance 0.5 m, safety 1 m
  ctx.ramp_inside_safety = true;
  PlanningModel ramped(&ctx, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_NEAR(ramped.step(kHover), 0.5 / 1.0 / (1.0 + 5.0), 1e-6);
  ctx.cx = {9.0f};  // far off: the seed's reward, ramp or not
  PlanningModel free(&ctx, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  EXPECT_NEAR(free.step(kHover), 1.0 / (1.0 + 5.0), 1e-12);
  // The walls keep the same margin: 0.25 m from the box's top face.
  PlanningModel high(&ctx, {0, 0, 9.75}, Eigen::Vector3d::Zero());
  const double to_goal = (Eigen::Vector3d(0, 0, 9.75) - ctx.goal).norm();
  EXPECT_NEAR(high.step(kHover), 0.25 / (1.0 + to_goal), 1e-9);
}

TEST(PlanningModel, LeavingTheBoundsCrashes) {
  PlanningContext ctx = context_with_sphere({0, 9, 0}, Eigen::Vector3d::Zero(), 0.5);
  ctx.inner_bounds.max.x() = 0.05;
  PlanningModel m(&ctx, Eigen::Vector3d::Zero(), Eigen::Vector3d(1, 0, 0));
  EXPECT_EQ(m.step(kPlusX), 0.0);
  EXPECT_TRUE(m.terminal());
}

TEST(PlanningModel, ReachingTheGoalIsAbsorbingAtMaximumReward) {
  PlanningContext ctx = context_with_sphere({0, 9, 0}, Eigen::Vector3d::Zero(), 0.5);
  ctx.goal = {0.1, 0, 0};
  PlanningModel m(&ctx, Eigen::Vector3d::Zero(), Eigen::Vector3d::Zero());
  m.step(kHover);
  EXPECT_EQ(m.status(), PlanningModel::Status::kReached);
  EXPECT_EQ(m.step(kMinusY), 1.0);
}

TEST(PlanningModel, MapClearanceAgreesWithSpheres) {
  Scenario s;
  s.vehicle.start = {0, 0, 5};
  s.vehicle.goal = Eigen::Vector3d(8, 0, 5);
  s.world.obstacles.placed.push_back({Eigen::Vector3d(2.5, 0, 5), 1.0, StaticMotion{}});
  Environment env(s);
  env.set_clearance_source(ClearanceSource::kMap);
  const Observation& o = env.reset(1);
  const PlanningModel m = o.model();
  const double exact = 2.5 - 1.0 - 0.3;
  EXPECT_NEAR(m.clearance(), exact, s.world.map_resolution);  // within one voxel
}

}  // namespace
}  // namespace quadplan
