#include "world/distance_field.hpp"

#include <dynamicEDT3D/dynamicEDTOctomap.h>
#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <limits>
#include <vector>

#include "world/random.hpp"

namespace quadplan {
namespace {

// Balls of voxels, as OccupancyMap writes them: a voxel belongs when its centre is inside.
struct Ball {
  Eigen::Vector3d center;
  double radius;
  bool holds(int x, int y, int z) const {
    return (Eigen::Vector3d(x, y, z) - center).squaredNorm() <= radius * radius;
  }
};

DistanceField make_field(const Eigen::Vector3i& size, int cap) {
  DistanceFieldConfig c;
  c.size = size;
  c.cap_voxels = cap;
  return DistanceField(c);
}

// Writes the balls' union into the field, as the changes from what it holds.
void write(DistanceField& field, const std::vector<Ball>& balls) {
  const Eigen::Vector3i& size = field.config().size;
  for (int z = 0; z < size.z(); ++z) {
    for (int y = 0; y < size.y(); ++y) {
      for (int x = 0; x < size.x(); ++x) {
        bool occupied = false;
        for (const Ball& b : balls) occupied = occupied || b.holds(x, y, z);
        field.set(x, y, z, occupied);
      }
    }
  }
}

// Voxels whose squared distance differs from the exact one: from each voxel centre to the
// nearest occupied voxel centre, the cap squared where none is nearer than the cap.
int wrong_voxels(const DistanceField& field) {
  const Eigen::Vector3i& size = field.config().size;
  std::vector<Eigen::Vector3i> occupied;
  for (int z = 0; z < size.z(); ++z) {
    for (int y = 0; y < size.y(); ++y) {
      for (int x = 0; x < size.x(); ++x) {
        if (field.occupied(x, y, z)) occupied.emplace_back(x, y, z);
      }
    }
  }
  int wrong = 0;
  for (int z = 0; z < size.z(); ++z) {
    for (int y = 0; y < size.y(); ++y) {
      for (int x = 0; x < size.x(); ++x) {
        std::int32_t want = field.cap_squared();
        for (const Eigen::Vector3i& o : occupied) {
          want = std::min(want, (Eigen::Vector3i(x, y, z) - o).squaredNorm());
        }
        wrong += field.squared_distance(x, y, z) != want;
      }
    }
  }
  return wrong;
}

TEST(DistanceField, BuildIsExact) {
  DistanceField field = make_field(Eigen::Vector3i(24, 20, 18), 6);
  write(field, {{{6, 7, 8}, 3.2}, {{15, 12, 11}, 3.6}, {{20, 4, 15}, 2.0}, {{3, 17, 2}, 1.1}});
  field.update();
  EXPECT_EQ(field.squared_distance(6, 7, 8), 0);
  EXPECT_EQ(field.squared_distance(6, 7, 12), 1);  // the ball's voxels reach z = 11
  EXPECT_EQ(wrong_voxels(field), 0);
}

TEST(DistanceField, EmptyReadsAsTheCap) {
  DistanceField field = make_field(Eigen::Vector3i(10, 10, 10), 5);
  field.update();
  EXPECT_EQ(field.squared_distance(3, 3, 3), 25);
}

// Moving balls, through each other and out of the box: after every incremental update the
// field is exact.
TEST(DistanceField, IncrementalUpdatesStayExact) {
  DistanceField field = make_field(Eigen::Vector3i(22, 20, 20), 8);
  std::vector<Ball> balls = {
      {{4, 10, 10}, 3.0}, {{16, 9, 10}, 2.5}, {{10, 4, 15}, 2.2}, {{10, 15, 4}, 4.1}};
  write(field, balls);
  field.update();
  Rng rng(7);
  for (int k = 0; k < 16; ++k) {
    balls[0].center.x() += 0.9;
    balls[1].center.x() -= 0.8;
    for (int b = 2; b < 4; ++b) {
      balls[b].center +=
          Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    }
    write(field, balls);
    field.update();
    ASSERT_EQ(wrong_voxels(field), 0) << "after move " << k;
  }
}

// Caps past 256 voxels share buckets between squared distances; still exact.
TEST(DistanceField, LargeCapsStayExact) {
  DistanceField field = make_field(Eigen::Vector3i(30, 12, 9), 300);
  std::vector<Ball> balls = {{{3, 3, 3}, 1.5}, {{25, 8, 5}, 2.0}};
  write(field, balls);
  field.update();
  EXPECT_EQ(wrong_voxels(field), 0);
  balls[0].center.x() += 6.3;
  balls[1].center.y() -= 3.4;
  write(field, balls);
  field.update();
  EXPECT_EQ(wrong_voxels(field), 0);
}

// The work follows what changed: moving one of four balls by a voxel visits under half of what
// building all four did.
TEST(DistanceField, UpdateCostFollowsTheChange) {
  DistanceField field = make_field(Eigen::Vector3i(20, 20, 20), 4);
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
  EXPECT_EQ(wrong_voxels(field), 0);
}

TEST(DistanceField, FreedVoxelsAreForgotten) {
  DistanceField field = make_field(Eigen::Vector3i(20, 20, 20), 6);
  write(field, {{{10, 10, 10}, 2.0}});
  field.update();
  EXPECT_EQ(field.squared_distance(10, 10, 15), 9);
  write(field, {});
  field.update();
  EXPECT_EQ(field.squared_distance(10, 10, 15), 36);
  EXPECT_EQ(field.squared_distance(10, 10, 10), 36);
  field.clear();
  field.update();
  EXPECT_EQ(field.squared_distance(0, 0, 0), 36);
}

// The reference: DynamicEDT3D over an OctoMap holding the same voxels, built afresh after every
// move, gives the same squared distances wherever it is below its cap.
TEST(DistanceField, SameAsDynamicEdt3d) {
  const Eigen::Vector3i size(40, 36, 30);
  constexpr double kResolution = 0.2;
  constexpr float kMaxDistance = 1.5f;
  const int cap = static_cast<int>(kMaxDistance / kResolution + 1);  // DynamicEDT3D's rounding
  ASSERT_EQ(cap, 8);
  DistanceField field = make_field(size, cap);
  Rng rng(11);
  std::vector<Ball> balls;
  for (int i = 0; i < 6; ++i) {
    balls.push_back(
        {{rng.uniform(0, 40), rng.uniform(0, 36), rng.uniform(0, 30)}, rng.uniform(2.5, 6.0)});
  }
  int compared = 0;
  for (int k = 0; k < 6; ++k) {
    write(field, balls);
    field.update();
    octomap::OcTree tree(kResolution);
    const octomap::OcTreeKey origin(32768, 32768, 32768);
    const auto key = [&](int x, int y, int z) {
      return octomap::OcTreeKey(origin[0] + x, origin[1] + y, origin[2] + z);
    };
    for (int z = 0; z < size.z(); ++z) {
      for (int y = 0; y < size.y(); ++y) {
        for (int x = 0; x < size.x(); ++x) {
          if (field.occupied(x, y, z)) tree.updateNode(key(x, y, z), true);
        }
      }
    }
    DynamicEDTOctomap edt(kMaxDistance, &tree, tree.keyToCoord(key(0, 0, 0)),
                          tree.keyToCoord(key(size.x() - 1, size.y() - 1, size.z() - 1)), false);
    edt.update();
    for (int z = 0; z < size.z(); ++z) {
      for (int y = 0; y < size.y(); ++y) {
        for (int x = 0; x < size.x(); ++x) {
          const octomap::point3d p = tree.keyToCoord(key(x, y, z));
          ASSERT_EQ(field.squared_distance(x, y, z), edt.getSquaredDistanceInCells(p))
              << x << " " << y << " " << z << " after move " << k;
          ++compared;
        }
      }
    }
    for (Ball& b : balls) {
      b.center += Eigen::Vector3d(rng.uniform(-1, 1), rng.uniform(-1, 1), rng.uniform(-1, 1));
    }
  }
  EXPECT_EQ(compared, 6 * size.prod());
}

}  // namespace
}  // namespace quadplan
