include(GoogleTest)
find_package(GTest REQUIRED)

# quadplan_test(NAME SOURCE LIBS...): one test binary, its tests registered with ctest.
function(quadplan_test name source)
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE ${ARGN} GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    QUADPLAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    QUADPLAN_BINARY="$<TARGET_FILE:quadplan>")
  # Prefixed with the binary's name, so `ctest -R tools_` selects a binary's tests.
  gtest_discover_tests(${name} TEST_PREFIX "${name}." DISCOVERY_TIMEOUT 60)
endfunction()

quadplan_test(world_random_test world/random_test.cpp quadplan_world)
quadplan_test(world_obstacles_test world/obstacles_test.cpp quadplan_world)
quadplan_test(world_collision_scene_test world/collision_scene_test.cpp quadplan_world)
quadplan_test(world_distance_field_test world/distance_field_test.cpp quadplan_world quadplan_octomap)
quadplan_test(world_occupancy_map_test world/occupancy_map_test.cpp quadplan_world quadplan_octomap)
quadplan_test(world_world_test world/world_test.cpp quadplan_world)
quadplan_test(agents_scenario_test agents/scenario_test.cpp quadplan_agents)
quadplan_test(agents_quadrotor_test agents/quadrotor_test.cpp quadplan_agents)
quadplan_test(agents_environment_test agents/environment_test.cpp quadplan_agents)
quadplan_test(agents_planning_model_test agents/planning_model_test.cpp quadplan_agents)
quadplan_test(agents_interval_model_test agents/interval_model_test.cpp quadplan_agents)
quadplan_test(agents_limits_test agents/limits_test.cpp quadplan_agents quadplan_planners)
quadplan_test(planners_planners_test planners/planners_test.cpp quadplan_planners)
target_compile_definitions(planners_planners_test PRIVATE
  QUADPLAN_PLUGIN_HOVER="$<TARGET_FILE:quadplan_plugin_hover>"
  QUADPLAN_PROCESS_HOVER="$<TARGET_FILE:quadplan_process_hover>")
add_dependencies(planners_planners_test quadplan_plugin_hover quadplan_process_hover)
quadplan_test(planners_opd_tree_test planners/opd_tree_test.cpp quadplan_planners)
quadplan_test(planners_mcts_tree_test planners/mcts_tree_test.cpp quadplan_planners)
quadplan_test(planners_search_budget_test planners/search_budget_test.cpp quadplan_planners)
quadplan_test(planners_friction_estimator_test planners/friction_estimator_test.cpp quadplan_planners)
# A plugin for another ABI version, which quadplan must refuse.
add_library(quadplan_plugin_bad_abi MODULE planners/plugin_bad_abi.c)
target_include_directories(quadplan_plugin_bad_abi PRIVATE ${PROJECT_SOURCE_DIR}/planners/include)
add_library(quadplan_plugin_failing MODULE planners/plugin_failing.c)
target_include_directories(quadplan_plugin_failing PRIVATE ${PROJECT_SOURCE_DIR}/planners/include)
add_library(quadplan_plugin_v1 MODULE planners/plugin_v1.c)
target_include_directories(quadplan_plugin_v1 PRIVATE ${PROJECT_SOURCE_DIR}/planners/include)
quadplan_test(planners_plugin_test planners/plugin_test.cpp quadplan_planners)
target_compile_definitions(planners_plugin_test PRIVATE
  QUADPLAN_PLUGIN_HOVER="$<TARGET_FILE:quadplan_plugin_hover>"
  QUADPLAN_PLUGIN_GREEDY="$<TARGET_FILE:quadplan_plugin_greedy>"
  QUADPLAN_PLUGIN_BAD_ABI="$<TARGET_FILE:quadplan_plugin_bad_abi>"
  QUADPLAN_PLUGIN_FAILING="$<TARGET_FILE:quadplan_plugin_failing>"
  QUADPLAN_PLUGIN_V1="$<TARGET_FILE:quadplan_plugin_v1>")
add_dependencies(planners_plugin_test quadplan_plugin_hover quadplan_plugin_greedy quadplan_plugin_bad_abi
  quadplan_plugin_failing quadplan_plugin_v1)
quadplan_test(planners_process_test planners/process_test.cpp quadplan_planners)
target_compile_definitions(planners_process_test PRIVATE
  QUADPLAN_PLUGIN_GREEDY="$<TARGET_FILE:quadplan_plugin_greedy>"
  QUADPLAN_PROCESS_HOVER="$<TARGET_FILE:quadplan_process_hover>")
add_dependencies(planners_process_test quadplan_plugin_greedy quadplan_process_hover)
quadplan_test(tools_runner_test tools/runs/runner_test.cpp quadplan_tools_runs)
quadplan_test(tools_cli_test tools/cli/cli_test.cpp quadplan_app)
quadplan_test(tools_output_folder_test tools/runs/output_folder_test.cpp quadplan_tools_runs)
quadplan_test(tools_replay_test tools/runs/replay_test.cpp quadplan_tools_runs)
quadplan_test(tools_extract_test tools/runs/extract_test.cpp quadplan_tools_runs)
quadplan_test(tools_stress_test tools/stress/stress_test.cpp quadplan_tools_stress)
quadplan_test(tools_run_folder_test tools/runs/run_folder_test.cpp quadplan_tools_runs)
quadplan_test(tools_bench_test tools/bench/bench_test.cpp quadplan_tools_bench)
quadplan_test(tools_scale_test tools/cli/scale_test.cpp quadplan_app)
quadplan_test(tools_read_back_test tools/runs/read_back_test.cpp quadplan_tools_runs)
quadplan_test(tools_continuous_actions_test tools/cli/continuous_actions_test.cpp quadplan_app)
target_compile_definitions(tools_continuous_actions_test PRIVATE
  QUADPLAN_PLUGIN_GREEDY="$<TARGET_FILE:quadplan_plugin_greedy>"
  QUADPLAN_PLUGIN_FAILING="$<TARGET_FILE:quadplan_plugin_failing>"
  QUADPLAN_PLUGIN_V1="$<TARGET_FILE:quadplan_plugin_v1>")
