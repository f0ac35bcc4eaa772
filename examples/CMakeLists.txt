# Planners of a user's own, one of each kind quadplan takes; built and run by the tests
# (tests/planners/plugin_test.cpp, process_test.cpp; process_greedy.py needs no build). A plugin
# needs only the header quadplan/planner_plugin.h.
foreach(name hover greedy)
  add_library(quadplan_plugin_${name} MODULE plugin_${name}.c)
  target_include_directories(quadplan_plugin_${name} PRIVATE ${PROJECT_SOURCE_DIR}/planners/include)
  set_target_properties(quadplan_plugin_${name} PROPERTIES
    LIBRARY_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/examples C_STANDARD 11 C_VISIBILITY_PRESET hidden)
endforeach()
target_link_libraries(quadplan_plugin_greedy PRIVATE m)
# A process planner is any program; this one is in C.
add_executable(quadplan_process_hover process_hover.c)
set_target_properties(quadplan_process_hover PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/examples C_STANDARD 11)
