// The planner kinds, one row each: how a kind is built from its `planner:` section, the
// parameters it declares (agents/fields.hpp) and a one-line doc. Adding a planner: its file,
// which defines its row function; one line in the table of registry.cpp; one CMake line.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "agents/config_node.hpp"
#include "agents/fields.hpp"
#include "planners/planner.hpp"

namespace quadplan {

// What one planner may cost, from its parameters alone: checked against limits::kTreeBytes and
// limits::kEpisodeModelSteps (agents/scenario_limits.hpp) before anything runs.
struct PlannerCost {
  double model_steps = 0;  // planning-model steps one decision may simulate
  double tree_nodes = 0;   // search-tree nodes it may hold at once (its vectors' capacity)
  double node_bytes = 0;   // sizeof one node, the model's state included
  std::string field;       // the parameter that sets both ("budget", "depth"); empty: none

  double tree_bytes() const { return tree_nodes * node_bytes; }
};

struct PlannerKind {
  std::string kind;
  std::string doc;  // one line
  // Reads the section's parameters (each range checked) and builds the planner for a scenario
  // whose task.actions is `actions` (always kDiscrete unless continuous_actions); the caller
  // rejects the section's other keys (finish()).
  std::function<std::unique_ptr<Planner>(const ConfigNode& section, ActionSpace actions)> make;
  // Every parameter with its value, defaults filled in (`kind` and `label` not included).
  std::function<YAML::Node(const ConfigNode& section)> resolve;
  // Its cost at these parameters (read and checked as make does).
  std::function<PlannerCost(const ConfigNode& section)> cost;
  // The declared parameters, for the reference tables.
  std::function<std::vector<FieldDoc>()> parameters;
  bool needs_learning_module = false;  // built by planners/learning (libtorch), loaded at run time
  bool continuous_actions = false;  // can fly task.actions: continuous (Planner::decide_direction)
};

const std::vector<PlannerKind>& planner_registry();
std::vector<std::string> planner_kinds();

// Reads, checks and consumes the section (unknown fields throw InputError), for discrete actions
// (or `actions`). Without a section the default planner is `uniform` with its defaults.
std::unique_ptr<Planner> make_planner(const std::optional<ConfigNode>& section,
                                      ActionSpace actions = ActionSpace::kDiscrete);
// The same, for the scenario's task.actions (a kind that cannot command directions is refused
// there), checked against the scenario it will drive (Planner::check_scenario) and against the
// limits on its cost: the search trees of `threads` workers flying at once (one planner each)
// within limits::kTreeBytes, an episode's model steps (task.max_steps decisions) within
// limits::kEpisodeModelSteps. InputError names the parameter (or task.max_steps).
std::unique_ptr<Planner> make_planner(const std::optional<ConfigNode>& section,
                                      const Scenario& scenario, int threads = 1);
// The section's cost (the default planner's without one). Throws InputError as make_planner does.
PlannerCost planner_cost(const std::optional<ConfigNode>& section);
// make_planner's checks of that cost against the limits, without building the planner.
void check_planner_cost(const std::optional<ConfigNode>& section, const Scenario& scenario,
                        int threads = 1);
// The section as it runs: label (when given), kind and every parameter at its value. Throws
// InputError as make_planner does.
YAML::Node resolved_planner_section(const std::optional<ConfigNode>& section);
// Model steps of a full look-ahead to `depth` decisions (uniform, hybrid): 7 + 49 + ... + 7^depth.
double look_ahead_steps(int depth);
// The section's `params` for a planner outside quadplan (plugin, process), unchecked inside: an
// empty map when absent; anything but a map fails, saying where it goes ("handed to the plugin
// as JSON").
YAML::Node foreign_params(const ConfigNode& section, const std::string& handed_to);
// The name a planner goes by in tables: its section's `label`, else its kind.
std::string planner_label(const std::optional<ConfigNode>& section);

// A row for a planner whose parameters are the struct `Params` (with `void visit(FieldVisitor&)`,
// where fields depend on each other `void check(const ConfigNode& section) const`, and where it
// simulates or stores anything `PlannerCost cost() const`; without it the cost is nothing).
template <class Params>
PlannerKind declared_planner(std::string kind, std::string doc,
                             std::unique_ptr<Planner> (*build)(const Params&));

// The rows, each defined in its planner's file.
PlannerKind hover_planner();
PlannerKind greedy_planner();
PlannerKind uniform_planner();
PlannerKind opd_planner();
PlannerKind mcts_planner();
PlannerKind robust_planner();
// The learned kinds (planners/learned_params.cpp): parameters declared here, planners built by
// the learning module.
PlannerKind dqn_planner();
PlannerKind ppo_planner();
PlannerKind hybrid_planner();
PlannerKind plugin_planner();
PlannerKind process_planner();
PlannerKind python_planner();

// The learned planners (dqn, ppo, hybrid) live in planners/learning/, a module that links
// libtorch and is loaded only when one is asked for: the application installs the factory that
// loads it, and the module reads the section through planners/learned_params.hpp. Without a
// factory, those kinds are an InputError naming the section.
using PlannerFactory = std::unique_ptr<Planner> (*)(const ConfigNode& section);
void set_learned_planner_factory(PlannerFactory factory);

// The budget, gamma and deadline_ms of OPD (opd and robust share them).
struct OpdLimits;
void visit_opd_limits(FieldVisitor& v, OpdLimits& limits);

template <class Params>
PlannerKind declared_planner(std::string kind, std::string doc,
                             std::unique_ptr<Planner> (*build)(const Params&)) {
  PlannerKind row;
  row.kind = std::move(kind);
  row.doc = std::move(doc);
  row.make = [build](const ConfigNode& section, ActionSpace) {
    return build(read_params<Params>(section));
  };
  row.resolve = [](const ConfigNode& section) {
    return written_params(read_params<Params>(section));
  };
  row.cost = [](const ConfigNode& section) {
    if constexpr (requires(const Params& p) { p.cost(); }) {
      return read_params<Params>(section).cost();
    } else {
      read_params<Params>(section);
      return PlannerCost{};
    }
  };
  row.parameters = documented_params<Params>;
  return row;
}

}  // namespace quadplan
