#include "agents/planning_model.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace quadplan {

int PlanningModel::proximity() const {
  const PlanningContext& c = *context_;
  if (c.clearance_source == ClearanceSource::kMap) {
    const double clearance = c.map->distance(p_) - c.vehicle_radius;
    return clearance <= 0 ? 0 : (clearance < c.safety_distance ? 1 : 2);
  }
  // Smallest (distance^2 - reach^2) against contact and against the safety margin.
  const std::size_t n = c.reach.size();
  const float px = static_cast<float>(p_.x()), py = static_cast<float>(p_.y()),
              pz = static_cast<float>(p_.z()), t = static_cast<float>(t_),
              s = static_cast<float>(c.safety_distance);
  const float* cx = c.cx.data();
  const float* cy = c.cy.data();
  const float* cz = c.cz.data();
  const float* vx = c.vx.data();
  const float* vy = c.vy.data();
  const float* vz = c.vz.data();
  const float* reach = c.reach.data();
  int contact = 0, unsafe = 0;  // counts, not bools: integer sums vectorise
  for (std::size_t i = 0; i < n; ++i) {
    const float dx = px - (cx[i] + vx[i] * t);
    const float dy = py - (cy[i] + vy[i] * t);
    const float dz = pz - (cz[i] + vz[i] * t);
    const float d2 = dx * dx + dy * dy + dz * dz;
    const float r = reach[i];
    contact += d2 <= r * r;
    unsafe += d2 < (r + s) * (r + s);
  }
  return contact > 0 ? 0 : (unsafe > 0 ? 1 : 2);
}

double PlanningModel::step(int action) {
  if (status_ == Status::kCrashed) return 0.0;
  if (status_ == Status::kReached) return 1.0;
  const PlanningContext& c = *context_;
  c.model.step(p_, v_, action_direction(action));
  t_ += c.period;
  if (!c.inner_bounds.contains(p_)) {
    status_ = Status::kCrashed;
    return 0.0;
  }
  const int near = proximity();
  if (near == 0) {
    status_ = Status::kCrashed;
    return 0.0;
  }
  const double distance = (p_ - c.goal).norm();
  if (distance <= c.goal_tolerance) status_ = Status::kReached;
  if (!c.ramp_inside_safety) return near == 2 ? 1.0 / (1.0 + distance) : 0.0;
  // The ramp keeps the same margin from the box's walls as from the spheres.
  const Eigen::Vector3d to_walls = (p_ - c.inner_bounds.min).cwiseMin(c.inner_bounds.max - p_);
  const double margin = std::min(near == 2 ? c.safety_distance : clearance(), to_walls.minCoeff());
  return std::clamp(margin / c.safety_distance, 0.0, 1.0) / (1.0 + distance);
}

double PlanningModel::clearance() const {
  const PlanningContext& c = *context_;
  if (c.clearance_source == ClearanceSource::kMap) return c.map->distance(p_) - c.vehicle_radius;
  double best = std::numeric_limits<double>::infinity();
  for (std::size_t i = 0; i < c.reach.size(); ++i) {
    const Eigen::Vector3d center(c.cx[i] + c.vx[i] * t_, c.cy[i] + c.vy[i] * t_,
                                 c.cz[i] + c.vz[i] * t_);
    best = std::min(best, (p_ - center).norm() - c.reach[i]);
  }
  return best;
}

}  // namespace quadplan
