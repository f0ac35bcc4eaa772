// The fields of a scenario file, each declared once (agents/fields.hpp): the reader, the
// resolved record (`quadplan validate`, a run folder's scenario.yaml) and the reference tables
// of scenarios/README.md (`quadplan schema --markdown`) all come from these functions.
#pragma once

#include "agents/fields.hpp"
#include "agents/scenario.hpp"

namespace quadplan {

void visit_fields(FieldVisitor& v, StaticMotion& motion);
void visit_fields(FieldVisitor& v, LinearMotion& motion);
void visit_fields(FieldVisitor& v, OrbitMotion& motion);
void visit_fields(FieldVisitor& v, RandomWalkMotion& motion);
void visit_fields(FieldVisitor& v, PlacedObstacle& obstacle);
void visit_fields(FieldVisitor& v, Bounds& bounds);
void visit_fields(FieldVisitor& v, ObstacleFieldConfig& obstacles);
void visit_fields(FieldVisitor& v, WorldConfig& world);
void visit_fields(FieldVisitor& v, VehicleConfig& vehicle);
void visit_fields(FieldVisitor& v, TaskConfig& task);
void visit_fields(FieldVisitor& v, SensorConfig& sensor);
// Every field but `planner` and `compare` (the planner registry declares those sections).
void visit_fields(FieldVisitor& v, Scenario& scenario);

}  // namespace quadplan
