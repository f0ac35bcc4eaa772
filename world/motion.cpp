#include "world/motion.hpp"

#include <cmath>
#include <numbers>

#include "world/world_config.hpp"

namespace quadplan {
namespace {

const double kLogSqrt2Pi = 0.5 * std::log(2 * std::numbers::pi);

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

void move_straight(MotionFrame f, double dt) {
  f.center += f.velocity * dt;
  for (int a = 0; a < 3; ++a) {
    reflect(f.center[a], f.velocity[a], f.bounds.min[a] + f.radius, f.bounds.max[a] - f.radius);
  }
}

}  // namespace

void LinearMotion::advance(MotionFrame frame, double dt) {
  move_straight(frame, dt);
}

void OrbitMotion::advance(MotionFrame frame, double dt) {
  const double r = *orbit_radius;
  if (r <= 0) return;
  phase += speed / r * dt;
  const double c = std::cos(phase), s = std::sin(phase);
  frame.center = anchor + r * (c * *axis_u + s * *axis_v);
  frame.velocity = speed * (-s * *axis_u + c * *axis_v);
}

void RandomWalkMotion::advance(MotionFrame frame, double dt) {
  // Stationary spread speed / 2.
  const double tau = time_constant;
  const double sigma = 0.5 * speed * std::sqrt(2.0 / tau);
  const double sqrt_dt = std::sqrt(dt);
  Eigen::Vector3d& v = frame.velocity;
  for (int a = 0; a < 3; ++a) {
    const double z = noise.normal();
    noise_log_density -= 0.5 * z * z + kLogSqrt2Pi;
    v[a] += -v[a] / tau * dt + sigma * sqrt_dt * z;
  }
  const double norm = v.norm();
  if (norm > speed) v *= speed / norm;
  move_straight(frame, dt);
}

Motion default_motion(MotionKind kind) {
  switch (kind) {
    case MotionKind::kLinear:
      return LinearMotion{};
    case MotionKind::kOrbit:
      return OrbitMotion{};
    case MotionKind::kRandomWalk:
      return RandomWalkMotion{};
    case MotionKind::kStatic:
      break;
  }
  return StaticMotion{};
}

}  // namespace quadplan
