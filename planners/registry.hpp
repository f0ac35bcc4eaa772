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

// Reads `budget`, `gamma` and `deadline_ms` over the given defaults (opd and robust share them).
struct OpdLimits;
OpdLimits read_opd_limits(const ConfigNode& section, OpdLimits defaults);

}  // namespace quadplan
