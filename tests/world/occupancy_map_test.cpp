#include "world/occupancy_map.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace quadplan {
namespace {

Obstacle sphere(const Eigen::Vector3d& c, double r) {
  Obstacle o;
  o.center = c;
  o.radius = r;
  o.motion = LinearMotion{};
  return o;
}

OccupancyMapConfig small_box(double resolution = 0.2) {
  OccupancyMapConfig c;
  c.bounds.min = {-5, -5, -5};
  c.bounds.max = {5, 5, 5};
  c.resolution = resolution;
  c.max_distance = 3.0;
  return c;
}

double analytic(const std::vector<Obstacle>& obstacles, const Eigen::Vector3d& p) {
  double d = 1e9;
  for (const Obstacle& o : obstacles) d = std::min(d, (p - o.center).norm() - o.radius);
  return std::max(0.0, d);
}

// Within one voxel edge: the voxelised surface and the query point's rounding to its voxel
// centre each err by up to half a voxel, and the half-voxel correction in distance() centres it.
constexpr double kOneVoxel = 0.2;

TEST(OccupancyMap, DistanceMatchesAnalyticWithinOneVoxel) {
  const std::vector<Obstacle> obstacles = {sphere({1, 0, 0}, 1.0), sphere({-2.5, 2, 1}, 0.6)};
  OccupancyMap map(small_box());
  map.reset(obstacles);
  map.refresh_distances();
  ASSERT_GT(map.occupied_voxels(), 100u);
  Rng rng(2);
  int checked = 0;
  for (int i = 0; i < 500; ++i) {
    const Eigen::Vector3d p(rng.uniform(-4, 4), rng.uniform(-4, 4), rng.uniform(-4, 4));
    const double truth = analytic(obstacles, p);
    if (truth > 2.5) continue;  // beyond the cap
    EXPECT_NEAR(map.distance(p), truth, kOneVoxel) << p.transpose();
    ++checked;
  }
  EXPECT_GT(checked, 200);
}

TEST(OccupancyMap, DistancesAreCapped) {
  OccupancyMap map(small_box());
  map.reset({sphere({4, 4, 4}, 0.5)});
  map.refresh_distances();
  EXPECT_DOUBLE_EQ(map.distance({-4, -4, -4}), 3.0);
}

TEST(OccupancyMap, IncrementalUpdateEqualsRebuild) {
  std::vector<Obstacle> obstacles = {sphere({1, 0, 0}, 1.0), sphere({-1.5, 0.5, 0}, 0.7)};
  OccupancyMap incremental(small_box());
  incremental.reset(obstacles);
  incremental.refresh_distances();
  for (int k = 0; k < 10; ++k) {  // the spheres move through each other
    obstacles[0].center.x() -= 0.23;
    obstacles[1].center.x() += 0.17;
    incremental.update(obstacles);
    incremental.refresh_distances();
  }
  OccupancyMap rebuilt(small_box());
  rebuilt.reset(obstacles);
  rebuilt.refresh_distances();
  EXPECT_EQ(incremental.occupied_voxels(), rebuilt.occupied_voxels());
  Rng rng(4);
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d p(rng.uniform(-4, 4), rng.uniform(-4, 4), rng.uniform(-4, 4));
    ASSERT_FLOAT_EQ(incremental.distance(p), rebuilt.distance(p)) << p.transpose();
  }
}

TEST(OccupancyMap, UpdateMarksDistancesStale) {
  std::vector<Obstacle> obstacles = {sphere({1, 0, 0}, 1.0)};
  OccupancyMap map(small_box());
  map.reset(obstacles);
  map.refresh_distances();
  EXPECT_TRUE(map.distances_fresh());
  obstacles[0].center.x() += 0.5;
  map.update(obstacles);
  EXPECT_FALSE(map.distances_fresh());
}

TEST(OccupancyMap, RayHitsSphereAtAnalyticRange) {
  OccupancyMap map(small_box());
  map.reset({sphere({3, 0, 0}, 1.0)});
  EXPECT_NEAR(map.cast_ray(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), 10.0), 2.0, 0.2);
  EXPECT_DOUBLE_EQ(map.cast_ray(Eigen::Vector3d::Zero(), -Eigen::Vector3d::UnitX(), 4.0), 4.0);
  EXPECT_DOUBLE_EQ(map.cast_ray(Eigen::Vector3d::Zero(), Eigen::Vector3d::UnitX(), 1.5), 1.5);
}

TEST(SphereDirections, UnitAndSpread) {
  const auto d = sphere_directions(26);
  ASSERT_EQ(d.size(), 26u);
  Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  for (const auto& v : d) {
    EXPECT_NEAR(v.norm(), 1.0, 1e-12);
    sum += v;
  }
  EXPECT_LT(sum.norm(), 1.0);  // balanced over the sphere
}

}  // namespace
}  // namespace quadplan