add_dependencies(tools_continuous_actions_test quadplan_plugin_greedy quadplan_plugin_failing
  quadplan_plugin_v1)
# mpirun's ranks (under the sanitizers without the leak check: see the test).
if(QUADPLAN_HAVE_MPI)
  quadplan_test(tools_mpi_test tools/mpi/mpi_test.cpp quadplan_tools_mpi)
  target_compile_definitions(tools_mpi_test PRIVATE
    QUADPLAN_PLUGIN_GREEDY="$<TARGET_FILE:quadplan_plugin_greedy>")
  add_dependencies(tools_mpi_test quadplan_plugin_greedy)
endif()
quadplan_test(tools_plot_command_test tools/bench/plot_command_test.cpp quadplan_tools_bench PNG::PNG)
quadplan_test(tools_results_db_test tools/bench/results_db_test.cpp quadplan_tools_bench)
quadplan_test(tools_bench_page_test tools/bench/bench_page_test.cpp quadplan_tools_bench PNG::PNG)
quadplan_test(render_scene_renderer_test render/scene_renderer_test.cpp quadplan_render)
quadplan_test(render_video_writer_test render/video_writer_test.cpp quadplan_render)
quadplan_test(render_box_filter_test render/box_filter_test.cpp quadplan_render PkgConfig::OSMESA)
target_compile_definitions(render_box_filter_test PRIVATE GL_GLEXT_PROTOTYPES)
quadplan_test(render_text_overlay_test render/text_overlay_test.cpp quadplan_render)
quadplan_test(tools_render_cli_test tools/frames/render_cli_test.cpp quadplan_tools_frames PNG::PNG)
# Replays the fuzz harnesses' corpora and saved findings (tests/fuzz/, tests/data/fuzz/).
quadplan_test(tools_fuzz_regression_test tools/cli/fuzz_regression_test.cpp quadplan_app quadplan_learning_files)
if(QUADPLAN_LEARNING)
  # The only test binary linking libtorch (its start-up costs about a second); the CLI tests
  # reach the module through the quadplan binary.
  quadplan_test(planners_learning_test planners/learning/learning_test.cpp quadplan_learning)
  target_sources(planners_learning_test PRIVATE planners/learning/distil_test.cpp)
  quadplan_test(tools_learning_cli_test tools/cli/learning_cli_test.cpp quadplan_app)
endif()

# The Python module's unittest files, one ctest test each, run from the build tree as a user would
# (PYTHONPATH=build/python), in the venv tools/install-deps makes (build/venv: the pinned
# gymnasium and stable-baselines3 of python/requirements.txt over Debian's python3), but for
# no_gymnasium, which runs under Debian's python3 alone.
if(QUADPLAN_PYTHON_BUILD)
  set(QUADPLAN_TEST_VENV_PYTHON ${PROJECT_SOURCE_DIR}/build/venv/bin/python)
  if(NOT EXISTS ${QUADPLAN_TEST_VENV_PYTHON})
    message(WARNING "quadplan: no ${QUADPLAN_TEST_VENV_PYTHON} (tools/install-deps makes it): "
                    "the Python tests will fail")
  endif()
  foreach(name env vector_env module render learning gymnasium sb3 ompl no_gymnasium)
    set(interpreter ${QUADPLAN_TEST_VENV_PYTHON})
    if(name STREQUAL "no_gymnasium")
      set(interpreter ${Python3_EXECUTABLE})
    endif()
    add_test(NAME python_${name}
      COMMAND ${interpreter} -m unittest -v test_${name}
      WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}/python)
    set_tests_properties(python_${name} PROPERTIES ENVIRONMENT
      "PYTHONPATH=${CMAKE_BINARY_DIR}/python;QUADPLAN_SOURCE_DIR=${PROJECT_SOURCE_DIR};QUADPLAN_BINARY=$<TARGET_FILE:quadplan>;PYTHONDONTWRITEBYTECODE=1")
    # A skipped unittest shows as a skip, not a pass ("... skipped 'why'"): tools/test fails on it.
    set_tests_properties(python_${name} PROPERTIES SKIP_REGULAR_EXPRESSION "\\.\\.\\. skipped ")
  endforeach()
  # The PPO training test takes about a minute: started early, it does not end the run alone.
  set_tests_properties(python_sb3 PROPERTIES COST 1000)
endif()
quadplan_test(tools_input_hardening_test tools/cli/input_hardening_test.cpp quadplan_app)
quadplan_test(tools_resume_test tools/runs/resume_test.cpp quadplan_tools_runs)
quadplan_test(tools_stress_command_test tools/stress/stress_command_test.cpp quadplan_tools_stress PNG::PNG)
quadplan_test(tools_stress_estimator_test tools/stress/stress_estimator_test.cpp quadplan_tools_stress)
# tools/ rooms include only the rooms they link (tests/tools/layout_test.py).
find_program(QUADPLAN_PYTHON3 python3 REQUIRED)
add_test(NAME tools_layout_test
  COMMAND ${QUADPLAN_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/tools/layout_test.py ${PROJECT_SOURCE_DIR})
