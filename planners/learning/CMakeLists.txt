# The learned planners and their training: the only code that includes libtorch. The tools load
# it at run time (libquadplan_learning.so next to the binary), so nothing else pays torch's
# start-up and build costs.
add_library(quadplan_learning STATIC
  networks.cpp
  encoding.cpp
  learned_planners.cpp
  module.cpp
  dqn.cpp
  ppo.cpp
  distil.cpp distil_labels.cpp)
target_link_libraries(quadplan_learning PUBLIC quadplan_planners quadplan_learning_files ${TORCH_LIBRARIES} nlohmann_json::nlohmann_json)

add_library(quadplan_learning_module MODULE module_entry.cpp)
set_target_properties(quadplan_learning_module PROPERTIES
  OUTPUT_NAME quadplan_learning
  LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
target_link_libraries(quadplan_learning_module PRIVATE quadplan_learning)
# The module carries its own copy of the project's static libraries; keep their symbols local
# so they never bind to the copy inside the executable that loads it.
target_link_options(quadplan_learning_module PRIVATE -Wl,--exclude-libs,ALL -Wl,--no-undefined)
