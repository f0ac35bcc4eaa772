// Sphere obstacles: random placement from an episode seed and their motions over time.
#pragma once

#include <Eigen/Core>
#include <cstdint>
#include <stdexcept>
#include <vector>

#include "world/random.hpp"
#include "world/variates.hpp"
#include "world/world_config.hpp"

namespace quadplan {

// One obstacle's complete state; advancing it needs nothing else, so episodes are independent.
struct Obstacle {
  Eigen::Vector3d center = Eigen::Vector3d::Zero();    // m
  Eigen::Vector3d velocity = Eigen::Vector3d::Zero();  // m/s
  double radius = 1.0;                                 // m
  Motion motion;                                       // every parameter set (none left to draw)

  bool moves() const { return !std::holds_alternative<StaticMotion>(motion); }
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
// The same with the draws taken from `variates` (SeededVariates(episode_seed) gives the above);
// the episode seed still names the random walks' noise streams.
EpisodeLayout make_layout(const WorldConfig& world, const VehicleConfig& vehicle,
                          std::uint64_t episode_seed, Variates& variates);

// Advances one obstacle by `dt` seconds; it never leaves `bounds` (it reflects off them).
void advance(Obstacle& obstacle, const Bounds& bounds, double dt);

// The obstacle as a placed sphere that flies exactly the same from t = 0: its motion with every
// drawn value written out (an orbit's centre is its anchor).
PlacedObstacle placed_at_start(const Obstacle& obstacle);

}  // namespace quadplan
