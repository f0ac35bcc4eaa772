// Plain parameter structs of the physical world, filled from a scenario file by
// agents/scenario.cpp.
#pragma once

#include <Eigen/Core>
#include <optional>
#include <vector>

#include "world/motion.hpp"

namespace quadplan {

// An axis-aligned box, metres.
struct Bounds {
  Eigen::Vector3d min{-10.0, -10.0, 0.0};  // m
  Eigen::Vector3d max{10.0, 10.0, 10.0};   // m

  // True when a sphere of `radius` at `p` lies entirely inside the box.
  bool contains(const Eigen::Vector3d& p, double radius = 0.0) const {
    return (p.array() - radius >= min.array()).all() && (p.array() + radius <= max.array()).all();
  }
};

// A closed interval [lo, hi]; lo == hi for a fixed value.
struct Range {
  double lo = 0.0;
  double hi = 0.0;
};

// One explicitly listed obstacle; what its motion leaves unset is drawn from the episode seed.
struct PlacedObstacle {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();  // m; an orbit's centre
  double radius = 1.0;                               // m
  Motion motion;
};

struct ObstacleFieldConfig {
  int count = 0;                            // random spheres
  Range radius{0.5, 1.2};                   // m
  double clearance = 2.0;                   // m kept free around start and goal
  MotionKind motion = MotionKind::kStatic;  // of the random spheres
  Range speed{0.0, 0.0};                    // m/s
  double orbit_radius = 2.0;                // m, largest circle radius of orbiting spheres
  double walk_time_constant = 1.0;          // s, Ornstein-Uhlenbeck velocity relaxation time
  int placement_tries = 1000;               // tries per sphere before placement gives up
  std::vector<PlacedObstacle> placed;       // added to the random ones
};

// How the distance map answers. Both give the same numbers, DynamicEDT3D's, to the bit.
enum class MapDistances {
  kOnDemand,  // each asked voxel from the spheres' voxels when asked (planners ask hundreds)
  kField,     // a whole capped field repaired at every decision (for reading most voxels)
};

struct WorldConfig {
  Bounds bounds;
  double physics_rate = 100.0;    // Hz
  double map_resolution = 0.2;    // m, OctoMap voxel edge
  double map_max_distance = 1.5;  // m, distance-map cap (>= safety + radius; cost grows fast)
  MapDistances map_distances = MapDistances::kOnDemand;
  ObstacleFieldConfig obstacles;
};

struct VehicleConfig {
  Eigen::Vector3d start{0.0, 0.0, 2.0};     // m
  std::optional<Eigen::Vector3d> goal;      // m; unset: random in the bounds
  double min_goal_distance = 8.0;           // m, for random goals
  double radius = 0.3;                      // m
  double mass = 1.0;                        // kg
  Eigen::Vector3d friction{0.3, 0.3, 0.3};  // theta per axis, 1/s (the lower end when drawn)
  // Set: each episode draws theta per axis uniformly in [friction, friction_max].
  std::optional<Eigen::Vector3d> friction_max;
  // Set: the episode's true theta, 1/s, instead of one drawn (planners still see the range).
  std::optional<Eigen::Vector3d> true_friction;
  double beta = 1.0;  // m/s^2 per unit action
};

// What the range sensor's rays are cast against.
enum class SensorSource {
  kSpheres,  // the obstacle spheres themselves, exactly (the default: cheap, no voxel error)
  kMap,      // the OctoMap's occupied voxels (the seed's sensor; keeps the map in step for it)
};

struct SensorConfig {
  int rays = 26;        // directions spread over the sphere
  double range = 10.0;  // m
  SensorSource source = SensorSource::kSpheres;
};

}  // namespace quadplan
