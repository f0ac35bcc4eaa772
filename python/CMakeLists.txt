# The Python module: the package python/quadplan/ with its C++ core _core, laid out in
# build/python/quadplan/ so that `PYTHONPATH=build/python python3 -c 'import quadplan'` works.
set(QUADPLAN_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/quadplan)

add_library(quadplan_python STATIC gym_env.cpp vector_env.cpp)
target_include_directories(quadplan_python PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(quadplan_python PUBLIC quadplan_app)

# NO_EXTRAS: no link-time optimisation (the static libraries under it are not built for it, so it
# only slowed the link) and no stripping.
pybind11_add_module(quadplan_python_core MODULE NO_EXTRAS module.cpp runs.cpp)
set_target_properties(quadplan_python_core PROPERTIES
  OUTPUT_NAME _core
  LIBRARY_OUTPUT_DIRECTORY ${QUADPLAN_PYTHON_DIR})
target_link_libraries(quadplan_python_core PRIVATE quadplan_python)
# Like the learning module: the project's static libraries stay private to this module.
target_link_options(quadplan_python_core PRIVATE -Wl,--exclude-libs,ALL)
if(QUADPLAN_LEARNING)
  add_dependencies(quadplan_python_core quadplan_learning_module)
  set(QUADPLAN_LEARNING_MODULE_FILE ${CMAKE_BINARY_DIR}/bin/libquadplan_learning.so)
else()
  set(QUADPLAN_LEARNING_MODULE_FILE "")
endif()

# The pure-Python part, copied (CMake copies it again when it changes), and where this build
# keeps the shipped scenarios and the learning module.
foreach(file __init__.py runs.py sb3.py)
  configure_file(quadplan/${file} ${QUADPLAN_PYTHON_DIR}/${file} COPYONLY)
endforeach()
file(WRITE ${CMAKE_BINARY_DIR}/python/build_paths.tmp
  "# Written by CMake: where this build's files are.\n"
  "SCENARIOS = \"${PROJECT_SOURCE_DIR}/scenarios\"\n"
  "LEARNING_MODULE = \"${QUADPLAN_LEARNING_MODULE_FILE}\"\n")
configure_file(${CMAKE_BINARY_DIR}/python/build_paths.tmp ${QUADPLAN_PYTHON_DIR}/_build.py COPYONLY)

# `pip install .` (pyproject.toml, scikit-build-core): the package as a wheel installs it, with
# the shipped scenarios and the learning module inside it (the .py files come from
# python/quadplan/ itself).
if(SKBUILD)
  install(TARGETS quadplan_python_core LIBRARY DESTINATION quadplan COMPONENT python)
  set(quadplan_installed_learning "")
  if(QUADPLAN_LEARNING)
    install(TARGETS quadplan_learning_module LIBRARY DESTINATION quadplan COMPONENT python)
    set(quadplan_installed_learning
        "os.path.join(os.path.dirname(__file__), \"libquadplan_learning.so\")")
  else()
    set(quadplan_installed_learning "\"\"")
  endif()
  file(WRITE ${CMAKE_BINARY_DIR}/python/installed_paths.py
    "# Written by CMake for the installed package: its files are inside it.\n"
    "import os\n"
    "SCENARIOS = os.path.join(os.path.dirname(__file__), \"scenarios\")\n"
    "LEARNING_MODULE = ${quadplan_installed_learning}\n")
  install(FILES ${CMAKE_BINARY_DIR}/python/installed_paths.py DESTINATION quadplan
          RENAME _build.py COMPONENT python)
  install(DIRECTORY ${PROJECT_SOURCE_DIR}/scenarios/ DESTINATION quadplan/scenarios
          COMPONENT python)
endif()
