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
}

PlanningModel ModelView::root(const Observation& observation) {
  const PlanningContext& given = *observation.planning;
  const Eigen::Vector3d& p = observation.vehicle.position;
  const Eigen::Vector3d& v = observation.vehicle.velocity;
  if (options_.true_friction || given.friction_min == given.friction_max) {
    return PlanningModel(&given, p, v);
  }
  nominal_ = given;
  nominal_.friction = 0.5 * (given.friction_min + given.friction_max);
  nominal_.model = DiscreteModel::exact(nominal_.friction, given.beta, given.period);
  return PlanningModel(&nominal_, p, v);
}

}  // namespace quadplan
