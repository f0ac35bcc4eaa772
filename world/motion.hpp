// How an obstacle moves: one struct per motion, each with its parameters (those a scenario may
// give; unset optionals are drawn from the episode seed when the layout is made), its state and
// its advance(). The scenario fields of each are declared in agents/scenario_fields.cpp.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <variant>
#include <vector>

#include "world/random.hpp"

namespace quadplan {

struct Bounds;

// The position and velocity a motion moves, and the box it stays in (its centre keeps within
// [min + radius, max - radius]).
struct MotionFrame {
  Eigen::Vector3d& center;    // m
  Eigen::Vector3d& velocity;  // m/s
  double radius;              // m
  const Bounds& bounds;
};

struct StaticMotion {
  void advance(MotionFrame, double) {}
};

// A straight line at constant velocity, reflected off the bounds.
struct LinearMotion {
  double speed = 0.0;                       // m/s, in a drawn direction when velocity is unset
  std::optional<Eigen::Vector3d> velocity;  // m/s at t = 0

  void advance(MotionFrame frame, double dt);
};

// A circle around the given centre (the anchor) spanned by axis_u and axis_v.
struct OrbitMotion {
  double speed = 0.0;                     // m/s along the circle
  std::optional<double> orbit_radius;     // m; unset: world.obstacles.orbit_radius, shrunk to fit
  std::optional<Eigen::Vector3d> axis_u;  // unit vectors spanning the circle; unset: drawn
  std::optional<Eigen::Vector3d> axis_v;
  double phase = 0.0;  // rad, where on the circle the sphere is at t = 0 (then its state)
  Eigen::Vector3d anchor = Eigen::Vector3d::Zero();  // m, state: the circle's centre

  void advance(MotionFrame frame, double dt);
};

// Ornstein-Uhlenbeck velocity, relaxing to zero over time_constant and capped at speed.
struct RandomWalkMotion {
  double speed = 0.0;                       // m/s, the cap
  std::optional<Eigen::Vector3d> velocity;  // m/s at t = 0; unset: drawn
  std::optional<std::uint64_t> noise_seed;  // the noise stream (Rng::from_key); unset: drawn
  // A stress search's choice (adaptive stress testing): per decision interval from t = 0, the
  // noise stream of that interval (Rng::from_key). Any stream's normals are the prior's, so a
  // chosen seed is a legal draw. Past the list the last stream goes on; empty: noise_seed's.
  std::vector<std::uint64_t> noise_seeds;
  double time_constant = 1.0;      // s, world.obstacles.walk_time_constant
  Rng noise = Rng();               // state: the stream noise_seed starts
  double noise_log_density = 0.0;  // state: sum of log N(z; 0, 1) over the normals drawn

  // At decision `k`: interval k's stream, where noise_seeds names one.
  void begin_interval(std::size_t k) {
    if (k < noise_seeds.size()) noise = Rng::from_key(noise_seeds[k]);
  }
  void advance(MotionFrame frame, double dt);
};

// The alternatives in the order of MotionKind and kMotionNames.
using Motion = std::variant<StaticMotion, LinearMotion, OrbitMotion, RandomWalkMotion>;
enum class MotionKind : std::size_t { kStatic, kLinear, kOrbit, kRandomWalk };
inline constexpr const char* kMotionNames[] = {"static", "linear", "orbit", "random_walk"};
static_assert(std::size(kMotionNames) == std::variant_size_v<Motion>);

inline MotionKind motion_kind(const Motion& motion) {
  return static_cast<MotionKind>(motion.index());
}
inline const char* motion_name(MotionKind kind) {
  return kMotionNames[static_cast<std::size_t>(kind)];
}
// Its speed parameter (a random walk's cap); 0 for static.
inline double speed_of(const Motion& motion) {
  return std::visit(
      [](const auto& m) {
        if constexpr (requires { m.speed; }) {
          return m.speed;
        } else {
          return 0.0;
        }
      },
      motion);
}
// A motion of `kind` with its parameters at their defaults.
Motion default_motion(MotionKind kind);

}  // namespace quadplan
