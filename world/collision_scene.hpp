// The collision authority: the vehicle's and the obstacles' spheres, FCL's broad-phase manager
// and FCL's narrow phase. Collision and clearance come from here, never from Bullet contacts.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <vector>

#include "world/obstacles.hpp"

namespace quadplan {

struct CollisionSceneConfig {
  // m: the broad phase holds each moving obstacle as a sphere this much larger, refitted only
  // when the obstacle has moved farther than this from where it was fitted (at 1 m/s and 100 Hz,
  // every 30th step; 0.1 m left refits at 40% of a 50-mover step); the narrow phase always tests
  // the exact spheres, so this changes cost, never an answer.
  double margin = 0.3;
};

class CollisionScene {
 public:
  explicit CollisionScene(const CollisionSceneConfig& config = {});
  ~CollisionScene();
  CollisionScene(const CollisionScene&) = delete;
  CollisionScene& operator=(const CollisionScene&) = delete;

  void reset(double vehicle_radius, const Eigen::Vector3d& vehicle,
             const std::vector<Obstacle>& obstacles);
  // Moves the vehicle and the obstacles to their current places; refits the broad phase for the
  // obstacles that left their margin.
  void update(const Eigen::Vector3d& vehicle, const std::vector<Obstacle>& obstacles);

  // Both answered once per update and then remembered.
  bool vehicle_collides() const;
  // Distance from the vehicle's surface to the nearest obstacle surface, m; 0 or less when they
  // touch, +infinity without obstacles.
  double clearance() const;

  // Broad-phase refits since reset (one per obstacle that left its margin): for tests.
  long long refits() const;

 private:
  struct Objects;
  CollisionSceneConfig config_;
  std::unique_ptr<Objects> objects_;
};

}  // namespace quadplan
