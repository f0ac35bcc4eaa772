// The simulated world of one episode: the Bullet plant, the FCL collision scene and the OctoMap
// map, kept in step. One World per thread; reset() starts the next episode in place.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <span>
#include <vector>

#include "world/collision_scene.hpp"
#include "world/obstacles.hpp"
#include "world/occupancy_map.hpp"
#include "world/physics_scene.hpp"
#include "world/world_config.hpp"

namespace quadplan {

class World {
 public:
  World(const WorldConfig& world, const VehicleConfig& vehicle, const SensorConfig& sensor);
  ~World();

  void reset(const EpisodeLayout& layout);

  // Holds `accel_command` (m/s^2, beta u) for one physics step: moves the obstacles, steps
  // Bullet under the friction model, moves them in FCL (collision is decided every step).
  void step(const Eigen::Vector3d& accel_command);
  // Before decision k's physics steps: each random walk takes interval k's noise stream where
  // it names one (RandomWalkMotion::noise_seeds).
  void begin_decision(std::size_t k);
  // Sum of the random walks' noise log densities so far (RandomWalkMotion::noise_log_density).
  double noise_log_density() const;

  // At the decision rate: brings Bullet's obstacle poses and, where something reads it at
  // decisions (the distance map, or sensor.source: map), the occupancy map (and distance map)
  // to the obstacles' current places. Otherwise the map catches up when map() is next asked.
  void sync_map();
  // The distance map costs a full EDT build per episode; only planners that ask for it pay.
  void enable_distance_map(bool enabled) { distance_map_enabled_ = enabled; }
  bool distance_map_enabled() const { return distance_map_enabled_; }

  double time() const { return time_; }  // s since reset
  double physics_dt() const { return physics_.dt(); }
  VehicleState vehicle() const { return physics_.vehicle(); }
  const std::vector<Obstacle>& obstacles() const { return obstacles_; }
  const Eigen::Vector3d& goal() const { return goal_; }
  const Eigen::Vector3d& friction() const { return friction_; }  // this episode's true theta
  const VehicleConfig& vehicle_config() const { return vehicle_config_; }
  const WorldConfig& config() const { return config_; }

  bool vehicle_collides() const { return collision_.vehicle_collides(); }
  double clearance() const { return collision_.clearance(); }  // m, surface to surface
  bool vehicle_in_bounds() const;
  // Up to date as of the last sync_map() (or reset()).
  const OccupancyMap& map() const;
  // Whether sync_map() keeps the occupancy map in step (else only on demand).
  bool map_in_step() const { return distance_map_enabled_ || sensor_.source == SensorSource::kMap; }
  // Bullet's pose of obstacle i, m: as of the last sync_map() (or reset()).
  Eigen::Vector3d physics_obstacle_position(std::size_t i) const {
    return physics_.obstacle_position(i);
  }

  // Range readings from the vehicle along the sensor's directions, m, into `out` (size rays):
  // to the first sphere surface (sensor.source: spheres) or occupied voxel (map) on each ray.
  void range_scan(std::span<double> out) const;
  const std::vector<Eigen::Vector3d>& ray_directions() const { return ray_directions_; }

 private:
  WorldConfig config_;
  VehicleConfig vehicle_config_;
  SensorConfig sensor_;
  // The map as of `map_obstacles_` (the obstacles at the last sync or reset); brought there
  // lazily by map() when map_stale_ (nothing read it at decisions).
  void bring_map_up_to_date() const;

  PhysicsScene physics_;
  CollisionScene collision_;
  mutable OccupancyMap map_;
  mutable bool map_stale_ = true;
  mutable bool map_built_ = false;  // false: map_ needs reset(), not update()
  std::vector<Obstacle> map_obstacles_;
  std::vector<Eigen::Vector3d> ray_directions_;
  std::vector<Obstacle> obstacles_;
  Eigen::Vector3d goal_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d friction_ = Eigen::Vector3d::Zero();
  double time_ = 0.0;
  bool distance_map_enabled_ = false;
};

}  // namespace quadplan
