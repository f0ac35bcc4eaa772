// The parameters of the learned planners (dqn, ppo, hybrid), declared here without libtorch: the
// application resolves and documents them without loading the learning module, and the module
// (planners/learning/learned_planners.cpp) reads them through these same declarations.
#pragma once

#include <optional>
#include <string>

#include "agents/config_node.hpp"
#include "agents/fields.hpp"
#include "planners/model_view.hpp"
#include "planners/registry.hpp"

namespace quadplan {

// `model`, the trained model file every learned kind requires. A path in the scenario file is
// relative to that file's folder, one given with --set to the working folder. FieldVisitor has
// no kind for text, so the learned rows read, write and document this one field themselves
// (learned_params.cpp); every other parameter goes through visit().
struct ModelFile {
  std::string path;                 // as read: relative to the scenario's folder, normalised
  std::optional<ConfigNode> field;  // where it was given, for messages about the file

  // The path written into a resolved section: absolute, so that a run folder's copy of the
  // section finds the same file.
  std::string absolute_path() const;
  // "FILE:LINE: planner.model: MESSAGE".
  [[noreturn]] void fail(const std::string& message) const;
};

// dqn and ppo: the action the network rates best. Nothing besides `model`.
struct NetworkParams {
  ModelFile model;

  void visit(FieldVisitor&) {}
};

// hybrid: a uniform look-ahead on the planning model whose leaves a dqn or ppo network values.
struct HybridParams {
  ModelFile model;
  int depth = 2;         // decisions expanded on the planning model before the network's value
  double gamma = 0.0;    // discount per decision; 0: the one the model was trained with
  ModelOptions options;  // clearance source, friction knowledge

  void visit(FieldVisitor& v);
  // The look-ahead's model steps (uniform's); the network values at most 7^depth leaves a decision.
  PlannerCost cost() const;
};

// Read and checked (InputError naming the field); the caller rejects the section's other keys.
NetworkParams read_network_params(const ConfigNode& section);
HybridParams read_hybrid_params(const ConfigNode& section);

}  // namespace quadplan
