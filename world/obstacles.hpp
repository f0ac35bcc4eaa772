// Sphere obstacles: random placement from an episode seed and their motions over time.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "world/random.hpp"
#include "world/world_config.hpp"

namespace quadplan {

// One obstacle's complete state; advancing it needs nothing else, so episodes are independent.
struct Obstacle {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();    // m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // m/s
  double radius = 1.0;                                 // m
  MotionKind motion = MotionKind::kStatic;
  double speed = 0.0;  // m/s: linear and orbit speed, random-walk cap
  // Orbit: circle around `anchor` spanned by `axis_u`, `axis_v`, at `phase` (rad).
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();
  Eigen::Vector3d axis_u = Eigen::Vector3d::UnitX();
  Eigen::Vector3d axis_v = Eigen::Vector3d::UnitY();
  double orbit_radius = 0.0;        // m
  double phase = 0.0;               // rad
  double walk_time_constant = 1.0;  // s, random walk's velocity relaxation time
  Rng rng;                          // random walk's own stream
};

// Where an episode starts: vehicle start and goal, and the obstacles at time 0.
struct EpisodeLayout {
  Eigen::Vector3d start = Eigen::Vector3d::Zero();
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  Eigen::Vector3d friction = Eigen::Vector3d::Constant(0.3);  // the vehicle's true theta, 1/s
  std::vector<Obstacle> obstacles;
};

// Why a layout could not be built; `field` is the scenario key path to blame.
class LayoutError : public std::runtime_error {
 public:
  LayoutError(std::string field, const std::string& message)
      : std::runtime_error(message), field_(std::move(field)) {}
  const std::string& field() const { return field_; }

 private:
  std::string field_;
};

// Sphere-overlap tests one layout may spend on random placement before it gives up: with the
// placement grid a layout of 10^4 spheres takes ~10^6 of them, and this is about a second.
inline constexpr long long kPlacementTests = 300000000;

// Draws the goal (when random) and the random spheres from `episode_seed`, and adds the listed
// ones. Gives up after a bounded number of tries (placement_tries per sphere, kPlacementTests
// in all) with LayoutError, never loops forever.
EpisodeLayout make_layout(const WorldConfig& world, const VehicleConfig& vehicle,
                          std::uint64_t episode_seed);

// Advances one obstacle by `dt` seconds; it never leaves `bounds` (it reflects off them).
void advance(Obstacle& obstacle, const Bounds& bounds, double dt);

}  // namespace quadplan
