// What a model-based planner plans on: the environment's planning context as it is, or a copy
// planning on the nominal friction (the midpoint of the scenario's range) when the planner is
// not told this episode's true value, and with its own reward inside the safety distance.
#pragma once

#include "agents/config_node.hpp"
#include "agents/environment.hpp"
#include "agents/fields.hpp"

namespace quadplan {

struct ModelOptions {
  ClearanceSource clearance = ClearanceSource::kSpheres;  // `clearance: spheres | map`
  bool true_friction = false;       // `friction: true | nominal`; the same when theta is fixed
  bool ramp_inside_safety = false;  // `inside_safety: zero | ramp`: the reward in the margin

  void visit(FieldVisitor& v);
};

// `clearance` alone, for planners that estimate the friction themselves (robust).
void visit_clearance(FieldVisitor& v, ClearanceSource& clearance);

class ModelView {
 public:
  explicit ModelView(const ModelOptions& options) : options_(options) {}
  // The root state to plan from; valid until the next call.
  PlanningModel root(const Observation& observation);
  const ModelOptions& options() const { return options_; }

 private:
  ModelOptions options_;
  // The context as this planner sees it (nominal friction, ramped margin), when not the given
  // one; reused: copying into it allocates nothing after the first call.
  PlanningContext own_;
};

}  // namespace quadplan
