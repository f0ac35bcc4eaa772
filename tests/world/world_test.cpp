#include "world/world.hpp"

#include <gtest/gtest.h>

#include <cmath>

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

// The two sensor sources see the same spheres: rays against the spheres are exact, the map's
// voxel rays within a voxel of them (and they also hit where a ray grazes a sphere, as voxels
// stick out of it).
TEST(World, SphereRaysMatchMapRaysWithinAVoxel) {
  SensorConfig spheres;
  spheres.rays = 64;
  SensorConfig voxels = spheres;
  voxels.source = SensorSource::kMap;
  const EpisodeLayout layout =
      layout_with({sphere({0, 0, 6}, 2.0), sphere({3, 1, 2}, 1.0), sphere({-2, -2, 1}, 0.7)});
  World a(WorldConfig{}, VehicleConfig{}, spheres);
  World b(WorldConfig{}, VehicleConfig{}, voxels);
  a.reset(layout);
  b.reset(layout);
  EXPECT_FALSE(a.map_in_step());
  EXPECT_TRUE(b.map_in_step());
  std::vector<double> exact(spheres.rays), mapped(spheres.rays);
  a.range_scan(exact);
  b.range_scan(mapped);
  const double voxel = 0.2 * std::sqrt(3.0);  // a voxel's diagonal
  int hits = 0;
  for (int i = 0; i < spheres.rays; ++i) {
    if (exact[i] < spheres.range) {
      EXPECT_NEAR(exact[i], mapped[i], voxel) << "ray " << i;
      ++hits;
    } else if (mapped[i] < spheres.range) {
      // Only the voxels, which stick out of the sphere, are hit: the ray grazes a sphere.
      double gap = 1e9;
      for (const Obstacle& o : layout.obstacles) {
        const Eigen::Vector3d m = o.center - layout.start;
        const Eigen::Vector3d& d = a.ray_directions()[i];
        gap = std::min(gap, (m - m.dot(d) * d).norm() - o.radius);
      }
      EXPECT_LT(gap, voxel) << "ray " << i;
    }
  }
  EXPECT_GT(hits, 3);
}

// Bullet's obstacles are brought to the obstacles' places at decisions, not at every step; the
// occupancy map (not kept in step without a reader) still answers for the last decision.
TEST(World, BulletObstaclesAndTheMapMoveAtDecisions) {
  Obstacle o = sphere({0, 4, 2}, 1.0);
  LinearMotion linear;
  linear.speed = 1.0;
  o.motion = linear;
  o.velocity = {0, -1, 0};
  World world(WorldConfig{}, VehicleConfig{}, SensorConfig{});
  world.reset(layout_with({o}));
  for (int i = 0; i < 20; ++i) world.step(Eigen::Vector3d::Zero());
  EXPECT_NEAR(world.physics_obstacle_position(0).y(), 4.0, 1e-12);
  EXPECT_NEAR(world.obstacles()[0].center.y(), 3.8, 1e-9);
  world.sync_map();
  EXPECT_NEAR(world.physics_obstacle_position(0).y(), 3.8, 1e-9);
  EXPECT_GT(world.map().occupied_voxels(), 400u);
  // The map ray up the y axis from the start hits the sphere's near side, 3.8 - 1 - 0 m away.
  EXPECT_NEAR(world.map().cast_ray({0, 0, 2}, Eigen::Vector3d::UnitY(), 10.0), 2.8, 0.2);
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
