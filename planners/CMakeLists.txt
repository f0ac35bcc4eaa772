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

if(QUADPLAN_LEARNING)
  add_subdirectory(learning)
endif()
