/* A plugin built against ABI version 1, whose table ends after destroy (no decide_direction):
 * quadplan must still load it for discrete actions, never read past its table, and refuse it
 * for task.actions: continuous. Always +x, so that its flight is not hover's. */
#include <stddef.h>
#include <stdint.h>

#include <quadplan/planner_plugin.h>

typedef struct {
  uint32_t abi_version;
  void* (*create)(const char*, char*, size_t);
  void (*reset)(void*, uint64_t);
  int32_t (*decide)(void*, const quadplan_observation*, char*, size_t);
  void (*destroy)(void*);
} version1_api;

static int planner;

static void* create(const char* params_json, char* error, size_t error_size) {
  (void)params_json, (void)error, (void)error_size;
  return &planner;
}

static void reset(void* p, uint64_t seed) {
  (void)p, (void)seed;
}

static int32_t decide(void* p, const quadplan_observation* o, char* error, size_t error_size) {
  (void)p, (void)o, (void)error, (void)error_size;
  return 1; /* +x */
}

static void destroy(void* p) {
  (void)p;
}

const quadplan_planner_api* quadplan_planner_plugin(void) {
  static const version1_api api = {1, create, reset, decide, destroy};
  return (const quadplan_planner_api*)(const void*)&api;
}
