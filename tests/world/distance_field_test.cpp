#include "world/distance_field.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

#include "world/random.hpp"

namespace quadplan {
namespace {

constexpr int kSize = 20;
constexpr double kCap = 6.0;  // voxel edges

// Balls of voxels, as OccupancyMap writes them: a voxel belongs when its centre is inside.
struct Ball {
  Eigen::Vector3d center;
  double radius;
  bool holds(const Eigen::Vector3i& v) const {
    return (v.cast<double>() - center).squaredNorm() <= radius * radius;
  }
};

std::vector<Eigen::Vector3i> all_voxels() {
  std::vector<Eigen::Vector3i> out;
  for (int z = 0; z < kSize; ++z) {
    for (int y = 0; y < kSize; ++y) {
      for (int x = 0; x < kSize; ++x) out.emplace_back(x, y, z);
    }
  }
  return out;
}

// Writes the balls' union into the field, as the changes from what it holds.
void write(DistanceField& field, const std::vector<Ball>& balls) {
  for (const Eigen::Vector3i& v : all_voxels()) {
    bool occupied = false;
    for (const Ball& b : balls) occupied = occupied || b.holds(v);
    field.set(v, occupied);
  }
}

// Largest error over the box, in voxel edges, against the exact distance from each voxel centre
// to the nearest occupied voxel centre (both read as the cap beyond it).
double max_error(const DistanceField& field) {
  std::vector<Eigen::Vector3d> occupied;
  for (const Eigen::Vector3i& v : all_voxels()) {
    if (field.occupied(v)) occupied.push_back(v.cast<double>());
  }
  double worst = 0.0;
  for (const Eigen::Vector3i& v : all_voxels()) {
    double want2 = std::numeric_limits<double>::infinity();
    for (const Eigen::Vector3d& o : occupied) {
      want2 = std::min(want2, (v.cast<double>() - o).squaredNorm());
    }
    const double cap = field.config().max_distance_voxels;
    const double want = std::min(std::sqrt(want2), cap);
    worst = std::max(worst, std::abs(std::min(field.distance(v), cap) - want));
  }
  return worst;
}

DistanceField make_field() {
  DistanceFieldConfig c;
  c.size = Eigen::Vector3i::Constant(kSize);
  c.max_distance_voxels = kCap;
  return DistanceField(c);
}

TEST(DistanceField, BuildIsNearlyExact) {
  DistanceField field = make_field();
  write(field, {{{6, 7, 8}, 3.2}, {{13, 12, 11}, 3.6}, {{16, 4, 16}, 2.0}});
  field.update();
  EXPECT_EQ(field.distance({6, 7, 8}), 0.0);
  EXPECT_LT(max_error(field), 0.1);
}

TEST(DistanceField, EmptyIsBeyondTheCap) {
  DistanceField field = make_field();
  field.update();
  EXPECT_TRUE(std::isinf(field.distance({3, 3, 3})));
}

// Moving balls, through each other: after every incremental update the field is within half a
// voxel of exact (measured: exact).
TEST(DistanceField, IncrementalUpdatesStayNearlyExact) {
  DistanceField field = make_field();
  std::vector<Ball> balls = {{{4, 10, 10}, 3.0}, {{15, 9, 10}, 2.5}, {{10, 4, 15}, 2.2}};
  write(field, balls);
  field.update();
  Rng rng(7);
  for (int k = 0; k < 12; ++k) {
    balls[0].center.x() += 0.9;
    balls[1].center.x() -= 0.8;
    balls[2].center += Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    write(field, balls);
    field.update();
    ASSERT_LT(max_error(field), 0.1) << "after move " << k;
  }
}

// The work follows what changed: moving one of four balls by a voxel visits under half of what
// building all four did (about 1.3 builds of that one ball's surroundings).
TEST(DistanceField, UpdateCostFollowsTheChange) {
  DistanceFieldConfig c;
  c.size = Eigen::Vector3i::Constant(kSize);
  c.max_distance_voxels = 3.0;
  DistanceField field(c);
  std::vector<Ball> balls = {
      {{5, 5, 5}, 2.0}, {{14, 14, 14}, 2.0}, {{5, 14, 5}, 2.0}, {{14, 5, 14}, 2.0}};
  write(field, balls);
  field.update();
  const std::size_t build = field.last_visited();
  balls[1].center.x() += 1.0;
  write(field, balls);
  field.update();
  EXPECT_GT(field.last_visited(), 0u);
  EXPECT_LT(field.last_visited(), build / 2);
  EXPECT_LT(max_error(field), 0.1);
}

TEST(DistanceField, FreedVoxelsAreForgotten) {
  DistanceField field = make_field();
  write(field, {{{10, 10, 10}, 2.0}});
  field.update();
  EXPECT_NEAR(field.distance({10, 10, 15}), 3.0, 1e-12);
  write(field, {});
  field.update();
  EXPECT_TRUE(std::isinf(field.distance({10, 10, 15})));
  EXPECT_TRUE(std::isinf(field.distance({10, 10, 10})));
}

}  // namespace
}  // namespace quadplan
