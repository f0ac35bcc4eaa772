#include "world/occupancy_map.hpp"

#include <dynamicEDT3D/dynamicEDTOctomap.h>
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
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

OccupancyMapConfig small_box(MapDistances distances = MapDistances::kOnDemand) {
  OccupancyMapConfig c;
  c.distances = distances;
  c.bounds.min = {-5, -5, -5};
  c.bounds.max = {5, 5, 5};
  c.resolution = 0.2;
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

// The distance tests run for both ways of answering (on demand, field).
class OccupancyMapDistances : public ::testing::TestWithParam<MapDistances> {};
INSTANTIATE_TEST_SUITE_P(BothWays, OccupancyMapDistances,
                         ::testing::Values(MapDistances::kOnDemand, MapDistances::kField),
                         [](const auto& info) {
                           return info.param == MapDistances::kOnDemand ? "OnDemand" : "Field";
                         });

TEST_P(OccupancyMapDistances, DistanceMatchesAnalyticWithinOneVoxel) {
  const std::vector<Obstacle> obstacles = {sphere({1, 0, 0}, 1.0), sphere({-2.5, 2, 1}, 0.6)};
  OccupancyMap map(small_box(GetParam()));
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

TEST_P(OccupancyMapDistances, DistancesAreCapped) {
  OccupancyMap map(small_box(GetParam()));
  map.reset({sphere({4, 4, 4}, 0.5)});
  map.refresh_distances();
  EXPECT_DOUBLE_EQ(map.distance({-4, -4, -4}), 3.0);
}

TEST_P(OccupancyMapDistances, IncrementalUpdateEqualsRebuild) {
  std::vector<Obstacle> obstacles = {sphere({1, 0, 0}, 1.0), sphere({-1.5, 0.5, 0}, 0.7)};
  OccupancyMap incremental(small_box(GetParam()));
  incremental.reset(obstacles);
  incremental.refresh_distances();
  for (int k = 0; k < 10; ++k) {  // the spheres move through each other
    obstacles[0].center.x() -= 0.23;
    obstacles[1].center.x() += 0.17;
    incremental.update(obstacles);
    incremental.refresh_distances();
  }
  OccupancyMap rebuilt(small_box(GetParam()));
  rebuilt.reset(obstacles);
  rebuilt.refresh_distances();
  EXPECT_EQ(incremental.occupied_voxels(), rebuilt.occupied_voxels());
  Rng rng(4);
  for (int i = 0; i < 300; ++i) {
    const Eigen::Vector3d p(rng.uniform(-4, 4), rng.uniform(-4, 4), rng.uniform(-4, 4));
    ASSERT_FLOAT_EQ(incremental.distance(p), rebuilt.distance(p)) << p.transpose();
  }
}

// The distances are DynamicEDT3D's, to the bit: against a DynamicEDTOctomap built afresh over a
// tree of the same voxels (centres inside a sphere) after every move, at random points and at
// the box's corners, for two caps (DynamicEDT3D rounds 1.5 m to 8 voxels, 1.3 m to 7).
TEST_P(OccupancyMapDistances, DistancesAreDynamicEdt3dsForTheSameVoxels) {
  for (const double cap : {1.5, 1.3}) {
    OccupancyMapConfig config;
    config.distances = GetParam();
    config.bounds.min = {-3, -3.1, -2};
    config.bounds.max = {3, 2.9, 2.5};
    config.resolution = 0.2;
    config.max_distance = cap;
    std::vector<Obstacle> obstacles = {sphere({-1, 0.2, 0}, 1.0), sphere({1.3, -0.4, 0.3}, 0.7),
                                       sphere({0.2, 1.9, -1.5}, 0.55)};
    OccupancyMap map(config);
    map.reset(obstacles);
    map.refresh_distances();
    Rng rng(5);
    for (int k = 0; k < 8; ++k) {
      octomap::OcTree tree(config.resolution);
      for (double x = -4.1; x <= 4.1; x += 0.2) {
        for (double y = -4.1; y <= 4.1; y += 0.2) {
          for (double z = -4.1; z <= 4.1; z += 0.2) {
            const octomap::OcTreeKey key = tree.coordToKey(x, y, z);
            const Eigen::Vector3d c(tree.keyToCoord(key[0]), tree.keyToCoord(key[1]),
                                    tree.keyToCoord(key[2]));
            const bool inside = std::any_of(obstacles.begin(), obstacles.end(), [&](auto& o) {
              return (c - o.center).squaredNorm() <= o.radius * o.radius;
            });
            if (inside) tree.updateNode(key, true);
          }
        }
      }
      const auto point = [](const Eigen::Vector3d& v) {
        return octomap::point3d(static_cast<float>(v.x()), static_cast<float>(v.y()),
                                static_cast<float>(v.z()));
      };
      DynamicEDTOctomap edt(static_cast<float>(cap), &tree, point(config.bounds.min),
                            point(config.bounds.max), false);
      edt.update();
      std::vector<Eigen::Vector3d> points = {config.bounds.min, config.bounds.max};
      for (int i = 0; i < 3000; ++i) {
        points.emplace_back(rng.uniform(-3, 3), rng.uniform(-3.1, 2.9), rng.uniform(-2, 2.5));
      }
      for (const Eigen::Vector3d& p : points) {
        const float d = edt.getDistance(point(p));
        ASSERT_NE(d, DynamicEDTOctomap::distanceValue_Error) << p.transpose();
        const double want = std::clamp(static_cast<double>(d) - 0.1, 0.0, cap);
        ASSERT_EQ(map.distance(p), want) << p.transpose() << " cap " << cap << " move " << k;
      }
      for (Obstacle& o : obstacles) {
        o.center += Eigen::Vector3d(rng.uniform(-0.25, 0.25), rng.uniform(-0.25, 0.25),
                                    rng.uniform(-0.25, 0.25));
      }
      map.update(obstacles);
      map.refresh_distances();
    }
  }
}

// Exactly 7 voxels from the nearest occupied voxel: DynamicEDT3D's float 1.4f m less half a
// voxel is 1.29999998 m, just under safety + radius = 1.3 m of the planners' tests (in double it
// would be 1.3000000000000003 m, and those tests' map planners then hover: 515d178's field).
TEST_P(OccupancyMapDistances, SevenVoxelsReadAsDynamicEdt3dsFloat) {
  OccupancyMapConfig config = small_box(GetParam());
  config.max_distance = 1.5;
  OccupancyMap map(config);
  map.reset({sphere({0.1, 0.1, 0.1}, 0.05)});  // one voxel
  map.refresh_distances();
  ASSERT_EQ(map.occupied_voxels(), 1u);
  const double d = map.distance({1.5, 0.1, 0.1});
  EXPECT_EQ(d, static_cast<double>(1.4f) - 0.1);
  EXPECT_LT(d - 0.3, 1.0);
}

// Both ways give the same number at every voxel of the box, through moves of a dozen spheres that
// overlap and stick out of the box, and for a cap larger than any sphere's reach into the box.
TEST(OccupancyMap, OnDemandIsTheFieldAtEveryVoxel) {
  for (const double cap : {1.5, 3.0}) {
    OccupancyMapConfig config = small_box(MapDistances::kOnDemand);
    config.bounds.min = {-3, -2.5, -2};
    config.bounds.max = {3, 2.5, 2.2};
    config.max_distance = cap;
    OccupancyMapConfig field_config = config;
    field_config.distances = MapDistances::kField;
    Rng rng(9);
    std::vector<Obstacle> obstacles;
    for (int i = 0; i < 12; ++i) {
      obstacles.push_back(
          sphere({rng.uniform(-3.5, 3.5), rng.uniform(-3, 3), rng.uniform(-2.5, 2.7)},
                 rng.uniform(0.3, 1.2)));
    }
    OccupancyMap on_demand(config), field(field_config);
    on_demand.reset(obstacles);
    field.reset(obstacles);
    const Eigen::Vector3i size = on_demand.box_size();
    ASSERT_EQ(size, field.box_size());
    ASSERT_EQ(size, Eigen::Vector3i(31, 26, 22));  // the keys of both corners included
    for (int k = 0; k < 6; ++k) {
      on_demand.refresh_distances();
      field.refresh_distances();
      int near = 0;
      for (int z = 0; z < size.z(); ++z) {
        for (int y = 0; y < size.y(); ++y) {
          for (int x = 0; x < size.x(); ++x) {
            const std::int32_t d2 = field.squared_distance(x, y, z);
            ASSERT_EQ(on_demand.squared_distance(x, y, z), d2)
                << x << " " << y << " " << z << " cap " << cap << " move " << k;
            near +=
                d2 > 0 && d2 < OccupancyMap::cap_voxels(config) * OccupancyMap::cap_voxels(config);
          }
        }
      }
      EXPECT_GT(near, size.prod() / 10);  // not a box of obstacles or of empty space
      for (Obstacle& o : obstacles) {
        o.center +=
            Eigen::Vector3d(rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4), rng.uniform(-0.4, 0.4));
      }
      on_demand.update(obstacles);
      field.update(obstacles);
    }
  }
}

TEST(OccupancyMap, CapIsDynamicEdt3dsRounding) {
  OccupancyMapConfig c;
  c.resolution = 0.2;
  c.max_distance = 1.5;
  EXPECT_EQ(OccupancyMap::cap_voxels(c), 8);  // 7.5 + 1, truncated
  c.max_distance = 3.0;
  EXPECT_EQ(OccupancyMap::cap_voxels(c), 16);
  c.max_distance = 0.05;
  EXPECT_EQ(OccupancyMap::cap_voxels(c), 1);
}

TEST_P(OccupancyMapDistances, UpdateMarksDistancesStale) {
  std::vector<Obstacle> obstacles = {sphere({1, 0, 0}, 1.0)};
  OccupancyMap map(small_box(GetParam()));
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

// A moved sphere's freed voxels do not pile up in the tree: after every move it holds at most
// four times the nodes of a tree built afresh for the same spheres (it used to keep a free leaf
// for every voxel a sphere ever swept, growing at every decision), and it casts the same rays as
// that tree, to the bit, including once a sphere covers no voxel centre at all.
TEST(OccupancyMap, MovedSpheresLeaveNoVoxelsBehind) {
  std::vector<Obstacle> obstacles = {sphere({-4, 0, 0}, 0.9), sphere({2, 3, -1}, 0.6),
                                     sphere({0.1, 0.1, 0.1}, 0.05)};
  OccupancyMap map(small_box());
  map.reset(obstacles);
  const std::vector<Eigen::Vector3d> directions = sphere_directions(64);
  std::size_t most = 0;
  for (int k = 0; k < 60; ++k) {
    // Rows across the box, 18 m and 14 m of new voxels in all.
    obstacles[0].center = Eigen::Vector3d(-4 + 0.3 * (k % 25), -3 + 2.0 * (k / 25), 0);
    obstacles[1].center = Eigen::Vector3d(2 - 1.5 * (k / 25), 3 - 0.23 * (k % 25), -1);
    obstacles[2].center.z() = 0.1 + 0.07 * (k % 20);  // one voxel or none: at times no centre
    map.update(obstacles);
    OccupancyMap rebuilt(small_box());
    rebuilt.reset(obstacles);
    ASSERT_EQ(map.occupied_voxels(), rebuilt.occupied_voxels()) << k;
    EXPECT_LE(map.tree_nodes(), 4 * rebuilt.tree_nodes()) << k;
    most = std::max(most, map.tree_nodes());
    for (const Eigen::Vector3d& origin :
         {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(-4, -4, -4), Eigen::Vector3d(1.5, -2, 3)}) {
      for (const Eigen::Vector3d& d : directions) {
        ASSERT_EQ(map.cast_ray(origin, d, 10.0), rebuilt.cast_ray(origin, d, 10.0))
            << k << " " << origin.transpose() << " " << d.transpose();
      }
    }
  }
  OccupancyMap start(small_box());
  start.reset({sphere({-4, 0, 0}, 0.9), sphere({2, 3, -1}, 0.6), sphere({0.1, 0.1, 0.1}, 0.05)});
  EXPECT_LT(most, 4 * start.tree_nodes());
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
