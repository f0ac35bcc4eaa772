# The application library (runner, outputs, commands) so tests can drive it, and the binary.
add_library(quadplan_app
  runner.cpp
  outputs.cpp
  result_table.cpp
  output_folder.cpp
  signal_cleanup.cpp
  run_record.cpp
  progress.cpp
  bench_command.cpp
  render_command.cpp
  run_folder.cpp
  run_folder_reader.cpp
  run_folder_input.cpp
  run_writer.cpp
  merge_command.cpp
  schema_command.cpp
  extract_command.cpp
  stress.cpp
  stress_methods.cpp
  stress_shrink.cpp
  stress_command.cpp
  plot.cpp
  bench_report.cpp
  bench_page.cpp
  plot_command.cpp
  ompl_format.cpp
  results_db.cpp
  learning_loader.cpp
  train_command.cpp
  mpi_messages.cpp
  mpi_runner.cpp
  mpi_stress.cpp
  commands.cpp)
find_package(SQLite3 REQUIRED)  # quadplan db: OMPL's benchmark database
target_link_libraries(quadplan_app PUBLIC quadplan_planners quadplan_render nlohmann_json::nlohmann_json
  CLI11::CLI11 Threads::Threads ${CMAKE_DL_LIBS} SQLite::SQLite3)

# MPI (OpenMPI from Debian) spreads episodes over mpirun's ranks; without it quadplan runs alone.
find_package(MPI COMPONENTS CXX QUIET)
if(MPI_CXX_FOUND)
  target_link_libraries(quadplan_app PUBLIC MPI::MPI_CXX)
  target_compile_definitions(quadplan_app PRIVATE QUADPLAN_HAVE_MPI)
  set(QUADPLAN_HAVE_MPI ON PARENT_SCOPE)
else()
  message(STATUS "MPI not found: quadplan builds without mpirun support (install libopenmpi-dev)")
endif()

# The build's identity for run records, taken when CMake configures (reconfigure to refresh).
execute_process(COMMAND git rev-parse --short=12 HEAD WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  OUTPUT_VARIABLE QUADPLAN_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
execute_process(COMMAND git status --porcelain --untracked-files=no WORKING_DIRECTORY ${PROJECT_SOURCE_DIR}
  OUTPUT_VARIABLE QUADPLAN_GIT_CHANGES OUTPUT_STRIP_TRAILING_WHITESPACE ERROR_QUIET)
if(NOT QUADPLAN_GIT_REVISION)
  set(QUADPLAN_GIT_REVISION "unknown")
elseif(QUADPLAN_GIT_CHANGES)
  string(APPEND QUADPLAN_GIT_REVISION "-modified")
endif()
# Out of the unity batches: its definitions are its own, and they change with every commit.
set_source_files_properties(run_record.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON COMPILE_DEFINITIONS
  "QUADPLAN_VERSION=\"${PROJECT_VERSION}\";QUADPLAN_GIT_REVISION=\"${QUADPLAN_GIT_REVISION}\";QUADPLAN_BUILD_TYPE=\"${CMAKE_BUILD_TYPE}\";QUADPLAN_COMPILER=\"${CMAKE_CXX_COMPILER_ID} ${CMAKE_CXX_COMPILER_VERSION}\"")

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
