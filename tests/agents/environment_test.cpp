#include "agents/environment.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace quadplan {
namespace {

Scenario open_space() {
  Scenario s;
  s.world.obstacles.count = 0;
  s.vehicle.start = {0, 0, 5};
  s.vehicle.goal = Eigen::Vector3d(8, 0, 5);
  s.vehicle.friction = {0.3, 0.5, 0.2};
  return s;
}

TEST(Environment, BulletPlantMatchesPlanningModelOverOneSecond) {
  Environment env(open_space());
  const Observation& first = env.reset(1);
  PlanningModel model = first.model();
  const int actions[] = {kPlusX, kPlusX, kPlusY, kMinusZ, kHover};  // 5 x 0.2 s
  for (int a : actions) {
    env.step(a);
    model.step(a);
  }
  const Observation& obs = env.observation();
  EXPECT_NEAR(obs.time, 1.0, 1e-9);
  EXPECT_LT((obs.vehicle.position - model.position()).norm(), 0.01)
      << obs.vehicle.position.transpose() << " vs " << model.position().transpose();
  EXPECT_LT((obs.vehicle.velocity - model.velocity()).norm(), 0.01);
  EXPECT_GT(obs.vehicle.position.x(), 0.1);  // it moved
}

TEST(Environment, RewardIsInverseDistanceWhenSafe) {
  Environment env(open_space());
  env.reset(1);
  const StepResult r = env.step(kPlusX);
  const double d = (env.observation().vehicle.position - Eigen::Vector3d(8, 0, 5)).norm();
  EXPECT_NEAR(r.reward, 1.0 / (1.0 + d), 1e-12);
  EXPECT_EQ(r.outcome, Outcome::kRunning);
  EXPECT_FALSE(r.terminated || r.truncated);
}

TEST(Environment, RewardIsZeroInsideTheSafetyDistance) {
  Scenario s = open_space();
  s.world.obstacles.placed.push_back({Eigen::Vector3d(0, 1.8, 5), 1.0, StaticMotion{}});
  Environment env(s);
  env.reset(1);
  const StepResult r = env.step(kHover);  // clearance 0.5 m < 1 m safety
  EXPECT_NEAR(r.clearance, 0.5, 1e-9);
  EXPECT_EQ(r.reward, 0.0);
}

TEST(Environment, ReachingTheGoalEndsInSuccess) {
  Scenario s = open_space();
  s.vehicle.goal = Eigen::Vector3d(1.0, 0, 5);
  Environment env(s);
  env.reset(1);
  StepResult r;
  for (int i = 0; i < 20 && !r.terminated; ++i) r = env.step(kPlusX);
  EXPECT_TRUE(r.terminated);
  EXPECT_EQ(r.outcome, Outcome::kReached);
}

TEST(Environment, CollisionEndsTheEpisode) {
  Scenario s = open_space();
  s.world.obstacles.placed.push_back({Eigen::Vector3d(3, 0, 5), 1.0, StaticMotion{}});
  Environment env(s);
  env.reset(1);
  StepResult r;
  for (int i = 0; i < 50 && !r.terminated; ++i) r = env.step(kPlusX);
  EXPECT_EQ(r.outcome, Outcome::kCollision);
  EXPECT_EQ(r.reward, 0.0);
}

TEST(Environment, LeavingTheBoundsIsItsOwnOutcome) {
  Environment env(open_space());
  env.reset(1);
  StepResult r;
  for (int i = 0; i < 100 && !r.terminated; ++i) r = env.step(kMinusZ);
  EXPECT_EQ(r.outcome, Outcome::kOutOfBounds);
}

TEST(Environment, TimeLimitTruncates) {
  Scenario s = open_space();
  s.task.max_steps = 3;
  Environment env(s);
  env.reset(1);
  env.step(kHover);
  env.step(kHover);
  const StepResult r = env.step(kHover);
  EXPECT_TRUE(r.truncated);
  EXPECT_FALSE(r.terminated);
  EXPECT_EQ(r.outcome, Outcome::kTimeLimit);
}

TEST(Environment, ObservationCarriesStateObstaclesAndFeatures) {
  Scenario s = open_space();
  s.world.obstacles.count = 5;
  s.sensor.rays = 10;
  Environment env(s);
  const Observation& o = env.reset(3);
  EXPECT_EQ(o.obstacles.size(), 5u);
  ASSERT_EQ(static_cast<int>(o.features.size()), 6 + 10);
  EXPECT_EQ(env.feature_size(), 16);
  EXPECT_NEAR(o.features[3], 8.0 / (s.world.bounds.max - s.world.bounds.min).norm(), 1e-6);
  for (int i = 6; i < 16; ++i) {
    EXPECT_GE(o.features[i], 0.0f);
    EXPECT_LE(o.features[i], 1.0f);
  }
  ASSERT_NE(o.planning, nullptr);
  EXPECT_EQ(o.planning->reach.size(), 5u);
}

TEST(Environment, SameSeedSameEpisode) {
  Scenario s = open_space();
  s.world.obstacles.count = 10;
  s.world.obstacles.motion = MotionKind::kRandomWalk;
  s.world.obstacles.speed = {0.5, 1.0};
  Environment a(s), b(s);
  a.reset(7);
  b.reset(7);
  for (int i = 0; i < 20; ++i) {
    a.step(i % kActionCount);
    b.step(i % kActionCount);
  }
  EXPECT_EQ(a.observation().vehicle.position, b.observation().vehicle.position);
  for (std::size_t i = 0; i < 10; ++i) {
    EXPECT_EQ(a.observation().obstacles[i].center, b.observation().obstacles[i].center);
  }
}

TEST(Environment, PhysicsObserverSeesEveryPhysicsStepUntilTheEpisodeEnds) {
  Scenario s = open_space();
  s.vehicle.start = {0, 0, 0.305};  // 5 mm above the floor (radius 0.3)
  Environment env(s);
  std::vector<Eigen::Vector3d> seen;
  std::vector<double> times;
  env.set_physics_observer([&](const World& world) {
    seen.push_back(world.vehicle().position);
    times.push_back(world.time());
  });
  env.reset(1);
  ASSERT_EQ(env.physics_steps_per_decision(), 20);
  env.step(kPlusX);
  ASSERT_EQ(seen.size(), 20u);
  EXPECT_EQ(seen.back(), env.observation().vehicle.position);
  EXPECT_NEAR(times.front(), 0.01, 1e-12);
  EXPECT_NEAR(times.back(), 0.2, 1e-12);
  // Down through the floor: the episode ends mid-decision, and so do the calls.
  const StepResult r = env.step(kMinusZ);
  EXPECT_EQ(r.outcome, Outcome::kOutOfBounds);
  EXPECT_GT(seen.size(), 21u);
  EXPECT_LT(seen.size(), 40u);
  EXPECT_EQ(seen.back(), env.observation().vehicle.position);
  // Unset: no more calls.
  const std::size_t before = seen.size();
  env.set_physics_observer({});
  env.reset(1);
  env.step(kPlusX);
  EXPECT_EQ(seen.size(), before);
}

}  // namespace
}  // namespace quadplan
