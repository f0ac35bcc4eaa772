#include "world/world.hpp"

namespace quadplan {

World::World(const WorldConfig& world, const VehicleConfig& vehicle, const SensorConfig& sensor)
    : config_(world),
      vehicle_config_(vehicle),
      sensor_(sensor),
      physics_(world.physics_rate, vehicle.radius, vehicle.mass),
      map_(OccupancyMapConfig{world.bounds, world.map_resolution, world.map_max_distance}),
      ray_directions_(sphere_directions(sensor.rays)) {}

World::~World() = default;

void World::reset(const EpisodeLayout& layout) {
  obstacles_ = layout.obstacles;
  goal_ = layout.goal;
  friction_ = layout.friction;
  time_ = 0.0;
  physics_.reset(layout.start, obstacles_);
  collision_.reset(vehicle_config_.radius, layout.start, obstacles_);
  map_.reset(obstacles_);
  if (distance_map_enabled_) map_.refresh_distances();
}

void World::step(const Eigen::Vector3d& accel_command) {
  const double dt = physics_.dt();
  for (Obstacle& o : obstacles_) advance(o, config_.bounds, dt);
  physics_.step(accel_command, friction_, obstacles_);
  collision_.update(physics_.vehicle().position, obstacles_);
  time_ += dt;
}

void World::sync_map() {
  map_.update(obstacles_);
  if (distance_map_enabled_) map_.refresh_distances();
}

bool World::vehicle_in_bounds() const {
  return config_.bounds.contains(physics_.vehicle().position, vehicle_config_.radius);
}

void World::range_scan(std::span<double> out) const {
  const Eigen::Vector3d p = physics_.vehicle().position;
  for (std::size_t i = 0; i < ray_directions_.size() && i < out.size(); ++i) {
    out[i] = map_.cast_ray(p, ray_directions_[i], sensor_.range);
  }
}

}  // namespace quadplan
