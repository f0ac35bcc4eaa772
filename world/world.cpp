#include "world/world.hpp"

#include <algorithm>
#include <cmath>

namespace quadplan {
namespace {

// Distance along the unit `d` from `p` to the surface of the sphere (c, r), or `none` when the
// ray misses it; 0 from inside it.
double ray_sphere(const Eigen::Vector3d& p, const Eigen::Vector3d& d, const Eigen::Vector3d& c,
                  double r, double none) {
  const Eigen::Vector3d m = c - p;
  const double outside = m.squaredNorm() - r * r;
  if (outside <= 0) return 0.0;
  const double along = m.dot(d);
  if (along <= 0) return none;  // behind, and p is outside
  const double disc = along * along - outside;
  if (disc < 0) return none;
  return along - std::sqrt(disc);
}

}  // namespace

World::World(const WorldConfig& world, const VehicleConfig& vehicle, const SensorConfig& sensor)
    : config_(world),
      vehicle_config_(vehicle),
      sensor_(sensor),
      physics_(world.physics_rate, vehicle.radius, vehicle.mass),
      map_(OccupancyMapConfig{world.bounds, world.map_resolution, world.map_max_distance,
                              world.map_distances}),
      ray_directions_(sphere_directions(sensor.rays)) {}

World::~World() = default;

void World::reset(const EpisodeLayout& layout) {
  obstacles_ = layout.obstacles;
  goal_ = layout.goal;
  friction_ = layout.friction;
  time_ = 0.0;
  physics_.reset(layout.start, obstacles_);
  collision_.reset(vehicle_config_.radius, layout.start, obstacles_);
  map_obstacles_ = obstacles_;
  map_built_ = false;
  map_stale_ = true;
  if (map_in_step()) bring_map_up_to_date();
  if (distance_map_enabled_) map_.refresh_distances();
}

void World::step(const Eigen::Vector3d& accel_command) {
  const double dt = physics_.dt();
  for (Obstacle& o : obstacles_) advance(o, config_.bounds, dt);
  physics_.step(accel_command, friction_);
  collision_.update(physics_.vehicle().position, obstacles_);
  time_ += dt;
}

void World::begin_decision(std::size_t k) {
  for (Obstacle& o : obstacles_) {
    if (auto* walk = std::get_if<RandomWalkMotion>(&o.motion)) walk->begin_interval(k);
  }
}

double World::noise_log_density() const {
  double sum = 0.0;
  for (const Obstacle& o : obstacles_) {
    if (const auto* walk = std::get_if<RandomWalkMotion>(&o.motion)) sum += walk->noise_log_density;
  }
  return sum;
}

void World::sync_map() {
  physics_.sync_obstacles(obstacles_);
  map_obstacles_.assign(obstacles_.begin(), obstacles_.end());  // same size: no allocation
  map_stale_ = true;
  if (!map_in_step()) return;
  bring_map_up_to_date();
  if (distance_map_enabled_) map_.refresh_distances();
}

void World::bring_map_up_to_date() const {
  if (!map_stale_) return;
  if (map_built_) {
    map_.update(map_obstacles_);
  } else {
    map_.reset(map_obstacles_);
    map_built_ = true;
  }
  map_stale_ = false;
}

const OccupancyMap& World::map() const {
  bring_map_up_to_date();
  return map_;
}

bool World::vehicle_in_bounds() const {
  return config_.bounds.contains(physics_.vehicle().position, vehicle_config_.radius);
}

void World::range_scan(std::span<double> out) const {
  const Eigen::Vector3d p = physics_.vehicle().position;
  const std::size_t n = std::min(ray_directions_.size(), out.size());
  if (sensor_.source == SensorSource::kMap) {
    const OccupancyMap& m = map();
    for (std::size_t i = 0; i < n; ++i) out[i] = m.cast_ray(p, ray_directions_[i], sensor_.range);
    return;
  }
  for (std::size_t i = 0; i < n; ++i) {
    double nearest = sensor_.range;
    for (const Obstacle& o : obstacles_) {
      nearest = std::min(nearest, ray_sphere(p, ray_directions_[i], o.center, o.radius, nearest));
    }
    out[i] = nearest;
  }
}

}  // namespace quadplan
