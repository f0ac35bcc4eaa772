#include "planners/registry.hpp"

#include <filesystem>
#include <set>

namespace quadplan {
namespace {

PlannerFactory& learned_factory() {
  static PlannerFactory factory = nullptr;
  return factory;
}

// A learned kind: the module reads its section. Its resolved section is the section as given,
// with the model path made absolute, so that the run folder's copy finds the same file.
std::unique_ptr<Planner> make_learned(const ConfigNode& section) {
  if (learned_factory() == nullptr) {
    section.fail("learned planners need the learning module (quadplan built with libtorch)");
  }
  return learned_factory()(section);
}

PlannerKind learned_planner(const char* kind, const char* doc) {
  PlannerKind row;
  row.kind = kind;
  row.doc = doc;
  row.make = make_learned;
  row.resolve = [](const ConfigNode& section) {
    make_learned(section);  // the module checks the section (and marks its keys as read)
    YAML::Node map = YAML::Clone(section.yaml());
    map.remove("kind");
    map.remove("label");
    if (section.has("model") && section.child("model").is_scalar()) {
      const ConfigNode model = section.child("model");
      std::filesystem::path path(model.as_string());
      // As the module reads it: relative to the file, or (from --set) to the working folder.
      if (path.is_relative() && !model.from_command_line()) {
        path = std::filesystem::path(section.file()).parent_path() / path;
      }
      map["model"] = std::filesystem::absolute(path).lexically_normal().string();
    }
    return map;
  };
  row.parameters = [] { return std::vector<FieldDoc>{}; };  // not declared yet (the module's)
  row.needs_learning_module = true;
  return row;
}

}  // namespace

const std::vector<PlannerKind>& planner_registry() {
  static const std::vector<PlannerKind> rows = {
      hover_planner(),
      greedy_planner(),
      uniform_planner(),
      opd_planner(),
      mcts_planner(),
      robust_planner(),
      learned_planner("dqn", "acts greedily on a trained Q-network (planners/learning)"),
      learned_planner("ppo", "acts on a trained PPO policy (planners/learning)"),
      learned_planner("hybrid", "uniform look-ahead scored by a trained network's values"),
  };
  return rows;
}

void set_learned_planner_factory(PlannerFactory factory) {
  learned_factory() = factory;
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
