#include "planners/search_budget.hpp"

#include <gtest/gtest.h>

#include <thread>

namespace quadplan {
namespace {

TEST(SearchBudget, AnIterationStartsOnlyWhenItsStepsFit) {
  SearchBudget search(21, 0.0);
  std::int64_t steps = 0, iterations = 0;
  while (search.allows(steps, 7)) {
    steps += 7;
    ++iterations;
  }
  EXPECT_EQ(iterations, 3);
  EXPECT_FALSE(SearchBudget(6, 0.0).allows(0, 7));
}

TEST(SearchBudget, TheDeadlineEndsTheSearchAfterTheFirstIteration) {
  SearchBudget search(1000000, 1e-6);
  EXPECT_TRUE(search.allows(0, 1));  // the first iteration always runs
  std::this_thread::sleep_for(std::chrono::milliseconds(1));
  EXPECT_FALSE(search.allows(1, 1));
}

}  // namespace
}  // namespace quadplan
