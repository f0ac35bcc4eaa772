// When a tree search stops (OpdTree, MctsTree): when its next iteration would take it past its
// budget of planning-model steps, or, with a deadline, once that much wall-clock time has passed
// since the search began. The first iteration always runs when it fits the budget; the clock is
// read only with a deadline, and then once per iteration.
#pragma once

#include <chrono>
#include <cstdint>

namespace quadplan {

class SearchBudget {
 public:
  // `deadline_ms` <= 0: the budget alone.
  SearchBudget(std::int64_t budget, double deadline_ms)
      : budget_(budget), deadline_ms_(deadline_ms), start_(Clock::now()) {}

  // Whether an iteration that costs `cost` more model steps may start, `used` being spent.
  bool allows(std::int64_t used, std::int64_t cost) {
    if (started_ && deadline_ms_ > 0 &&
        std::chrono::duration<double, std::milli>(Clock::now() - start_).count() >= deadline_ms_) {
      return false;
    }
    started_ = true;
    return used + cost <= budget_;
  }

 private:
  using Clock = std::chrono::steady_clock;
  std::int64_t budget_;
  double deadline_ms_;
  Clock::time_point start_;
  bool started_ = false;  // the deadline is checked after each iteration, not before the first
};

}  // namespace quadplan
