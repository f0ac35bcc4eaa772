add_library(quadplan_tools_stress
  stress.cpp
  failure_kinds.cpp
  stress_methods.cpp
  subset.cpp
  ast.cpp
  stress_shrink.cpp
  stress_command.cpp)
target_link_libraries(quadplan_tools_stress PUBLIC quadplan_tools_runs quadplan_tools_frames
  quadplan_tools_plots)
