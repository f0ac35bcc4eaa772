// What the tests of planners from outside quadplan (plugin, process) share: sections read from
// text, and a scenario with moving spheres to fly them in.
#pragma once

#include <string>

#include "agents/config_node.hpp"
#include "agents/scenario.hpp"

namespace quadplan::testing {

inline ConfigNode section(const std::string& yaml) {
  return ConfigNode::root(YAML::Load(yaml), "test.yaml");
}

// Eight spheres on random walks between the start and the goal, 12 m apart.
inline Scenario moving_spheres(int max_steps) {
  Scenario s;
  s.vehicle.start = {-6, 0, 5};
  s.vehicle.goal = Eigen::Vector3d(6, 0, 5);
  s.task.max_steps = max_steps;
  s.world.obstacles.count = 8;
  s.world.obstacles.motion = MotionKind::kRandomWalk;
  s.world.obstacles.speed = {0.2, 0.8};
  return s;
}

}  // namespace quadplan::testing
