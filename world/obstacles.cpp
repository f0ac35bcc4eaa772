#include "world/obstacles.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>
#include <vector>

namespace quadplan {
namespace {

// Streams of an episode's randomness, so that adding draws to one leaves the others unchanged.
constexpr std::uint64_t kLayoutStream = 1;
constexpr std::uint64_t kGoalStream = 2;
constexpr std::uint64_t kFrictionStream = 3;
constexpr std::uint64_t kWalkStreamBase = 1000;
constexpr int kGoalTries = 10000;

Eigen::Vector3d uniform_in(Rng& rng, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  return {rng.uniform(lo.x(), hi.x()), rng.uniform(lo.y(), hi.y()), rng.uniform(lo.z(), hi.z())};
}

Eigen::Vector3d random_unit(Rng& rng) {
  for (;;) {
    Eigen::Vector3d d(rng.normal(), rng.normal(), rng.normal());
    const double n = d.norm();
    if (n > 1e-9) return d / n;
  }
}

double draw(Rng& rng, const Range& range) {
  return range.lo == range.hi ? range.lo : rng.uniform(range.lo, range.hi);
}

// Sets up the motion-specific state of a sphere that starts at `obstacle.center`.
void init_motion(Obstacle& obstacle, const Bounds& bounds, const ObstacleFieldConfig& field,
                 Rng& rng, const std::optional<Eigen::Vector3d>& velocity) {
  const double orbit_radius = field.orbit_radius;
  obstacle.walk_time_constant = field.walk_time_constant;
  switch (obstacle.motion) {
    case MotionKind::kStatic:
      obstacle.velocity.setZero();
      break;
    case MotionKind::kLinear:
      obstacle.velocity = velocity ? *velocity : random_unit(rng) * obstacle.speed;
      obstacle.speed = obstacle.velocity.norm();
      break;
    case MotionKind::kOrbit: {
      // A circle around the spawn point; shrunk to the room there so it never leaves the bounds
      // (every point of it is within orbit_radius of the spawn point on each axis).
      const Eigen::Vector3d room_lo =
          obstacle.center - (bounds.min.array() + obstacle.radius).matrix();
      const Eigen::Vector3d room_hi =
          (bounds.max.array() - obstacle.radius).matrix() - obstacle.center;
      obstacle.anchor = obstacle.center;
      obstacle.orbit_radius =
          std::max(0.0, std::min({orbit_radius, room_lo.minCoeff(), room_hi.minCoeff()}));
      obstacle.axis_u = random_unit(rng);
      obstacle.axis_v = obstacle.axis_u.cross(random_unit(rng));
      if (obstacle.axis_v.norm() < 1e-6) obstacle.axis_v = obstacle.axis_u.unitOrthogonal();
      obstacle.axis_v.normalize();
      obstacle.phase = 0.0;
      obstacle.center = obstacle.anchor + obstacle.orbit_radius * obstacle.axis_u;
      obstacle.velocity = obstacle.speed * obstacle.axis_v;
      if (obstacle.orbit_radius <= 0) obstacle.velocity.setZero();
      break;
    }
    case MotionKind::kRandomWalk:
      obstacle.velocity = random_unit(rng) * obstacle.speed * rng.uniform();
      break;
  }
}

bool overlaps_any(const std::vector<Obstacle>& obstacles, const Eigen::Vector3d& c, double r) {
  for (const Obstacle& o : obstacles) {
    if ((o.center - c).norm() < o.radius + r) return true;
  }
  return false;
}

// The spheres placed so far, found by position: a hash grid with cells as wide as the largest
// random sphere's diameter, so that a new random sphere is tested against the spheres in its 27
// cells only (two spheres closer than the sum of their radii are at most one cell apart). Wider
// spheres (placed by hand) are tested always. Gives the same answers as overlaps_any().
class PlacementGrid {
 public:
  PlacementGrid(const Bounds& bounds, double largest_radius) : origin_(bounds.min) {
    // At most 2^20 cells an axis, so a cell's three indices pack into one 64-bit key.
    const double extent = (bounds.max - bounds.min).maxCoeff();
    // A hair wider than the diameter, so rounding in cell_of() cannot split a near pair.
    cell_ = std::max(2.0 * largest_radius * (1.0 + 1e-6), extent / double(1 << 20));
  }

