// The symbol the application looks up after loading libquadplan_learning.so.
#include "planners/learning/learning.hpp"

extern "C" __attribute__((visibility("default"))) const quadplan::learning::ModuleApi*
quadplan_learning_module() {
  static const quadplan::learning::ModuleApi api{quadplan::learning::kModuleVersion,
                                                 quadplan::learning::train,
                                                 quadplan::learning::make_learned_planner};
  return &api;
}
