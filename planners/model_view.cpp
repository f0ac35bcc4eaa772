#include "planners/model_view.hpp"

namespace quadplan {

ModelOptions read_model_options(const ConfigNode& section) {
  ModelOptions options;
  options.clearance = section.choice("clearance", "spheres", {"spheres", "map"}) == "map"
                          ? ClearanceSource::kMap
                          : ClearanceSource::kSpheres;
  options.true_friction = section.choice("friction", "nominal", {"true", "nominal"}) == "true";
  return options;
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
