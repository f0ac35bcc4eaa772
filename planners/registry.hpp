// Builds planners from the `planner:` section of a scenario.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "agents/config_node.hpp"
#include "planners/planner.hpp"

namespace quadplan {

// Reads, checks and consumes the section (unknown fields throw InputError). Without a section
// the default planner is `uniform` with its defaults.
std::unique_ptr<Planner> make_planner(const std::optional<ConfigNode>& section);
// The same, checked against the scenario it will drive (Planner::check_scenario).
std::unique_ptr<Planner> make_planner(const std::optional<ConfigNode>& section,
                                      const Scenario& scenario);
std::vector<std::string> planner_kinds();
// The name a planner goes by in tables: its section's `label`, else its kind.
std::string planner_label(const std::optional<ConfigNode>& section);

// One registry entry: each planner's file defines its factory.
using PlannerFactory = std::unique_ptr<Planner> (*)(const ConfigNode& section);
std::unique_ptr<Planner> make_hover(const ConfigNode& section);
std::unique_ptr<Planner> make_greedy(const ConfigNode& section);
std::unique_ptr<Planner> make_uniform(const ConfigNode& section);
std::unique_ptr<Planner> make_opd(const ConfigNode& section);
std::unique_ptr<Planner> make_mcts(const ConfigNode& section);
std::unique_ptr<Planner> make_robust(const ConfigNode& section);

// The learned planners (dqn, ppo, hybrid) live in planners/learning/, a module that links
// libtorch and is loaded only when one is asked for: the application installs the factory that
// loads it. Without one, those kinds are an InputError naming the section.
void set_learned_planner_factory(PlannerFactory factory);
std::vector<std::string> learned_planner_kinds();

// Reads `budget`, `gamma` and `deadline_ms` over the given defaults (opd and robust share them).
struct OpdLimits;
OpdLimits read_opd_limits(const ConfigNode& section, OpdLimits defaults);

}  // namespace quadplan
