// One episode of a run as a scenario of its own: what `quadplan extract` writes and what the
// stress search saves a failure as.
#pragma once

#include "agents/scenario.hpp"
#include "world/obstacles.hpp"

namespace quadplan {

// The scenario that flies exactly episode `index` of `run`: the layout drawn for it written out
// (start, goal, the true friction, every sphere placed with its motion's drawn values, count 0),
// one episode, first_episode = run.first_episode + index (so the planner draws the same
// numbers). Running it gives the same trajectory, hash for hash. Throws InputError when the
// index is not one of the run's or its layout cannot be built.
Scenario episode_scenario(const Scenario& run, int index);

// The scenario that flies `layout` as episode `index` of `run` (its seed: the planner's numbers
// and the random walks' noise), named `name`: the layout written out as episode_scenario does.
Scenario layout_scenario(const Scenario& run, std::int64_t index, const EpisodeLayout& layout,
                         std::string name);

}  // namespace quadplan
