/* A plugin built for another ABI version: quadplan must refuse it (plugin_test.cpp). */
#include <quadplan/planner_plugin.h>

const quadplan_planner_api* quadplan_planner_plugin(void) {
  static const quadplan_planner_api api = {99, 0, 0, 0, 0, 0};
  return &api;
}
