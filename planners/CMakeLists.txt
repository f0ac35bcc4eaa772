add_library(quadplan_planners
  registry.cpp
  learned_params.cpp
  model_view.cpp
  friction_estimator.cpp
  opd.cpp
  mcts.cpp
  robust.cpp
  hover.cpp
  greedy.cpp
  uniform.cpp
  plugin.cpp
  process.cpp
  child_process.cpp
  python_record.cpp)
target_link_libraries(quadplan_planners PUBLIC quadplan_agents PRIVATE ${CMAKE_DL_LIBS})
# The plugin ABI's C header, for users' planners: #include <quadplan/planner_plugin.h>.
target_include_directories(quadplan_planners PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
install(FILES include/quadplan/planner_plugin.h DESTINATION include/quadplan COMPONENT plugin)

# The files training writes and reads back, without libtorch: built always, so the fuzzers and
# tests reach them.
add_library(quadplan_learning_files learning/checkpoint_file.cpp learning/checked_write.cpp)
target_link_libraries(quadplan_learning_files PUBLIC quadplan_agents nlohmann_json::nlohmann_json)

if(QUADPLAN_LEARNING)
  add_subdirectory(learning)
endif()
