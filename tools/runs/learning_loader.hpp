// Loads the learning module (libquadplan_learning.so, which links libtorch) the first time a
// learned planner or `quadplan train` needs it, so every other command starts without torch.
#pragma once

#include <string>

#include "planners/learning/learning.hpp"

namespace quadplan {

// Lets make_planner build dqn, ppo and hybrid sections through the module.
void install_learned_planners();

// The module's functions; throws std::runtime_error naming the file when it cannot be loaded.
// The file is looked for at $QUADPLAN_LEARNING_MODULE, else at the path set below, else next to
// the running binary.
const learning::ModuleApi& learning_module();
// Where to find the module when the running binary is not quadplan's (the Python interpreter);
// takes effect only before the module is first loaded.
void set_learning_module_path(const std::string& path);

}  // namespace quadplan
