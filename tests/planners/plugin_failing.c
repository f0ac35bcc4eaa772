/* A plugin whose decide fails at decision 3 of every episode: the episode must end with
 * planner_error and the reason, and the next one start normally. */
#include <stdio.h>

#include <quadplan/planner_plugin.h>

static int planner;

static void* create(const char* params_json, char* error, size_t error_size) {
  (void)params_json, (void)error, (void)error_size;
  return &planner;
}

static void reset(void* p, uint64_t seed) {
  (void)p, (void)seed;
}

static int32_t decide(void* p, const quadplan_observation* o, char* error, size_t error_size) {
  (void)p;
  if (o->step < 3) return 0;
  snprintf(error, error_size, "lost my map");
  return -1;
}

static void destroy(void* p) {
  (void)p;
}

const quadplan_planner_api* quadplan_planner_plugin(void) {
  static const quadplan_planner_api api = {QUADPLAN_PLANNER_ABI_VERSION, create, reset, decide,
                                           destroy};
  return &api;
}
