cmake_minimum_required(VERSION 3.22)
project(quadplan VERSION 0.1 LANGUAGES C CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)

option(QUADPLAN_SANITIZE "Build with AddressSanitizer and UndefinedBehaviorSanitizer" OFF)
option(QUADPLAN_TESTS "Build the GoogleTest suite" ON)
option(QUADPLAN_BENCHMARKS "Build the Google Benchmark programs" ON)
option(QUADPLAN_LEARNING "Build the learned planners (libtorch), loaded by the tools at run time" ON)
option(QUADPLAN_PYTHON "Build the Python module (python/) when pybind11, Python 3 and numpy are found" ON)
option(QUADPLAN_FUZZ "Build the libFuzzer harnesses in tests/fuzz (clang only; see tools/fuzz)" OFF)
# Each library's sources compiled as batches of 8 (CMake's unity build): the headers they share
# (nlohmann/json, yaml-cpp, Eigen, libtorch) are parsed and their templates compiled once per
# batch, not once per file. Halves a cold build; an edit then recompiles its whole batch.
option(QUADPLAN_UNITY "Compile each library in batches of sources (faster cold builds)" OFF)
# Off by default so that a newer compiler's new warnings do not block a user; CI sets it.
option(QUADPLAN_WERROR "Make warnings errors in the project's own code (CI builds with ON)" OFF)
# The learning module links the project's static libraries into a shared object.
set(CMAKE_POSITION_INDEPENDENT_CODE ON)

add_compile_options(-Wall -Wextra)
if(QUADPLAN_WERROR)
  add_compile_options(-Werror)
endif()
if(QUADPLAN_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()
if(QUADPLAN_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "QUADPLAN_FUZZ=ON needs clang (libFuzzer), not ${CMAKE_CXX_COMPILER_ID}: "
                        "configure a fresh build folder with CC=clang CXX=clang++ (tools/fuzz does)")
  endif()
  # Debian's libtorch 1.13 headers do not compile with clang 14 in C++20 (std::vector of the
  # incomplete c10::IValue in ATen/core/List.h), so the learning module cannot be fuzzed yet.
  if(QUADPLAN_LEARNING)
    message(FATAL_ERROR "QUADPLAN_FUZZ=ON needs -DQUADPLAN_LEARNING=OFF: libtorch's headers do "
                        "not compile with clang 14 in C++20 (tools/fuzz sets it)")
  endif()
  # Coverage for libFuzzer and the sanitizers on every project library; only the harnesses link
  # libFuzzer itself (tests/fuzz/CMakeLists.txt).
  add_compile_options(-fsanitize=fuzzer-no-link,address,undefined -fno-omit-frame-pointer
                      -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
endif()

include(cmake/Dependencies.cmake)

set(CMAKE_UNITY_BUILD ${QUADPLAN_UNITY})
set(CMAKE_UNITY_BUILD_BATCH_SIZE 8)
add_subdirectory(world)
add_subdirectory(agents)
add_subdirectory(planners)
add_subdirectory(render)
add_subdirectory(tools)
if(QUADPLAN_PYTHON_BUILD)
  add_subdirectory(python)
endif()
# A test binary is one source file: nothing to batch.
set(CMAKE_UNITY_BUILD OFF)
add_subdirectory(examples)
if(QUADPLAN_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(QUADPLAN_FUZZ)
  add_subdirectory(tests/fuzz)
endif()
