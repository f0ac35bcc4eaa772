// The Bullet side of the world: the quadrotor as a dynamic sphere driven by the seed's linear
// friction model, and the obstacles as spheres Bullet never simulates. Collisions are not
// Bullet's business (FCL decides them, see collision_scene.hpp), so no pair is ever formed, and
// nothing in Bullet reads an obstacle between decisions: their poses are written at decisions
// only (sync_obstacles), which keeps them out of every physics step's broad-phase work.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "world/obstacles.hpp"

namespace quadplan {

struct VehicleState {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // m, world frame
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // m/s, world frame
};

class PhysicsScene {
 public:
  PhysicsScene(double physics_rate, double vehicle_radius, double vehicle_mass);
  ~PhysicsScene();
  PhysicsScene(const PhysicsScene&) = delete;
  PhysicsScene& operator=(const PhysicsScene&) = delete;

  // Starts an episode: the vehicle at rest at `start`, one collision object per obstacle.
  void reset(const Eigen::Vector3d& start, const std::vector<Obstacle>& obstacles);
  // One physics step of 1 / physics_rate seconds under F = m (beta u - theta v).
  void step(const Eigen::Vector3d& accel_command, const Eigen::Vector3d& friction);
  // Moves the obstacles' objects (and their broad-phase boxes) to `obstacles`: at decisions.
  void sync_obstacles(const std::vector<Obstacle>& obstacles);
  Eigen::Vector3d obstacle_position(std::size_t i) const;  // as of the last sync
  VehicleState vehicle() const;
  double dt() const { return dt_; }

 private:
  struct Bodies;
  double dt_;
  double vehicle_radius_;
  double vehicle_mass_;
  std::unique_ptr<Bodies> bodies_;
};

}  // namespace quadplan
