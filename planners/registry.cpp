#include "planners/registry.hpp"

#include <map>

namespace quadplan {
namespace {

PlannerFactory& learned_factory() {
  static PlannerFactory factory = nullptr;
  return factory;
}

std::unique_ptr<Planner> make_learned(const ConfigNode& section) {
  if (learned_factory() == nullptr) {
    section.fail("learned planners need the learning module (quadplan built with libtorch)");
  }
  return learned_factory()(section);
}

const std::map<std::string, PlannerFactory>& registry() {
  static const std::map<std::string, PlannerFactory> factories = {
      {"hover", make_hover}, {"greedy", make_greedy}, {"uniform", make_uniform},
      {"opd", make_opd},     {"mcts", make_mcts},     {"robust", make_robust},
      {"dqn", make_learned}, {"ppo", make_learned},   {"hybrid", make_learned},
  };
  return factories;
}

}  // namespace

void set_learned_planner_factory(PlannerFactory factory) {
  learned_factory() = factory;
}

std::vector<std::string> learned_planner_kinds() {
  return {"dqn", "hybrid", "ppo"};
}

std::vector<std::string> planner_kinds() {
  std::vector<std::string> kinds;
  for (const auto& [kind, factory] : registry()) kinds.push_back(kind);
  return kinds;
}

std::unique_ptr<Planner> make_planner(const std::optional<ConfigNode>& section) {
  if (!section) return make_uniform(ConfigNode::root(YAML::Load("{}"), "<default planner>"));
  if (!section->is_map()) section->fail("expected a map with a `kind` field");
  std::set<std::string> kinds;
  for (const auto& [kind, factory] : registry()) kinds.insert(kind);
  const std::string kind = section->choice("kind", "uniform", kinds);
  section->string("label", kind);  // a name for tables (quadplan bench); no effect on planning
  std::unique_ptr<Planner> planner = registry().at(kind)(*section);
  section->finish();
  return planner;
}

std::unique_ptr<Planner> make_planner(const std::optional<ConfigNode>& section,
                                      const Scenario& scenario) {
  std::unique_ptr<Planner> planner = make_planner(section);
  planner->check_scenario(scenario);
  return planner;
}

std::string planner_label(const std::optional<ConfigNode>& section) {
  if (!section || !section->is_map()) return "uniform";
  const YAML::Node& node = section->yaml();
  if (node["label"] && node["label"].IsScalar()) return node["label"].Scalar();
  if (node["kind"] && node["kind"].IsScalar()) return node["kind"].Scalar();
  return "uniform";
}

}  // namespace quadplan
