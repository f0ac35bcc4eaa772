/* A planner of your own as another program, in C: it always hovers. quadplan runs it as
 *
 *   planner: {kind: process, command: [build/examples/quadplan_process_hover]}
 *
 * and speaks protocol 1 with it in JSON lines (docs/your-planner.md). This one needs no JSON
 * parser: it only tells the three messages apart by their first key. It is also what
 * quadplan_perf's BM_ProcessDecision measures the protocol's round trip with. */
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

static int starts_with(const char* line, const char* prefix) {
  return strncmp(line, prefix, strlen(prefix)) == 0;
}

int main(void) {
  char* line = NULL;
  size_t capacity = 0;
  /* One message a line; quadplan writes no spaces before the first key. */
  while (getline(&line, &capacity, stdin) > 0) {
    if (starts_with(line, "{\"observation\"")) {
      fputs("{\"action\": 0}\n", stdout);
    } else if (starts_with(line, "{\"hello\"")) {
      fputs("{\"ready\": true}\n", stdout);
    } else if (!starts_with(line, "{\"reset\"")) {
      fprintf(stderr, "unknown message: %.60s\n", line);
      return 1;
    }
    fflush(stdout); /* a pipe is block-buffered: without this quadplan waits for the answer */
  }
  free(line);
  return 0;
}
