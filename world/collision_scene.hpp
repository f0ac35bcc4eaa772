// The collision authority: the vehicle's and the obstacles' spheres in an FCL broad-phase
// manager. Collision and clearance come from here, never from Bullet contacts.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "world/obstacles.hpp"

namespace quadplan {

class CollisionScene {
 public:
  CollisionScene();
  ~CollisionScene();
  CollisionScene(const CollisionScene&) = delete;
  CollisionScene& operator=(const CollisionScene&) = delete;

  void reset(double vehicle_radius, const Eigen::Vector3d& vehicle,
             const std::vector<Obstacle>& obstacles);
  // Moves the vehicle and the obstacles to their current places and refits the broad phase.
  void update(const Eigen::Vector3d& vehicle, const std::vector<Obstacle>& obstacles);

  bool vehicle_collides() const;
  // Distance from the vehicle's surface to the nearest obstacle surface, m; 0 or less when they
  // touch, +infinity without obstacles.
  double clearance() const;

 private:
  struct Objects;
  std::unique_ptr<Objects> objects_;
};

}  // namespace quadplan
