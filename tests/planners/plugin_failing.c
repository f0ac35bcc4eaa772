/* A plugin whose decide fails at decision 3 of every episode: the episode must end with
 * planner_error and the reason, and the next one start normally. Its decide_direction hovers,
 * then at decision 3 commands a direction that is not a number, which must end the episode so
 * too. */
#include <math.h>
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

static int32_t decide_direction(void* p, const quadplan_observation* o, double direction[3],
                                char* error, size_t error_size) {
  (void)p, (void)error, (void)error_size;
  direction[0] = o->step < 3 ? 0.0 : NAN;
  direction[1] = direction[2] = 0.0;
  return 0;
}

static void destroy(void* p) {
  (void)p;
}

const quadplan_planner_api* quadplan_planner_plugin(void) {
  static const quadplan_planner_api api = {
      QUADPLAN_PLANNER_ABI_VERSION, create, reset, decide, destroy, decide_direction};
  return &api;
}
