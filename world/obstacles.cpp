#include "world/obstacles.hpp"

#include <Eigen/Geometry>
#include <algorithm>
#include <cmath>
#include <string>
#include <unordered_map>
#include <variant>
#include <vector>

namespace quadplan {
namespace {

// Random-walk noise streams: keys derived from the episode seed, not draws (a walk's noise is
// drawn as the episode runs).
constexpr std::uint64_t kPlacedNoiseStreamBase = kPlacedStreamBase + 500000;
constexpr std::uint64_t kRandomNoiseStreamBase = kPlacedStreamBase + 1000000;
constexpr int kGoalTries = 10000;

// The draws of one thing (a sphere, the goal, the friction) from its stream.
struct Draws {
  Variates& variates;
  std::uint64_t stream;
  int slot = 0;

  double uniform(DrawQuantity quantity, int offset = 0) {
    return variates.uniform({stream, slot, DrawQuantity(static_cast<int>(quantity) + offset)});
  }
  double uniform(DrawQuantity quantity, double lo, double hi) {
    return lo + (hi - lo) * uniform(quantity);
  }
  double normal(DrawQuantity quantity, int offset) {
    return variates.normal({stream, slot, DrawQuantity(static_cast<int>(quantity) + offset)});
  }
};

Eigen::Vector3d uniform_in(Draws& d, DrawQuantity first, const Eigen::Vector3d& lo,
                           const Eigen::Vector3d& hi) {
  const auto q = [&](int axis) { return DrawQuantity(static_cast<int>(first) + axis); };
  // A braced list is evaluated left to right: x, y, z.
  return {d.uniform(q(0), lo.x(), hi.x()), d.uniform(q(1), lo.y(), hi.y()),
          d.uniform(q(2), lo.z(), hi.z())};
}

Eigen::Vector3d random_unit(Draws& d, DrawQuantity first) {
  for (;;) {
    // Drawn z, y, x: the order g++ evaluated the arguments of the constructor call this replaced
    // (an unspecified order, so clang flew other episodes), kept so the episodes stay the same.
    const double z = d.normal(first, 2);
    const double y = d.normal(first, 1);
    const double x = d.normal(first, 0);
    const Eigen::Vector3d v(x, y, z);
    const double n = v.norm();
    if (n > 1e-9) return v / n;
  }
}

double draw(Draws& d, DrawQuantity quantity, const Range& range) {
  return range.lo == range.hi ? range.lo : d.uniform(quantity, range.lo, range.hi);
}

template <class... F>
struct Overloaded : F... {
  using F::operator()...;
};
// Spelt out: clang before 17 has no deduction of an aggregate's template arguments.
template <class... F>
Overloaded(F...) -> Overloaded<F...>;

// Sets up the motion of a sphere that starts at `obstacle.center`, drawing from `d` what the
// motion leaves unset; `noise_key` names a random walk's noise stream when it gives none.
void start_motion(Obstacle& obstacle, const Bounds& bounds, const ObstacleFieldConfig& field,
                  Draws& d, std::uint64_t noise_key) {
  std::visit(Overloaded{
                 [&](StaticMotion&) { obstacle.velocity.setZero(); },
                 [&](LinearMotion& m) {
                   if (!m.velocity) m.velocity = random_unit(d, DrawQuantity::kDirection) * m.speed;
                   obstacle.velocity = *m.velocity;
                   m.speed = m.velocity->norm();
                 },
                 [&](OrbitMotion& m) {
                   // A circle around the spawn point; shrunk to the room there so it never leaves
                   // the bounds (every point of it is within its radius of the spawn point on each
                   // axis).
                   const Eigen::Vector3d room_lo =
                       obstacle.center - (bounds.min.array() + obstacle.radius).matrix();
                   const Eigen::Vector3d room_hi =
                       (bounds.max.array() - obstacle.radius).matrix() - obstacle.center;
                   m.anchor = obstacle.center;
                   m.orbit_radius =
                       std::max(0.0, std::min({m.orbit_radius.value_or(field.orbit_radius),
                                               room_lo.minCoeff(), room_hi.minCoeff()}));
                   if (!m.axis_u || !m.axis_v) {
                     const Eigen::Vector3d u = random_unit(d, DrawQuantity::kDirection);
                     Eigen::Vector3d v = u.cross(random_unit(d, DrawQuantity::kSecondDirection));
                     if (v.norm() < 1e-6) v = u.unitOrthogonal();
                     m.axis_u = u;
                     m.axis_v = v.normalized();
                   }
                   const double c = std::cos(m.phase), s = std::sin(m.phase);
                   obstacle.center = m.anchor + *m.orbit_radius * (c * *m.axis_u + s * *m.axis_v);
                   obstacle.velocity = m.speed * (-s * *m.axis_u + c * *m.axis_v);
                   if (*m.orbit_radius <= 0) obstacle.velocity.setZero();
                 },
                 [&](RandomWalkMotion& m) {
                   m.time_constant = field.walk_time_constant;
                   if (!m.velocity) {
                     // Fraction first: g++'s order for the expression this replaced.
                     const double fraction = d.uniform(DrawQuantity::kSpeedFraction);
                     const Eigen::Vector3d direction = random_unit(d, DrawQuantity::kDirection);
                     m.velocity = direction * m.speed * fraction;
                   }
                   obstacle.velocity = *m.velocity;
                   if (!m.noise_seed) m.noise_seed = noise_key;
                   m.noise = Rng::from_key(*m.noise_seed);
                 },
             },
             obstacle.motion);
}

// The random spheres' motion at `speed`.
Motion field_motion(MotionKind kind, double speed) {
  Motion motion = default_motion(kind);
  std::visit(
      [&](auto& m) {
        if constexpr (requires { m.speed; }) m.speed = speed;
      },
      motion);
  return motion;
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

}  // namespace

EpisodeLayout make_layout(const WorldConfig& world, const VehicleConfig& vehicle,
                          std::uint64_t seed) {
  SeededVariates prior(seed);
  return make_layout(world, vehicle, seed, prior);
}

EpisodeLayout make_layout(const WorldConfig& world, const VehicleConfig& vehicle,
                          std::uint64_t seed, Variates& variates) {
  EpisodeLayout layout;
  layout.start = vehicle.start;
  layout.friction = vehicle.friction;
  if (vehicle.true_friction) {
    layout.friction = *vehicle.true_friction;
  } else if (vehicle.friction_max) {
    Draws d{variates, kFrictionStream};
    for (int a = 0; a < 3; ++a) {
      layout.friction[a] = d.uniform(DrawQuantity(static_cast<int>(DrawQuantity::kFrictionX) + a),
                                     vehicle.friction[a], (*vehicle.friction_max)[a]);
    }
  }
  const Bounds& bounds = world.bounds;
  const ObstacleFieldConfig& field = world.obstacles;

  for (std::size_t i = 0; i < field.placed.size(); ++i) {
    const PlacedObstacle& spec = field.placed[i];
    Obstacle o;
    o.center = spec.center;
    o.radius = spec.radius;
    o.motion = spec.motion;
    Draws d{variates, kPlacedStreamBase + i, static_cast<int>(i)};
    start_motion(o, bounds, field, d, Rng::key(seed, kPlacedNoiseStreamBase + i));
    layout.obstacles.push_back(o);
  }

  // Goal: uniform in the bounds, far enough from the start, clear of the placed spheres.
  if (vehicle.goal) {
    layout.goal = *vehicle.goal;
  } else {
    Draws d{variates, kGoalStream};
    const Eigen::Vector3d lo = (bounds.min.array() + vehicle.radius).matrix();
    const Eigen::Vector3d hi = (bounds.max.array() - vehicle.radius).matrix();
    bool found = false;
    for (int t = 0; t < kGoalTries && !found; ++t) {
      layout.goal = uniform_in(d, DrawQuantity::kGoalX, lo, hi);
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

  PlacementGrid grid(bounds, field.radius.hi);
  for (std::size_t i = 0; i < layout.obstacles.size(); ++i) grid.add(layout.obstacles, i);
  long long tests = 0;  // tries and sphere tests spent, against kPlacementTests
  for (int k = 0; k < field.count; ++k) {
    Draws d{variates, kLayoutStream, k};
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
      const double radius = draw(d, DrawQuantity::kRadius, field.radius);
      const Eigen::Vector3d lo = (bounds.min.array() + radius).matrix();
      const Eigen::Vector3d hi = (bounds.max.array() - radius).matrix();
      if ((lo.array() > hi.array()).any()) continue;  // this radius does not fit the box at all
      const Eigen::Vector3d c = uniform_in(d, DrawQuantity::kCentreX, lo, hi);
      // An orbiting sphere sweeps its circle: keep the whole circle clear of start and goal.
      const double sweep = field.motion == MotionKind::kOrbit ? field.orbit_radius : 0.0;
      const double keep = radius + field.clearance + vehicle.radius + sweep;
      if ((c - layout.start).norm() < keep || (c - layout.goal).norm() < keep) continue;
      if (grid.overlaps(layout.obstacles, c, radius, tests)) continue;
      Obstacle o;
      o.center = c;
      o.radius = radius;
      o.motion = field_motion(field.motion, draw(d, DrawQuantity::kSpeed, field.speed));
      start_motion(o, bounds, field, d,
                   Rng::key(seed, kRandomNoiseStreamBase + static_cast<std::uint64_t>(k)));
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
  std::visit(
      [&](auto& motion) {
        motion.advance({o.center, o.velocity, o.radius, bounds}, dt);
      },
      o.motion);
}

PlacedObstacle placed_at_start(const Obstacle& o) {
  PlacedObstacle placed{o.center, o.radius, o.motion};
  std::visit(Overloaded{
                 [](StaticMotion&) {},
                 [&](LinearMotion& m) { m.velocity = o.velocity; },
                 [&](OrbitMotion& m) { placed.center = m.anchor; },
                 [&](RandomWalkMotion& m) { m.velocity = o.velocity; },
             },
             placed.motion);
  return placed;
}

}  // namespace quadplan
