// The learned planners' rows: their parameters read, resolved and documented here; the planners
// themselves built by the learning module, through the factory the application installs.
#include "planners/learned_params.hpp"

#include <filesystem>

#include "planners/registry.hpp"

namespace quadplan {
namespace fs = std::filesystem;

std::string ModelFile::absolute_path() const {
  return fs::absolute(fs::path(path)).lexically_normal().string();
}

void ModelFile::fail(const std::string& message) const {
  if (field) field->fail(message);
  throw InputError("model: " + message);
}

void HybridParams::visit(FieldVisitor& v) {
  v.integer("depth", depth, "decisions", closed(1, 4),
            "decisions expanded on the planning model before the network values the leaves "
            "(7^depth leaves per decision)");
  v.number("gamma", gamma, "", Limits{0, 1, "", false, true},
           "discount per decision; 0: the one the model was trained with");
  options.visit(v);
}

PlannerCost HybridParams::cost() const {
  return {look_ahead_steps(depth), 0.0, 0.0, "depth"};
}

namespace {

ModelFile read_model_file(const ConfigNode& section) {
  if (!section.has("model")) section.fail("missing field `model` (path of a trained model file)");
  const ConfigNode field = section.child("model");
  fs::path path(field.as_string());
  // A path in the file is relative to the file; one given with --set, to the working folder.
  if (path.is_relative() && !field.from_command_line()) {
    path = fs::path(section.file()).parent_path() / path;
  }
  return {path.lexically_normal().string(), field};
}

// read_params with the model file first (`model` is not a declared field: it is resolved
// against the scenario file's folder).
template <class Params>
Params read_learned(const ConfigNode& section) {
  Params params;
  params.model = read_model_file(section);
  ReadFields reader(section);
  params.visit(reader);
  return params;
}

PlannerFactory& learned_factory() {
  static PlannerFactory factory = nullptr;
  return factory;
}

// A learned kind's row: `model` first, then the fields of Params::visit.
template <class Params>
PlannerKind learned_row(const char* kind, const char* doc, const char* model_doc) {
  PlannerKind row;
  row.kind = kind;
  row.doc = doc;
  row.make = [](const ConfigNode& section, ActionSpace) {
    read_learned<Params>(section);  // checked before the module (and libtorch) loads
    if (learned_factory() == nullptr) {
      section.fail("learned planners need the learning module (quadplan built with libtorch)");
    }
    return learned_factory()(section);  // which reads it again through read_learned
  };
  row.resolve = [](const ConfigNode& section) {
    Params params = read_learned<Params>(section);
    YAML::Node map(YAML::NodeType::Map);
    map["model"] = params.model.absolute_path();
    WriteFields writer(map);
    params.visit(writer);
    return map;
  };
  row.cost = [](const ConfigNode& section) {
    if constexpr (requires(const Params& p) { p.cost(); }) {
      return read_learned<Params>(section).cost();
    } else {
      read_learned<Params>(section);
      return PlannerCost{};  // one network evaluation a decision, no model steps
    }
  };
  row.parameters = [model_doc] {
    std::vector<FieldDoc> rows = {{"", "model", "(required)", "", "a file path", model_doc}};
    Params params;
    DocFields docs;
    params.visit(docs);
    rows.insert(rows.end(), docs.rows.begin(), docs.rows.end());
    return rows;
  };
  row.needs_learning_module = true;
  return row;
}

}  // namespace

NetworkParams read_network_params(const ConfigNode& section) {
  return read_learned<NetworkParams>(section);
}

HybridParams read_hybrid_params(const ConfigNode& section) {
  return read_learned<HybridParams>(section);
}

void set_learned_planner_factory(PlannerFactory factory) {
  learned_factory() = factory;
}

PlannerKind dqn_planner() {
  return learned_row<NetworkParams>(
      "dqn", "acts greedily on a trained Q-network (planners/learning)",
      "a model file written by `quadplan train --algo dqn`, relative to the scenario file's "
      "folder, or to the working folder when given with --set");
}

PlannerKind ppo_planner() {
  return learned_row<NetworkParams>(
      "ppo", "acts on a trained PPO policy: its most likely action (planners/learning)",
      "a model file written by `quadplan train --algo ppo` (paths as for dqn)");
}

PlannerKind hybrid_planner() {
  return learned_row<HybridParams>(
      "hybrid", "uniform look-ahead scored by a trained network's values (planners/learning)",
      "a dqn or ppo model file (paths as for dqn): its max Q-value or its critic values the "
      "leaves");
}

}  // namespace quadplan
