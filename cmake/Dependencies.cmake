# All third-party libraries, found once. See shared notes on Debian's quirks.
find_package(Threads REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(fcl 0.7 REQUIRED)
find_package(octomap REQUIRED)
find_package(dynamicEDT3D REQUIRED)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
# Off-screen GL: OSMesa directly, never libGL (shared notes, OSMesa pitfalls).
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
find_package(PNG REQUIRED)

# Bullet's own CMake config is broken on Debian (relative include path, missing
# BulletInverseDynamics): find the double-precision libraries directly.
find_path(BULLET_INCLUDE_DIR btBulletDynamicsCommon.h PATH_SUFFIXES bullet REQUIRED)
foreach(lib BulletDynamics BulletCollision LinearMath)
  find_library(BULLET_${lib}_LIBRARY ${lib}-float64 REQUIRED)
endforeach()
add_library(quadplan_bullet INTERFACE)
target_include_directories(quadplan_bullet SYSTEM INTERFACE ${BULLET_INCLUDE_DIR})
target_compile_definitions(quadplan_bullet INTERFACE BT_USE_DOUBLE_PRECISION)
target_link_libraries(quadplan_bullet INTERFACE
  ${BULLET_BulletDynamics_LIBRARY} ${BULLET_BulletCollision_LIBRARY} ${BULLET_LinearMath_LIBRARY})

# OctoMap's config exports include dirs as variables, not on the targets.
add_library(quadplan_octomap INTERFACE)
target_include_directories(quadplan_octomap SYSTEM INTERFACE ${OCTOMAP_INCLUDE_DIRS} ${DYNAMICEDT3D_INCLUDE_DIRS})
target_link_libraries(quadplan_octomap INTERFACE ${DYNAMICEDT3D_LIBRARIES} ${OCTOMAP_LIBRARIES})

if(QUADPLAN_LEARNING)
  # Torch's config adds -D_GLIBCXX_USE_CXX11_ABI=1 (matches g++ 12) and its own C++14 flag, which
  # our C++20 setting overrides.
  find_package(Torch REQUIRED)
endif()

# The Python module (python/): needs pybind11, Python 3's headers and, to run, numpy. Without
# them it is left out with a message, never an error. Not under the sanitizers: an ASan-built
# extension cannot load into an interpreter that was not built with ASan.
set(QUADPLAN_PYTHON_BUILD OFF)
if(QUADPLAN_PYTHON AND (QUADPLAN_SANITIZE OR QUADPLAN_FUZZ))
  message(STATUS "quadplan: the Python module is not built with the sanitizers")
elseif(QUADPLAN_PYTHON)
  # The first python3 on PATH that imports numpy: a pyenv or venv interpreter ahead of Debian's
  # may lack python3-numpy, which only Debian's own interpreter sees.
  if(NOT Python3_EXECUTABLE)
    string(REPLACE ":" ";" quadplan_path "$ENV{PATH}")
    foreach(dir IN LISTS quadplan_path)
      if(EXISTS "${dir}/python3")
        execute_process(COMMAND "${dir}/python3" -c "import numpy"
          RESULT_VARIABLE quadplan_no_numpy OUTPUT_QUIET ERROR_QUIET)
        if(quadplan_no_numpy EQUAL 0)
          set(Python3_EXECUTABLE "${dir}/python3")
          break()
        endif()
      endif()
    endforeach()
  endif()
  find_package(Python3 COMPONENTS Interpreter Development.Module)
  if(Python3_FOUND AND SKBUILD)
    # `pip install .` (pyproject.toml): pip's build environment holds pybind11, not numpy, which
    # pip installs beside the module.
    set(quadplan_no_numpy 0)
    find_package(pybind11 2.6 CONFIG QUIET)
  elseif(Python3_FOUND)
    # The module imports numpy: without it every test would fail at the import.
    execute_process(COMMAND "${Python3_EXECUTABLE}" -c "import numpy"
      RESULT_VARIABLE quadplan_no_numpy OUTPUT_QUIET ERROR_QUIET)
    find_package(pybind11 2.6 CONFIG QUIET)
  endif()
  if(Python3_FOUND AND pybind11_FOUND AND quadplan_no_numpy EQUAL 0)
    set(QUADPLAN_PYTHON_BUILD ON)
    message(STATUS "quadplan: Python module for ${Python3_EXECUTABLE} (pybind11 ${pybind11_VERSION})")
  elseif(Python3_FOUND AND pybind11_FOUND)
    message(STATUS "quadplan: no Python module: ${Python3_EXECUTABLE} cannot import numpy "
                   "(python3-numpy; or -DPython3_EXECUTABLE=... an interpreter that can)")
  else()
    message(STATUS "quadplan: no Python module (needs python3-dev, python3-numpy, pybind11-dev)")
  endif()
endif()
