# Performance benchmarks (Google Benchmark): build/bin/quadplan_perf.
find_package(benchmark REQUIRED)
add_executable(quadplan_perf benchmarks.cpp)
target_link_libraries(quadplan_perf PRIVATE quadplan_tools_runs quadplan_tools_frames
  benchmark::benchmark)
target_compile_definitions(quadplan_perf PRIVATE QUADPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
  QUADPLAN_PLUGIN_HOVER="$<TARGET_FILE:quadplan_plugin_hover>"
  QUADPLAN_PROCESS_HOVER="$<TARGET_FILE:quadplan_process_hover>")
add_dependencies(quadplan_perf quadplan_plugin_hover quadplan_process_hover)
