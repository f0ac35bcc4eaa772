#include "planners/registry.hpp"

#include <set>

namespace quadplan {

const std::vector<PlannerKind>& planner_registry() {
  static const std::vector<PlannerKind> rows = {
      hover_planner(),  greedy_planner(), uniform_planner(), opd_planner(),    mcts_planner(),
      robust_planner(), dqn_planner(),    ppo_planner(),     hybrid_planner(),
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

std::unique_ptr<Planner> make_planner(const std::optional<ConfigNode>& given) {
  const ConfigNode section = given ? *given : default_section();
  std::unique_ptr<Planner> planner = row_of(section).make(section);
  section.finish();
  return planner;
}

std::unique_ptr<Planner> make_planner(const std::optional<ConfigNode>& section,
                                      const Scenario& scenario) {
  std::unique_ptr<Planner> planner = make_planner(section);
  planner->check_scenario(scenario);
  return planner;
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