  void add(const std::vector<Obstacle>& obstacles, std::size_t index) {
    const Obstacle& o = obstacles[index];
    if (2.0 * o.radius > cell_) {
      wide_.push_back(index);
    } else {
      cells_[key(cell_of(o.center))].push_back(index);
    }
  }

  // Whether a sphere (c, r) with 2r <= the cell width overlaps any added; counts the spheres
  // tested into `tests`.
  bool overlaps(const std::vector<Obstacle>& obstacles, const Eigen::Vector3d& c, double r,
                long long& tests) const {
    const auto hits = [&](std::size_t i) {
      ++tests;
      const Obstacle& o = obstacles[i];
      return (o.center - c).norm() < o.radius + r;
    };
    for (const std::size_t i : wide_) {
      if (hits(i)) return true;
    }
    const Eigen::Array3i mid = cell_of(c);
    for (int dx = -1; dx <= 1; ++dx) {
      for (int dy = -1; dy <= 1; ++dy) {
        for (int dz = -1; dz <= 1; ++dz) {
          const Eigen::Array3i at = mid + Eigen::Array3i(dx, dy, dz);
          if ((at < 0).any() || (at >= kCells).any()) continue;
          const auto found = cells_.find(key(at));
          if (found == cells_.end()) continue;
          for (const std::size_t i : found->second) {
            if (hits(i)) return true;
          }
        }
      }
    }
    return false;
  }

 private:
  static constexpr int kCells = (1 << 20) + 1;

  Eigen::Array3i cell_of(const Eigen::Vector3d& p) const {
    const Eigen::Array3d scaled = ((p - origin_) / cell_).array().floor();
    return scaled.max(0.0).min(double(kCells - 1)).cast<int>();
  }
  static std::uint64_t key(const Eigen::Array3i& at) {
    return (std::uint64_t(at.x()) << 42) | (std::uint64_t(at.y()) << 21) | std::uint64_t(at.z());
  }

