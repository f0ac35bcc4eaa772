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
  // Bullet under the friction model, refits FCL.
  void step(const Eigen::Vector3d& accel_command);

  // Brings the occupancy map (and, when enabled, the distance map) to the obstacles' current
  // places: called at the decision rate.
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
  const OccupancyMap& map() const { return map_; }

  // Range readings from the vehicle along the sensor's directions, m, into `out` (size rays).
  void range_scan(std::span<double> out) const;
  const std::vector<Eigen::Vector3d>& ray_directions() const { return ray_directions_; }

 private:
  WorldConfig config_;
  VehicleConfig vehicle_config_;
  SensorConfig sensor_;
  PhysicsScene physics_;
  CollisionScene collision_;
  OccupancyMap map_;
  std::vector<Eigen::Vector3d> ray_directions_;
  std::vector<Obstacle> obstacles_;
  Eigen::Vector3d goal_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d friction_ = Eigen::Vector3d::Zero();
  double time_ = 0.0;
  bool distance_map_enabled_ = false;
};

}  // namespace quadplan
