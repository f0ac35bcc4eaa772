// Making a failure minimal while it still fails, as Hypothesis shrinks and delta debugging
// (Zeller and Hildebrandt 2002) reduces: fewer spheres, then still ones, then round numbers.
#pragma once

#include <functional>

#include "agents/environment.hpp"
#include "agents/scenario.hpp"
#include "planners/planner.hpp"

namespace quadplan {

struct ShrinkResult {
  Scenario scenario;  // the smallest scenario found that still fails the same way
  int episodes = 0;   // flown while shrinking
  std::uint64_t trajectory_hash = 0;
  int obstacles = 0;
};

// `failing` flies one episode with every sphere placed (a layout_scenario) and ends in
// `outcome`. Drops spheres (delta debugging: halves first, then quarters, ... down to single
// spheres), then stops each remaining moving sphere, then rounds the numbers (centres and goal to
// 0.1 m, radii to 0.05 m, speeds and velocities to 0.1 m/s), keeping each step only where the
// episode still ends in `outcome`. A step whose scenario `loadable` refuses (a rounded goal just
// outside the bounds, say) is a step not taken. Flies at most `max_episodes`. `env` and `planner`
// are built for the scenario `failing` came from.
ShrinkResult shrink_failure(const Scenario& failing, Outcome outcome, int max_episodes,
                            Environment& env, Planner& planner,
                            const std::function<bool(const Scenario&)>& loadable);

}  // namespace quadplan
