#include "agents/episode_scenario.hpp"

#include <string>


namespace quadplan {

Scenario episode_scenario(const Scenario& run, int index) {
  if (index < 0 || index >= run.episodes) {
    throw InputError("--episode " + std::to_string(index) + ": the run has episodes 0 to " +
                     std::to_string(run.episodes - 1));
  }
  EpisodeLayout layout;
  try {
    layout = make_layout(run.world, run.vehicle, run.seed_of_episode(index));
  } catch (const LayoutError& e) {
    throw InputError(run.error_at(e.field(), e.what()));
  }
  return layout_scenario(run, index, layout,
                         run.name + "-episode-" + std::to_string(run.first_episode + index));
}

Scenario layout_scenario(const Scenario& run, std::int64_t index, const EpisodeLayout& layout,
                         std::string name) {
  Scenario s = run;
  s.name = std::move(name);
  s.episodes = 1;
  s.first_episode = run.first_episode + index;
  s.vehicle.start = layout.start;
  s.vehicle.goal = layout.goal;
  if (run.vehicle.friction_max) s.vehicle.true_friction = layout.friction;
  s.world.obstacles.count = 0;
  s.world.obstacles.placed.clear();
  for (const Obstacle& o : layout.obstacles) s.world.obstacles.placed.push_back(placed_at_start(o));
  return s;
}

}  // namespace quadplan
