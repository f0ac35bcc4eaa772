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

TEST(CollisionScene, NoObstaclesMeansInfiniteClearance) {
  CollisionScene scene;
  scene.reset(0.3, Eigen::Vector3d::Zero(), {});
  EXPECT_FALSE(scene.vehicle_collides());
  EXPECT_TRUE(std::isinf(scene.clearance()));
}

}  // namespace
}  // namespace quadplan
