# The application library (runner, outputs, commands) so tests can drive it, and the binary.
add_library(quadplan_app
  runner.cpp
  outputs.cpp
  output_folder.cpp
  signal_cleanup.cpp
  progress.cpp
  bench_command.cpp
  render_command.cpp
  learning_loader.cpp
  train_command.cpp
  commands.cpp)
target_link_libraries(quadplan_app PUBLIC quadplan_planners quadplan_render nlohmann_json::nlohmann_json
  CLI11::CLI11 Threads::Threads ${CMAKE_DL_LIBS})

add_executable(quadplan main.cpp)
target_link_libraries(quadplan PRIVATE quadplan_app)
if(QUADPLAN_LEARNING)
  add_dependencies(quadplan quadplan_learning_module)
endif()

if(QUADPLAN_BENCHMARKS)
  find_package(benchmark REQUIRED)
  add_executable(quadplan_bench bench.cpp)
  target_link_libraries(quadplan_bench PRIVATE quadplan_app benchmark::benchmark)
  target_compile_definitions(quadplan_bench PRIVATE QUADPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
endif()
