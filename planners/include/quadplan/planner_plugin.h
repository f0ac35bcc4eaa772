/* quadplan's planner plugin ABI, version 2: a planner of your own in a shared library that
 * quadplan loads with dlopen, for `run`, `bench` and `stress` like its built-in kinds:
 *
 *   planner: {kind: plugin, library: path/to/libmyplanner.so, params: {gain: 2}}
 *
 * The library exports one function, quadplan_planner_plugin(), returning a table of functions.
 * quadplan creates one planner per worker thread (never calls one planner from two threads at
 * once), resets it with each episode's seed and asks it for an action at every decision: one of
 * the 7 discrete actions (decide), or with the scenario's task.actions: continuous an
 * acceleration direction (decide_direction). Everything is plain C, so any language that can
 * export C functions can implement it. quadplan loads tables of version 1 (no decide_direction)
 * and 2, and refuses any other abi_version. docs/your-planner.md walks through it;
 * examples/plugin_greedy.c is one. */
#ifndef QUADPLAN_PLANNER_PLUGIN_H
#define QUADPLAN_PLANNER_PLUGIN_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

#define QUADPLAN_PLANNER_ABI_VERSION 2

/* The discrete actions: hover, then a unit acceleration along +x, -x, +y, -y, +z, -z. */
enum { QUADPLAN_ACTION_COUNT = 7 };

/* One decision's observation; the pointers are valid for the call only. */
typedef struct quadplan_observation {
  int32_t step;          /* decisions taken so far in the episode */
  double time;           /* s since the episode began */
  double position[3];    /* m, the vehicle's centre */
  double velocity[3];    /* m/s */
  double goal[3];        /* m */
  int32_t sphere_count;  /* the obstacles, moving or not */
  const double* spheres; /* sphere_count rows of 7: centre (m), velocity (m/s), radius (m) */
  int32_t feature_count; /* 6 + sensor rays */
  const float* features; /* the learned planners' features: velocity / terminal speed, goal
                            offset / box diagonal, range readings / sensor range */
} quadplan_observation;

typedef struct quadplan_planner_api {
  uint32_t abi_version; /* QUADPLAN_PLANNER_ABI_VERSION */
  /* A new planner from the section's `params` as JSON text ("{}" when none). On bad params it
   * returns NULL and writes a one-line reason (NUL-terminated, at most error_size bytes). */
  void* (*create)(const char* params_json, char* error, size_t error_size);
  /* Called before each episode with its seed (0 to 2^64 - 1), the source of any randomness. */
  void (*reset)(void* planner, uint64_t seed);
  /* The action, 0 .. QUADPLAN_ACTION_COUNT - 1, for the next decision period; -1 with a reason
   * in error ends the episode with the outcome planner_error and that reason in its record (the
   * run goes on: reset starts the next episode). NULL for a planner of directions only. */
  int32_t (*decide)(void* planner, const quadplan_observation* observation, char* error,
                    size_t error_size);
  void (*destroy)(void* planner);
  /* Since version 2, for task.actions: continuous: writes the acceleration direction a for the
   * next decision period (the vehicle accelerates by beta * a; |a| <= 1, a longer one is scaled
   * to length 1) and returns 0; -1 with a reason in error ends the episode as decide's -1 does.
   * NULL for a planner of discrete actions only. */
  int32_t (*decide_direction)(void* planner, const quadplan_observation* observation,
                              double direction[3], char* error, size_t error_size);
} quadplan_planner_api;

/* The one symbol a plugin exports (visible even where a build hides symbols by default). */
#if defined(__GNUC__)
#define QUADPLAN_PLUGIN_EXPORT __attribute__((visibility("default")))
#else
#define QUADPLAN_PLUGIN_EXPORT
#endif
QUADPLAN_PLUGIN_EXPORT const quadplan_planner_api* quadplan_planner_plugin(void);

#ifdef __cplusplus
}
#endif

#endif /* QUADPLAN_PLANNER_PLUGIN_H */
