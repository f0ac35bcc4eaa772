add_library(quadplan_planners
  registry.cpp
  model_view.cpp
  friction_estimator.cpp
  opd.cpp
  mcts.cpp
  robust.cpp
  hover.cpp
  greedy.cpp
  uniform.cpp)
target_link_libraries(quadplan_planners PUBLIC quadplan_agents)

# What training reads back, without libtorch: built always, so the fuzzers and tests reach it.
add_library(quadplan_learning_files learning/checkpoint_file.cpp)
target_link_libraries(quadplan_learning_files PUBLIC quadplan_agents nlohmann_json::nlohmann_json)

if(QUADPLAN_LEARNING)
  add_subdirectory(learning)
endif()
