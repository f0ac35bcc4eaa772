// A hand-made deterministic model for tree-search unit tests: rewards depend only on the depth
// and the first action taken, from a small table.
#pragma once

#include <functional>

namespace quadplan::testing {

struct ToyModel {
  // reward(depth, first action, action) for the step taken at `depth` (0 at the root).
  std::function<double(int, int, int)> reward;
  int depth = 0;
  int first = -1;
  bool crashed = false;
  int* steps = nullptr;  // counts every step, when set

  double step(int action) {
    if (steps) ++*steps;
    if (crashed) return 0.0;
    if (depth == 0) first = action;
    const double r = reward(depth, first, action);
    ++depth;
    if (r < 0) {  // a negative entry marks a crash
      crashed = true;
      return 0.0;
    }
    return r;
  }
  bool terminal() const { return crashed; }
  double absorbing_reward() const { return 0.0; }
  void shift_time(double) {}
};

}  // namespace quadplan::testing
