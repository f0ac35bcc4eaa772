/* The smallest planner plugin: always hovers. Built by examples/CMakeLists.txt as
 * libquadplan_plugin_hover.so; `planner: {kind: plugin, library: .../libquadplan_plugin_hover.so}`
 * flies exactly what `planner: {kind: hover}` flies. */
#include <quadplan/planner_plugin.h>

static int planner_state; /* hover keeps nothing; create() must still return non-NULL */

static void* create(const char* params_json, char* error, size_t error_size) {
  (void)params_json, (void)error, (void)error_size;
  return &planner_state;
}

static void reset(void* planner, uint64_t seed) {
  (void)planner, (void)seed;
}

static int32_t decide(void* planner, const quadplan_observation* observation, char* error,
                      size_t error_size) {
  (void)planner, (void)observation, (void)error, (void)error_size;
  return 0; /* hover */
}

static int32_t decide_direction(void* planner, const quadplan_observation* observation,
                                double direction[3], char* error, size_t error_size) {
  (void)planner, (void)observation, (void)error, (void)error_size;
  direction[0] = direction[1] = direction[2] = 0.0; /* hover */
  return 0;
}

static void destroy(void* planner) {
  (void)planner;
}

const quadplan_planner_api* quadplan_planner_plugin(void) {
  static const quadplan_planner_api api = {
      QUADPLAN_PLANNER_ABI_VERSION, create, reset, decide, destroy, decide_direction};
  return &api;
}
