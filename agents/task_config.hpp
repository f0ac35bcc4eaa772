#pragma once

namespace quadplan {

// What a planner commands: one of the seed's 7 discrete actions, or an acceleration direction a
// with |a| <= 1 (the seed's model with beta * a), for planners outside quadplan.
enum class ActionSpace { kDiscrete, kContinuous };

// What the vehicle must do and how often it decides.
struct TaskConfig {
  double decision_rate = 5.0;    // Hz
  int max_steps = 150;           // decisions per episode
  double goal_tolerance = 0.5;   // m
  double safety_distance = 1.0;  // m; reward is 0 where clearance is below it (obs_d in the seed)
  ActionSpace actions = ActionSpace::kDiscrete;
};

}  // namespace quadplan
