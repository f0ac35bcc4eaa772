# libFuzzer harnesses (QUADPLAN_FUZZ=ON, clang only; the root CMakeLists.txt instruments the
# project libraries). Run them with tools/fuzz; tests/tools/cli/fuzz_regression_test.cpp replays
# their corpora and saved findings in the normal suite.

# quadplan_fuzzer(NAME LIBS...): fuzz_NAME from NAME.cpp.
function(quadplan_fuzzer name)
  add_executable(fuzz_${name} ${name}.cpp)
  target_link_libraries(fuzz_${name} PRIVATE ${ARGN})
  target_compile_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer,address,undefined)
endfunction()

quadplan_fuzzer(scenario quadplan_app)
quadplan_fuzzer(run_folder quadplan_app)
# checkpoint.json through its reader (planners/learning/checkpoint_file.hpp, torch-free): no
# model-file harness, since libtorch's headers do not build with clang 14 (see the root
# CMakeLists.txt).
quadplan_fuzzer(checkpoint quadplan_app quadplan_learning_files)
# bench.json and a run's summary.json as db, export and plot read them.
quadplan_fuzzer(results quadplan_app)
set(fuzzers fuzz_scenario fuzz_run_folder fuzz_checkpoint fuzz_results)
# What tools/fuzz builds: the harnesses and the libraries under them; not the quadplan binary or
# the learning module, which fuzzing does not need.
add_custom_target(quadplan_fuzzers DEPENDS ${fuzzers})
