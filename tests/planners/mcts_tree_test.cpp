#include "planners/mcts_tree.hpp"

#include <gtest/gtest.h>

#include "tests/planners/toy_model.hpp"

namespace quadplan {
namespace {

using testing::ToyModel;

ToyModel action3_pays() {
  ToyModel m;
  m.reward = [](int, int first, int) { return first == 3 ? 1.0 : 0.1; };
  return m;
}

TEST(MctsTree, TriesEveryRootActionFirst) {
  MctsTree<ToyModel> tree;
  MctsLimits limits;
  limits.rollout_horizon = 0;
  limits.budget = 7;
  Rng rng(1);
  tree.plan(action3_pays(), limits, rng);
  for (int a = 0; a < kActionCount; ++a)
    EXPECT_EQ(tree.nodes()[tree.nodes()[0].children[a]].visits, 1);
}

TEST(MctsTree, UctSelectsTheBestValueWhenVisitsAreEqual) {
  MctsTree<ToyModel> tree;
  MctsLimits limits;
  limits.rollout_horizon = 0;
  limits.budget = 7;
  Rng rng(1);
  tree.plan(action3_pays(), limits, rng);
  // All children visited once: the exploration bonus is equal, so the value decides.
  const int selected = tree.select();
  EXPECT_EQ(selected, tree.nodes()[0].children[3]);
  const auto& root = tree.nodes()[0];
  const auto& best = tree.nodes()[root.children[3]];
  EXPECT_NEAR(tree.uct(best, root.visits), 1.0 * (1 - 0.9) + 0.3 * std::sqrt(std::log(7.0)), 1e-12);
}

TEST(MctsTree, ExplorationTermFavoursTheLessVisited) {
  MctsTree<ToyModel> tree;
  MctsLimits limits;
  limits.exploration = 1.0;
  MctsTree<ToyModel>::Node often{action3_pays(), 0, {}, 100, 0.0, 0.5};
  MctsTree<ToyModel>::Node rarely{action3_pays(), 0, {}, 2, 0.0, 0.5};
  Rng rng(1);
  limits.budget = 7;
  tree.plan(action3_pays(), limits, rng);  // sets the limits used by uct()
  EXPECT_GT(tree.uct(rarely, 102), tree.uct(often, 102));
}

TEST(MctsTree, ConvergesOnThePayingActionWithinBudget) {
  int steps = 0;
  ToyModel m = action3_pays();
  m.steps = &steps;
  MctsTree<ToyModel> tree;
  MctsLimits limits;
  limits.budget = 2000;
  Rng rng(5);
  tree.plan(m, limits, rng);
  EXPECT_EQ(tree.most_visited_root_action(), 3);
  EXPECT_LE(steps, 2000);
  EXPECT_EQ(tree.model_steps(), steps);
  // The visit shares (a distilled student's soft target) sum to 1, the paying action's largest.
  std::array<double, kActionCount> shares{};
  tree.root_visit_shares(shares);
  double total = 0.0;
  for (int a = 0; a < kActionCount; ++a) {
    total += shares[a];
    if (a != 3) {
      EXPECT_LT(shares[a], shares[3]) << a;
    }
  }
  EXPECT_NEAR(total, 1.0, 1e-12);
}

}  // namespace
}  // namespace quadplan
