// A scenario file in memory: what to simulate, how many episodes, and which planner drives.
#pragma once

#include <cstdint>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include "agents/config_node.hpp"
#include "agents/task_config.hpp"
#include "world/random.hpp"
#include "world/world_config.hpp"

namespace quadplan {

struct Scenario {
  std::string name = "scenario";
  std::string file;  // where it was read from
  std::uint64_t seed = 1;
  int episodes = 10;
  // The episodes flown are first_episode, first_episode + 1, ... of `seed` (their seeds and
  // planner seeds), so one episode of a run can be flown alone (quadplan extract).
  std::int64_t first_episode = 0;
  WorldConfig world;
  VehicleConfig vehicle;
  TaskConfig task;
  SensorConfig sensor;
  // The planner section, kept as a node: the planner registry reads it (planners/registry.hpp).
  std::optional<ConfigNode> planner;
  // The `compare:` sections for `quadplan bench`, each a planner section with a unique `label`
  // (checked here); the registry reads the rest, as for `planner`. Empty when not given.
  std::vector<ConfigNode> compare;
  // "FILE:LINE" (or the --set text) of every field by key path (world.obstacles.count, ...;
  // the enclosing map's where the file leaves the field out), for checks made later.
  std::map<std::string, std::string> locations;

  // The seed of episode `index` of this scenario (counted from first_episode).
  std::uint64_t seed_of_episode(int index) const {
    return episode_seed(seed, static_cast<std::uint64_t>(first_episode + index));
  }
  // "FILE:LINE: key.path: message", for errors found after loading.
  std::string error_at(const std::string& key_path, const std::string& message) const;
};

// Loads and checks a scenario. `overrides` are "key.path=value" strings (the command's --set),
// applied before validation so they get the same checks as the file. Throws InputError.
Scenario load_scenario(const std::string& file, const std::vector<std::string>& overrides = {});

// The scenario with every default filled in, as YAML (what `quadplan validate` prints).
std::string resolved_yaml(const Scenario& scenario);

// Checks that one run of the scenario fits the budgets of agents/scenario_limits.hpp (map voxels,
// rows kept in memory, physics steps per episode, ...) before anything runs; `distance_map`:
// a planner builds the distance map (clearance: map). Throws InputError naming the field to
// change. load_scenario calls it (peeking at the planner sections); the runner again with the
// planners it built.
void check_resources(const Scenario& scenario, bool distance_map);

// Checks that every episode's random layout can be built (placement terminates, start and goal
// are free). Throws InputError naming the field to change.
void check_layouts(const Scenario& scenario);

}  // namespace quadplan
