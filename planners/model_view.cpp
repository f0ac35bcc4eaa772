#include "planners/model_view.hpp"

namespace quadplan {

void visit_clearance(FieldVisitor& v, ClearanceSource& clearance) {
  v.choice("clearance", clearance,
           {{"spheres", ClearanceSource::kSpheres}, {"map", ClearanceSource::kMap}},
           "what the planning model's clearance is measured against: the obstacle spheres, or "
           "the distance map (the seed's improved planner; slow with moving obstacles)");
}

void ModelOptions::visit(FieldVisitor& v) {
  visit_clearance(v, clearance);
  v.choice("friction", true_friction, {{"nominal", false}, {"true", true}},
           "plan on the episode's true friction, or on the nominal one (the middle of "
           "vehicle.friction's range); the same when the friction is fixed");
  v.choice("inside_safety", ramp_inside_safety, {{"zero", false}, {"ramp", true}},
           "the planning model's reward inside task.safety_distance: the seed's 0, or ramp: the "
           "seed's reward times clearance / safety_distance, the box's walls kept at the same "
           "margin as the spheres, so that a search can rank the ways out (the episode's own "
           "rewards do not change)");
}

PlanningModel ModelView::root(const Observation& observation) {
  const PlanningContext& given = *observation.planning;
  const Eigen::Vector3d& p = observation.vehicle.position;
  const Eigen::Vector3d& v = observation.vehicle.velocity;
  const bool true_friction = options_.true_friction || given.friction_min == given.friction_max;
  if (true_friction && !options_.ramp_inside_safety) return PlanningModel(&given, p, v);
  own_ = given;
  own_.ramp_inside_safety = options_.ramp_inside_safety;
  if (!true_friction) {
    own_.friction = 0.5 * (given.friction_min + given.friction_max);
    own_.model = DiscreteModel::exact(own_.friction, given.beta, given.period);
  }
  return PlanningModel(&own_, p, v);
}

}  // namespace quadplan
