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

struct PlannerKind {
  std::string kind;
  std::string doc;  // one line
  // Reads the section's parameters (each range checked) and builds the planner; the caller
  // rejects the section's other keys (finish()).
  std::function<std::unique_ptr<Planner>(const ConfigNode& section)> make;
  // Every parameter with its value, defaults filled in (`kind` and `label` not included).
  std::function<YAML::Node(const ConfigNode& section)> resolve;
  // The declared parameters, for the reference tables.
  std::function<std::vector<FieldDoc>()> parameters;
  bool needs_learning_module = false;  // built by planners/learning (libtorch), loaded at run time
};

const std::vector<PlannerKind>& planner_registry();
std::vector<std::string> planner_kinds();

// Reads, checks and consumes the section (unknown fields throw InputError). Without a section
// the default planner is `uniform` with its defaults.
std::unique_ptr<Planner> make_planner(const std::optional<ConfigNode>& section);
// The same, checked against the scenario it will drive (Planner::check_scenario).
std::unique_ptr<Planner> make_planner(const std::optional<ConfigNode>& section,
                                      const Scenario& scenario);
// The section as it runs: label (when given), kind and every parameter at its value. Throws
// InputError as make_planner does.
YAML::Node resolved_planner_section(const std::optional<ConfigNode>& section);
// The name a planner goes by in tables: its section's `label`, else its kind.
std::string planner_label(const std::optional<ConfigNode>& section);

// A row for a planner whose parameters are the struct `Params` (with `void visit(FieldVisitor&)`
// and, where fields depend on each other, `void check(const ConfigNode& section) const`).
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
  row.make = [build](const ConfigNode& section) { return build(read_params<Params>(section)); };
  row.resolve = [](const ConfigNode& section) {
    return written_params(read_params<Params>(section));
  };
  row.parameters = documented_params<Params>;
  return row;
}

}  // namespace quadplan
