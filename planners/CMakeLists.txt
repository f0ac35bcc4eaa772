add_library(quadplan_planners
  registry.cpp
  hover.cpp
  greedy.cpp
  uniform.cpp)
target_link_libraries(quadplan_planners PUBLIC quadplan_agents)
