#include "world/collision_scene.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace quadplan {
namespace {

Obstacle sphere(const Eigen::Vector3d& c, double r, MotionKind motion = MotionKind::kStatic) {
  Obstacle o;
  o.center = c;
  o.radius = r;
  o.motion = default_motion(motion);
  return o;
}

TEST(CollisionScene, ClearanceMatchesAnalyticSphereDistance) {
  const std::vector<Obstacle> obstacles = {sphere({3, 0, 0}, 1.0), sphere({0, 5, 1}, 0.5),
                                           sphere({-2, -2, -2}, 0.8)};
  CollisionScene scene;
  scene.reset(0.3, Eigen::Vector3d::Zero(), obstacles);
  Rng rng(1);
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d p(rng.uniform(-4, 4), rng.uniform(-4, 6), rng.uniform(-3, 3));
    scene.update(p, obstacles);
    double analytic = 1e9;
    for (const Obstacle& o : obstacles)
      analytic = std::min(analytic, (p - o.center).norm() - o.radius - 0.3);
    if (analytic > 1e-6) {
      EXPECT_FALSE(scene.vehicle_collides()) << p.transpose();
      EXPECT_NEAR(scene.clearance(), analytic, 1e-6) << p.transpose();
    } else if (analytic < -1e-6) {
      EXPECT_TRUE(scene.vehicle_collides()) << p.transpose();
      EXPECT_LE(scene.clearance(), 0.0);
    }
  }
}

TEST(CollisionScene, FollowsMovingObstacles) {
  std::vector<Obstacle> obstacles = {sphere({5, 0, 0}, 1.0, MotionKind::kLinear)};
  CollisionScene scene;
  scene.reset(0.5, Eigen::Vector3d::Zero(), obstacles);
  EXPECT_NEAR(scene.clearance(), 3.5, 1e-9);
  obstacles[0].center = {1.2, 0, 0};
  scene.update(Eigen::Vector3d::Zero(), obstacles);
  EXPECT_TRUE(scene.vehicle_collides());
  obstacles[0].center = {0, 0, 2.0};
  scene.update(Eigen::Vector3d::Zero(), obstacles);
  EXPECT_FALSE(scene.vehicle_collides());
  EXPECT_NEAR(scene.clearance(), 0.5, 1e-9);
}

// Movers stay in the broad phase as enlarged boxes refitted only past the margin; the answers
// are still exact at every step, against the analytic sphere distances.
TEST(CollisionScene, RefitsOnlyPastTheMarginAndStaysExact) {
  std::vector<Obstacle> obstacles = {sphere({2, 0, 0}, 0.8, MotionKind::kLinear),
                                     sphere({-2, 1, 0}, 0.6, MotionKind::kLinear),
                                     sphere({0, -3, 0}, 1.0)};
  CollisionSceneConfig config;
  config.margin = 0.1;
  CollisionScene scene(config);
  scene.reset(0.3, Eigen::Vector3d::Zero(), obstacles);
  int steps = 0;
  for (; steps < 400; ++steps) {  // 0.01 m per step each: through the vehicle and beyond
    obstacles[0].center.x() -= 0.01;
    obstacles[1].center.x() += 0.01;
    const Eigen::Vector3d p(0, 0.002 * steps, 0);
    scene.update(p, obstacles);
    double analytic = 1e9;
    for (const Obstacle& o : obstacles) {
      analytic = std::min(analytic, (p - o.center).norm() - o.radius - 0.3);
    }
    ASSERT_EQ(scene.vehicle_collides(), analytic < 0) << "step " << steps;
    if (analytic > 0) {
      ASSERT_NEAR(scene.clearance(), analytic, 1e-9) << "step " << steps;
    }
  }
  // Two movers, a refit per 0.1 m: 40 each, not one per step (400 each).
  EXPECT_GE(scene.refits(), 2 * 39);
  EXPECT_LE(scene.refits(), 2 * 40);
}

TEST(CollisionScene, NoObstaclesMeansInfiniteClearance) {
  CollisionScene scene;
  scene.reset(0.3, Eigen::Vector3d::Zero(), {});
  EXPECT_FALSE(scene.vehicle_collides());
  EXPECT_TRUE(std::isinf(scene.clearance()));
}

}  // namespace
}  // namespace quadplan
