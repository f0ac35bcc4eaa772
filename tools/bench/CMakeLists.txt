add_library(quadplan_tools_bench
  bench_command.cpp
  bench_inputs.cpp
  bench_report.cpp
  bench_page.cpp
  plot_command.cpp
  ompl_format.cpp
  results_db.cpp
  merge_command.cpp)
find_package(SQLite3 REQUIRED)  # quadplan db: OMPL's benchmark database
target_link_libraries(quadplan_tools_bench PUBLIC quadplan_tools_runs quadplan_tools_frames
  quadplan_tools_plots SQLite::SQLite3)
