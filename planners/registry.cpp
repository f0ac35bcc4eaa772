#include "planners/registry.hpp"

#include <cmath>
#include <set>

#include "agents/scenario_limits.hpp"

namespace quadplan {

const std::vector<PlannerKind>& planner_registry() {
  static const std::vector<PlannerKind> rows = {
      hover_planner(),  greedy_planner(), uniform_planner(), opd_planner(),
      mcts_planner(),   robust_planner(), dqn_planner(),     ppo_planner(),
      hybrid_planner(), plugin_planner(), process_planner(), python_planner(),
  };
  return rows;
}

std::vector<std::string> planner_kinds() {
  std::vector<std::string> kinds;
  for (const PlannerKind& row : planner_registry()) kinds.push_back(row.kind);
  return kinds;
}

namespace {

const PlannerKind& row_of(const ConfigNode& section) {
  if (!section.is_map()) section.fail("expected a map with a `kind` field");
  const std::vector<std::string> kinds = planner_kinds();
  const std::string kind =
      section.choice("kind", "uniform", std::set<std::string>(kinds.begin(), kinds.end()));
  section.string("label", kind);  // a name for tables (quadplan bench); no effect on planning
  for (const PlannerKind& row : planner_registry()) {
    if (row.kind == kind) return row;
  }
  section.fail("no planner kind " + kind);  // not reached: choice() checked it
}

ConfigNode default_section() {
  return ConfigNode::root(YAML::Load("{}"), "<default planner>");
}

}  // namespace

std::unique_ptr<Planner> make_planner(const std::optional<ConfigNode>& given, ActionSpace actions) {
  const ConfigNode section = given ? *given : default_section();
  const PlannerKind& row = row_of(section);
  if (actions == ActionSpace::kContinuous && !row.continuous_actions) {
    const std::string message = "planner kind " + row.kind +
                                " commands the 7 discrete actions only; task.actions: continuous "
                                "takes a plugin, process or Python planner";
    if (given && section.has("kind")) section.child("kind").fail(message);
    section.fail(message);
  }
  std::unique_ptr<Planner> planner = row.make(section, actions);
  section.finish();
  return planner;
}

namespace {

std::string gib(double bytes) {
  return pretty_number(std::round(bytes / (1024.0 * 1024.0 * 1024.0) * 100.0) / 100.0) + " GiB";
}

// The cost's checks against the limits; `section` holds the planner's parameters.
void check_cost(const PlannerCost& cost, const ConfigNode& section, const Scenario& scenario,
                int threads) {
  // The parameter that sets the cost, else the section (its defaults): where the message points.
  const bool given = !cost.field.empty() && section.has(cost.field);
  const auto fail = [&](const std::string& message) {
    if (given) section.child(cost.field).fail(message);
    section.fail(message);
  };
  const std::string named = cost.field.empty() ? "its parameters" : "its " + cost.field;
  const std::string parameter =
      section.path().empty() ? cost.field : section.path() + "." + cost.field;
  const double bytes = threads * cost.tree_bytes();
  if (bytes > limits::kTreeBytes) {
    const std::string trees =
        threads == 1 ? "its search tree"
                     : std::to_string(threads) + " worker threads (--threads), a search tree each,";
    fail(trees + " may hold " + pretty_number(threads * cost.tree_nodes) + " nodes of " +
         pretty_number(cost.node_bytes) + " bytes: that needs " + gib(bytes) +
         ", more than the limit of " + gib(limits::kTreeBytes) + "; lower " + parameter +
         (threads == 1 ? "" : " or --threads"));
  }
  const double episode = cost.model_steps * scenario.task.max_steps;
  if (episode > limits::kEpisodeModelSteps) {
    const std::string message =
        "an episode would take up to " + pretty_number(episode) +
        " planning-model steps (task.max_steps " + std::to_string(scenario.task.max_steps) +
        " decisions * " + pretty_number(cost.model_steps) + " steps a decision, from " + named +
        "; limit " + pretty_number(limits::kEpisodeModelSteps) + "); lower task.max_steps" +
        (cost.field.empty() ? "" : " or " + parameter);
    if (given) section.child(cost.field).fail(message);
    throw InputError(scenario.error_at("task.max_steps", message));
  }
}

}  // namespace

std::unique_ptr<Planner> make_planner(const std::optional<ConfigNode>& section,
                                      const Scenario& scenario, int threads) {
  if (!section && scenario.task.actions == ActionSpace::kContinuous) {
    throw InputError(
        scenario.error_at("task.actions",
                          "continuous, but the scenario names no planner and the default (uniform) "
                          "commands the 7 discrete actions only; give a plugin, process or Python "
                          "planner"));
  }
  std::unique_ptr<Planner> planner = make_planner(section, scenario.task.actions);
  check_planner_cost(section, scenario, threads);
  planner->check_scenario(scenario);
  return planner;
}

void check_planner_cost(const std::optional<ConfigNode>& given, const Scenario& scenario,
                        int threads) {
  const ConfigNode section = given ? *given : default_section();
  check_cost(row_of(section).cost(section), section, scenario, threads);
}

PlannerCost planner_cost(const std::optional<ConfigNode>& given) {
  const ConfigNode section = given ? *given : default_section();
  return row_of(section).cost(section);
}

YAML::Node foreign_params(const ConfigNode& section, const std::string& handed_to) {
  const auto given = section.optional_child("params");
  if (!given) return YAML::Node(YAML::NodeType::Map);
  if (!given->is_map()) given->fail("expected a map (" + handed_to + ")");
  return YAML::Clone(given->yaml());
}

double look_ahead_steps(int depth) {
  double steps = 0.0, level = 1.0;
  for (int d = 0; d < depth; ++d) steps += level *= kActionCount;
  return steps;
}

YAML::Node resolved_planner_section(const std::optional<ConfigNode>& given) {
  const ConfigNode section = given ? *given : default_section();
  const PlannerKind& row = row_of(section);
  YAML::Node resolved(YAML::NodeType::Map);
  if (section.has("label")) resolved["label"] = section.child("label").as_string();
  resolved["kind"] = row.kind;
  for (const auto& item : row.resolve(section)) resolved[item.first] = item.second;
  section.finish();
  return resolved;
}

std::string planner_label(const std::optional<ConfigNode>& section) {
  if (!section || !section->is_map()) return "uniform";
  const YAML::Node& node = section->yaml();
  if (node["label"] && node["label"].IsScalar()) return node["label"].Scalar();
  if (node["kind"] && node["kind"].IsScalar()) return node["kind"].Scalar();
  return "uniform";
}

}  // namespace quadplan
