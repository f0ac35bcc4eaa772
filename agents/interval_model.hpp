// An interval predictor of the quadrotor for an unknown friction theta in a box [lo, hi] per
// axis: it propagates a box of positions and velocities guaranteed to contain the true state for
// any theta in the box, and scores the box pessimistically (Leurent et al. 2020). Same shape as
// PlanningModel, so the OPD tree runs on either.
#pragma once

#include <Eigen/Core>

#include "agents/planning_model.hpp"

namespace quadplan {

// Per decision: the exact discretisation at both ends of the theta box, and the obstacles.
struct IntervalContext {
  const PlanningContext* base = nullptr;  // goal, obstacles, bounds, safety distance
  // Every coefficient of DiscreteModel decreases with theta: these are its ends.
  DiscreteModel at_theta_max;  // smallest coefficients
  DiscreteModel at_theta_min;  // largest coefficients

  void set_theta_box(const Eigen::Vector3d& theta_min, const Eigen::Vector3d& theta_max);
};

class IntervalModel {
 public:
  IntervalModel() = default;
  IntervalModel(const IntervalContext* context, const Eigen::Vector3d& p, const Eigen::Vector3d& v)
      : context_(context), p_lo_(p), p_hi_(p), v_lo_(v), v_hi_(v) {}

  // One period: the box of every state reachable with theta in the box. Reward: 0 if any point
  // of the box is within the safety distance, else 1 / (1 + farthest distance to the goal).
  // Crashed when any point could touch an obstacle or leave the bounds; reached when the whole
  // box is within the goal tolerance.
  double step(int action);

  bool terminal() const { return status_ != PlanningModel::Status::kFlying; }
  double absorbing_reward() const { return status_ == PlanningModel::Status::kReached ? 1.0 : 0.0; }
  PlanningModel::Status status() const { return status_; }
  const Eigen::Vector3d& position_min() const { return p_lo_; }
  const Eigen::Vector3d& position_max() const { return p_hi_; }
  const Eigen::Vector3d& velocity_min() const { return v_lo_; }
  const Eigen::Vector3d& velocity_max() const { return v_hi_; }
  double time() const { return t_; }

 private:
  // 0: some point of the box touches an obstacle; 1: within the safety distance; 2: clear.
  int proximity() const;

  const IntervalContext* context_ = nullptr;
  Eigen::Vector3d p_lo_ = Eigen::Vector3d::Zero(), p_hi_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_lo_ = Eigen::Vector3d::Zero(), v_hi_ = Eigen::Vector3d::Zero();
  double t_ = 0.0;
  PlanningModel::Status status_ = PlanningModel::Status::kFlying;
};

}  // namespace quadplan
