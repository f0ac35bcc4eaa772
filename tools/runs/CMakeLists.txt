add_library(quadplan_tools_runs
  runner.cpp
  outputs.cpp
  result_table.cpp
  output_folder.cpp
  signal_cleanup.cpp
  run_record.cpp
  progress.cpp
  run_folder.cpp
  run_folder_reader.cpp
  run_folder_input.cpp
  run_writer.cpp
  extract_command.cpp
  learning_loader.cpp
  seed_option.cpp)
target_link_libraries(quadplan_tools_runs PUBLIC quadplan_planners nlohmann_json::nlohmann_json
  CLI11::CLI11 Threads::Threads ${CMAKE_DL_LIBS})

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

