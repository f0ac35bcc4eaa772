// The Bullet side of the world: the quadrotor as a dynamic sphere driven by the seed's linear
// friction model, and the obstacles as kinematic spheres. Collisions are not Bullet's business
// (FCL decides them, see collision_scene.hpp), so contacts are filtered out.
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

  // Starts an episode: the vehicle at rest at `start`, one kinematic body per obstacle.
  void reset(const Eigen::Vector3d& start, const std::vector<Obstacle>& obstacles);
  // One physics step of 1 / physics_rate seconds under F = m (beta u - theta v); the obstacles'
  // kinematic bodies are moved to `obstacles` (already advanced by the caller).
  void step(const Eigen::Vector3d& accel_command, const Eigen::Vector3d& friction,
            const std::vector<Obstacle>& obstacles);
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
