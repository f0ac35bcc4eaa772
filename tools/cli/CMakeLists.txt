# The command line over every room; tests link it to drive the commands in process.
add_library(quadplan_app
  commands.cpp
  usage.cpp
  schema_command.cpp
  train_command.cpp)
target_link_libraries(quadplan_app PUBLIC quadplan_tools_runs quadplan_tools_frames
  quadplan_tools_stress quadplan_tools_bench quadplan_tools_mpi)

# The learning module (libtorch) is not a dependency: quadplan loads it only for a learned planner,
# so `--target quadplan` (tools/demo) builds without it; the default target builds both.
add_executable(quadplan main.cpp)
target_link_libraries(quadplan PRIVATE quadplan_app)

