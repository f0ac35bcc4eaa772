// Loads the learning module (libquadplan_learning.so, which links libtorch) the first time a
// learned planner or `quadplan train` needs it, so every other command starts without torch.
#pragma once

#include "planners/learning/learning.hpp"

namespace quadplan {

// Lets make_planner build dqn, ppo and hybrid sections through the module.
void install_learned_planners();

// The module's functions; throws std::runtime_error naming the file when it cannot be loaded.
// The file is looked for next to the running binary, or at $QUADPLAN_LEARNING_MODULE.
const learning::ModuleApi& learning_module();

}  // namespace quadplan
