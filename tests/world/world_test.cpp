#include "world/world.hpp"

#include <gtest/gtest.h>

namespace quadplan {
namespace {

EpisodeLayout layout_with(std::vector<Obstacle> obstacles, Eigen::Vector3d start = {0, 0, 2}) {
  EpisodeLayout layout;
  layout.start = start;
  layout.goal = {8, 8, 8};
  layout.obstacles = std::move(obstacles);
  return layout;
}

Obstacle sphere(const Eigen::Vector3d& c, double r) {
  Obstacle o;
  o.center = c;
  o.radius = r;
  return o;
}

TEST(World, VehicleFollowsFrictionModel) {
  WorldConfig w;
  VehicleConfig v;
  v.friction = {0.5, 0.2, 0.0};
  World world(w, v, SensorConfig{});
  EpisodeLayout layout = layout_with({});
  layout.friction = v.friction;
  world.reset(layout);
  for (int i = 0; i < 100; ++i) world.step(Eigen::Vector3d(1.0, -1.0, 0.5));
  EXPECT_NEAR(world.time(), 1.0, 1e-12);
  // v(t) = (a / theta)(1 - e^{-theta t}); frictionless axis: v = a t.
  const VehicleState s = world.vehicle();
  EXPECT_NEAR(s.velocity.x(), (1.0 / 0.5) * (1 - std::exp(-0.5)), 1e-2);
  EXPECT_NEAR(s.velocity.y(), -(1.0 / 0.2) * (1 - std::exp(-0.2)), 1e-2);
  EXPECT_NEAR(s.velocity.z(), 0.5, 1e-9);
  EXPECT_NEAR(s.position.z(), 2.0 + 0.25, 1e-2);
}

TEST(World, CollisionAndClearanceFromFcl) {
  World world(WorldConfig{}, VehicleConfig{}, SensorConfig{});
  world.reset(layout_with({sphere({2, 0, 2}, 1.0)}));
  EXPECT_NEAR(world.clearance(), 2.0 - 1.0 - 0.3, 1e-9);
  EXPECT_FALSE(world.vehicle_collides());
  for (int i = 0; i < 300 && !world.vehicle_collides(); ++i) world.step({2, 0, 0});
  EXPECT_TRUE(world.vehicle_collides());
  EXPECT_LE(world.vehicle().position.x(), 2.0 - 1.0 - 0.3 + 0.05);
}

TEST(World, LeavingTheBoundsIsDetected) {
  World world(WorldConfig{}, VehicleConfig{}, SensorConfig{});
  world.reset(layout_with({}, {0, 0, 0.5}));
  EXPECT_TRUE(world.vehicle_in_bounds());
  for (int i = 0; i < 200; ++i) world.step({0, 0, -1});
  EXPECT_FALSE(world.vehicle_in_bounds());
}

TEST(World, RangeScanSeesTheObstacle) {
  SensorConfig sensor;
  sensor.rays = 26;
  World world(WorldConfig{}, VehicleConfig{}, sensor);
  world.reset(layout_with({sphere({0, 0, 6}, 2.0)}));  // seen within 30 degrees of vertical
  std::vector<double> ranges(sensor.rays);
  world.range_scan(ranges);
  double nearest = 1e9;
  for (double r : ranges) {
    EXPECT_GE(r, 0.0);
    EXPECT_LE(r, sensor.range);
    nearest = std::min(nearest, r);
  }
  EXPECT_LT(nearest, sensor.range);  // some ray points up enough to hit the sphere above
}

TEST(World, ObstaclesMoveAndTheMapFollows) {
  WorldConfig w;
  w.map_max_distance = 3.0;  // both distances below stay under the cap
  World world(w, VehicleConfig{}, SensorConfig{});
  world.enable_distance_map(true);
  Obstacle o = sphere({0, 3.5, 2}, 1.0);
  LinearMotion linear;
  linear.speed = 1.0;
  o.motion = linear;
  o.velocity = {0, -1, 0};
  world.reset(layout_with({o}));
  const double before = world.map().distance({0, 0, 2});
  for (int i = 0; i < 100; ++i) world.step(Eigen::Vector3d::Zero());
  world.sync_map();
  EXPECT_NEAR(world.obstacles()[0].center.y(), 2.5, 1e-9);
  EXPECT_NEAR(before - world.map().distance({0, 0, 2}), 1.0, 0.25);
}

}  // namespace
}  // namespace quadplan
