#include "planners/opd_tree.hpp"

#include <gtest/gtest.h>

#include "tests/planners/toy_model.hpp"

namespace quadplan {
namespace {

using testing::ToyModel;

// Action 0 pays 1 at once and nothing after; action 1 pays 0.6 at once and 1 at every later
// step; the others pay nothing. With gamma 0.5 OPD must look past the immediate reward.
ToyModel delayed_reward() {
  ToyModel m;
  m.reward = [](int depth, int first, int action) {
    if (depth == 0) return action == 0 ? 1.0 : (action == 1 ? 0.6 : 0.0);
    return first == 1 ? 1.0 : 0.0;
  };
  return m;
}

TEST(OpdTree, BoundsOfAHandMadeTree) {
  OpdTree<ToyModel> tree;
  OpdLimits limits;
  limits.gamma = 0.5;

  limits.budget = 7;  // one expansion: the root's children
  tree.plan(delayed_reward(), limits);
  const auto& n = tree.nodes();
  ASSERT_EQ(n.size(), 8u);
  EXPECT_DOUBLE_EQ(n[1].lower, 1.0);  // action 0: path reward 1
  EXPECT_DOUBLE_EQ(n[1].upper, 2.0);  // + gamma / (1 - gamma)
  EXPECT_DOUBLE_EQ(n[2].lower, 0.6);
  EXPECT_DOUBLE_EQ(n[2].upper, 1.6);
  EXPECT_DOUBLE_EQ(n[0].lower, 1.0);
  EXPECT_DOUBLE_EQ(n[0].upper, 2.0);
  EXPECT_EQ(tree.best_action(), 0);

  limits.budget = 14;  // then the most optimistic leaf, action 0, whose children pay 0
  tree.plan(delayed_reward(), limits);
  EXPECT_EQ(tree.nodes()[1].first_child, 8);
  EXPECT_DOUBLE_EQ(tree.nodes()[1].lower, 1.0);
  EXPECT_DOUBLE_EQ(tree.nodes()[1].upper, 1.5);  // 1 + 0 + gamma^2 / (1 - gamma)
  EXPECT_DOUBLE_EQ(tree.nodes()[0].upper, 1.6);  // action 1 is now the most optimistic
  EXPECT_EQ(tree.best_action(), 0);

  limits.budget = 21;  // so action 1 is expanded: 0.6 + 0.5 * 1 beats 1
  tree.plan(delayed_reward(), limits);
  EXPECT_EQ(tree.nodes()[2].first_child, 15);
  EXPECT_DOUBLE_EQ(tree.nodes()[2].lower, 1.1);
  EXPECT_DOUBLE_EQ(tree.nodes()[2].upper, 1.6);
  EXPECT_EQ(tree.best_action(), 1);
  EXPECT_EQ(tree.model_steps(), 21);
}

// The search's shares of the root actions: nodes below each (the soft target a distilled student
// imitates). Budget 21 is the hand-made tree's third step: actions 0 and 1 expanded once.
TEST(OpdTree, RootNodeSharesCountTheNodesBelowEachAction) {
  OpdTree<ToyModel> tree;
  tree.plan(delayed_reward(), OpdLimits{21, 0.5, 0.0});
  std::array<double, kActionCount> shares{};
  tree.root_node_shares(shares);
  EXPECT_DOUBLE_EQ(shares[0], 8.0 / 21);
  EXPECT_DOUBLE_EQ(shares[1], 8.0 / 21);
  for (int a = 2; a < kActionCount; ++a) EXPECT_DOUBLE_EQ(shares[a], 1.0 / 21) << a;
}

TEST(OpdTree, RespectsTheBudgetExactly) {
  for (std::int64_t budget : {7, 50, 700, 7000}) {
    int steps = 0;
    ToyModel m = delayed_reward();
    m.steps = &steps;
    OpdTree<ToyModel> tree;
    tree.plan(m, OpdLimits{budget, 0.9, 0.0});
    EXPECT_EQ(steps, budget / 7 * 7) << budget;
    EXPECT_EQ(tree.model_steps(), steps);
  }
}

TEST(OpdTree, CrashesAreTerminalWithExactBounds) {
  ToyModel m;
  m.reward = [](int, int, int action) { return action == 2 ? 0.5 : -1.0; };  // all else crash
  OpdTree<ToyModel> tree;
  tree.plan(m, OpdLimits{70, 0.9, 0.0});
  const auto& n = tree.nodes();
  EXPECT_DOUBLE_EQ(n[1].lower, 0.0);
  EXPECT_DOUBLE_EQ(n[1].upper, 0.0);  // crashed: nothing more to hope for
  EXPECT_EQ(n[1].first_child, -1);    // and never expanded
  EXPECT_EQ(tree.best_action(), 2);
}

TEST(OpdTree, ReuseRebasesTheKeptSubtree) {
  OpdTree<ToyModel> tree;
  OpdLimits limits{21, 0.5, 0.0};
  tree.plan(delayed_reward(), limits);
  ASSERT_EQ(tree.best_action(), 1);
  tree.reuse(1, 0.2);
  const auto& n = tree.nodes();
  ASSERT_EQ(n.size(), 8u);  // action 1's node and its seven children
  EXPECT_EQ(n[0].depth, 0);
  EXPECT_DOUBLE_EQ(n[0].path, 0.0);
  EXPECT_DOUBLE_EQ(n[1].path, 1.0);   // (1.1 - 0.6) / 0.5: the reward of the next step
  EXPECT_DOUBLE_EQ(n[1].upper, 2.0);  // 1 + gamma / (1 - gamma)
}

// A model whose first action always pays and the others never do: every expansion goes down
// that one branch (a chain), so the subtree kept under it is all but the root and its siblings.
// Untrimmed, the kept tree grew by the budget at every decision; trimmed, the two vectors stay
// within max_nodes() (what the memory limit counts) and the plan keeps taking that action.
TEST(OpdTree, ReuseStaysWithinMaxNodes) {
  ToyModel m;
  m.reward = [](int, int, int action) { return action == 0 ? 1.0 : 0.0; };
  constexpr std::int64_t kBudget = 70;
  OpdTree<ToyModel> tree;
  for (int decision = 0; decision < 30; ++decision) {
    tree.plan(m, OpdLimits{kBudget, 0.9, 0.0});
    ASSERT_EQ(tree.best_action(), 0) << decision;
    ASSERT_LE(tree.nodes().size(), static_cast<std::size_t>(2 * kBudget + 1)) << decision;
    ASSERT_LE(tree.capacity(), OpdTree<ToyModel>::max_nodes(kBudget, true)) << decision;
    tree.reuse(0, 0.2);
    ASSERT_LE(tree.nodes().size(), static_cast<std::size_t>(kBudget + 1)) << decision;
  }
  // The first decision's tree, untrimmed: the chain of 10 expansions, 7 nodes each, and the root.
  OpdTree<ToyModel> fresh;
  fresh.plan(m, OpdLimits{kBudget, 0.9, 0.0});
  EXPECT_EQ(fresh.nodes().size(), 71u);
  EXPECT_LE(fresh.capacity(), OpdTree<ToyModel>::max_nodes(kBudget, false));
}

}  // namespace
}  // namespace quadplan
