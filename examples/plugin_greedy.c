/* A planner plugin that steers toward the goal, braking as it nears it: the action whose
 * direction best matches (goal - position) - brake * velocity. One parameter, `brake` (s,
 * default 1.5), from the section's `params`:
 *   planner: {kind: plugin, library: .../libquadplan_plugin_greedy.so, params: {brake: 1.5}}
 * It ignores the spheres: a planner for stress tests to break. With task.actions: continuous
 * (decide_direction) it flies that braked offset itself, shortened to length 1. */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include <quadplan/planner_plugin.h>

typedef struct {
  double brake; /* s */
} greedy;

/* The number after "brake": in the params' JSON text, if any (a real plugin would use a JSON
 * library; this one reads one flat number). */
static int read_brake(const char* json, double* brake) {
  const char* key = strstr(json, "\"brake\"");
  if (key == NULL) return 1;
  const char* colon = strchr(key, ':');
  char* end = NULL;
  if (colon == NULL) return 0;
  *brake = strtod(colon + 1, &end);
  return end != colon + 1;
}

static void* create(const char* params_json, char* error, size_t error_size) {
  double brake = 1.5;
  if (!read_brake(params_json, &brake) || !(brake >= 0.0)) {
    snprintf(error, error_size, "brake: must be a number >= 0 (s)");
    return NULL;
  }
  greedy* planner = malloc(sizeof *planner);
  if (planner == NULL) {
    snprintf(error, error_size, "out of memory");
    return NULL;
  }
  planner->brake = brake;
  return planner;
}

static void reset(void* planner, uint64_t seed) {
  (void)planner, (void)seed;
}

static int32_t decide(void* planner, const quadplan_observation* o, char* error,
                      size_t error_size) {
  (void)error, (void)error_size;
  const double brake = ((const greedy*)planner)->brake;
  double want[3];
  for (int a = 0; a < 3; ++a) want[a] = o->goal[a] - o->position[a] - brake * o->velocity[a];
  /* Actions 1 .. 6 accelerate along +x, -x, +y, -y, +z, -z: the largest component wins. */
  int32_t best = 0;
  double best_value = 0.0;
  for (int a = 0; a < 3; ++a) {
    if (fabs(want[a]) > best_value) {
      best_value = fabs(want[a]);
      best = 1 + 2 * a + (want[a] < 0 ? 1 : 0);
    }
  }
  return best;
}

static int32_t decide_direction(void* planner, const quadplan_observation* o, double direction[3],
                                char* error, size_t error_size) {
  (void)error, (void)error_size;
  const double brake = ((const greedy*)planner)->brake;
  double want[3];
  for (int a = 0; a < 3; ++a) want[a] = o->goal[a] - o->position[a] - brake * o->velocity[a];
  const double norm = sqrt(want[0] * want[0] + want[1] * want[1] + want[2] * want[2]);
  const double scale = norm > 1.0 ? norm : 1.0;
  for (int a = 0; a < 3; ++a) direction[a] = want[a] / scale;
  return 0;
}

static void destroy(void* planner) {
  free(planner);
}

const quadplan_planner_api* quadplan_planner_plugin(void) {
  static const quadplan_planner_api api = {
      QUADPLAN_PLANNER_ABI_VERSION, create, reset, decide, destroy, decide_direction};
  return &api;
}
