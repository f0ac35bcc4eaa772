#include "world/obstacles.hpp"

#include <gtest/gtest.h>

namespace quadplan {
namespace {

WorldConfig field(int count, MotionKind motion, Range speed) {
  WorldConfig w;
  w.obstacles.count = count;
  w.obstacles.motion = motion;
  w.obstacles.speed = speed;
  return w;
}

VehicleConfig fixed_goal() {
  VehicleConfig v;
  v.start = {-7, -7, 2};
  v.goal = Eigen::Vector3d(7, 7, 6);
  return v;
}

TEST(Layout, RespectsClearanceOverlapAndBounds) {
  const WorldConfig w = field(40, MotionKind::kStatic, {0, 0});
  const VehicleConfig v = fixed_goal();
  for (std::uint64_t seed = 0; seed < 20; ++seed) {
    const EpisodeLayout layout = make_layout(w, v, seed);
    ASSERT_EQ(layout.obstacles.size(), 40u);
    for (std::size_t i = 0; i < layout.obstacles.size(); ++i) {
      const Obstacle& o = layout.obstacles[i];
      EXPECT_TRUE(w.bounds.contains(o.center, o.radius));
      EXPECT_GE(o.radius, w.obstacles.radius.lo);
      EXPECT_LE(o.radius, w.obstacles.radius.hi);
      const double keep = o.radius + w.obstacles.clearance + v.radius;
      EXPECT_GE((o.center - layout.start).norm(), keep);
      EXPECT_GE((o.center - layout.goal).norm(), keep);
      for (std::size_t j = 0; j < i; ++j) {
        const Obstacle& p = layout.obstacles[j];
        EXPECT_GE((o.center - p.center).norm(), o.radius + p.radius);
      }
    }
  }
}

TEST(Layout, SameSeedSameLayoutOtherSeedOther) {
  const WorldConfig w = field(10, MotionKind::kLinear, {0.2, 1.0});
  VehicleConfig v = fixed_goal();
  v.goal.reset();
  const EpisodeLayout a = make_layout(w, v, 11), b = make_layout(w, v, 11),
                      c = make_layout(w, v, 12);
  EXPECT_EQ(a.goal, b.goal);
  EXPECT_NE(a.goal, c.goal);
  for (std::size_t i = 0; i < a.obstacles.size(); ++i) {
    EXPECT_EQ(a.obstacles[i].center, b.obstacles[i].center);
    EXPECT_EQ(a.obstacles[i].velocity, b.obstacles[i].velocity);
  }
}

TEST(Layout, RandomGoalFarEnoughAndInside) {
  WorldConfig w = field(5, MotionKind::kStatic, {0, 0});
  VehicleConfig v = fixed_goal();
  v.goal.reset();
  v.min_goal_distance = 10.0;
  for (std::uint64_t seed = 0; seed < 50; ++seed) {
    const EpisodeLayout layout = make_layout(w, v, seed);
    EXPECT_GE((layout.goal - layout.start).norm(), 10.0);
    EXPECT_TRUE(w.bounds.contains(layout.goal, v.radius));
  }
}

TEST(Layout, TooManyObstaclesGivesUpWithTheFieldToBlame) {
  WorldConfig w = field(5000, MotionKind::kStatic, {0, 0});
  w.obstacles.radius = {1.5, 1.5};
  w.obstacles.placement_tries = 200;
  try {
    make_layout(w, fixed_goal(), 1);
    FAIL() << "placement should have given up";
  } catch (const LayoutError& e) {
    EXPECT_EQ(e.field(), "world.obstacles.count");
    EXPECT_NE(std::string(e.what()).find("of 5000"), std::string::npos) << e.what();
  }
}

// The placement grid: no two of 10^4 random spheres overlap each other or a placed one, however
// wide the placed ones are. How fast they place (the old all-pairs search took seconds) is
// measured by BM_Layout in tools/perf/benchmarks.cpp, not here: a loaded machine or the sanitizers
// would make a time limit fail for the wrong reason.
TEST(Layout, TenThousandSpheresPlaceWithoutOverlap) {
  WorldConfig w = field(10000, MotionKind::kStatic, {0, 0});
  w.bounds.min = {-100, -100, 0};
  w.bounds.max = {100, 100, 100};
  w.obstacles.radius = {0.2, 0.6};
  // Built in place: GCC 12 at -O1 with ASan takes the copy of a variant holding StaticMotion for a
  // read of the other alternatives' fields (-Wmaybe-uninitialized, a false positive).
  w.obstacles.placed.clear();
  PlacedObstacle& wide = w.obstacles.placed.emplace_back();
  wide.center = {0, 50, 50};
  wide.radius = 30;
  const EpisodeLayout layout = make_layout(w, fixed_goal(), 3);
  ASSERT_EQ(layout.obstacles.size(), 10001u);
  for (std::size_t i = 1; i < layout.obstacles.size(); ++i) {
    const Obstacle& o = layout.obstacles[i];
    for (std::size_t j = 0; j < i; ++j) {
      const Obstacle& p = layout.obstacles[j];
      ASSERT_GE((o.center - p.center).norm(), o.radius + p.radius) << i << " and " << j;
    }
  }
}

TEST(Layout, HopelessPlacementGivesUpAtTheFirstSphereThatCannotFit) {
  // 10^4 spheres of 1.5 m in a 20 m box with 10^5 tries each: the first that cannot fit ends it,
  // after its own 10^5 tries. A search that went on to the next spheres would run into the
  // overall budget of sphere tests instead, and say so ("placement budget"); one that never
  // gave up would hang (ctest's timeout). The time it takes is BM_Layout's
  // (tools/perf/benchmarks.cpp).
  WorldConfig w = field(10000, MotionKind::kStatic, {0, 0});
  w.obstacles.radius = {1.5, 1.5};
  w.obstacles.placement_tries = 100000;
  try {
    make_layout(w, fixed_goal(), 1);
    FAIL() << "placement should have given up";
  } catch (const LayoutError& e) {
    const std::string what = e.what();
    EXPECT_EQ(e.field(), "world.obstacles.count");
    EXPECT_NE(what.find("of 10000 spheres without overlap after 100000 tries"), std::string::npos)
        << what;
    EXPECT_EQ(what.find("budget"), std::string::npos) << what;
  }
}

TEST(Layout, ImpossibleRandomGoalGivesUp) {
  WorldConfig w = field(0, MotionKind::kStatic, {0, 0});
  VehicleConfig v = fixed_goal();
  v.goal.reset();
  v.min_goal_distance = 100.0;  // longer than the box's diagonal
  EXPECT_THROW(make_layout(w, v, 1), LayoutError);
}

class MotionStaysInside : public ::testing::TestWithParam<MotionKind> {};

TEST_P(MotionStaysInside, OverALongRun) {
  WorldConfig w = field(30, GetParam(), {0.5, 3.0});
  w.bounds.min = {-5, -5, 0};
  w.bounds.max = {5, 5, 5};
  w.obstacles.radius = {0.3, 0.8};
  w.obstacles.clearance = 0.5;
  VehicleConfig v;
  v.start = {-4, -4, 1};
  v.goal = Eigen::Vector3d(4, 4, 4);
  EpisodeLayout layout = make_layout(w, v, 3);
  const Eigen::Vector3d first = layout.obstacles[0].center;
  double travelled = 0.0;
  for (int step = 0; step < 20000; ++step) {  // 200 s at 100 Hz
    for (Obstacle& o : layout.obstacles) {
      const Eigen::Vector3d before = o.center;
      advance(o, w.bounds, 0.01);
      ASSERT_TRUE(w.bounds.contains(o.center, o.radius - 1e-9)) << "step " << step;
      ASSERT_LE(o.velocity.norm(), speed_of(o.motion) + 1e-9);
      travelled += (o.center - before).norm();
    }
  }
  if (GetParam() == MotionKind::kStatic) {
    EXPECT_EQ(layout.obstacles[0].center, first);
  } else {
    EXPECT_GT(travelled, 100.0);  // they did move
  }
}

INSTANTIATE_TEST_SUITE_P(AllMotions, MotionStaysInside,
                         ::testing::Values(MotionKind::kStatic, MotionKind::kLinear,
                                           MotionKind::kOrbit, MotionKind::kRandomWalk));

TEST(Motion, OrbitKeepsItsRadiusAndSpeed) {
  WorldConfig w;
  // Built in place, as above: a copied OrbitMotion's unset optionals read as uninitialized.
  PlacedObstacle& placed = w.obstacles.placed.emplace_back();
  placed.center = Eigen::Vector3d(0, 0, 5);
  placed.radius = 0.5;
  placed.motion.emplace<OrbitMotion>().speed = 1.0;
  w.obstacles.orbit_radius = 2.0;
  VehicleConfig v = fixed_goal();
  EpisodeLayout layout = make_layout(w, v, 1);
  Obstacle& o = layout.obstacles[0];
  EXPECT_DOUBLE_EQ(*std::get<OrbitMotion>(o.motion).orbit_radius, 2.0);
  for (int i = 0; i < 1000; ++i) {
    advance(o, w.bounds, 0.01);
    EXPECT_NEAR((o.center - Eigen::Vector3d(0, 0, 5)).norm(), 2.0, 1e-9);
    EXPECT_NEAR(o.velocity.norm(), 1.0, 1e-9);
  }
}

TEST(Motion, LinearReflectsOffTheWall) {
  WorldConfig w;
  LinearMotion linear;
  linear.velocity = Eigen::Vector3d(1, 0, 0);
  w.obstacles.placed.push_back({Eigen::Vector3d(9, 0, 5), 0.5, linear});
  EpisodeLayout layout = make_layout(w, fixed_goal(), 1);
  Obstacle& o = layout.obstacles[0];
  for (int i = 0; i < 100; ++i) advance(o, w.bounds, 0.01);  // 1 m: hits x = 9.5 and comes back
  EXPECT_NEAR(o.center.x(), 9.0, 1e-9);
  EXPECT_DOUBLE_EQ(o.velocity.x(), -1.0);
}

}  // namespace
}  // namespace quadplan
