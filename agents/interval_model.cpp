#include "agents/interval_model.hpp"

#include <algorithm>
#include <cmath>

namespace quadplan {
namespace {

// [a] * [b] for intervals.
void multiply(double a_lo, double a_hi, double b_lo, double b_hi, double& lo, double& hi) {
  const double p1 = a_lo * b_lo, p2 = a_lo * b_hi, p3 = a_hi * b_lo, p4 = a_hi * b_hi;
  lo = std::min({p1, p2, p3, p4});
  hi = std::max({p1, p2, p3, p4});
}

}  // namespace

void IntervalContext::set_theta_box(const Eigen::Vector3d& theta_min,
                                    const Eigen::Vector3d& theta_max) {
  at_theta_min = DiscreteModel::exact(theta_min, base->beta, base->period);
  at_theta_max = DiscreteModel::exact(theta_max, base->beta, base->period);
}

double IntervalModel::step(int action) {
  if (status_ == PlanningModel::Status::kCrashed) return 0.0;
  if (status_ == PlanningModel::Status::kReached) return 1.0;
  const IntervalContext& c = *context_;
  const DiscreteModel& small = c.at_theta_max;
  const DiscreteModel& large = c.at_theta_min;
  const Eigen::Vector3d& u = action_direction(action);
  for (int a = 0; a < 3; ++a) {
    // p+ = p + pv v + bp u,  v+ = vv v + bv u, each coefficient in [small, large] (all > 0).
    double pv_lo, pv_hi, vv_lo, vv_hi;
    multiply(small.pv[a], large.pv[a], v_lo_[a], v_hi_[a], pv_lo, pv_hi);
    multiply(small.vv[a], large.vv[a], v_lo_[a], v_hi_[a], vv_lo, vv_hi);
    double bp_lo, bp_hi, bv_lo, bv_hi;
    multiply(small.bp[a], large.bp[a], u[a], u[a], bp_lo, bp_hi);
    multiply(small.bv[a], large.bv[a], u[a], u[a], bv_lo, bv_hi);
    p_lo_[a] += pv_lo + bp_lo;
    p_hi_[a] += pv_hi + bp_hi;
    v_lo_[a] = vv_lo + bv_lo;
    v_hi_[a] = vv_hi + bv_hi;
  }
  t_ += c.base->period;

  const Bounds& inner = c.base->inner_bounds;
  if (!inner.contains(p_lo_) || !inner.contains(p_hi_)) {
    status_ = PlanningModel::Status::kCrashed;
    return 0.0;
  }
  const int near = proximity();
  if (near == 0) {
    status_ = PlanningModel::Status::kCrashed;
    return 0.0;
  }
  // The farthest point of the box from the goal, per axis.
  const Eigen::Vector3d far =
      (p_lo_ - c.base->goal).cwiseAbs().cwiseMax((p_hi_ - c.base->goal).cwiseAbs());
  const double worst = far.norm();
  if (worst <= c.base->goal_tolerance) status_ = PlanningModel::Status::kReached;
  return near == 2 ? 1.0 / (1.0 + worst) : 0.0;
}

int IntervalModel::proximity() const {
  const PlanningContext& c = *context_->base;
  if (c.clearance_source == ClearanceSource::kMap) {
    // The box's farthest point from its centre is half its diagonal away.
    const Eigen::Vector3d centre = 0.5 * (p_lo_ + p_hi_);
    const double clearance =
        c.map->distance(centre) - 0.5 * (p_hi_ - p_lo_).norm() - c.vehicle_radius;
    return clearance <= 0 ? 0 : (clearance < c.safety_distance ? 1 : 2);
  }
  const float lx = static_cast<float>(p_lo_.x()), ly = static_cast<float>(p_lo_.y()),
              lz = static_cast<float>(p_lo_.z());
  const float hx = static_cast<float>(p_hi_.x()), hy = static_cast<float>(p_hi_.y()),
              hz = static_cast<float>(p_hi_.z());
  const float t = static_cast<float>(t_), s = static_cast<float>(c.safety_distance);
  int contact = 0, unsafe = 0;
  for (std::size_t i = 0; i < c.reach.size(); ++i) {
    // Distance from the sphere's predicted centre to the nearest point of the box.
    const float x = c.cx[i] + c.vx[i] * t, y = c.cy[i] + c.vy[i] * t, z = c.cz[i] + c.vz[i] * t;
    const float dx = x - std::clamp(x, lx, hx);
    const float dy = y - std::clamp(y, ly, hy);
    const float dz = z - std::clamp(z, lz, hz);
    const float d2 = dx * dx + dy * dy + dz * dz;
    const float r = c.reach[i];
    contact += d2 <= r * r;
    unsafe += d2 < (r + s) * (r + s);
  }
  return contact > 0 ? 0 : (unsafe > 0 ? 1 : 2);
}

}  // namespace quadplan
