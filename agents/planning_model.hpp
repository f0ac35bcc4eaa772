// What tree searches expand thousands of times per decision: the vehicle's exact discrete model
// among the obstacles as seen at decision time, predicted at constant velocity. A copyable value
// that allocates nothing and calls neither Bullet nor the map update.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "agents/quadrotor.hpp"
#include "world/occupancy_map.hpp"
#include "world/world_config.hpp"

namespace quadplan {

enum class ClearanceSource {
  kSpheres,  // the predicted obstacle spheres (moving ones extrapolated)
  kMap,      // the OctoMap distance map at decision time (static snapshot)
};

// Everything shared by all nodes of one decision's search. Spheres are kept as arrays of
// coordinates so the clearance loop vectorises.
struct PlanningContext {
  DiscreteModel model;                                        // built from `friction`
  Eigen::Vector3d friction = Eigen::Vector3d::Constant(0.3);  // this episode's true theta, 1/s
  // The range the scenario draws theta from (equal ends: fixed). Planners that are not told the
  // true value plan on its midpoint.
  Eigen::Vector3d friction_min = Eigen::Vector3d::Constant(0.3);
  Eigen::Vector3d friction_max = Eigen::Vector3d::Constant(0.3);
  double period = 0.2;  // s per step
  double beta = 1.0;    // m/s^2 per unit action
  Eigen::Vector3d goal = Eigen::Vector3d::Zero();
  double goal_tolerance = 0.5;   // m
  double safety_distance = 1.0;  // m
  Bounds inner_bounds;           // where the vehicle's centre may be (bounds shrunk by radius)
  ClearanceSource clearance_source = ClearanceSource::kSpheres;
  // A planner's choice, not the task's: inside the safety distance the seed's reward is 0, which
  // leaves a search no way to rank the ways out; ramped, it is the seed's reward scaled by
  // clearance / safety_distance, the walls' clearance counted as the spheres'.
  bool ramp_inside_safety = false;
  const OccupancyMap* map = nullptr;  // fresh distance map, for kMap
  double vehicle_radius = 0.3;        // m
  // Obstacles at decision time: centre, velocity, and radius grown by the vehicle's radius.
  // Single precision (micrometres at these scales) doubles the spheres tested per instruction.
  std::vector<float> cx, cy, cz, vx, vy, vz, reach;
};

class PlanningModel {
 public:
  enum class Status { kFlying, kReached, kCrashed };

  PlanningModel() = default;
  PlanningModel(const PlanningContext* context, const Eigen::Vector3d& p, const Eigen::Vector3d& v)
      : context_(context), p_(p), v_(v) {}

  // Holds `action` for one period; returns the seed's reward in [0, 1]. Once crashed (collision
  // or out of bounds) every reward is 0; once the goal is reached every reward is 1 (the episode
  // would end in success, the best possible outcome).
  double step(int action);

  // Surface-to-surface distance to the nearest obstacle now, m (<= 0 in contact).
  double clearance() const;

  const Eigen::Vector3d& position() const { return p_; }
  const Eigen::Vector3d& velocity() const { return v_; }
  double time() const { return t_; }  // s after the decision
  Status status() const { return status_; }
  bool terminal() const { return status_ != Status::kFlying; }
  // The reward of every step once terminal: 0 after a crash, 1 at the goal.
  double absorbing_reward() const { return status_ == Status::kReached ? 1.0 : 0.0; }
  // Moves this state's clock by `dt` s: a state predicted at the last decision, re-based on the
  // next decision's snapshot (tree reuse).
  void shift_time(double dt) { t_ += dt; }
  const PlanningContext& context() const { return *context_; }

 private:
  // 0 when in contact, 1 when within the safety distance, 2 when clear: no square roots.
  int proximity() const;

  const PlanningContext* context_ = nullptr;
  Eigen::Vector3d p_ = Eigen::Vector3d::Zero();
  Eigen::Vector3d v_ = Eigen::Vector3d::Zero();
  double t_ = 0.0;
  Status status_ = Status::kFlying;
};

}  // namespace quadplan