  Eigen::Vector3d origin_;
  double cell_ = 1.0;
  std::unordered_map<std::uint64_t, std::vector<std::size_t>> cells_;
  std::vector<std::size_t> wide_;
};

// Reflects a coordinate and its velocity back into [lo, hi].
void reflect(double& x, double& v, double lo, double hi) {
  if (x < lo) {
    x = std::min(hi, 2 * lo - x);
    v = std::abs(v);
  } else if (x > hi) {
    x = std::max(lo, 2 * hi - x);
    v = -std::abs(v);
  }
}

}  // namespace

EpisodeLayout make_layout(const WorldConfig& world, const VehicleConfig& vehicle,
                          std::uint64_t seed) {
  EpisodeLayout layout;
  layout.start = vehicle.start;
  layout.friction = vehicle.friction;
  if (vehicle.friction_max) {
    Rng rng(seed, kFrictionStream);
    for (int a = 0; a < 3; ++a)
      layout.friction[a] = rng.uniform(vehicle.friction[a], (*vehicle.friction_max)[a]);
  }
  const Bounds& bounds = world.bounds;
  const ObstacleFieldConfig& field = world.obstacles;

  for (std::size_t i = 0; i < field.placed.size(); ++i) {
    const PlacedObstacle& spec = field.placed[i];
    Obstacle o;
    o.center = spec.center;
    o.radius = spec.radius;
    o.motion = spec.motion;
    o.speed = spec.speed;
    Rng rng(seed, kWalkStreamBase + i);
    init_motion(o, bounds, field, rng, spec.velocity);
    o.rng = Rng(seed, kWalkStreamBase + 500000 + i);
    layout.obstacles.push_back(o);
  }

  // Goal: uniform in the bounds, far enough from the start, clear of the placed spheres.
  if (vehicle.goal) {
    layout.goal = *vehicle.goal;
  } else {
    Rng rng(seed, kGoalStream);
    const Eigen::Vector3d lo = (bounds.min.array() + vehicle.radius).matrix();
    const Eigen::Vector3d hi = (bounds.max.array() - vehicle.radius).matrix();
    bool found = false;
    for (int t = 0; t < kGoalTries && !found; ++t) {
      layout.goal = uniform_in(rng, lo, hi);
      found = (layout.goal - layout.start).norm() >= vehicle.min_goal_distance &&
              !overlaps_any(layout.obstacles, layout.goal, vehicle.radius);
    }
    if (!found) {
      throw LayoutError("vehicle.min_goal_distance", "no free random goal at least " +
                                                         std::to_string(vehicle.min_goal_distance) +
                                                         " m from the start after " +
                                                         std::to_string(kGoalTries) + " tries");
    }
  }

  Rng rng(seed, kLayoutStream);
  PlacementGrid grid(bounds, field.radius.hi);
  for (std::size_t i = 0; i < layout.obstacles.size(); ++i) grid.add(layout.obstacles, i);
  long long tests = 0;  // tries and sphere tests spent, against kPlacementTests
  for (int k = 0; k < field.count; ++k) {
    bool placed = false;
    for (int t = 0; t < field.placement_tries && !placed; ++t) {
      if (++tests > kPlacementTests) {
        throw LayoutError("world.obstacles.count",
                          "could place only " + std::to_string(k) + " of " +
                              std::to_string(field.count) +
                              " spheres without overlap within the placement budget (" +
                              std::to_string(kPlacementTests) +
                              " sphere tests in all); use fewer or smaller obstacles, or a "
                              "larger box");
      }
      const double radius = draw(rng, field.radius);
      const Eigen::Vector3d lo = (bounds.min.array() + radius).matrix();
      const Eigen::Vector3d hi = (bounds.max.array() - radius).matrix();
      if ((lo.array() > hi.array()).any()) continue;  // this radius does not fit the box at all
      const Eigen::Vector3d c = uniform_in(rng, lo, hi);
      // An orbiting sphere sweeps its circle: keep the whole circle clear of start and goal.
      const double sweep = field.motion == MotionKind::kOrbit ? field.orbit_radius : 0.0;
      const double keep = radius + field.clearance + vehicle.radius + sweep;
      if ((c - layout.start).norm() < keep || (c - layout.goal).norm() < keep) continue;
      if (grid.overlaps(layout.obstacles, c, radius, tests)) continue;
      Obstacle o;
      o.center = c;
      o.radius = radius;
      o.motion = field.motion;
      o.speed = draw(rng, field.speed);
      init_motion(o, bounds, field, rng, std::nullopt);
      o.rng = Rng(seed, kWalkStreamBase + 1000000 + static_cast<std::uint64_t>(k));
      layout.obstacles.push_back(o);
      grid.add(layout.obstacles, layout.obstacles.size() - 1);
      placed = true;
    }
    if (!placed) {
      throw LayoutError("world.obstacles.count",
                        "could place only " + std::to_string(k) + " of " +
                            std::to_string(field.count) + " spheres without overlap after " +
                            std::to_string(field.placement_tries) +
                            " tries; use fewer or smaller obstacles, or a larger box");
    }
  }
  return layout;
}

void advance(Obstacle& o, const Bounds& bounds, double dt) {
  switch (o.motion) {
    case MotionKind::kStatic:
      return;
    case MotionKind::kOrbit: {
      if (o.orbit_radius <= 0) return;
      o.phase += o.speed / o.orbit_radius * dt;
      const double c = std::cos(o.phase), s = std::sin(o.phase);
      o.center = o.anchor + o.orbit_radius * (c * o.axis_u + s * o.axis_v);
      o.velocity = o.speed * (-s * o.axis_u + c * o.axis_v);
      return;
    }
    case MotionKind::kRandomWalk: {
      // Ornstein-Uhlenbeck velocity: relaxes to zero over `tau`, stationary spread speed / 2.
      const double tau = o.walk_time_constant;
      const double sigma = 0.5 * o.speed * std::sqrt(2.0 / tau);
      const double sqrt_dt = std::sqrt(dt);
      for (int a = 0; a < 3; ++a)
        o.velocity[a] += -o.velocity[a] / tau * dt + sigma * sqrt_dt * o.rng.normal();
      const double v = o.velocity.norm();
      if (v > o.speed) o.velocity *= o.speed / v;
      [[fallthrough]];
    }
    case MotionKind::kLinear:
      o.center += o.velocity * dt;
      for (int a = 0; a < 3; ++a) {
        reflect(o.center[a], o.velocity[a], bounds.min[a] + o.radius, bounds.max[a] - o.radius);
      }
      return;
  }
}

}  // namespace quadplan
